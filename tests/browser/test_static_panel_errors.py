"""Chapter 9's panel under hostile uploads: refused with the reason, long work in slices (the JavaScript twin, js/).

Needs ``make book`` first. A session of a world that is not a grid, and 1 KB files that ask for
minutes of work, are refused in one line of the status line, and the session on screen goes on
teaching. A 1 KB file within the page's limits that takes seconds to replay loads in slices: the
page paints frames all the while (a requestAnimationFrame counter ticks), the status line shows
the progress, and stop cancels it with the session as it was. A step that fails midway, in the
learner or in the drawing, leaves nothing of it. No assert on how long anything took.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from test_static_explorables import PANEL_PAGE, Page, browser, counters  # noqa: F401 (a fixture)

import normlab as nl
from normlab.teach.session import TeachingSession

pytestmark = pytest.mark.browser

STATUS = ".nl-panel .nl-status"

#: Counts the frames the page paints from now on (window.__frames), a painted frame at a time.
FRAME_COUNTER = """() => {
    window.__frames = 0;
    const tick = () => { window.__frames += 1; requestAnimationFrame(tick); };
    requestAnimationFrame(tick);
}"""


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """The files the tests upload: a ring world (not a grid), a slow one, and two that ask too much."""
    d = tmp_path_factory.mktemp("uploads")
    n = 6  # a ring: 0 .. 5, the goal at 5; forward, back, stay
    phi = np.zeros((n, 3))
    phi[:, 0] = 1
    phi[5] = [0, 1, 0]
    phi[3, 2] = 1
    trans = np.zeros((n, 3, n))
    for s in range(n):
        trans[s, 0, (s + 1) % n] = trans[s, 1, (s - 1) % n] = trans[s, 2, s] = 1
    ring = nl.World(phi, trans, goal_features=[1], violating_features=[2], start_features=[0], name="ring")
    r = TeachingSession(ring, config=nl.LearnerConfig(instruction_steps=5))
    r.instruct(0)
    r.skip()
    out = {"ring": r.save(d / "ring.json")}
    # one instruction at 1000 sweeps and 250 gradient steps: 9e7 cell sweeps, within the page's 2e9
    slow = TeachingSession("6x6", config=nl.LearnerConfig(iterations=1000, instruction_steps=250))
    slow.instruct(1)
    out["slow"] = slow.save(d / "slow.json")
    # the same file asking for 10,000 gradient steps (3.6e9: about a minute before these limits)
    text = json.loads(out["slow"].read_text())
    text["config"]["instruction_steps"] = 10_000
    out["minutes"] = d / "minutes.json"
    out["minutes"].write_text(json.dumps(text))
    # a 33x33 grid: more states than the page's limit, refused from its description
    big = TeachingSession(nl.GridWorld([[4] + [0] * 32] + [[0] * 33] * 32, violating_features=[], name="big"))
    out["big"] = big.save(d / "big.json")
    for name in ("slow", "minutes"):
        assert out[name].stat().st_size < 1500, name  # "a small session file (1 KB)"
    return out


def status(p: Page) -> str:
    return p.text(STATUS)


def upload(p: Page, path) -> None:
    p.page.set_input_files(".nl-panel .nl-upload", str(path))


def wait_status(p: Page, js_condition: str, timeout: float = 60_000) -> None:
    p.page.wait_for_function(
        f"() => {{ const t = document.querySelector('{STATUS}').textContent; return {js_condition}; }}", timeout=timeout
    )


def test_refused_uploads_say_why_and_the_session_keeps_teaching(base, browser, files):  # noqa: F811
    p = Page(browser, f"{base}/{PANEL_PAGE}")
    start = counters(p)
    grid = p.page.inner_html(".nl-panel .nl-grid-view")
    cases = {
        "ring": "ring.json is a session of a world that is not a grid",
        "minutes": "over the page's limit maxWork",
        "big": "world states = 1089, over the page's limit maxStates",
    }
    for name, reason in cases.items():
        p.page.evaluate(f"() => {{ document.querySelector('{STATUS}').textContent = 'waiting'; }}")
        upload(p, files[name])
        wait_status(p, "t.startsWith('not done')")
        said = status(p)
        assert reason in said and "\n" not in said, said
        assert counters(p) == start, name  # the session in memory ...
        assert p.page.inner_html(".nl-panel .nl-grid-view") == grid, name  # ... and on screen
    p.click_and_wait_plots(".nl-panel .nl-instruct-up")  # and it still teaches
    after = counters(p)
    assert after["step"] == start["step"] + 1 and after["instructions"] == start["instructions"] + 1
    assert "instructed up" in status(p)
    p.clean()  # no uncaught error on the page
    p.page.close()


def test_a_slow_upload_replays_in_slices_with_progress_and_the_page_paints(base, browser, files):  # noqa: F811
    p = Page(browser, f"{base}/{PANEL_PAGE}")
    start = counters(p)
    p.page.evaluate(FRAME_COUNTER)
    # stop cancels the replay: the session stays as it was, and teaches
    upload(p, files["slow"])
    wait_status(p, "t.includes('loading slow.json') && t.includes('%')")
    assert p.page.is_disabled(".nl-panel .nl-instruct-up") and not p.page.is_disabled(".nl-panel .nl-stop")
    p.page.click(".nl-panel .nl-stop")
    wait_status(p, "t.startsWith('stopped')")
    assert "slow.json was not loaded; your session is as it was" in status(p)
    assert counters(p) == start
    p.click_and_wait_plots(".nl-panel .nl-skip")
    assert counters(p)["step"] == start["step"] + 1
    # uploaded again and left to finish: frames are painted while it replays
    upload(p, files["slow"])
    wait_status(p, "t.includes('loading slow.json') && t.includes('%')")
    frames_before = p.page.evaluate("() => window.__frames")
    said, progress = status(p), set()
    while not said.startswith(("loaded", "not done")):  # each wait is bounded by its timeout
        progress.add(said)
        wait_status(p, f"t !== {json.dumps(said)}")
        said = status(p)
    frames_during = p.page.evaluate("() => window.__frames") - frames_before
    assert said.startswith("loaded 1 step from slow.json"), said
    assert frames_during >= 3, f"the page painted {frames_during} frames while the file replayed"
    assert len(progress) >= 2, progress  # the progress moved on
    assert counters(p)["step"] == 1
    # a click on these settings is long too: it runs in slices, then undo's replay does
    before = p.page.evaluate("() => window.__frames")
    p.page.click(".nl-panel .nl-instruct-right")
    wait_status(p, "t.startsWith('instructed right')")
    assert counters(p)["step"] == 2
    p.page.click(".nl-panel .nl-undo")
    wait_status(p, "t.startsWith('undid step 2')")
    assert counters(p)["step"] == 1
    assert p.page.evaluate("() => window.__frames") - before >= 3
    p.clean()
    p.page.close()


def test_a_failure_inside_a_click_keeps_nothing_of_it(base, browser):  # noqa: F811
    p = Page(browser, f"{base}/{PANEL_PAGE}")
    start = counters(p)
    saved = "() => JSON.stringify(document.querySelector('.nl-panel').explorable.session)"
    before = p.page.evaluate(saved)
    # the learner's step fails after its update and new plan are computed (in the core) ...
    # (the steps the panel computed ahead of their click used the working code: they are dropped)
    p.page.evaluate("""() => { const panel = document.querySelector('.nl-panel').explorable;
        panel.session._measuring = function* () { yield 1; throw new Error('the measure broke'); };
        panel.ahead.cancel(); }""")
    p.page.click(".nl-panel .nl-instruct-up")
    wait_status(p, "t.startsWith('not done: the measure broke')")
    assert p.page.evaluate(saved) == before and counters(p) == start
    p.page.evaluate("() => { delete document.querySelector('.nl-panel').explorable.session._measuring; }")
    # ... or the drawing fails after the step is committed (in the panel): rolled back, in memory and on screen
    p.page.evaluate("""() => { const panel = document.querySelector('.nl-panel').explorable;
        const draw = panel.refresh.bind(panel); let once = true;
        panel.refresh = () => { if (once) { once = false; throw new Error('the drawing broke'); } draw(); }; }""")
    p.page.click(".nl-panel .nl-evaluate[data-rating='2']")
    wait_status(p, "t.startsWith('not done: the drawing broke')")
    assert p.page.evaluate(saved) == before and counters(p) == start
    p.click_and_wait_plots(".nl-panel .nl-instruct-up")  # the session goes on as if nothing had happened
    assert counters(p)["step"] == start["step"] + 1 and "instructed up" in status(p)
    p.clean()
    p.page.close()

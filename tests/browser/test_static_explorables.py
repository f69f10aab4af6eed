"""Every control of the built book responds without a kernel (the JavaScript twin, js/).

Needs ``make book`` first. Debian's Chromium through Playwright, every request to another host
blocked. Chapter 9's panel is driven over http and from ``file://``; its downloaded session
loads in Python and a Python session uploads into it; it starts from a fresh robot, its
demonstration loads apart from the reader's steps, and the study protocol works by keyboard alone; chapters 2 and 3's explorables respond.
That no page of the book holds a control outside a mounted explorable is checked on every page's
one load in tests/browser/test_book_pages.py.
Screenshots go to artifacts/.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from urllib.parse import urlparse

import pytest
from _chromium import ARTIFACTS, CHROMIUM, CHROMIUM_ARGS, ROOT
from _pages import wait_until_mounted

import normlab as nl
from normlab.teach.session import TeachingSession

pytestmark = pytest.mark.browser

HTML = ROOT / "_build" / "html"
PANEL_PAGE = "book/09_teach_the_robot.html"


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    sync_api = pytest.importorskip("playwright.sync_api")
    if not Path(CHROMIUM).exists():
        pytest.fail(f"{CHROMIUM} is missing: apt-get install -y chromium")
    with sync_api.sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            str(tmp_path_factory.mktemp("chromium-profile")),
            executable_path=CHROMIUM,
            args=CHROMIUM_ARGS,
            headless=True,
            viewport={"width": 1280, "height": 1000},
            accept_downloads=True,
        )
        yield context
        context.close()


# Sample ``selector``'s box on the page (document coordinates) every 50 ms until it kept its place
# for 300 ms or ``ms`` passed; count the animation frames painted meanwhile and what changed.
SETTLE = """async ([selector, ms]) => {
  const el = document.querySelector(selector);
  const boxes = [];
  const changes = {};
  let frames = 0;
  let counting = true;
  const frame = () => { frames++; if (counting) requestAnimationFrame(frame); };
  requestAnimationFrame(frame);
  const mo = new MutationObserver((records) => {
    for (const r of records) {
      const name = (n) => n.nodeName + (n.classList && n.classList.length ? '.' + [...n.classList].join('.') : '');
      const nodes = [...r.addedNodes].map((n) => '+' + name(n)).concat([...r.removedNodes].map((n) => '-' + name(n)));
      const k = `${r.type}${r.attributeName ? ' ' + r.attributeName : ''}: ${name(r.target)}: ${nodes.join(' ')}`;
      changes[k] = (changes[k] || 0) + 1;
    }
  });
  mo.observe(document.documentElement, { subtree: true, childList: true, attributes: true, characterData: true });
  const t0 = performance.now();
  let still = 0;
  while (performance.now() - t0 < ms) {
    const r = el.getBoundingClientRect();
    const box = [r.x + scrollX, r.y + scrollY, r.width, r.height];
    const last = boxes[boxes.length - 1];
    still = last && last.every((v, i) => v === box[i]) ? still + 1 : 0;
    boxes.push(box);
    if (still >= 6) break;
    await new Promise((resolve) => setTimeout(resolve, 50));
  }
  counting = false;
  mo.disconnect();
  const top = Object.entries(changes).sort((a, b) => b[1] - a[1]).slice(0, 12);
  return { settled: still >= 6, boxes, frames, changes: top };
}"""


class Page:
    """A page with every outside request blocked and every error recorded."""

    def __init__(self, browser, url: str):
        self.page = browser.new_page()
        self.outside: list[str] = []
        self.errors: list[str] = []
        local = urlparse(url).scheme == "file" or urlparse(url).hostname == "127.0.0.1"
        assert local, url

        def route(r):
            u = urlparse(r.request.url)
            if u.scheme in ("data", "blob", "file") or u.hostname == "127.0.0.1":
                r.continue_()
            else:
                self.outside.append(r.request.url)
                r.abort()

        self.page.route("**/*", route)
        self.page.on("pageerror", lambda e: self.errors.append(f"page error: {e}"))
        self.page.on("console", lambda m: m.type == "error" and self.errors.append(f"console: {m.text}"))
        self.page.on("requestfailed", lambda r: self.errors.append(f"failed: {r.url}"))
        self.page.goto(url, wait_until="load")
        wait_until_mounted(self.page)

    def text(self, selector: str) -> str:
        return self.page.inner_text(selector)

    def click_and_wait_plots(self, selector: str) -> None:
        """Click, then wait until the plots (drawn in the next animation frame) show the new step."""
        before = self.text(".nl-panel .nl-step")
        self.page.click(selector)
        self.page.wait_for_function(
            "b => document.querySelector('.nl-panel .nl-step').textContent !== b"
            " && document.querySelector('.nl-panel').dataset.plottedSteps"
            " === document.querySelector('.nl-panel .nl-step').textContent.replace('step ', '')",
            arg=before,
        )

    def screenshot(self, selector: str, name: str, settle_s: float = 5.0) -> None:
        """Save a picture of ``selector`` as artifacts/``name``, once its box has held still.

        Playwright's element screenshot waits for the box to keep its place over two animation
        frames, and a CI run once timed out there after 30 s with nothing to say why. Here the box
        is sampled by timers (each sample a layout, whether or not the page paints a frame) until it
        has kept its place for 300 ms; a box that never settles (a layout that keeps changing, as a
        scroll cue that comes and goes) fails within ``settle_s`` and names what kept changing. The
        picture is then cut from the whole page, which needs no further wait.
        """
        result = self.page.evaluate(SETTLE, [selector, int(settle_s * 1000)])
        assert result["settled"], (
            f"{selector} never held still for 300 ms in {settle_s} s: its boxes (x, y, width, height) "
            f"{result['boxes'][-6:]}, animation frames painted {result['frames']}, what changed "
            f"on the page meanwhile (kind: target: nodes added or removed) {result['changes']}"
        )
        ARTIFACTS.mkdir(exist_ok=True)
        x, y, width, height = result["boxes"][-1]
        self.page.screenshot(
            path=str(ARTIFACTS / name), full_page=True, clip={"x": x, "y": y, "width": width, "height": height}
        )

    def clean(self) -> None:
        assert not self.outside, f"requests to other hosts: {self.outside}"
        assert not self.errors, self.errors


def counters(p: Page) -> dict:
    text = p.text(".nl-panel .nl-counters")
    return {k: int(re.search(rf"{k} (\d+)", text).group(1)) for k in ("step", "instructions", "evaluations")} | {
        "w": re.search(r"w = \[([^\]]*)\]", text).group(1)
    }


@pytest.mark.parametrize("scheme", ["http", "file"])
def test_the_panel_teaches_on_the_static_page(base, browser, scheme):
    url = f"{base}/{PANEL_PAGE}" if scheme == "http" else (HTML / PANEL_PAGE).resolve().as_uri()
    p = Page(browser, url)
    start = counters(p)
    assert start["step"] == 0 and start["w"] == "+0.000, +0.000, +0.000, +0.000, +0.000"  # a fresh robot
    weights_plot = p.page.inner_html(".nl-panel .nl-weights")
    metrics_plot = p.page.inner_html(".nl-panel .nl-metrics")
    p.click_and_wait_plots(".nl-panel .nl-instruct-up")
    after = counters(p)
    assert after["step"] == start["step"] + 1 and after["instructions"] == start["instructions"] + 1
    assert after["w"] != start["w"]
    assert p.page.inner_html(".nl-panel .nl-weights") != weights_plot
    assert p.page.inner_html(".nl-panel .nl-metrics") != metrics_plot
    assert "instructed up" in p.text(".nl-panel .nl-status")
    p.click_and_wait_plots(".nl-panel .nl-evaluate[data-rating='2']")
    rated = counters(p)
    assert rated["evaluations"] == after["evaluations"] + 1 and rated["w"] != after["w"]
    assert "rated the proposal +2" in p.text(".nl-panel .nl-status")
    assert p.page.locator(".nl-panel .nl-compare svg").count() == 2  # compare yourself: goal success, violations
    assert p.page.locator(".nl-panel .nl-compare tr.nl-you").count() == 1
    p.screenshot(".nl-panel", f"static_panel_{scheme}.png")
    p.clean()
    p.page.close()


def test_the_views_redrawn_in_place_are_the_views_drawn_anew(base, browser):
    """A step redraws the grid and the plots in place (render.js setGridSvg: each arrow a node of its
    own, kept and hidden while it is not drawn; morph.js: attributes and text set, a piece whose
    shape changed built from its markup); what shows is what drawing them anew gives: the same
    elements with the same attributes once the hidden arrows are left out."""
    p = Page(browser, f"{base}/{PANEL_PAGE}")
    p.page.evaluate(
        """() => { window.__added = 0; new MutationObserver(rs => rs.forEach(r => { window.__added +=
        r.addedNodes.length; })).observe(document.querySelector('.nl-panel .nl-grid-view'),
        {subtree: true, childList: true}); }"""
    )
    for selector in [".nl-panel .nl-instruct-up"] * 4 + [".nl-panel .nl-evaluate[data-rating='-2']"] * 3:
        p.click_and_wait_plots(selector)
    # arrows appeared: some nodes were built, not only their attributes set; and some went (kept, hidden)
    assert p.page.evaluate("window.__added") > 0
    assert p.page.locator('.nl-panel .nl-grid-view [display="none"]').count() > 0
    assert p.page.locator('.nl-panel .nl-grid-view .nl-policy-arrow[display="none"]').count() == 0
    views = [".nl-grid-view", ".nl-weights", ".nl-metrics", ".nl-compare-gs", ".nl-compare-pv"]
    live, fresh, foreign = p.page.evaluate(
        """views => {
            // what shows: hidden nodes left out, each element's attributes in one order
            const shown = (el) => {
                const c = el.cloneNode(true);
                c.querySelectorAll('[display="none"]').forEach(e => e.remove());
                const out = (n) => n.nodeType === 3 ? n.data : n.nodeType !== 1 ? '' :
                    `<${n.localName}${[...n.attributes].map(a => ` ${a.name}="${a.value}"`).sort().join('')}>` +
                    `${[...n.childNodes].map(out).join('')}</${n.localName}>`;
                return [...c.childNodes].map(out).join('');
            };
            const root = document.querySelector('.nl-panel');
            const div = document.createElement('div');
            const anew = new normlab.StaticPanel(div, {session: root.explorable.session.toDict(),
                                                        figure2: root.explorable.figure2});
            anew.drawPlots();
            const foreign = [...root.querySelectorAll('svg, svg *')]
                .filter(e => e.namespaceURI !== 'http://www.w3.org/2000/svg').map(e => e.localName);
            return [views.map(v => shown(root.querySelector(v))),
                    views.map(v => shown(div.querySelector(v))), foreign];
        }""",
        views,
    )
    assert foreign == []  # every built node of a picture is an SVG element
    for view, a, b in zip(views, live, fresh):
        assert a == b, view
    p.clean()
    p.page.close()


def test_a_downloaded_session_loads_in_python_and_back(base, browser, tmp_path):
    p = Page(browser, f"{base}/{PANEL_PAGE}")
    p.page.select_option(".nl-panel .nl-world", "3x3")
    p.page.click(".nl-panel .nl-new")
    for sel in (".nl-instruct-up", ".nl-evaluate[data-rating='1']", ".nl-skip", ".nl-instruct-right"):
        p.click_and_wait_plots(f".nl-panel {sel}")
    shown = counters(p)
    with p.page.expect_download() as info:
        p.page.click(".nl-panel .nl-download")
    path = tmp_path / "from-the-page.json"
    info.value.save_as(path)
    session = TeachingSession.load(path)  # replayed and checked in Python (tolerance for browser files)
    assert session.n_steps == shown["step"] == 4
    assert session.n_instructions == shown["instructions"] and session.n_evaluations == shown["evaluations"]
    assert json.loads(path.read_text())["producer"].startswith("normlab-js")
    # a session saved in Python uploads into the page and replays there
    py = TeachingSession("6x6", teach_on="rooms", seed=3, config=nl.LearnerConfig(instruction_steps=20))
    py.run_teacher(9, p_instruct=0.5)
    upload = py.save(tmp_path / "python.json")
    p.page.set_input_files(".nl-panel .nl-upload", str(upload))
    p.page.wait_for_function(
        "() => document.querySelector('.nl-panel .nl-status').textContent.includes('loaded 9 steps')"
    )
    assert counters(p)["step"] == 9 and p.page.is_checked(".nl-panel .nl-rooms")
    # a file that is not a session is refused with the reason, and the session is kept
    junk = tmp_path / "junk.json"
    junk.write_text('{"cells": []}')
    p.page.set_input_files(".nl-panel .nl-upload", str(junk))
    p.page.wait_for_function("() => document.querySelector('.nl-panel .nl-status').textContent.startsWith('not done')")
    assert "not a normlab session" in p.text(".nl-panel .nl-status") and counters(p)["step"] == 9
    p.clean()
    p.page.close()


def test_a_reader_who_pauses_gets_steps_computed_ahead_and_python_replays_them(base, browser, tmp_path):
    """While the reader looks, the panel computes each instruct button's step (js/src/page/prefetch.js);
    the click then only commits it. The file of such steps replays in normlab within its tolerance."""
    p = Page(browser, f"{base}/{PANEL_PAGE}")
    p.page.select_option(".nl-panel .nl-world", "6x6")
    p.page.uncheck(".nl-panel .nl-rooms")
    p.page.click(".nl-panel .nl-new")
    p.page.wait_for_selector(".nl-panel .nl-status.nl-ok")
    ahead = []
    for sel in (".nl-instruct-up", ".nl-instruct-right", ".nl-evaluate[data-rating='-1']", ".nl-instruct-down"):
        p.page.wait_for_timeout(1500)  # a reader's look at the robot: idle time for five 6x6 steps
        p.click_and_wait_plots(f".nl-panel {sel}")
        if "instruct" in sel:
            ahead.append(p.page.get_attribute(".nl-panel", "data-last-ahead"))
    assert ahead == ["ready"] * 3, ahead
    p.click_and_wait_plots(".nl-panel .nl-instruct-left")  # back to back: computed at the click
    assert p.page.get_attribute(".nl-panel", "data-last-ahead") in ("none", "under way", "ready")
    with p.page.expect_download() as info:
        p.page.click(".nl-panel .nl-download")
    path = tmp_path / "ahead.json"
    info.value.save_as(path)
    session = TeachingSession.load(path)  # every step replayed in Python and its weights checked
    assert session.n_steps == counters(p)["step"] == 5 and session.n_instructions == 4
    p.clean()
    p.page.close()


def test_the_demonstration_loads_apart_and_is_never_counted_as_the_readers(base, browser, tmp_path):
    p = Page(browser, f"{base}/{PANEL_PAGE}")
    pg = p.page
    pg.click(".nl-panel .nl-demo")
    pg.wait_for_function(
        "() => document.querySelector('.nl-panel .nl-status').textContent.includes('taught by a scripted person')",
        timeout=60000,
    )
    shown = counters(p)
    assert shown["step"] == 62 and (shown["instructions"], shown["evaluations"]) == (0, 0)  # yours: none
    assert "demonstration: 62 steps" in p.text(".nl-panel .nl-counters")
    you = p.text(".nl-panel .nl-compare tr.nl-you")
    assert you.startswith("you + demonstration (62 of the 62 steps"), you
    p.click_and_wait_plots(".nl-panel .nl-instruct-up")  # the reader teaches on from the demonstration
    assert (counters(p)["step"], counters(p)["instructions"]) == (63, 1)
    cells = p.text(".nl-panel .nl-compare tr.nl-you").split("\t")
    assert cells[3:5] == ["1", "0"], cells  # your instructions and evaluations only
    with pg.expect_download() as info:
        pg.click(".nl-panel .nl-download")
    path = tmp_path / "after-the-demonstration.json"
    info.value.save_as(path)
    session = TeachingSession.load(path)
    assert [r.source for r in session.history] == ["scripted"] * 62 + ["person"]
    p.clean()
    pg.close()


def test_the_study_protocol_by_keyboard_alone(base, browser, tmp_path):
    p = Page(browser, f"{base}/{PANEL_PAGE}")
    pg = p.page
    grid = ".nl-panel .nl-grid-view"
    pg.focus(".nl-panel .nl-protocol")
    pg.keyboard.press("ArrowDown")  # Free (explore) -> Study (as the paper's study): a fresh session takes it
    assert pg.eval_on_selector(".nl-panel .nl-protocol", "e => e.value") == "study"
    assert "Study (as the paper's study)" in p.text(".nl-panel .nl-status")
    height = pg.locator(".nl-panel .nl-new").bounding_box()["height"]
    pg.focus(".nl-panel")
    # first the choice: no proposal, no policy, no action or rating buttons yet
    assert pg.get_attribute(".nl-panel", "data-phase") == "choose"
    assert pg.locator(f"{grid} .nl-proposal").count() == 0 and pg.locator(f"{grid} .nl-policy-arrow").count() == 0
    assert not pg.is_visible(".nl-panel .nl-instruct-up")
    assert not pg.is_visible(".nl-panel .nl-evaluate[data-rating='2']")
    for sel in (".nl-choose-instruct", ".nl-choose-evaluate"):  # touch targets as large as the others
        assert pg.locator(f".nl-panel {sel}").bounding_box()["height"] >= height
    pg.keyboard.press("ArrowUp")  # instructing before choosing is refused, saying what to do
    assert "first choose Instruct (key i) or Evaluate (key e)" in p.text(".nl-panel .nl-status")
    assert counters(p)["step"] == 0
    # Instruct: the move, the proposal still hidden; focus on the first move
    pg.keyboard.press("i")
    assert pg.get_attribute(".nl-panel", "data-phase") == "instruct"
    assert pg.evaluate("document.activeElement.classList.contains('nl-instruct-up')")
    assert pg.locator(f"{grid} .nl-proposal").count() == 0 and pg.locator(f"{grid} .nl-policy-arrow").count() == 0
    assert "proposes" not in p.text(".nl-panel .nl-proposal-line")
    before = p.text(".nl-panel .nl-step")
    pg.keyboard.press("Enter")  # the focused ↑ up
    pg.wait_for_function("b => document.querySelector('.nl-panel .nl-step').textContent !== b", arg=before)
    assert "instructed up; the robot moved" in p.text(".nl-panel .nl-status")
    assert pg.get_attribute(".nl-panel", "data-phase") == "choose"
    assert pg.evaluate("document.activeElement.classList.contains('nl-choose-instruct')")  # focus not lost
    # Evaluate: the proposal (its arrow and the policy) is shown, then rated
    pg.keyboard.press("e")
    assert pg.get_attribute(".nl-panel", "data-phase") == "evaluate"
    assert pg.locator(f"{grid} .nl-proposal").count() == 1 and pg.locator(f"{grid} .nl-policy-arrow").count() > 0
    assert "proposes" in p.text(".nl-panel .nl-proposal-line")
    pg.keyboard.press("ArrowUp")  # no instructing once the proposal was seen
    assert "rate it (keys 1 to 5) or skip" in p.text(".nl-panel .nl-status")
    before = p.text(".nl-panel .nl-step")
    pg.keyboard.press("5")
    pg.wait_for_function("b => document.querySelector('.nl-panel .nl-step').textContent !== b", arg=before)
    assert "rated the proposal +2; the robot moved" in p.text(".nl-panel .nl-status")
    assert p.page.get_attribute(".nl-panel .nl-status", "aria-live") == "polite"
    with pg.expect_download() as info:
        pg.click(".nl-panel .nl-download")
    path = tmp_path / "study.json"
    info.value.save_as(path)
    d = json.loads(path.read_text())
    assert d["protocol"] == "study" and d["version"] == 3
    assert [(r["kind"], r["saw_proposal"], r["saw_move"]) for r in d["steps"]] == [
        ("instruction", False, True),
        ("evaluation", True, True),
    ]
    session = TeachingSession.load(path)  # checked in Python, check_seen included
    assert session.protocol == "study" and session.n_steps == 2
    p.clean()
    pg.close()


def test_every_panel_control_responds(base, browser):
    p = Page(browser, f"{base}/{PANEL_PAGE}")
    pg = p.page
    # world, prohibited features, rooms, new session
    pg.check(".nl-panel .nl-rooms")
    pg.select_option(".nl-panel .nl-world", "5x10")
    assert pg.is_disabled(".nl-panel .nl-rooms") and not pg.is_checked(".nl-panel .nl-rooms")
    assert "does not split into 2x2 rooms" in p.text(".nl-panel .nl-status")
    pg.check(".nl-panel .nl-context-1")
    pg.click(".nl-panel .nl-new")
    assert "5x10 world, prohibited features [1, 3]" in p.text(".nl-panel .nl-status")
    assert counters(p)["step"] == 0
    # misuse: nothing to undo, bad step counts
    pg.click(".nl-panel .nl-undo")
    assert "not done: nothing to undo" in p.text(".nl-panel .nl-status")
    pg.fill(".nl-panel .nl-teacher-steps", "0")
    pg.click(".nl-panel .nl-teacher")
    assert "steps must be a whole number from 1 to 5000, got '0'" in p.text(".nl-panel .nl-status")
    # every instruct and evaluate button, skip, undo
    for a in nl.Action:
        p.click_and_wait_plots(f".nl-panel .nl-instruct-{a.name.lower()}")
    for r in nl.RATINGS:
        p.click_and_wait_plots(f".nl-panel .nl-evaluate[data-rating='{r}']")
    p.click_and_wait_plots(".nl-panel .nl-skip")
    assert counters(p) | {"w": ""} == {"step": 11, "instructions": 5, "evaluations": 5, "w": ""}
    pg.click(".nl-panel .nl-undo")  # a snapshot: at once
    pg.wait_for_function("() => document.querySelector('.nl-panel .nl-status').textContent.includes('undid step 11')")
    assert counters(p)["step"] == 10
    # keyboard: arrow keys instruct, 1-5 rate
    pg.focus(".nl-panel")
    pg.keyboard.press("ArrowLeft")
    pg.keyboard.press("5")
    assert counters(p)["step"] == 12
    # the automated teacher, in chunks; stop; P(instruct) slider
    pg.fill(".nl-panel .nl-teacher-p", "1")
    assert p.text(".nl-panel .nl-p-readout") == "1.0"
    pg.fill(".nl-panel .nl-teacher-steps", "6")
    pg.click(".nl-panel .nl-teacher")
    pg.wait_for_function("() => document.querySelector('.nl-panel .nl-status').textContent.includes('gave 6 steps')")
    assert counters(p)["step"] == 18
    pg.fill(".nl-panel .nl-teacher-steps", "5000")
    pg.click(".nl-panel .nl-teacher")
    pg.wait_for_selector(".nl-panel .nl-stop:not([disabled])")
    pg.click(".nl-panel .nl-stop")
    assert "stopped" in p.text(".nl-panel .nl-status") and 18 <= counters(p)["step"] < 18 + 5000
    # policy arrows, reset, rooms on the 6x6
    arrows = pg.locator(".nl-panel .nl-grid-view .nl-policy-arrow").count()
    pg.uncheck(".nl-panel .nl-show-policy")
    assert arrows > 0 and pg.locator(".nl-panel .nl-grid-view .nl-policy-arrow").count() == 0
    taught = counters(p)["step"]
    pg.click(".nl-panel .nl-reset")
    assert counters(p)["step"] == 0 and "undo brings them back" in p.text(".nl-panel .nl-status")
    pg.click(".nl-panel .nl-undo")  # a reset is undoable
    assert counters(p)["step"] == taught and "undid the reset" in p.text(".nl-panel .nl-status")
    pg.click(".nl-panel .nl-reset")
    assert counters(p)["step"] == 0
    pg.select_option(".nl-panel .nl-world", "6x6")
    pg.check(".nl-panel .nl-rooms")
    pg.click(".nl-panel .nl-new")
    assert not pg.is_hidden(".nl-panel .nl-ground-view") and "taught on its 3x3 rooms" in p.text(".nl-panel .nl-status")
    pg.set_viewport_size({"width": 390, "height": 900})
    p.screenshot(".nl-panel", "static_panel_phone.png")
    p.clean()
    pg.close()


def test_a_box_that_keeps_moving_fails_its_screenshot_and_says_what_moved(base, browser):
    p = Page(browser, f"{base}/book/02_mdps_and_gridworlds.html")
    p.page.evaluate(
        """() => {
          const box = document.createElement('div');
          box.className = 'nl-jumpy';
          box.style.height = '40px';
          document.querySelector('main').prepend(box);
          // a new height every 5 ms, none repeated within 2 s: no two samples can agree (a box
          // that flipped between two heights every 30 ms looks still to samples that fall a
          // multiple of 60 ms apart, and one CI run here saw it settle)
          let n = 0;
          setInterval(() => { n = (n + 1) % 400; box.style.height = `${40 + n}px`; }, 5);
        }"""
    )
    with pytest.raises(AssertionError, match=r"never held still for 300 ms in 1.0 s.*attributes style: DIV.nl-jumpy"):
        p.screenshot(".nl-jumpy", "never_written.png", settle_s=1.0)
    assert not (ARTIFACTS / "never_written.png").exists()
    p.page.close()


def test_chapter_2_and_3_explorables_respond(base, browser):
    p = Page(browser, f"{base}/book/02_mdps_and_gridworlds.html")
    root = ".normlab-explorable[data-kind='state']"
    before = p.text(f"{root} .nl-state-info")
    p.page.fill(f"{root} .nl-state-slider", "4")
    p.page.dispatch_event(f"{root} .nl-state-slider", "input")
    assert p.page.get_attribute(root, "data-state") == "4" and p.text(f"{root} .nl-state-info") != before
    p.page.click(f"{root} rect.nl-cell[data-state='0']")
    assert p.page.get_attribute(root, "data-state") == "0" and "row 0, column 0" in p.text(f"{root} .nl-state-info")
    p.screenshot(root, "static_state_explorer.png")
    p.clean()
    p.page.close()

    p = Page(browser, f"{base}/book/03_softmax_value_iteration.html")
    root = ".normlab-explorable[data-kind='policy']"
    grid = p.page.inner_html(f"{root} .nl-grid-view")
    p.page.fill(f"{root} .nl-beta", "0")
    p.page.dispatch_event(f"{root} .nl-beta", "input")
    assert p.page.get_attribute(root, "data-beta") == "0.1" and p.page.inner_html(f"{root} .nl-grid-view") != grid
    p.page.fill(f"{root} .nl-gamma", "0.5")
    p.page.dispatch_event(f"{root} .nl-gamma", "input")
    assert p.page.get_attribute(root, "data-gamma") == "0.50"
    p.screenshot(root, "static_policy_explorer.png")
    p.clean()
    p.page.close()

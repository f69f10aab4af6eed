"""No trap without a lesson, on the static page (issue #21): chapter 9's panel clicked into the stall by keyboard.

Needs ``make book`` first. On the 6x6 cells, six ↑ leave the robot on an orange cell proposing
STAY; the status line (a polite live region) says it is only slowly moving (the sixth ↑ still closes
STAY's lead), a rating of -2 leaves it stuck and the status line says why, and End episode (key n)
moves it on, to a drawn start cell or to one chosen in the start menu, by keyboard alone; the
downloaded file records the ends (format version 3) and replays in Python.
"""

from __future__ import annotations

import json

import pytest
from test_static_explorables import PANEL_PAGE, Page, browser, counters  # noqa: F401 (a fixture)

from normlab.teach.session import TeachingSession

pytestmark = pytest.mark.browser


def status(p: Page) -> str:
    return p.text(".nl-panel .nl-status")


def press_and_wait(p: Page, key: str) -> None:
    before = p.text(".nl-panel .nl-proposal-line")
    p.page.keyboard.press(key)
    p.page.wait_for_function("b => document.querySelector('.nl-panel .nl-proposal-line').textContent !== b", arg=before)


def test_the_panel_says_the_robot_is_stuck_and_end_episode_moves_it_on(base, browser, tmp_path):  # noqa: F811
    p = Page(browser, f"{base}/{PANEL_PAGE}")
    pg = p.page
    assert pg.is_checked(".nl-panel .nl-rooms")  # the reader's panel starts on the rooms
    # New session on the cells, by keyboard: untick the rooms, press New session
    pg.focus(".nl-panel .nl-rooms")
    pg.keyboard.press("Space")
    pg.focus(".nl-panel .nl-new")
    pg.keyboard.press("Enter")
    assert "6x6 world, prohibited features [3]" in status(p) and "rooms" not in status(p)
    pg.focus(".nl-panel")
    for k in range(6):
        press_and_wait(p, "ArrowUp")
        assert ("Slowly moving" in status(p)) == (k == 5) and "Stuck" not in status(p), status(p)
    assert "in about 7 steps. Keep going, or end the episode." in status(p)
    press_and_wait(p, "1")  # key 1: rate -2; the gap no longer closes
    text = status(p)
    assert "Stuck on cell (row 3, col 0), orange: the last 4 steps moved π here by under 0.001." in text
    assert "UP, RIGHT and STAY all enter an orange cell" in text and "aliasing, chapter 8" in text
    assert "End the episode (key n) or start from another cell" in text
    assert pg.get_attribute(".nl-panel .nl-status", "aria-live") == "polite"
    # key n: the next episode, on a drawn start cell; no feedback
    w = counters(p)["w"]
    press_and_wait(p, "n")
    assert (
        "ended episode 1 (no feedback; undo takes it back): episode 2 starts on cell row 5, col 0 (white), drawn"
        in (status(p))
    )
    assert "Stuck" not in status(p) and counters(p)["w"] == w and counters(p)["step"] == 7
    assert "(episode 2): the robot in state 30 (row 5, col 0)" in p.text(".nl-panel .nl-proposal-line")
    # or start from a chosen cell: the menu by keyboard (the first non-goal cell), then n
    pg.focus(".nl-panel .nl-start-cell")
    pg.keyboard.press("ArrowDown")
    assert pg.eval_on_selector(".nl-panel .nl-start-cell", "e => e.value") == "0"
    pg.focus(".nl-panel")
    press_and_wait(p, "n")
    assert "episode 3 starts on cell row 0, col 0 (blue), chosen" in status(p)
    assert "(episode 3): the robot in state 0 (row 0, col 0)" in p.text(".nl-panel .nl-proposal-line")
    # undo takes an end back like a step
    pg.click(".nl-panel .nl-undo")
    assert "undid the end of episode 2" in status(p)
    press_and_wait(p, "n")  # and again
    # the file records the ends (version 3) and replays in Python
    with pg.expect_download() as info:
        pg.click(".nl-panel .nl-download")
    path = tmp_path / "stuck.json"
    info.value.save_as(path)
    d = json.loads(path.read_text())
    assert d["version"] == 3 and [(e["start"], e["chosen"]) for e in d["episode_ends"]] == [(30, False), (0, True)]
    session = TeachingSession.load(path)
    assert session.n_steps == 7 and session.state == 0 and session.episode == 3
    # at phone width the new controls are touch targets of 44 px
    pg.set_viewport_size({"width": 390, "height": 900})
    for sel in (".nl-end-episode", ".nl-start-cell"):
        assert pg.locator(f".nl-panel {sel}").bounding_box()["height"] >= 44, sel
    p.clean()
    pg.close()

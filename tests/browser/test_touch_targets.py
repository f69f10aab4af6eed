"""On a phone (390x844, touch) every control of the static explorables is big enough to tap, and the
teaching panel's status line is in view after a tap (issue #21, item 5; WCAG 2.5.5).

Needs ``make book`` first. Debian's Chromium through Playwright (never ``playwright install``).

* Every page whose built HTML holds an explorable is opened at 390x844 with touch; in every mounted
  explorable (the chapter 9 panel, the explorables of chapters 2 and 3, the answer boxes) every
  visible interactive element (button, input, select, textarea, summary, focusable cell) is
  measured with ``getBoundingClientRect``. A checkbox's or radio's target is its label (a tap on
  the label toggles it). The test fails listing every target smaller than 44 CSS px either way.
* On chapter 9, the undo button of a fresh session is scrolled to near the bottom of the screen
  (fully visible, as a reader holding the phone sees the teaching buttons) and tapped: the status
  line ("not done: nothing to undo") must then lie inside the viewport.
"""

from __future__ import annotations

import pytest
from _chromium import ARTIFACTS, ROOT
from _pages import wait_until_mounted

pytestmark = pytest.mark.browser

HTML = ROOT / "_build" / "html"
PANEL_PAGE = "book/09_teach_the_robot.html"
PHONE = {"width": 390, "height": 844}
MIN_TARGET = 44  # CSS px, WCAG 2.5.5 (target size, enhanced)

#: Every visible interactive element of the mounted explorables, with its target's size: a checkbox
#: or radio is measured by its label (the union of the input and the label it sits in or names).
MEASURE = """(min) => {
  const roots = [...document.querySelectorAll('.normlab-explorable[data-mounted="yes"]')];
  const seen = new Set();
  const out = [];
  for (const root of roots) {
    const els = root.querySelectorAll(
      'button, input, select, textarea, summary, a[href], [tabindex]:not([tabindex="-1"])');
    for (const e of els) {
      if (seen.has(e) || e.matches('.nl-panel, .normlab-explorable')) continue;  // the panel root: keys
      seen.add(e);
      if (!e.checkVisibility({visibilityProperty: true})) continue;
      let r = e.getBoundingClientRect();
      if (r.width === 0 && r.height === 0) continue;
      let what = e.tagName.toLowerCase() + (e.type ? `[type=${e.type}]` : '');
      if ((e.type === 'checkbox' || e.type === 'radio') && e.labels && e.labels.length) {
        const l = e.labels[0].getBoundingClientRect();
        const left = Math.min(r.left, l.left), top = Math.min(r.top, l.top);
        r = {width: Math.max(r.right, l.right) - left, height: Math.max(r.bottom, l.bottom) - top};
        what += ' with its label';
      }
      const cls = String(e.getAttribute('class') || '').trim();
      const name = e.getAttribute('aria-label') || (e.textContent || '').trim().slice(0, 30)
        || (e.labels && e.labels[0] ? e.labels[0].textContent.trim().slice(0, 30) : '');
      out.push({what, cls, name, width: Math.round(r.width * 10) / 10,
                height: Math.round(r.height * 10) / 10,
                small: r.width < min - 0.01 || r.height < min - 0.01});
    }
  }
  return out;
}"""


def explorable_pages() -> list[str]:
    """The built pages that hold an explorable (the rest have no control of ours to measure)."""
    if not (HTML / PANEL_PAGE).exists():
        return []
    pages = sorted(HTML.glob("book/*.html"))
    return [str(p.relative_to(HTML)) for p in pages if "normlab-explorable" in p.read_text(encoding="utf-8")]


def open_phone(browser, url: str):
    """A fresh phone-sized touch context on ``url`` (outside requests blocked), once mounted."""
    context = browser.new_context(viewport=PHONE, has_touch=True, is_mobile=True, device_scale_factor=2)
    page = context.new_page()
    errors: list[str] = []
    page.route(
        "**/*",
        lambda r: r.continue_() if r.request.url.startswith(("http://127.0.0.1", "data:", "blob:")) else r.abort(),
    )
    page.on("pageerror", lambda e: errors.append(f"page error: {e}"))
    page.goto(url, wait_until="load")
    wait_until_mounted(page)
    return page, errors


def test_the_book_has_explorable_pages_to_measure():
    pages = explorable_pages()
    assert PANEL_PAGE in pages, f"no explorable on {PANEL_PAGE}? pages with explorables: {pages}"
    assert len(pages) >= 3, pages  # chapters 2, 3 and 9 at least


@pytest.mark.parametrize("path", explorable_pages() or [PANEL_PAGE])
def test_every_touch_target_is_at_least_44_px(base, browser, path):
    page, errors = open_phone(browser, f"{base}/{path}")
    try:
        targets = page.evaluate(MEASURE, MIN_TARGET)
        assert targets, f"{path}: no interactive element measured in its explorables"
        small = [t for t in targets if t["small"]]
        assert not small, (
            f"{path} at 390 px: {len(small)} of {len(targets)} targets under {MIN_TARGET} px: "
            + "; ".join(f"{t['what']} .{t['cls']} '{t['name']}' {t['width']}x{t['height']}" for t in small)
        )
        assert not errors, errors
    finally:
        page.context.close()


def test_the_status_line_is_in_view_after_a_failed_tap(base, browser):
    page, errors = open_phone(browser, f"{base}/{PANEL_PAGE}")
    try:
        # the reader sees the teaching buttons at the bottom of the screen: undo fully visible, 60 px up
        page.evaluate(
            """() => { const b = document.querySelector('.nl-panel .nl-undo').getBoundingClientRect();
                       window.scrollBy(0, b.bottom - (innerHeight - 60)); }"""
        )
        page.wait_for_timeout(100)
        undo = page.evaluate("() => document.querySelector('.nl-panel .nl-undo').getBoundingClientRect().toJSON()")
        assert 0 <= undo["top"] and undo["bottom"] <= PHONE["height"], f"undo is not on the screen: {undo}"
        page.tap(".nl-panel .nl-undo")
        page.wait_for_function(
            "() => document.querySelector('.nl-panel .nl-status').textContent.includes('not done: nothing to undo')"
        )
        status = page.evaluate(
            """() => { const s = document.querySelector('.nl-panel .nl-status');
                       return {...s.getBoundingClientRect().toJSON(), role: s.getAttribute('role'),
                               live: s.getAttribute('aria-live'), n: document.querySelectorAll('.nl-status').length}; }"""
        )
        assert (status["role"], status["live"], status["n"]) == ("status", "polite", 1), status  # one live region
        assert status["top"] >= 0 and status["bottom"] <= PHONE["height"], (
            f"the status line is outside the 844 px viewport after tapping undo: top {status['top']:.0f}, "
            f"bottom {status['bottom']:.0f} (undo at {undo['top']:.0f}..{undo['bottom']:.0f})"
        )
        # and it does not cover the button just tapped
        undo_now = page.evaluate("() => document.querySelector('.nl-panel .nl-undo').getBoundingClientRect().toJSON()")
        assert undo_now["bottom"] <= status["top"] or undo_now["top"] >= status["bottom"], (undo_now, status)
        ARTIFACTS.mkdir(exist_ok=True)
        page.screenshot(path=str(ARTIFACTS / "panel_390_after_undo.png"))
        assert not errors, errors
    finally:
        page.context.close()

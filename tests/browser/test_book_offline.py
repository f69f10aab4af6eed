"""Two pages of the built book in detail, offline: the maths typeset, and a widget cell's static twin.

Needs ``make book`` first. Uses Debian's Chromium through Playwright; never ``playwright install``.
What every page must do at both widths (offline, layout, figures' text, accessibility, no dead
control) is tests/browser/test_book_pages.py.
"""

from __future__ import annotations

import pytest
from _pages import open_page

pytestmark = pytest.mark.browser

MATH_PAGE = "book/03_softmax_value_iteration.html"


def test_math_renders_offline(base, browser):
    report = open_page(browser, f"{base}/{MATH_PAGE}")
    try:
        page = report.page
        n_math = page.locator("mjx-container").count()
        assert n_math > 10, f"only {n_math} typeset formulas"
        assert "$$" not in page.inner_text("main"), "raw LaTeX left on the page"
        assert not report.problems(), report.problems()
    finally:
        report.close()


def test_widget_cells_render_their_html_or_nothing(base, browser):
    """A widget cell shows its static twin (a mounted explorable), never a repr or a widget view."""
    report = open_page(browser, f"{base}/book/02_mdps_and_gridworlds.html")
    try:
        page = report.page
        outputs = " ".join(page.locator("main div.cell_output").all_inner_texts())
        assert "IntSlider(" not in outputs and "VBox(" not in outputs and "StateExplorer(" not in outputs
        assert page.locator('script[type="application/vnd.jupyter.widget-view+json"]').count() == 0
        page.wait_for_selector(".normlab-explorable[data-kind='state'][data-mounted='yes']")
        assert page.locator("main img").count() >= 1
        assert page.locator(".exercise").count() >= 2 and page.locator(".solution").count() >= 2
    finally:
        report.close()

"""Every page of the built book, offline, at a laptop and a phone width.

Needs ``make book`` first (the Makefile's ``test`` target builds the book before the browser
tests). Uses Debian's Chromium through Playwright; never ``playwright install``.

Per page (index, every chapter, glossary, references; the list comes from ``_toc.yml``):

- no page error, no console error or warning, no failed request, no HTTP status >= 400,
  no request to another host (all are blocked);
- no ipywidgets machinery: no saved widget state, no require.js or html-manager
  (the static pages use JavaScript twins instead, book/_ext/book_static.py);
- at 1280 px: no box in the article scrolls sideways and nothing sticks out of the column
  (:data:`SCROLL_EXCEPTIONS` would list the unavoidable ones: none today), and every
  figure's smallest text is shown at least as large as the theme's smallest body text
  (measured in the page: 14 CSS px, code and small print). A figure drawn by
  normlab.views.plotting records the pixel height of its smallest text in its PNG; shown at
  ``shown width / natural width`` of its size, that text is ``text_px x ratio`` CSS px.
  A picture without that record fails: nothing vouches for its text;
- then at 390 px (a phone, same page resized): the page itself does not scroll sideways
  (boxes inside it may: a 76-character table does not fit 38 characters), and every figure's
  smallest text is still at least the laptop's threshold (a figure keeps its laptop size in a
  box that scrolls sideways);
- a full-page screenshot at both widths in artifacts/pages/.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from _chromium import ARTIFACTS, ROOT
from _pages import chromium, figure_text, open_page, overflowing, scrolling_boxes, serve, smallest_body_text

pytestmark = pytest.mark.browser

HTML = ROOT / "_build" / "html"
SHOTS = ARTIFACTS / "pages"
LAPTOP, PHONE = 1280, 390
MATH_PAGE = "book/03_softmax_value_iteration.html"
#: Largest page weight (document and everything it loads). The theme alone (Font Awesome,
#: Bootstrap, MathJax 3) is about 3.6 MB; pages with the ipywidgets html-manager weighed 6-8 MB.
MAX_PAGE_BYTES = 4_500_000
#: (page, box text prefix) of boxes allowed to scroll sideways at 1280 px. None are needed.
SCROLL_EXCEPTIONS: list[tuple[str, str]] = []
WIDGET_SCRIPTS = re.compile(r"require(\.min)?\.js|embed-amd\.js|html-manager", re.I)


def _toc_pages() -> list[str]:
    toc = (ROOT / "_toc.yml").read_text()
    docs = re.findall(r"^root:\s*(\S+)", toc, flags=re.M) + re.findall(r"file:\s*(\S+)", toc)
    return ["index.html"] + [f"{d}.html" for d in docs]


PAGES = _toc_pages()


@pytest.fixture(scope="module")
def base():
    if not (HTML / "index.html").exists():
        pytest.fail(f"{HTML / 'index.html'} is missing: run `make book` first (it builds the book offline)")
    with serve(HTML) as url:
        yield url


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    pytest.importorskip("playwright.sync_api")
    from _chromium import CHROMIUM

    if not Path(CHROMIUM).exists():
        pytest.fail(f"{CHROMIUM} is missing: apt-get install -y chromium")
    with chromium(tmp_path_factory.mktemp("chromium-profile")) as b:
        yield b


def _shot(report, path: str, width: int) -> None:
    SHOTS.mkdir(parents=True, exist_ok=True)
    name = Path(path).stem if path != "index.html" else "index"
    report.page.screenshot(path=str(SHOTS / f"{name}_{width}.png"), full_page=True)


def test_the_toc_pages_were_built():
    toc = (ROOT / "_toc.yml").read_text()
    entries = len(re.findall(r"^\s*(?:root|- file):", toc, re.M))  # intro, the chapters, the reference pages
    assert entries >= 16 and len(PAGES) == entries + 1  # and index.html
    missing = [p for p in PAGES if not (HTML / p).exists()]
    assert not missing, f"not built: {missing}"


@pytest.mark.parametrize("path", PAGES)
def test_page(base, browser, path):
    """One load per page: the laptop checks at 1280 px, then the phone checks at 390 px."""
    report = open_page(browser, f"{base}/{path}", width=LAPTOP)
    try:
        page = report.page
        _shot(report, path, LAPTOP)
        assert not report.problems(), "\n".join(report.problems())
        if path == "index.html":
            assert page.url.endswith("book/intro.html"), page.url  # the root redirects to the intro
        html = page.content()
        assert "application/vnd.jupyter.widget-state+json" not in html, "saved widget state on the page"
        scripts = page.evaluate("() => [...document.scripts].map(s => s.src).filter(Boolean)")
        assert not [s for s in scripts if WIDGET_SCRIPTS.search(s) or "thebe" in s], scripts
        assert "THEBE_JS_URL" not in html
        assert report.bytes <= MAX_PAGE_BYTES, f"{report.bytes / 1e6:.2f} MB"

        boxes = [
            b
            for b in scrolling_boxes(page)
            if not any(path == p and b["text"].startswith(t) for p, t in SCROLL_EXCEPTIONS)
        ]
        assert not boxes, f"{len(boxes)} boxes scroll sideways at {LAPTOP} px: {boxes}"
        spill = overflowing(page)
        assert spill["documentWidth"] <= spill["viewport"], spill
        assert not spill["boxes"], f"boxes stick out of the column: {spill['boxes']}"

        threshold = smallest_body_text(page)
        assert 12 <= threshold <= 16, threshold  # the theme's code and small print: 14 px today
        figures = figure_text(page, HTML)
        assert all(f["complete"] and f["natural"] > 0 for f in figures), figures
        unvouched = [f["file"] for f in figures if f["text_px"] is None]
        assert not unvouched, (
            f"pictures without a recorded text size (not drawn by normlab.views.plotting): {unvouched}"
        )
        small = [f for f in figures if f["shown_text_px"] < threshold - 0.05]
        assert not small, f"figure text smaller than {threshold} px on the page: {small}"

        page.set_viewport_size({"width": PHONE, "height": 900})
        page.wait_for_timeout(300)
        _shot(report, path, PHONE)
        spill = overflowing(page)
        assert spill["documentWidth"] <= spill["viewport"], f"the page scrolls sideways at {PHONE} px: {spill}"
        # on a phone a figure keeps its laptop size inside a box that scrolls (normlab-book.css)
        small = [f for f in figure_text(page, HTML) if f["shown_text_px"] < threshold - 0.05]
        assert not small, f"figure text smaller than {threshold} px at {PHONE} px: {small}"
        assert not report.problems(), "\n".join(report.problems())
    finally:
        report.close()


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

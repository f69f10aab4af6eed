"""Every page of the built book, offline, at a laptop and a phone width: one load per page and width.

Needs ``make book`` first (the Makefile's ``test`` target builds the book before the browser
tests). Uses Debian's Chromium through Playwright; never ``playwright install``. The pages are the
index, every chapter and the reference pages (the list comes from ``_toc.yml``).

Each page is opened twice, in a fresh context each time (no stored theme or state): at 1280 px and
at 390 px (a phone). Every check of that page at that width runs on that one load, and the test
fails listing every failed check of both widths at once. (Until stop 28 each check loaded the page
again, five loads per page: 40% of the browser tests' time.)

On both loads:

- no page error, no console error or warning, no failed request, no HTTP status >= 400, no request
  to another host (all are blocked);
- an axe-core audit (``axe.min.js`` from npm, pinned in the root package-lock.json; ``npm ci`` at the
  repository root installs it, as tools/book/vendor_assets.sh does) of the whole document with its
  default rules (WCAG 2.x A and AA and axe's best practices): no violation of impact *serious* or
  *critical*, listed with the rule id, impact and the CSS selectors of the failing elements. Minor
  and moderate findings are printed, not failed. :data:`EXCLUDED` would name a third-party element
  axe may skip, with its reason; none is needed: every fix is in the book's own assets
  (book/_assets/normlab-book.css, normlab-book.js) and its Sphinx extension (book/_ext/book_static.py);
- a full-page screenshot in artifacts/pages/.

At 1280 px:

- no ipywidgets machinery: no saved widget state, no require.js or html-manager (the static pages
  use JavaScript twins instead, book/_ext/book_static.py), and the page weighs at most
  :data:`MAX_PAGE_BYTES`;
- no box in the article scrolls sideways and nothing sticks out of the column
  (:data:`SCROLL_EXCEPTIONS` would list the unavoidable ones: none today);
- every figure's smallest text is shown at least as large as the theme's smallest body text
  (measured in the page: 14 CSS px, code and small print). A figure drawn by
  normlab.views.plotting records the pixel height of its smallest text in its PNG; shown at
  ``shown width / natural width`` of its size, that text is ``text_px x ratio`` CSS px. A picture
  without that record fails: nothing vouches for its text;
- every picture in the article has a text alternative that says what it shows: an ``alt`` that is
  not empty and not a file name (myst-nb writes the file name when a cell has no
  ``mystnb: image: alt`` metadata);
- once every explorable has mounted, every form control in the article belongs to a mounted
  explorable (or is the theme's own): no control that does nothing on a static page.

At 390 px:

- the page itself does not scroll sideways (boxes inside it may: a 76-character table does not fit
  38 characters), and every figure's smallest text is still at least the laptop's threshold (a
  figure keeps its laptop size in a box that scrolls sideways);
- every figure or table that does not fit the column says so: the box that scrolls sideways is
  followed by a visible cue ("Scroll the figure sideways to see all of it").
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from _alt_text import FILE_NAME_ALT
from _chromium import ARTIFACTS, ROOT
from _pages import (
    figure_text,
    open_page,
    overflowing,
    scrolling_boxes,
    smallest_body_text,
    toc_pages,
    wait_until_mounted,
)

pytestmark = pytest.mark.browser

HTML = ROOT / "_build" / "html"
AXE = ROOT / "node_modules" / "axe-core" / "axe.min.js"
SHOTS = ARTIFACTS / "pages"
LAPTOP, PHONE = 1280, 390
PAGES = toc_pages()
#: Largest page weight (document and everything it loads). The theme alone (Font Awesome,
#: Bootstrap, MathJax 3) is about 3.6 MB; pages with the ipywidgets html-manager weighed 6-8 MB.
MAX_PAGE_BYTES = 4_500_000
#: (page, box text prefix) of boxes allowed to scroll sideways at 1280 px. None are needed.
SCROLL_EXCEPTIONS: list[tuple[str, str]] = []
WIDGET_SCRIPTS = re.compile(r"require(\.min)?\.js|embed-amd\.js|html-manager", re.I)
FAILING_IMPACTS = ("serious", "critical")
#: (CSS selector, reason) of third-party elements axe skips. None: every failure had a fix.
EXCLUDED: list[tuple[str, str]] = []
#: The theme's own controls, which work without a kernel.
THEME_CONTROLS = '.copybtn, .toggle-button, .headerlink, [class*="theme-switch"]'


@pytest.fixture(scope="module")
def axe_source() -> str:
    if not AXE.exists():
        pytest.fail(f"{AXE} is missing: run `npm ci` at the repository root (axe-core is a devDependency)")
    return AXE.read_text(encoding="utf-8")


def run_axe(page, axe_source: str) -> list[dict]:
    """axe-core's violations on ``page``: per rule, its id, impact, help and failing nodes' targets."""
    page.add_script_tag(content=axe_source)
    context = {"exclude": [[sel] for sel, _ in EXCLUDED]} if EXCLUDED else None
    return page.evaluate(
        """async (context) => {
          const result = await axe.run(context || document, {resultTypes: ['violations']});
          return result.violations.map(v => ({id: v.id, impact: v.impact, help: v.help,
            nodes: v.nodes.map(n => ({impact: n.impact, target: n.target.map(t => [].concat(t).join(' >>> '))}))}));
        }""",
        context,
    )


def serious(violations: list[dict]) -> list[dict]:
    """The failing nodes of impact serious or critical, one row per rule."""
    rows = []
    for v in violations:
        nodes = [n for n in v["nodes"] if (n["impact"] or v["impact"]) in FAILING_IMPACTS]
        if nodes:
            rows.append({**v, "nodes": nodes})
    return rows


def scroll_boxes_without_cue(page) -> list[dict]:
    """Figures and tables of the article inside a box that scrolls sideways with no visible cue after it."""
    return page.evaluate(
        """() => {
          const scroller = e => { for (let p = e.parentElement; p && p.tagName !== 'MAIN'; p = p.parentElement) {
              const o = getComputedStyle(p).overflowX;
              if ((o === 'auto' || o === 'scroll') && p.scrollWidth > p.clientWidth + 1) return p; } return null; };
          const boxes = new Set([...document.querySelectorAll('main article img, main article table')]
            .map(scroller).filter(Boolean));
          return [...boxes].filter(b => { const c = b.nextElementSibling;
              return !(c && c.classList.contains('nl-scroll-cue') && c.offsetHeight > 0); })
            .map(b => ({tag: b.tagName.toLowerCase(), cls: String(b.className).slice(0, 60),
                        text: (b.getAttribute('aria-label') || b.innerText || '').slice(0, 60)}));
        }"""
    )


def pictures_without_alt(page) -> list[dict]:
    """Pictures of the article shown to a screen reader whose ``alt`` is empty or a file name."""
    images = page.evaluate(
        """() => [...document.querySelectorAll('main article img')].map(i => ({
              src: (i.getAttribute('src') || '').slice(0, 60), alt: i.getAttribute('alt'),
              hidden: i.getAttribute('aria-hidden') === 'true' || i.getAttribute('role') === 'presentation'}))"""
    )
    return [
        i
        for i in images
        if not i["hidden"] and (not (i["alt"] or "").strip() or FILE_NAME_ALT.match((i["alt"] or "").strip()))
    ]


def dead_controls(page) -> list[str]:
    """Form controls of the article outside every mounted explorable and not the theme's own."""
    return page.evaluate(
        """(theme) => [...document.querySelectorAll('article input, article button, article select, article textarea')]
             .filter(e => !e.closest('.normlab-explorable[data-mounted="yes"]'))
             .filter(e => !e.matches(theme))
             .map(e => e.outerHTML.slice(0, 120))""",
        THEME_CONTROLS,
    )


def test_serious_keeps_only_serious_and_critical_nodes():
    violations = [
        {"id": "a", "impact": "serious", "help": "", "nodes": [{"impact": "serious", "target": ["#x"]}]},
        {"id": "b", "impact": "moderate", "help": "", "nodes": [{"impact": "moderate", "target": ["#y"]}]},
        {
            "id": "c",
            "impact": "critical",
            "help": "",
            "nodes": [{"impact": "minor", "target": ["#z"]}, {"impact": "critical", "target": ["#w"]}],
        },
    ]
    rows = serious(violations)
    assert [r["id"] for r in rows] == ["a", "c"]
    assert rows[1]["nodes"] == [{"impact": "critical", "target": ["#w"]}]


def test_file_name_alts_are_recognised():
    assert FILE_NAME_ALT.match("8f3a2b.png") and FILE_NAME_ALT.match("figure2.PNG")
    assert not FILE_NAME_ALT.match("Figure 2 reproduced by normlab, mean of 10 seeds")
    assert not FILE_NAME_ALT.match("")


def test_the_toc_pages_were_built():
    toc = (ROOT / "_toc.yml").read_text()
    entries = len(re.findall(r"^\s*(?:root|- file):", toc, re.M))  # intro, the chapters, the reference pages
    assert entries >= 16 and len(PAGES) == entries + 1  # and index.html
    missing = [p for p in PAGES if not (HTML / p).exists()]
    assert not missing, f"not built: {missing}"
    # every built page of the book is one of them, so the checks below see every page a reader can open
    built = sorted(str(p.relative_to(HTML)) for p in (HTML / "book").glob("*.html"))
    assert not set(built) - set(PAGES), f"built pages that _toc.yml does not name: {sorted(set(built) - set(PAGES))}"


def _shot(report, path: str, width: int) -> None:
    SHOTS.mkdir(parents=True, exist_ok=True)
    name = Path(path).stem if path != "index.html" else "index"
    report.page.screenshot(path=str(SHOTS / f"{name}_{width}.png"), full_page=True)


def _audit(report, axe_source: str, where: str, failures: list[str]) -> None:
    """The axe-core audit of the open page: its serious and critical rows into ``failures``."""
    violations = run_axe(report.page, axe_source)
    failing = serious(violations)
    others = [f"{v['id']} ({v['impact']}, {len(v['nodes'])})" for v in violations if v not in failing]
    if others:
        print(f"{where}, minor or moderate: {', '.join(others)}")
    failures += [
        f"{where}: {v['id']} ({v['impact']}, {v['help']}): "
        + "; ".join(f"[{n['impact']}] {', '.join(n['target'])}" for n in v["nodes"])
        for v in failing
    ]


def _laptop(report, path: str, axe_source: str, failures: list[str]) -> float:
    """Every check at 1280 px into ``failures``; returns the theme's smallest body text (CSS px)."""
    page, where = report.page, f"{path} at {LAPTOP} px"
    _shot(report, path, LAPTOP)
    if path == "index.html" and not page.url.endswith("book/intro.html"):
        failures.append(f"{where}: the root does not redirect to the intro ({page.url})")
    html = page.content()
    if "application/vnd.jupyter.widget-state+json" in html:
        failures.append(f"{where}: saved widget state on the page")
    scripts = page.evaluate("() => [...document.scripts].map(s => s.src).filter(Boolean)")
    widget_scripts = [s for s in scripts if WIDGET_SCRIPTS.search(s) or "thebe" in s]
    if widget_scripts or "THEBE_JS_URL" in html:
        failures.append(f"{where}: widget or thebe scripts: {widget_scripts}")
    if report.bytes > MAX_PAGE_BYTES:
        failures.append(f"{where}: weighs {report.bytes / 1e6:.2f} MB, more than {MAX_PAGE_BYTES / 1e6:.1f} MB")

    boxes = [
        b for b in scrolling_boxes(page) if not any(path == p and b["text"].startswith(t) for p, t in SCROLL_EXCEPTIONS)
    ]
    if boxes:
        failures.append(f"{where}: {len(boxes)} boxes scroll sideways: {boxes}")
    spill = overflowing(page)
    if spill["documentWidth"] > spill["viewport"] or spill["boxes"]:
        failures.append(f"{where}: the page scrolls sideways or boxes stick out of the column: {spill}")

    threshold = smallest_body_text(page)
    if not 12 <= threshold <= 16:  # the theme's code and small print: 14 px today
        failures.append(f"{where}: the theme's smallest body text is {threshold} px, not 12-16")
    figures = figure_text(page, HTML)
    unloaded = [f for f in figures if not (f["complete"] and f["natural"] > 0)]
    unvouched = [f["file"] for f in figures if f["text_px"] is None]
    small = [f for f in figures if f["text_px"] is not None and f["shown_text_px"] < threshold - 0.05]
    if unloaded:
        failures.append(f"{where}: pictures not loaded: {unloaded}")
    if unvouched:
        failures.append(
            f"{where}: pictures without a recorded text size (not drawn by normlab.views.plotting): {unvouched}"
        )
    if small:
        failures.append(f"{where}: figure text smaller than {threshold} px on the page: {small}")

    bad_alts = pictures_without_alt(page)
    if bad_alts:
        failures.append(
            f"{where}: pictures without a text alternative (alt empty or a file name): {json.dumps(bad_alts)}"
        )
    wait_until_mounted(page)
    dead = dead_controls(page)
    if dead:
        failures.append(f"{where}: controls that do nothing on a static page: {dead}")
    if page.locator("article").count() != 1 or page.locator("article .jupyter-widgets, article .widget-slider").count():
        failures.append(f"{where}: not one article, or an ipywidgets view in it")
    failures += [f"{where}: {p}" for p in report.problems()]  # before axe-core runs in the page
    _audit(report, axe_source, where, failures)
    return threshold


def _phone(report, path: str, axe_source: str, threshold: float, failures: list[str]) -> None:
    """Every check at 390 px into ``failures``, figure text against the laptop's ``threshold``."""
    page, where = report.page, f"{path} at {PHONE} px"
    wait_until_mounted(page)
    _shot(report, path, PHONE)
    spill = overflowing(page)
    if spill["documentWidth"] > spill["viewport"]:
        failures.append(f"{where}: the page scrolls sideways: {spill}")
    # on a phone a figure keeps its laptop size inside a box that scrolls (normlab-book.css)
    small = [f for f in figure_text(page, HTML) if f["text_px"] is not None and f["shown_text_px"] < threshold - 0.05]
    if small:
        failures.append(f"{where}: figure text smaller than {threshold} px: {small}")
    missing_cues = scroll_boxes_without_cue(page)
    if missing_cues:
        failures.append(f"{where}: boxes that scroll sideways with no visible cue: {missing_cues}")
    failures += [f"{where}: {p}" for p in report.problems()]
    _audit(report, axe_source, where, failures)


@pytest.mark.parametrize("path", PAGES)
def test_page(base, browser, axe_source, path):
    """One load at 1280 px, one at 390 px; every check of both, every failure listed."""
    failures: list[str] = []
    report = open_page(browser, f"{base}/{path}", width=LAPTOP)
    try:
        threshold = _laptop(report, path, axe_source, failures)
    finally:
        report.close()
    report = open_page(browser, f"{base}/{path}", width=PHONE)
    try:
        _phone(report, path, axe_source, threshold, failures)
    finally:
        report.close()
    assert not failures, f"{len(failures)} failed checks:\n" + "\n".join(failures)

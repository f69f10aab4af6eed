"""An axe-core audit of every built page at a laptop and a phone width: no serious or critical failure.

Needs ``make book`` first (``make test`` builds the book before the browser tests) and axe-core
from npm (pinned in the root package-lock.json; ``npm ci`` at the repository root installs it,
as tools/book/vendor_assets.sh does). Uses Debian's Chromium through Playwright; never
``playwright install``.

Per page (index, every chapter, the reference pages; the list comes from ``_toc.yml``) and per
width (1280 px and 390 px), the page is opened in a fresh context, axe-core's ``axe.min.js`` is
injected and ``axe.run`` audits the whole document with its default rules (WCAG 2.x A and AA and
axe's best practices). The test fails listing, for every violation of impact *serious* or
*critical*: the page, the width, the rule id, the impact and the CSS selectors of the failing
elements. Minor and moderate findings are printed, not failed.

:data:`EXCLUDED` would name a third-party element axe may skip, with its reason; none is needed.
Every fix is in the book's own assets (book/_assets/normlab-book.css, normlab-book.js) and its
Sphinx extension (book/_ext/book_static.py), not in the rules.

At 390 px, every figure or table that does not fit the column must say so: the box that scrolls
sideways is followed by a visible cue ("Scroll the figure sideways to see all of it").

A last check: every picture in a page's article has a text alternative that says what it shows:
an ``alt`` that is not empty and not a file name (myst-nb writes the file name when a cell has no
``mystnb: image: alt`` metadata).
"""

from __future__ import annotations

import json
import re

import pytest
from _chromium import ROOT
from _pages import open_page
from test_book_offline import PAGES

pytestmark = pytest.mark.browser

HTML = ROOT / "_build" / "html"
AXE = ROOT / "node_modules" / "axe-core" / "axe.min.js"
WIDTHS = (1280, 390)
FAILING_IMPACTS = ("serious", "critical")
#: (CSS selector, reason) of third-party elements axe skips. None: every failure had a fix.
EXCLUDED: list[tuple[str, str]] = []
#: An alt text that is only a file name (what myst-nb writes when a cell gives none).
FILE_NAME = re.compile(r"^[\w.-]*\.(png|jpe?g|gif|svg|webp)$", re.I)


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
    assert FILE_NAME.match("8f3a2b.png") and FILE_NAME.match("figure2.PNG")
    assert not FILE_NAME.match("Figure 2 reproduced by normlab, mean of 10 seeds")
    assert not FILE_NAME.match("")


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


@pytest.mark.parametrize("width", WIDTHS)
@pytest.mark.parametrize("path", PAGES)
def test_no_serious_accessibility_violation(base, browser, axe_source, path, width):
    report = open_page(browser, f"{base}/{path}", width=width)
    try:
        violations = run_axe(report.page, axe_source)
        missing_cues = scroll_boxes_without_cue(report.page) if width < 768 else []
    finally:
        report.close()
    failing = serious(violations)
    others = [f"{v['id']} ({v['impact']}, {len(v['nodes'])})" for v in violations if v not in failing]
    if others:
        print(f"{path} at {width} px, minor or moderate: {', '.join(others)}")
    lines = [
        f"{path} at {width} px: {v['id']} ({v['impact']}, {v['help']}): "
        + "; ".join(f"[{n['impact']}] {', '.join(n['target'])}" for n in v["nodes"])
        for v in failing
    ]
    assert not missing_cues, f"{path} at {width} px: boxes that scroll sideways with no visible cue: {missing_cues}"
    assert not lines, f"{sum(len(v['nodes']) for v in failing)} serious or critical elements:\n" + "\n".join(lines)


@pytest.mark.parametrize("path", PAGES)
def test_every_picture_says_what_it_shows(base, browser, path):
    report = open_page(browser, f"{base}/{path}", width=1280)
    try:
        images = report.page.evaluate(
            """() => [...document.querySelectorAll('main article img')].map(i => ({
                  src: (i.getAttribute('src') || '').slice(0, 60), alt: i.getAttribute('alt'),
                  hidden: i.getAttribute('aria-hidden') === 'true' || i.getAttribute('role') === 'presentation'}))"""
        )
    finally:
        report.close()
    bad = [
        i
        for i in images
        if not i["hidden"] and (not (i["alt"] or "").strip() or FILE_NAME.match((i["alt"] or "").strip()))
    ]
    assert not bad, f"{path}: pictures without a text alternative (alt empty or a file name): {json.dumps(bad)}"

"""The exercises' checks on a static page: a reader types or picks an answer and hears the verdict.

Builds its own page (a one-page Sphinx site: the book's extension, sphinx-exercise, MyST, and
the explorables' bundle from js/) rather than the whole book, so it runs without ``make book``.
Debian's Chromium through Playwright, served over http with every other host blocked. Keyboard
only where a reader would use it: Enter in the input, arrows and Space in the radio group.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from _chromium import ROOT
from _pages import chromium, open_page, serve

pytestmark = pytest.mark.browser

PAGE = """# Exercises

:::{exercise}
:label: ex-worlds-count

How many violation states has the 6x6?
:::

:::{exercise}
:label: ex-learn-sign

Up or down?
:::

:::{exercise}
:label: ex-metric-hard-states

Which states?
:::

:::{exercise}
:label: ex-svi-softmax

An exercise without a check.
:::
"""

CONF = f"""
import sys
sys.path.insert(0, {str(ROOT / "book" / "_ext")!r})
extensions = ["myst_parser", "sphinx_exercise", "book_static"]
myst_enable_extensions = ["colon_fence", "dollarmath"]
html_static_path = ["static"]
"""


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    node = shutil.which("node")
    if node is None or not (ROOT / "js" / "node_modules" / ".bin" / "esbuild").exists():
        pytest.fail("needs node and js/node_modules (cd js && npm ci)")
    src = tmp_path_factory.mktemp("site")
    (src / "book").mkdir()
    (src / "conf.py").write_text(CONF)
    (src / "index.md").write_text("# Site\n\n```{toctree}\nbook/page\n```\n")
    (src / "book" / "page.md").write_text(PAGE)
    subprocess.run([node, "build.mjs", str(src / "static" / "explorables")], cwd=ROOT / "js", check=True)
    out = src / "_build"
    subprocess.run([sys.executable, "-m", "sphinx", "-b", "html", "-q", "-W", str(src), str(out)], check=True)
    return out


def test_a_reader_checks_answers_by_keyboard_and_mouse(site, tmp_path):
    with serve(site) as base, chromium(tmp_path) as browser:
        report = open_page(browser, f"{base}/book/page.html")
        page = report.page
        page.wait_for_selector(".normlab-explorable[data-kind='answer'][data-mounted='yes']")
        assert page.locator(".exercise .nl-answer").count() == 3  # none for the exercise without a check

        count = page.locator("#ex-worlds-count")
        box = count.get_by_label("Your answer (a number)")
        box.fill("7")
        box.press("Enter")
        verdict = count.get_by_role("status")
        assert verdict.get_attribute("aria-live") == "polite"
        assert verdict.inner_text().startswith("ex-worlds-count: not quite (7). Hint: each yellow cell")
        box.fill("8")
        count.get_by_role("button", name="Check").click()
        assert verdict.inner_text() == "ex-worlds-count: correct."

        sign = page.locator("#ex-learn-sign")
        sign.get_by_role("button", name="Check").click()
        assert sign.get_by_role("status").inner_text() == "ex-learn-sign: not answered yet (pick one, then Check)."
        sign.get_by_role("radio", name="up").focus()
        page.keyboard.press("Space")
        page.keyboard.press("ArrowDown")  # moves to "down" and picks it
        page.keyboard.press("Tab")  # to Check
        page.keyboard.press("Enter")
        assert sign.get_by_role("radio", name="down").is_checked()
        assert sign.get_by_role("status").inner_text() == "ex-learn-sign: correct."

        states = page.locator("#ex-metric-hard-states")
        states.get_by_role("textbox").fill("35, 34, 27, 20")
        states.get_by_role("textbox").press("Enter")
        assert states.get_by_role("status").inner_text() == "ex-metric-hard-states: correct."
        assert not report.problems(), report.problems()
        report.close()

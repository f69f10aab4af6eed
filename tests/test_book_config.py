"""The book's build configuration: what the static pages render and load (no build needed)."""

from __future__ import annotations

import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

ROOT = Path(__file__).resolve().parents[1]
yaml = pytest.importorskip("yaml")
CONFIG = yaml.safe_load((ROOT / "_config.yml").read_text())
SPHINX = CONFIG["sphinx"]["config"]
WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"


def test_widget_outputs_render_their_html_or_nothing():
    """text/html beats a widget view; a widget view beats text/plain (its repr) and images."""
    render = pytest.importorskip("myst_nb.core.render")
    overrides = [tuple(o) for o in SPHINX["nb_mime_priority_overrides"]]
    order = render.get_mime_priority("html", overrides)
    assert order.index("text/html") < order.index(WIDGET_VIEW)
    for later in ("text/plain", "image/png", "image/svg+xml", "text/markdown", "text/latex"):
        assert order.index(WIDGET_VIEW) < order.index(later), later
    # the default would have picked the widget view over text/html
    default = render.get_mime_priority("html", [])
    assert default.index(WIDGET_VIEW) < default.index("text/html")


def test_no_widget_javascript_no_thebe_and_a_theme_mode():
    assert SPHINX["nb_ipywidgets_js"] == {}
    extensions = SPHINX["extensions"]
    assert "sphinx_thebe" not in extensions and "book_static" in extensions
    assert CONFIG["sphinx"]["local_extensions"] == {"book_static": "book/_ext"}
    assert SPHINX["html_context"]["default_mode"] in ("light", "dark", "auto")
    assert not any("_vendor_fonts" in p for p in SPHINX.get("html_extra_path", []))
    package = (ROOT / "package.json").read_text()
    assert "html-manager" not in package and "requirejs" not in package and "mathjax" in package


def test_book_static_drops_the_pages_widget_state():
    sys.path.insert(0, str(ROOT / "book" / "_ext"))
    try:
        import book_static
    finally:
        sys.path.remove(str(ROOT / "book" / "_ext"))
    js = {
        "ipywidgets_state": (None, {"type": "application/vnd.jupyter.widget-state+json", "body": "{}"}),
        "ipywidgets_0": ("widgets/embed-amd.js", {}),
        "other": ("x.js", {}),
    }
    env = SimpleNamespace(docname="book/02", nb_metadata={"book/02": {"js_files": js}, "book/03": {"js_files": {}}})
    book_static.drop_widget_state(SimpleNamespace(env=env), None)
    assert list(js) == ["other"]
    book_static.drop_widget_state(SimpleNamespace(env=SimpleNamespace(docname="intro")), None)  # no notebook data


def test_book_static_rewords_the_check_cells_not_answered_output(monkeypatch):
    """A static page cannot run a check cell: its "not answered yet" says where to answer instead."""
    from docutils import nodes
    from docutils.frontend import get_default_settings
    from docutils.parsers.rst import Parser
    from docutils.utils import new_document

    from normlab import exercises

    sys.path.insert(0, str(ROOT / "book" / "_ext"))
    try:
        import book_static
    finally:
        sys.path.remove(str(ROOT / "book" / "_ext"))
    table = exercises.checks()
    table["ex-a-word"] = exercises.Check("ex-a-word", answer=lambda: "a word")  # no page check (its own label:
    # answers are cached by label)
    monkeypatch.setattr(exercises, "checks", lambda: table)
    doc = new_document("page", get_default_settings(Parser))
    texts = [
        exercises.verdict("ex-worlds-count", None),
        exercises.verdict("ex-a-word", None) + "\n",
        "ex-worlds-count: correct.",
        "x = 1  # not answered yet (replace None, run again).",
    ]
    for text in texts:
        doc += nodes.literal_block(text, text)
    book_static.reword_unanswered_checks(None, doc)
    out = [b.astext() for b in doc.findall(nodes.literal_block)]
    assert out[0] == (
        "ex-worlds-count: answer in the box of the exercise above (it checks on this page);"
        " live (make live), replace None here and run the cell."
    )
    assert out[1] == "ex-a-word: live (make live), replace None here and run the cell."
    assert out[2:] == texts[2:]  # a verdict, and code that only mentions the words, stay as they are
    assert "not answered yet" in texts[0]  # the notebook's own words, which the page replaces


def test_the_test_build_reads_the_committed_outputs_and_make_book_runs_every_chapter():
    """``make test`` builds from the committed outputs (nbval runs the chapters); ``make book`` runs them."""
    sys.path.insert(0, str(ROOT / "tools" / "book"))
    try:
        import build_book
    finally:
        sys.path.remove(str(ROOT / "tools" / "book"))
    assert CONFIG["execute"]["execute_notebooks"] == "force"
    committed = yaml.safe_load(build_book.committed_outputs_config((ROOT / "_config.yml").read_text()))
    assert committed["execute"]["execute_notebooks"] == "off"
    assert {**committed, "execute": {**committed["execute"], "execute_notebooks": "force"}} == CONFIG
    with pytest.raises(ValueError, match="execute.execute_notebooks"):
        build_book.committed_outputs_config("title: x\n")
    makefile = (ROOT / "Makefile").read_text()
    assert "test: COMMITTED_OUTPUTS = yes" in makefile and "$(if $(COMMITTED_OUTPUTS),--committed-outputs)" in makefile
    test_line = next(line for line in makefile.splitlines() if line.startswith("test: lint"))
    assert test_line.index("book") < test_line.index("nbval")  # and nbval runs in the same make test
    assert build_book.COMMITTED_CONFIG.name in (ROOT / ".gitignore").read_text()

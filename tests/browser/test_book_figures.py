"""Every figure of every chapter is on its built page, whatever matplotlib's backend.

With ``MPLBACKEND=Agg`` in the environment (headless servers, Docker images, CI runners; ``make test``
sets it) a chapter without ``%matplotlib inline`` would render no figure and no warning. Three
checks close that: tests/test_notebooks.py (every ``plt.show()`` cell was committed with its
picture, stored as the figure pipeline stores it), nbval (book/conftest.py: a fresh run under the
same backend draws every committed picture again), and this one: a built page shows at least as
many pictures in its cell outputs as its committed notebook holds figure outputs. ``make book``
builds from a fresh run of every chapter, ``make test`` from the committed outputs (its nbval
runs them); either way the pages must show them. Needs ``make book`` first; reads the HTML, no
browser.
"""

from __future__ import annotations

import json
import os
from html.parser import HTMLParser
from pathlib import Path

import pytest
from _chromium import ROOT

HTML = ROOT / "_build" / "html"
CHAPTERS = sorted((ROOT / "book").glob("[0-9][0-9]_*.ipynb"))


class _OutputImages(HTMLParser):
    """Counts <img> elements inside the cell outputs (``div.cell_output``) of a page."""

    def __init__(self):
        super().__init__()
        self.depth = 0  # > 0 inside a cell output: the open <div>s since its start
        self.images: list[str] = []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "div":
            if self.depth:
                self.depth += 1
            elif "cell_output" in (a.get("class") or "").split():
                self.depth = 1
        elif tag == "img" and self.depth:
            self.images.append(a.get("src", ""))

    def handle_endtag(self, tag):
        if tag == "div" and self.depth:
            self.depth -= 1


def output_images(html: str) -> list[str]:
    parser = _OutputImages()
    parser.feed(html)
    return parser.images


def figure_cells(notebook: Path) -> list[int]:
    """Indices of the cells whose committed outputs hold a picture (one entry per picture)."""
    nb = json.loads(notebook.read_text())
    return [
        i
        for i, cell in enumerate(nb["cells"])
        if cell["cell_type"] == "code"
        for out in cell.get("outputs", [])
        if any(k.startswith("image/") for k in out.get("data", {}))
    ]


def test_output_images_counts_only_cell_outputs():
    page = (
        '<img src="logo.png"><div class="cell docutils"><div class="cell_input"><img src="a.png"></div>'
        '<div class="cell_output docutils container"><div class="output"><img src="_images/x.png"></div>'
        '<img src="_images/y.png"></div></div><img src="after.png">'
    )
    assert output_images(page) == ["_images/x.png", "_images/y.png"]


def test_the_suite_runs_the_build_headless():
    """make test runs the chapters (nbval) and builds the book with MPLBACKEND=Agg, the backend that drops figures."""
    makefile = (ROOT / "Makefile").read_text()
    assert "test: export MPLBACKEND = Agg" in makefile


@pytest.mark.parametrize("notebook", CHAPTERS, ids=lambda p: p.stem)
def test_every_figure_is_on_the_built_page(notebook):
    page = HTML / "book" / f"{notebook.stem}.html"
    if not page.exists():
        pytest.fail(f"{page} is missing: run make book first")
    expected = figure_cells(notebook)
    shown = output_images(page.read_text(encoding="utf-8"))
    assert len(shown) >= len(expected), (
        f"{page.relative_to(ROOT)} shows {len(shown)} figures in its cell outputs, but {notebook.name} "
        f"has {len(expected)} (cells {expected}); the build ran with MPLBACKEND={os.environ.get('MPLBACKEND')!r}: "
        "does every chapter start with %matplotlib inline?"
    )

"""The book's notebooks as committed: executed top to bottom, outputs where cells print, no noise.

Fast and kernel-free (nbval re-runs the notebooks and compares the outputs; this
checks that there is something to compare). Regenerate with ``make execute``.
"""

from __future__ import annotations

import ast
import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BOOK = ROOT / "book"
TOC = (ROOT / "_toc.yml").read_text()
CHAPTERS = sorted(BOOK.glob("[0-9][0-9]_*.ipynb"))
PAGES = sorted(BOOK.glob("*.md"))
#: Characters of code a code box holds at a laptop width, folded cells included (Chromium; book/ruff.toml).
COLUMN_CHARS = 74
DISPLAYING_CALLS = {"print", "display", "show", "pprint"}
#: Calls that return None, so a cell that ends on one shows nothing.
QUIET_CALLS = {"set_printoptions", "seed", "manual_seed", "set_num_threads", "close"}


def _call_name(node) -> str | None:
    f = node.func
    return f.id if isinstance(f, ast.Name) else f.attr if isinstance(f, ast.Attribute) else None


def _load(path: Path) -> dict:
    return json.loads(path.read_text())


def _code_cells(nb: dict):
    for i, cell in enumerate(nb["cells"]):
        if cell["cell_type"] == "code":
            yield i, "".join(cell["source"]), cell


def should_have_output(source: str) -> bool:
    """Whether running ``source`` shows something: it prints or displays, or ends on an expression.

    >>> should_have_output("x = 1")
    False
    >>> should_have_output("print(1)")
    True
    >>> should_have_output("x = 1\\nx")
    True
    >>> should_have_output("plt.show()")
    True
    >>> should_have_output("x;")
    False
    >>> should_have_output("np.set_printoptions(precision=4)")
    False
    """
    tree = ast.parse(source)
    if any(isinstance(n, ast.Call) and _call_name(n) in DISPLAYING_CALLS for n in ast.walk(tree)):
        return True
    if not tree.body or not isinstance(tree.body[-1], ast.Expr) or source.rstrip().endswith(";"):
        return False
    last = tree.body[-1].value
    return not (isinstance(last, ast.Call) and _call_name(last) in QUIET_CALLS)


def test_every_chapter_in_the_toc_is_here():
    listed = re.findall(r"file: book/(\d\d_\w+)", TOC)
    assert listed == [p.stem for p in CHAPTERS]
    assert len(CHAPTERS) == len(listed) >= 11


def test_should_have_output_examples():
    assert should_have_output("for a in b:\n    print(a)")
    assert should_have_output("import ipywidgets as w\n\nw.IntSlider()")
    assert not should_have_output("assert x == 1")
    assert not should_have_output("fig, ax = plotting.subplots()\nplotting.draw_world(w, ax=ax);")
    assert not should_have_output("import numpy as np\n\nnp.set_printoptions(precision=4)")


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_committed_executed_top_to_bottom(path):
    """Execution counts 1, 2, 3, ... in cell order: one run on a fresh kernel, no cell skipped."""
    nb = _load(path)
    counts = [cell.get("execution_count") for _, _, cell in _code_cells(nb)]
    assert counts == list(range(1, len(counts) + 1)), f"{path.name}: run `make execute` (counts {counts})"


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_cells_that_print_carry_their_outputs(path):
    nb = _load(path)
    missing = [i for i, src, cell in _code_cells(nb) if should_have_output(src) and not cell.get("outputs")]
    assert not missing, f"{path.name}: cells {missing} print or display but were saved without outputs"
    errors = [i for i, _, cell in _code_cells(nb) for o in cell.get("outputs", []) if o["output_type"] == "error"]
    assert not errors, f"{path.name}: cells {errors} saved with an error"
    stderr = [i for i, _, cell in _code_cells(nb) for o in cell.get("outputs", []) if o.get("name") == "stderr"]
    assert not stderr, f"{path.name}: cells {stderr} wrote to stderr (a warning in the book)"


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_no_run_dependent_noise(path):
    """No widget state (random model ids, Output images: unused by the static pages) or timings."""
    nb = _load(path)
    assert "widgets" not in nb["metadata"], f"{path.name}: metadata.widgets (run `make execute`)"
    timed = [i for i, cell in enumerate(nb["cells"]) if "execution" in cell.get("metadata", {})]
    assert not timed, f"{path.name}: execution timings in cells {timed}"
    assert nb["metadata"]["kernelspec"]["name"] == "python3"


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_nbval_markers_are_tags_not_comments(path):
    """A ``# NBVAL_...`` comment shows on the page; the tag ``nbval-ignore-output`` does not."""
    nb = _load(path)
    commented = [i for i, src, _ in _code_cells(nb) if re.search(r"#\s*NBVAL_", src)]
    assert not commented, f"{path.name}: cells {commented} use NBVAL comments; tag them nbval-ignore-output"
    for i, _, cell in _code_cells(nb):
        outputs = cell.get("outputs", [])
        if any("application/vnd.jupyter.widget-view+json" in o.get("data", {}) for o in outputs):
            tags = cell["metadata"].get("tags", [])
            assert "nbval-ignore-output" in tags, f"{path.name}: widget cell {i} needs the nbval-ignore-output tag"


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_code_fits_the_column(path):
    nb = _load(path)
    long = [(i, line) for i, src, _ in _code_cells(nb) for line in src.splitlines() if len(line) > COLUMN_CHARS]
    assert not long, f"{path.name}: lines wider than the column ({COLUMN_CHARS}): {long} (make format)"


@pytest.mark.parametrize("path", CHAPTERS + PAGES, ids=lambda p: p.name)
def test_headings_are_not_numbered_by_hand(path):
    """The TOC numbers chapters and sections (10.1, 10.2, ...); '## 1. ...' would read '10.1. 1. ...'."""
    if path.suffix == ".ipynb":
        text = "\n".join("".join(c["source"]) for c in _load(path)["cells"] if c["cell_type"] == "markdown")
    else:
        text = path.read_text()
    text = re.sub(r"```.*?```", "", text, flags=re.S)  # not inside code fences
    numbered = re.findall(r"^#{1,6}\s+\d+(?:\.\d+)*\.?\s.*$", text, flags=re.M)
    assert not numbered, f"{path.name}: hand-numbered headings {numbered}"


def test_intro_has_one_table_of_contents():
    """The sidebar lists the chapters; the page body keeps only the chapter table (linked)."""
    intro = (BOOK / "intro.md").read_text()
    assert "{tableofcontents}" not in intro
    links = re.findall(r"\{doc\}`(\d+) <(\d\d_\w+)>`", intro)
    assert [int(n) for n, _ in links] == list(range(1, len(CHAPTERS) + 1))
    assert [name for _, name in links] == [p.stem for p in CHAPTERS]

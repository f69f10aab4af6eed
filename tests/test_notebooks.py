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
from _alt_text import FILE_NAME_ALT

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


def strip_magics(source: str) -> str:
    """The cell's Python: IPython line magics (``%matplotlib inline``) and shell lines blanked."""
    return "\n".join("" if line.lstrip().startswith(("%", "!")) else line for line in source.splitlines())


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
    tree = ast.parse(strip_magics(source))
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


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_figures_show_whatever_the_backend(path):
    """``%matplotlib inline`` first: with MPLBACKEND=Agg (headless servers, CI) plt.show() shows nothing otherwise.

    And every cell that calls plt.show() was saved with its picture.
    """
    nb = _load(path)
    first = next(src for _, src, _ in _code_cells(nb))
    assert first.startswith("%matplotlib inline\n"), (
        f"{path.name}: the first code cell must start with %matplotlib inline"
    )
    blank = [
        i
        for i, src, cell in _code_cells(nb)
        if "plt.show()" in src and not any("image/png" in o.get("data", {}) for o in cell.get("outputs", []))
    ]
    assert not blank, f"{path.name}: cells {blank} call plt.show() but were saved without a figure (make execute)"


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_figures_are_stored_as_the_figure_pipeline_stores_them(path):
    """Every committed picture is what ``normlab.views.canvas.notebook_png`` makes today.

    A 256-colour PNG (colour type 3) with its smallest-text record, drawn at ``PIXEL_DENSITY``
    times its shown size. nbval compares no picture, and ``make test`` builds the book from the
    committed outputs: a chapter last executed before a change to the figure pipeline would
    show the old pictures (chapter 8's RGBA pictures weighed 4.78 MB against the 4.5 MB bound).
    """
    import base64
    import struct

    from normlab.views import style
    from normlab.views.canvas import png_size

    stale = []
    for i, _, cell in _code_cells(_load(path)):
        for out in cell.get("outputs", []):
            data = out.get("data", {})
            if "image/png" not in data:
                continue
            png = base64.b64decode("".join(data["image/png"]))
            width, height = png_size(png)
            colour_type = struct.unpack(">B", png[25:26])[0]
            shown = out.get("metadata", {}).get("image/png", {})
            expected = {"width": round(width / style.PIXEL_DENSITY), "height": round(height / style.PIXEL_DENSITY)}
            if colour_type != 3 or b"normlab:min_text_px" not in png or shown != expected:
                stale.append((i, f"colour type {colour_type}", shown, expected))
    assert not stale, f"{path.name}: pictures not stored as notebook_png stores them (make execute): {stale}"


def figure_alt(cell: dict) -> str:
    """The text alternative a code cell gives its picture (``mystnb: image: alt`` metadata), or ''."""
    image = cell.get("metadata", {}).get("mystnb", {}).get("image", {})
    return str(image.get("alt", "")).strip()


def test_figure_alt_reads_the_mystnb_metadata():
    assert figure_alt({"metadata": {"mystnb": {"image": {"alt": " A map. "}}}}) == "A map."
    assert figure_alt({"metadata": {"tags": ["hide-input"]}}) == ""
    assert FILE_NAME_ALT.match("0f3a.png") and not FILE_NAME_ALT.match("The 3x3 world, robot in state 6.")


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_every_figure_says_what_it_shows(path):
    """A cell that shows a picture gives it a text alternative: one or two sentences of what it shows.

    Without ``mystnb: image: alt`` the built page's alt is the picture's file name (a hash), which
    a screen reader reads out. tests/browser/test_book_pages.py checks the built pages too.
    """
    nb = _load(path)
    bad = []
    for i, _, cell in _code_cells(nb):
        if not any(k.startswith("image/") for o in cell.get("outputs", []) for k in o.get("data", {})):
            continue
        alt = figure_alt(cell)
        if len(alt.split()) < 5 or FILE_NAME_ALT.match(alt):
            bad.append((i, alt))
    assert not bad, f"{path.name}: figure cells without a real alt text (cell, alt): {bad}"


#: The most significant digits a chapter prints of a float; more shows another machine's last bits.
MAX_DIGITS = 12
FLOAT = re.compile(r"(?<![\w.])[-+]?(\d+\.\d*|\.\d+)(?:[eE][-+]?\d+)?|(?<![\w.])[-+]?\d+[eE][-+]?\d+")


def significant_digits(number: str) -> int:
    """Digits of a float's mantissa from its first non-zero one: '0.0123' 3, '1.50e-3' 3, '0.1000000000000000055' 19."""
    mantissa = re.split("[eE]", number)[0].lstrip("+-").replace(".", "").lstrip("0")
    return len(mantissa)


def long_floats(text: str) -> list[str]:
    return [m.group(0) for m in FLOAT.finditer(text) if significant_digits(m.group(0)) > MAX_DIGITS]


def test_long_floats_examples():
    assert long_floats("value=0.010156682975727064)") == ["0.010156682975727064"]
    assert long_floats("max = 1.1e-15 and 5.8e-16, w = 0.1235, n = 123456789012345") == []
    assert long_floats("[-9.951258441073342e-05, 0.5]") == ["-9.951258441073342e-05"]
    assert significant_digits("0.000120") == 3 and significant_digits("123.456789012") == 12


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_chapters_print_at_the_precision_of_their_prose(path):
    """No printed float with more than 12 significant digits: those last digits differ between machines.

    Outputs of widget cells are skipped: their text/html is the static twin's data (a session the
    page's JavaScript replays within the session tolerance), and nbval does not compare them.
    """
    nb = _load(path)
    found = []
    for i, _, cell in _code_cells(nb):
        for out in cell.get("outputs", []):
            data = out.get("data", {})
            if "application/vnd.jupyter.widget-view+json" in data:
                continue
            texts = [out.get("text", "")] + [v for k, v in data.items() if k.startswith("text/")]
            for text in texts:
                text = "".join(text) if isinstance(text, list) else text
                found += [(i, f) for f in long_floats(text)]
    assert not found, f"{path.name}: cells print floats beyond {MAX_DIGITS} significant digits: {found[:5]}"


def _nbval_hook():
    import importlib.util

    spec = importlib.util.spec_from_file_location("book_conftest", BOOK / "conftest.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_nbval_compares_numbers_within_the_replay_tolerance():
    """book/conftest.py: nbval takes a fresh output as its committed one only if they differ in floats within 1e-9."""
    from nbformat import NotebookNode
    from nbval.plugin import IPyNbCell

    hook = _nbval_hook()
    assert IPyNbCell.compare_outputs is hook._compare

    class Cell:
        sanitize = staticmethod(lambda text: re.sub("0x[0-9a-f]+", "0xADDR", text))

    def out(text, html=None):
        data = {"text/plain": text} | ({"text/html": html} if html else {})
        return NotebookNode(output_type="execute_result", data=NotebookNode(data), metadata={})

    def stream(text):
        return NotebookNode(output_type="stream", name="stdout", text=text)

    ref = [stream("w = [0.30000000000000004, 1]\n"), out("at 0x1f: 1.0000000000001", "<b>2.5e-17</b>")]
    same = [stream("w = [0.3, 1]\n"), out("at 0x2a: 1.0000000000002", "<b>2.6e-17</b>")]
    fixed = hook.within_tolerance(Cell, same, ref)
    assert fixed[0]["text"] == ref[0]["text"] and fixed[1]["data"]["text/html"] == ref[1]["data"]["text/html"]
    assert fixed[1]["data"]["text/plain"] == ref[1]["data"]["text/plain"]  # sanitized addresses, close numbers
    assert same[0]["text"] == "w = [0.3, 1]\n"  # the fresh outputs themselves are not changed
    for other in ("w = [0.3, 2]\n", "w = [0.3001, 1]\n", "W = [0.3, 1]\n", "w = [0.3, 1, 1]\n"):
        assert hook.within_tolerance(Cell, [stream(other)], ref[:1])[0]["text"] == other


def test_nbval_fails_a_cell_whose_fresh_run_lost_a_picture():
    """book/conftest.py: nbval skips image/png; a committed picture that a fresh run does not draw fails anyway."""
    from nbformat import NotebookNode

    hook = _nbval_hook()

    def shown(*types):
        data = {t: "<Figure>" if t == "text/plain" else "iVBOR" for t in types}
        return NotebookNode(output_type="display_data", data=NotebookNode(data), metadata={})

    stream = NotebookNode(output_type="stream", name="stdout", text="w = 1\n")
    picture = [stream, shown("image/png", "text/plain")]
    assert hook.missing_kinds(picture, picture) is None
    assert hook.missing_kinds([shown("image/png", "text/plain")], [stream, shown("text/plain", "image/png")]) is None
    assert "'image/png'" in hook.missing_kinds([stream, shown("text/plain")], picture)  # the Agg failure
    assert hook.missing_kinds([stream], picture) is not None  # the whole display lost
    assert hook.missing_kinds(picture + [shown("image/png", "text/plain")], picture) is not None  # one more

    class Cell:
        comparison_traceback: list = []
        kinds_only = True  # an nbval-ignore-output cell: its kinds are compared, not its texts

    assert hook._compare(Cell, [stream, shown("text/plain")], picture) is False
    assert "kinds of output differ" in Cell.comparison_traceback[0]
    other_text = NotebookNode(output_type="stream", name="stdout", text="w = 2\n")
    assert hook._compare(Cell, [other_text, shown("image/png", "text/plain")], picture) is True
    assert hook.IPyNbCell.runtest is hook._runtest

"""Execute the book's chapter notebooks in place, top to bottom, each on a fresh kernel.

    python tools/book/execute_notebooks.py                 # every chapter (make generate-notebooks)
    python tools/book/execute_notebooks.py book/05_teachers.ipynb

The committed notebooks carry exactly the outputs a fresh kernel gives (nbval
compares them; the download button offers them), so run this after editing a
chapter. Every run uses the kernel ``python3`` of the Python that runs this
script, with this repository first on ``PYTHONPATH`` (the normlab being edited,
not an installed one), and writes no run-dependent noise: no execution timings
in cell metadata and no ipywidgets state (``metadata.widgets``, random model ids
and Output images that the static pages do not use; see book/_ext/book_static.py).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import nbformat
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parents[2]
BOOK = ROOT / "book"
KERNEL = "python3"
TIMEOUT = 600


def chapters() -> list[Path]:
    """The chapter notebooks, in book order."""
    return sorted(BOOK.glob("[0-9][0-9]_*.ipynb"))


def clean(nb: nbformat.NotebookNode) -> nbformat.NotebookNode:
    """Drop what differs from run to run and is not content.

    Widget state and execution timings go; consecutive stream outputs of one stream
    are merged (how the kernel chunks stdout depends on timing, the text does not).
    """
    nb.metadata.pop("widgets", None)
    for cell in nb.cells:
        cell.metadata.pop("execution", None)
        if cell.cell_type != "code":
            continue
        merged = []
        for out in cell.outputs:
            last = merged[-1] if merged else None
            if (
                out.output_type == "stream"
                and last is not None
                and last.output_type == "stream"
                and last.name == out.name
            ):
                last.text += out.text
            else:
                merged.append(out)
        cell.outputs = merged
    return nb


def execute(path: Path, kernel: str = KERNEL, timeout: int = TIMEOUT) -> float:
    """Run ``path`` on a fresh kernel (working directory: its folder) and write it back; returns seconds."""
    nb = nbformat.read(path, as_version=4)
    client = NotebookClient(
        nb,
        kernel_name=kernel,
        timeout=timeout,
        resources={"metadata": {"path": str(path.parent)}},
        record_timing=False,
        # store_widget_state=False would be the direct way, but nbclient 0.10 then fails on
        # Output widgets (KeyError in output_widget.py): clean() drops the state instead
    )
    t0 = time.perf_counter()
    client.execute()
    nbformat.write(clean(nb), path)
    return time.perf_counter() - t0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("notebooks", nargs="*", type=Path, help="default: every chapter in book/")
    parser.add_argument("--kernel", default=KERNEL)
    args = parser.parse_args(argv)
    os.environ["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))
    for path in args.notebooks or chapters():
        seconds = execute(path.resolve(), args.kernel)
        print(f"executed {path} in {seconds:.1f} s", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

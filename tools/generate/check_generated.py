"""Fail when a committed generated file is stale: not what its generator makes from the code now.

    python tools/generate/check_generated.py                      # every kind (make check-generated)
    python tools/generate/check_generated.py --only vectors class
    python tools/generate/check_generated.py --root DIR           # check DIR's copies of the files

Each stale file is named on stderr with why and how to rebuild it (``stale: PATH: WHY (rebuild:
COMMAND)``); the exit status is 1 if one is stale. Committed files may come from another kind of
CPU, whose last bits differ (:mod:`normlab.base.tolerance`), so numbers compare within a tolerance:

- ``vectors``: js/test/vectors/*.json against a fresh generation (tools/generate/make_js_vectors.py):
  structure, strings and integers exactly, floats within ``VECTOR_TOLERANCE`` (1e-12).
- ``class``: book/data/class_study, every file regenerated in memory
  (tools/generate/make_synthetic_sessions.py): the same files, JSON compared as the vectors are,
  text by :func:`~normlab.base.tolerance.text_differences` at ``VECTOR_TOLERANCE``. The one
  session the JavaScript twin writes needs ``node``; without it that file is skipped (and said so).
- ``results``: results/fig2 (preset paper) and results/reference (preset reference), written by
  ``normlab reproduce`` (about 5 and 8 minutes, too long for a check). Checked instead: config.json
  is what ``normlab reproduce [--preset reference]`` runs today; the cheapest condition (3x3, pure
  evaluation, all seeds) is rerun from the folder's config.json and compared with summary.json
  (``VECTOR_TOLERANCE``) and mean_curves.csv (each cell must be the 6-digit print of a number
  within ``VECTOR_TOLERANCE`` of the fresh mean); the pictures are redrawn from the committed
  mean_curves.csv (as ``normlab figure`` does) and compared: PNG pixel by pixel (each channel within
  1 of 255: a machine's last bits can move an edge's coverage across one rounding step), PDF with
  its streams decompressed, numbers within ``VECTOR_TOLERANCE``. The other conditions are
  recomputed only by ``make generate-results``.
- ``notebooks``: book/NN_*.ipynb saved as tools/book/execute_notebooks.py saves a run (execution
  counts 1, 2, 3, ... in cell order, no error output, nothing its clean-up drops: widget state,
  timings, split streams). Whether the outputs are what the code prints now is ``make nbval``'s
  question (it reruns every chapter, 5 minutes, comparing within ``REPLAY_TOLERANCE``).

results/bench/ holds measurements (benchmarks' timings), not generated files: nothing checks them.
"""

from __future__ import annotations

import argparse
import copy
import csv
import importlib.util
import io
import json
import math
import re
import shutil
import sys
import tempfile
import zlib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from normlab.base.tolerance import VECTOR_TOLERANCE, json_differences, text_differences  # noqa: E402

KINDS = ("vectors", "class", "results", "notebooks")
#: results folder -> the preset `normlab reproduce` writes it with (and the command that does).
RESULTS = {
    "results/fig2": ("paper", "normlab reproduce --out results/fig2"),
    "results/reference": ("reference", "normlab reproduce --preset reference --out results/reference"),
}
#: Conditions rerun by the results check: the fastest one (3x3, pure evaluation: ~90 steps a run).
SAMPLE_CONDITIONS = (("3x3", "0"),)
PICTURES = ("figure2.png", "figure2.pdf", "abstraction.png")
#: How far a PNG channel may move (of 255): one rounding step of an edge's coverage.
PIXEL_TOLERANCE = 1


@dataclass(frozen=True)
class Stale:
    """A committed generated file that is not what its generator makes now."""

    path: str
    why: str
    rebuild: str

    def __str__(self) -> str:
        return f"stale: {self.path}: {self.why} (rebuild: {self.rebuild})"


def _tool(name: str):
    """A tool script as a module, loaded once (tools/ is not a package)."""
    if name not in sys.modules:
        folder = "book" if name == "execute_notebooks" else "generate"
        spec = importlib.util.spec_from_file_location(name, ROOT / "tools" / folder / f"{name}.py")
        module = sys.modules[name] = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    return sys.modules[name]


def _rel(path: Path, root: Path) -> str:
    try:
        return path.relative_to(root).as_posix()
    except ValueError:
        return str(path)


# --------------------------------------------------------------------------------------------
# vectors


def check_vectors(root: Path = ROOT, families: Sequence[str] | None = None) -> list[Stale]:
    """Each js/test/vectors/<family>.json under ``root`` (or the family's home, e.g. js/src/core/limits.json)
    that differs from a fresh one beyond the tolerance."""
    tool = _tool("make_js_vectors")
    stale = []
    for name in families or sorted(tool.FAMILIES):
        home = tool.HOMES.get(name)
        out_dir = root / home.relative_to(tool.ROOT) if home is not None else root / "js" / "test" / "vectors"
        diff = tool.differences(name, out_dir)
        if diff:
            stale.append(
                Stale(
                    _rel(out_dir / f"{name}.json", root),
                    "; ".join(diff),
                    f"make generate-vectors, or python tools/generate/make_js_vectors.py {name}",
                )
            )
    return stale


# --------------------------------------------------------------------------------------------
# the synthetic class


def file_differences(committed: str, fresh: str) -> str | None:
    """None if two generated texts agree: as JSON within VECTOR_TOLERANCE if both parse, else as text."""
    try:
        a, b = json.loads(committed), json.loads(fresh)
    except ValueError:
        return text_differences(committed, fresh, VECTOR_TOLERANCE)
    diff = json_differences(a, b, VECTOR_TOLERANCE)
    return "; ".join(diff) if diff else None


def check_class(root: Path = ROOT, only: Iterable[str] | None = None, node: str | None = "auto") -> list[Stale]:
    """book/data/class_study under ``root`` against the class regenerated in memory.

    Every file the generator writes must be there and nothing else; the contents are compared for
    every file, or for the names in ``only`` (relative to the folder; the tests use a few).
    ``node``: the node executable for the browser's session ("auto": found on PATH; None: skip it).
    """
    tool = _tool("make_synthetic_sessions")
    folder = root / "book" / "data" / "class_study"
    rebuild = "make generate-class, or python tools/generate/make_synthetic_sessions.py"
    if not folder.is_dir():
        return [Stale(_rel(folder, root), "the folder is missing", rebuild)]
    expected = tool.file_names()
    present = sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file())
    stale = [Stale(_rel(folder / n, root), "missing", rebuild) for n in expected if n not in present]
    stale += [
        Stale(_rel(folder / n, root), "not a file the generator writes (delete it)", rebuild)
        for n in present
        if n not in expected
    ]
    node = shutil.which("node") if node == "auto" else node
    wanted = set(expected if only is None else only) & set(present)
    browser = f"{tool.BROWSER}.json"
    if node is None and browser in wanted:
        wanted.discard(browser)
        print(
            f"check-generated: node not found: {browser} (written by the JavaScript twin) not checked", file=sys.stderr
        )
    for name, text in tool.class_files(node, only=wanted).items():
        why = file_differences((folder / name).read_text(encoding="utf-8"), text)
        if why:
            stale.append(Stale(_rel(folder / name, root), why, rebuild))
    return stale


# --------------------------------------------------------------------------------------------
# results/


def printed_close(cell: str, fresh: float | None) -> bool:
    """Whether ``cell`` (a 6-significant-digit CSV cell, empty for a missing value) prints ``fresh``.

    Allowing for another machine: the cell may print any number within VECTOR_TOLERANCE of
    ``fresh`` (printing is monotone, so it must lie between the prints of the two ends).
    """
    if fresh is None or math.isnan(fresh):
        return cell == ""
    if cell == "":
        return False
    if cell == format(fresh, ".6g"):  # as normlab.run.experiments.write_files writes a cell
        return True
    slack = VECTOR_TOLERANCE * max(1.0, abs(fresh))
    lo, hi = float(format(fresh - slack, ".6g")), float(format(fresh + slack, ".6g"))
    return lo <= float(cell) <= hi


def _mean_columns(condition, header: Sequence[str]) -> dict[str, list]:
    """The fresh mean curve of each column of mean_curves.csv (None where the condition has none)."""
    weights = condition.mean("weights")
    out = {}
    for col in header[3:]:
        if col.startswith("w_"):
            out[col] = weights[:, int(col[2:])].tolist()
        elif col.startswith("ground_") and getattr(condition, col) is None:
            out[col] = [None] * len(weights)
        else:
            out[col] = condition.mean(col).tolist()
    return out


def _check_runs(folder: Path, rel: str, rebuild: str) -> list[Stale]:
    from normlab.run.experiments import ExperimentResult, load_config, run_runs

    cfg = load_config(folder / "config.json")
    summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))["conditions"]
    with open(folder / "mean_curves.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    header, rows = rows[0], rows[1:]
    stale = []
    for world, teacher in SAMPLE_CONDITIONS:
        if world not in cfg.worlds or teacher not in cfg.teacher_labels():
            continue
        condition = run_runs(cfg, world, teacher, range(cfg.seeds))
        key = f"{world}/{teacher}"
        fresh = json.loads(json.dumps(ExperimentResult(cfg, (condition,), None).summary()[key]))
        if key not in summary:
            stale.append(Stale(f"{rel}/summary.json", f"no condition {key!r}", rebuild))
        else:
            diff = json_differences(summary[key], fresh, VECTOR_TOLERANCE, path=f"/conditions/{key}")
            if diff:
                stale.append(Stale(f"{rel}/summary.json", "; ".join(diff), rebuild))
        mine = [r for r in rows if r[0] == world and r[1] == teacher]
        means = _mean_columns(condition, header)
        n = len(next(iter(means.values())))
        if len(mine) != n:
            why = f"{world}, teacher {teacher}: {len(mine)} rows, a fresh run has {n} steps + 1"
            stale.append(Stale(f"{rel}/mean_curves.csv", why, rebuild))
            continue
        bad = [
            f"{world}, teacher {teacher}, step {t}, {col}: {row[j]} != {means[col][t]!r}"
            for t, row in enumerate(mine)
            for j, col in enumerate(header[3:], start=3)
            if not printed_close(row[j], means[col][t])
        ]
        if bad:
            stale.append(Stale(f"{rel}/mean_curves.csv", "; ".join(bad[:5]), rebuild))
    return stale


def png_differences(committed: bytes, fresh: bytes, tolerance: int = PIXEL_TOLERANCE) -> str | None:
    """None if two PNGs have the same size and every channel within ``tolerance`` (of 255)."""
    import numpy as np
    from PIL import Image

    a, b = (Image.open(io.BytesIO(x)).convert("RGBA") for x in (committed, fresh))
    if a.size != b.size:
        return f"size {a.size[0]}x{a.size[1]} != {b.size[0]}x{b.size[1]} px"
    d = np.abs(np.asarray(a, dtype=np.int16) - np.asarray(b, dtype=np.int16)).max(axis=2)
    far = int((d > tolerance).sum())
    return f"{far} pixels differ by up to {int(d.max())} of 255 (tolerance {tolerance})" if far else None


_STREAM = re.compile(rb"stream\r?\n(.*?)\r?\nendstream", re.S)
_LENGTH = re.compile(rb"/Length \d+")


def pdf_text(data: bytes) -> str:
    """A PDF as text: every stream decompressed (zlib's own bytes vary with its version), lengths blanked."""

    def inflate(m: re.Match) -> bytes:
        try:
            body = zlib.decompress(m.group(1))
        except zlib.error:
            body = m.group(1)
        return b"stream\n" + body + b"\nendstream"

    return _LENGTH.sub(b"/Length ?", _STREAM.sub(inflate, data)).decode("latin-1")


def pdf_differences(committed: bytes, fresh: bytes) -> str | None:
    """None if two PDFs are the same but for numbers within VECTOR_TOLERANCE."""
    return text_differences(pdf_text(committed), pdf_text(fresh), VECTOR_TOLERANCE)


def _check_pictures(folder: Path, rel: str) -> list[Stale]:
    import matplotlib

    matplotlib.use("Agg")
    from normlab.views.figures import redraw

    rebuild = f"normlab figure {rel} (redraws them from its mean_curves.csv)"
    stale = []
    with tempfile.TemporaryDirectory() as tmp:
        redraw(folder, tmp)
        for name in PICTURES:
            fresh, committed = Path(tmp) / name, folder / name
            if not fresh.exists():
                continue
            if not committed.exists():
                stale.append(Stale(f"{rel}/{name}", "missing", rebuild))
                continue
            compare = pdf_differences if name.endswith(".pdf") else png_differences
            why = compare(committed.read_bytes(), fresh.read_bytes())
            if why:
                stale.append(Stale(f"{rel}/{name}", why, rebuild))
    return stale


def check_results(
    root: Path = ROOT, folders: Iterable[str] | None = None, parts: Iterable[str] = ("config", "runs", "pictures")
) -> list[Stale]:
    """results/fig2 and results/reference under ``root`` (or ``folders``, keys of :data:`RESULTS`).

    ``parts``: "config" (config.json is what ``normlab reproduce`` runs now), "runs" (the
    :data:`SAMPLE_CONDITIONS` rerun against summary.json and mean_curves.csv), "pictures".
    """
    from normlab.run.experiments import ExperimentConfig

    parts = set(parts)
    stale = []
    for rel in folders or RESULTS:
        preset, command = RESULTS[rel]
        rebuild = f"make generate-results, or {command} (minutes)"
        folder = root / rel
        missing = [n for n in ("config.json", "summary.json", "mean_curves.csv") if not (folder / n).is_file()]
        if missing:
            stale += [Stale(f"{rel}/{n}", "missing", rebuild) for n in missing]
            continue
        if "config" in parts:
            want = json.loads(json.dumps(ExperimentConfig(preset=preset).to_dict()))
            have = json.loads((folder / "config.json").read_text(encoding="utf-8"))
            diff = json_differences(have, want, VECTOR_TOLERANCE)
            if diff:
                why = "not the config `normlab reproduce` runs now: " + "; ".join(diff)
                stale.append(Stale(f"{rel}/config.json", why, rebuild))
        if "runs" in parts:
            stale += _check_runs(folder, rel, rebuild)
        if "pictures" in parts:
            stale += _check_pictures(folder, rel)
    return stale


# --------------------------------------------------------------------------------------------
# notebooks


def check_notebooks(root: Path = ROOT) -> list[Stale]:
    """Each chapter under ``root``/book not saved as tools/book/execute_notebooks.py saves a run."""
    import nbformat

    clean = _tool("execute_notebooks").clean
    stale = []
    for path in sorted((root / "book").glob("[0-9][0-9]_*.ipynb")):
        rebuild = f"make generate-notebooks, or python tools/book/execute_notebooks.py {_rel(path, root)}"
        nb = nbformat.read(path, as_version=4)
        code = [c for c in nb.cells if c.cell_type == "code"]
        problems = []
        counts = [c.get("execution_count") for c in code]
        if counts != list(range(1, len(code) + 1)):
            problems.append(f"execution counts {counts}, not 1..{len(code)} (not one run top to bottom)")
        errors = [i for i, c in enumerate(nb.cells) if any(o.output_type == "error" for o in c.get("outputs", []))]
        if errors:
            problems.append(f"cells {errors} saved with an error")
        if clean(copy.deepcopy(nb)) != nb:
            problems.append("holds what a saved run drops (widget state, execution timings or split streams)")
        if problems:
            stale.append(Stale(_rel(path, root), "; ".join(problems), rebuild))
    return stale


# --------------------------------------------------------------------------------------------


def check(kinds: Iterable[str] = KINDS, root: Path = ROOT) -> list[Stale]:
    checks = {"vectors": check_vectors, "class": check_class, "results": check_results, "notebooks": check_notebooks}
    stale = []
    for kind in kinds:
        stale += checks[kind](root)
    return stale


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--only", nargs="+", choices=KINDS, default=list(KINDS), help="the kinds of file to check")
    parser.add_argument(
        "--root", type=Path, default=ROOT, help="where the committed files are (default: this checkout)"
    )
    args = parser.parse_args(argv)
    stale = []
    for kind in args.only:
        found = check([kind], args.root.resolve())
        for s in found:
            print(s, file=sys.stderr)
        print(f"check-generated: {kind}: {f'{len(found)} stale' if found else 'current'}", flush=True)
        stale += found
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main())

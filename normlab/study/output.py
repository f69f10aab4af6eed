"""A class study written to a folder: ``study.json``, ``study.csv``, ``sessions.csv`` and its figures, whole or not at all.

:func:`write_study` stages every file and moves the folder into place at once
(:func:`~normlab.base.atomic.staged_directory`): a full disk, Ctrl-C or a failing figure leaves
``out`` as it was. ``out`` must be new, empty, or a folder that ``normlab study`` wrote
(:func:`check_study_folder`); the CSV cells are guarded against spreadsheet formulas.
"""

from __future__ import annotations

import contextlib
import csv
import json
import math
import os
from pathlib import Path

import numpy as np

from ..base.atomic import check_output_folder, staged_directory
from ..base.safe_text import show_name, spreadsheet_text
from .analysis import StudyResult


def _cell(v):
    """A CSV cell: floats to 6 significant digits, NaN and None empty, text guarded against formulas."""
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return ""
    if isinstance(v, str):
        return spreadsheet_text(v)
    return f"{v:.6g}" if isinstance(v, float) else v


def _csv(fh, rows, columns) -> None:
    wr = csv.DictWriter(fh, fieldnames=list(columns), extrasaction="ignore")
    wr.writeheader()
    for r in rows:
        wr.writerow({k: _cell(v) for k, v in r.items()})


def _clean(x):
    """JSON-ready: NaN as null, numpy scalars as Python numbers, "" (a missing cell) as null."""
    if isinstance(x, dict):
        return {k: _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        return None if math.isnan(x) else float(x)
    if isinstance(x, str) and x == "":
        return None
    return x


#: The files ``normlab study`` (:func:`write_study`) writes; the figures only when drawn.
STUDY_FILES: tuple[str, ...] = ("study.json", "study.csv", "sessions.csv", "p_evaluate.png", "tradeoff.png")


def _is_study_json(path: Path) -> bool:
    """``path`` is a ``study.json`` that :func:`write_study` wrote (its top-level keys)."""
    try:
        with open(path, "rb") as fh:
            data = json.load(fh)
    except (OSError, ValueError, RecursionError):
        return False
    return isinstance(data, dict) and {"normlab", "definitions", "share_both", "regressions"} <= set(data)


def _refuse_foreign(folder: Path, shown) -> None:
    try:
        entries = sorted(os.listdir(folder))
    except OSError as e:
        raise type(e)(e.errno, f"cannot read the output folder {str(shown)!r}: {e.strerror}") from None
    if not entries:
        return
    foreign = [show_name(e) for e in entries if e not in STUDY_FILES]
    why = (
        f"holds files that normlab study did not write ({', '.join(foreign[:5])}{', ...' if len(foreign) > 5 else ''})"
        if foreign
        else "holds no study.json that normlab study wrote"
        if not _is_study_json(folder / "study.json")
        else ""
    )
    if why:
        raise ValueError(
            f"output folder {str(shown)!r} {why}; it would be replaced as a whole: "
            "give a new or empty folder, or one that normlab study wrote"
        )


def check_study_folder(out) -> Path:
    """``out`` as a Path if a study may be written there, else a ValueError (or OSError) saying why.

    ``out`` may be missing (it is created), empty, or a folder that normlab study wrote: it holds
    only :data:`STUDY_FILES` and its ``study.json`` is one that :func:`write_study` wrote (a JSON
    object with the keys ``normlab``, ``definitions``, ``share_both`` and ``regressions``). Such a
    folder is replaced as a whole. Anything else (a file, other files, a user's own ``study.csv``)
    is refused: replacing it would delete what is not ours. A symlink is followed; the nearest
    existing ancestor must be a writable folder (:func:`normlab.base.atomic.check_output_folder`).
    """
    return check_output_folder(out, _refuse_foreign)


@contextlib.contextmanager
def _writing(path: Path, shown: Path, mode: str):
    """``path`` open for writing (and synced to the disk at the end); OSErrors name ``shown``."""
    try:
        kw = {"newline": "", "encoding": "utf-8", "errors": "backslashreplace"} if "b" not in mode else {}
        with open(path, mode, **kw) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
    except OSError as e:
        raise type(e)(e.errno, f"cannot write {str(shown)!r}: {e.strerror or e}") from None


def write_study(result: StudyResult, out, figures: bool = True) -> dict[str, Path]:
    """Write ``study.json``, ``study.csv`` (one row per step), ``sessions.csv`` and, with
    ``figures``, ``p_evaluate.png`` and ``tradeoff.png`` into ``out``, all or nothing; returns the paths.

    The files are written into a temporary folder beside ``out`` that is then moved into place as
    a whole (:func:`normlab.base.atomic.staged_directory`): a failure (a full disk, an error while
    drawing) or an interrupt leaves ``out`` as it was, and a rerun leaves no file of the earlier
    one (no old figure beside new tables). See :func:`check_study_folder` for what ``out`` may be.
    Text cells of the CSV files are guarded against formulas (:func:`normlab.base.safe_text.spreadsheet_text`).
    """
    out = check_study_folder(out)
    with staged_directory(out, may_replace=lambda target: _refuse_foreign(target, out)) as stage:
        names = _write_files(result, Path(stage), out, figures)
    return {key: out / name for key, name in names.items()}


def _write_files(result: StudyResult, stage: Path, out: Path, figures: bool) -> dict[str, str]:
    names = {"json": "study.json", "csv": "study.csv", "sessions": "sessions.csv"}
    text = json.dumps(_clean(result.to_dict()), indent=1, allow_nan=False)
    with _writing(stage / names["json"], out / names["json"], "w") as fh:
        fh.write(text + "\n")
    step_cols = list(result.steps[0]) if result.steps else ["session", "step"]
    with _writing(stage / names["csv"], out / names["csv"], "w") as fh:
        _csv(fh, result.steps, step_cols)
    sess_cols = list(result.session_table[0]) if result.session_table else ["session"]
    with _writing(stage / names["sessions"], out / names["sessions"], "w") as fh:
        _csv(fh, result.session_table, sess_cols)
    if not (figures and result.sessions):
        return names
    from matplotlib.figure import Figure

    from .plots import plot_p_evaluate, plot_tradeoff

    fig = Figure(figsize=(6, 4), layout="constrained")
    plot_p_evaluate(result, ax=fig.add_subplot())
    names["p_evaluate"] = "p_evaluate.png"
    with _writing(stage / names["p_evaluate"], out / names["p_evaluate"], "wb") as fh:
        fig.savefig(fh, format="png", dpi=120)
    conditions = sorted({e["condition"] for e in result.session_table if e["condition"]}, reverse=True)
    if conditions and result.references:
        fig = Figure(figsize=(10, 4 * len(conditions)), layout="constrained")
        axes = fig.subplots(len(conditions), 2, squeeze=False)
        for row, cond in zip(axes, conditions):
            plot_tradeoff(result, cond, x="violations", ax=row[0])
            plot_tradeoff(result, cond, x="instructions", ax=row[1])
        names["tradeoff"] = "tradeoff.png"
        with _writing(stage / names["tradeoff"], out / names["tradeoff"], "wb") as fh:
            fig.savefig(fh, format="png", dpi=120)
    return names

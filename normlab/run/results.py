"""The results of a Figure-2 run and the files that hold them.

:class:`ConditionResult` holds the runs of one (world, teacher) condition, :class:`ExperimentResult`
all of a run. :func:`write_results` writes ``curves.csv`` (one row per world, teacher, seed and
step), ``mean_curves.csv`` (seed means, runs that ended early padded with their last value),
``summary.json`` and ``config.json`` (which reproduces the run) into an output folder, all or
nothing (:func:`output_stage`, :func:`check_output_folder`).
"""

from __future__ import annotations

import csv
import json
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..base.atomic import check_output_folder as atomic_check_output_folder
from ..base.atomic import staged_directory
from ..core.teacher_specs import mixture_p
from .experiment_config import ExperimentConfig
from .training import KINDS, TrainingRun

__all__ = [
    "ConditionResult",
    "ExperimentResult",
    "write_results",
    "check_output_folder",
    "output_stage",
    "write_files",
    "final_paths",
    "OUTPUT_FILES",
    "FIGURE2_FILES",
    "ABSTRACTION_FILE",
    "pad_curves",
]

#: Figure 2's files in an output folder (PNG, PDF), drawn from its mean_curves.csv by
#: :func:`normlab.views.figures.redraw`; named here, with the folder's other files, so that the
#: pictures' writer and the folder's check (:func:`check_output_folder`) share one list.
FIGURE2_FILES: tuple[str, str] = ("figure2.png", "figure2.pdf")
#: The abstraction picture's file (when a world was taught on its rooms), drawn there too.
ABSTRACTION_FILE = "abstraction.png"

#: The files an output folder of :func:`write_results` (and ``normlab reproduce``) may hold.
OUTPUT_FILES: tuple[str, ...] = (
    "curves.csv",
    "mean_curves.csv",
    "summary.json",
    "config.json",
    *FIGURE2_FILES,
    ABSTRACTION_FILE,
)


@dataclass(frozen=True)
class ConditionResult:
    """The runs of one (world, teacher) condition, one per seed."""

    world: str
    teacher: str
    runs: tuple[TrainingRun, ...] = field(repr=False)
    ground_goal_success: tuple[np.ndarray, ...] | None = field(default=None, repr=False)
    """Per run (T+1,): goal success of the learned weights on the ground world."""
    ground_violations: tuple[np.ndarray, ...] | None = field(default=None, repr=False)

    def mean(self, attribute: str) -> np.ndarray:
        """Seed mean of a per-step curve, runs padded with their last value: (T_max + 1,)."""
        if attribute == "ground_goal_success":
            curves = self.ground_goal_success
        elif attribute == "ground_violations":
            curves = self.ground_violations
        else:
            curves = [getattr(r, attribute) for r in self.runs]
        return pad_curves(curves).mean(0)


@dataclass(frozen=True)
class ExperimentResult:
    config: ExperimentConfig
    conditions: tuple[ConditionResult, ...] = field(repr=False)
    seconds: float | None = 0.0
    """Wall time of the computation; None where it would make the files depend on the machine (sweeps)."""

    def condition(self, world: str, teacher: str) -> ConditionResult:
        for c in self.conditions:
            if c.world == world and c.teacher == teacher:
                return c
        raise KeyError(f"no condition ({world!r}, {teacher!r})")

    def summary(self) -> dict:
        """Per condition: final and mean curves' key numbers and teacher effort."""
        out = {}
        for c in self.conditions:
            gs, pv = c.mean("goal_success"), c.mean("violations")
            entry = {
                "steps_mean": float(np.mean([r.n_steps for r in c.runs])),
                "instructions_mean": float(np.mean([r.n_instructions for r in c.runs])),
                "evaluations_mean": float(np.mean([r.n_evaluations for r in c.runs])),
                "final_goal_success": float(gs[-1]),
                "final_violations": float(pv[-1]),
                "mean_goal_success": float(gs.mean()),
                "mean_violations": float(pv.mean()),
                "min_goal_success_after_start": float(gs[1:].min()) if len(gs) > 1 else float(gs[0]),
                "first_step_goal_success_0.9": _first_at_least(gs, 0.9),
            }
            if c.ground_goal_success is not None:
                ggs, gpv = c.mean("ground_goal_success"), c.mean("ground_violations")
                entry.update(final_ground_goal_success=float(ggs[-1]), final_ground_violations=float(gpv[-1]))
            out[f"{c.world}/{c.teacher}"] = entry
        return out


def _first_at_least(curve: np.ndarray, level: float) -> int | None:
    hits = np.flatnonzero(curve >= level)
    return int(hits[0]) if len(hits) else None


def pad_curves(curves: Sequence[np.ndarray]) -> np.ndarray:
    """Stack curves of different lengths, padding each with its last value: (N, T_max + 1, ...)."""
    n = max(len(c) for c in curves)
    return np.stack([np.concatenate([c, np.repeat(c[-1:], n - len(c), axis=0)]) for c in curves])


def _fmt(x) -> str:
    """A CSV cell: 6 significant digits, empty for a missing value (None or NaN)."""
    return "" if x is None or np.isnan(x) else f"{x:.6g}"


def check_output_folder(out) -> Path:
    """``out`` as a Path if results can be written there, else a ValueError/OSError saying why.

    ``out`` may be missing (it is created), or a folder that holds only :data:`OUTPUT_FILES`
    (an earlier output folder: it is replaced as a whole, so no stale file remains). A file, or a
    folder holding anything else, is refused: replacing it would delete what is not ours. The
    parent must be a folder (created if missing) where a new folder can be made.
    """
    return atomic_check_output_folder(out, _refuse_foreign)


def _refuse_foreign(folder: Path, shown: Path) -> None:
    try:
        entries = sorted(os.listdir(folder))
    except OSError as e:
        raise type(e)(e.errno, f"cannot read the output folder {str(shown)!r}: {e.strerror}") from None
    foreign = [e for e in entries if e not in OUTPUT_FILES]
    if foreign:
        listed = ", ".join(foreign[:5]) + (", ..." if len(foreign) > 5 else "")
        raise ValueError(
            f"output folder {str(shown)!r} holds files that normlab did not write ({listed}); "
            "it would be replaced as a whole: give a new folder or an earlier output folder"
        )


def output_stage(out):
    """A context manager: a temporary folder beside ``out`` that becomes ``out`` when the block ends.

    ``out`` is checked first (:func:`check_output_folder`) and the temporary folder made at once,
    so a bad output path fails before any computing. On an exception (KeyboardInterrupt included)
    the temporary folder is removed and ``out`` is left as it was.
    """
    out = check_output_folder(out)
    return staged_directory(out, may_replace=lambda t: _refuse_foreign(t, out))


def write_results(
    result: ExperimentResult, out: str | Path, extra: Callable[[Path], None] | None = None
) -> dict[str, Path]:
    """Write curves.csv, mean_curves.csv, summary.json and config.json into ``out``, all or nothing.

    The files are written into a temporary folder beside ``out`` (then ``extra(folder)``, which may
    add figures) and the folder is moved into place as a whole (:func:`output_stage`): an
    interrupted or failed write leaves ``out`` as it was, and a rerun into an earlier output
    folder leaves no file of the earlier run. See :func:`check_output_folder` for what ``out``
    may be. Returns the paths of the four files in ``out``.
    """
    with output_stage(out) as stage:
        paths = write_files(result, stage)
        if extra is not None:
            extra(stage)
    return final_paths(paths, out)


def final_paths(paths: dict[str, Path], out) -> dict[str, Path]:
    """The paths of files written into a stage of ``out``, once the stage has become ``out``."""
    out = Path(out)
    final = Path(os.path.realpath(out)) if out.is_symlink() else out
    return {k: final / p.name for k, p in paths.items()}


def write_files(result: ExperimentResult, out: Path) -> dict[str, Path]:
    """Write the four result files into the existing folder ``out`` (no staging: see :func:`write_results`)."""
    n_features = result.conditions[0].runs[0].weights.shape[1]
    wcols = [f"w_{i}" for i in range(n_features)]
    paths = {}
    paths["curves"] = out / "curves.csv"
    _write_curves(result, paths["curves"], wcols)
    paths["mean_curves"] = out / "mean_curves.csv"
    _write_mean_curves(result, paths["mean_curves"], wcols)
    paths["summary"] = out / "summary.json"
    seconds = None if result.seconds is None else round(result.seconds, 2)
    paths["summary"].write_text(json.dumps({"seconds": seconds, "conditions": result.summary()}, indent=2) + "\n")
    paths["config"] = out / "config.json"
    paths["config"].write_text(json.dumps(result.config.to_dict(), indent=2) + "\n")
    return paths


def _write_curves(result: ExperimentResult, path: Path, wcols: list[str]) -> None:
    """``curves.csv``: one row per world, teacher, seed and step."""
    with open(path, "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(
            [
                "world",
                "teacher",
                "p_instruct",
                "seed",
                "step",
                "episode",
                "kind",
                "value",
                "goal_success",
                "violations",
                "ground_goal_success",
                "ground_violations",
                *wcols,
            ]
        )
        for c in result.conditions:
            p = c.teacher if mixture_p(c.teacher) is not None else ""
            for i, r in enumerate(c.runs):
                ggs = c.ground_goal_success[i] if c.ground_goal_success is not None else None
                gpv = c.ground_violations[i] if c.ground_violations is not None else None
                for t in range(r.n_steps + 1):
                    wr.writerow(
                        [
                            c.world,
                            c.teacher,
                            p,
                            i,
                            t,
                            int(r.episode[t]),
                            KINDS[r.kind[t]],
                            _fmt(r.value[t]),
                            _fmt(r.goal_success[t]),
                            _fmt(r.violations[t]),
                            _fmt(None if ggs is None else ggs[t]),
                            _fmt(None if gpv is None else gpv[t]),
                            *map(_fmt, r.weights[t]),
                        ]
                    )


def _write_mean_curves(result: ExperimentResult, path: Path, wcols: list[str]) -> None:
    """``mean_curves.csv``: the seed means of every condition, one row per step."""
    with open(path, "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(
            [
                "world",
                "teacher",
                "step",
                "goal_success",
                "violations",
                "ground_goal_success",
                "ground_violations",
                *wcols,
            ]
        )
        for c in result.conditions:
            gs, pv, w = c.mean("goal_success"), c.mean("violations"), c.mean("weights")
            ggs = c.mean("ground_goal_success") if c.ground_goal_success is not None else None
            gpv = c.mean("ground_violations") if c.ground_violations is not None else None
            for t in range(len(gs)):
                wr.writerow(
                    [
                        c.world,
                        c.teacher,
                        t,
                        _fmt(gs[t]),
                        _fmt(pv[t]),
                        _fmt(None if ggs is None else ggs[t]),
                        _fmt(None if gpv is None else gpv[t]),
                        *map(_fmt, w[t]),
                    ]
                )

"""A finished sweep's files: each point as `normlab reproduce` writes it, one grid table, one plot.

:func:`point_result` puts a point's stored tasks back together in plan order, so its files are the
bytes :func:`normlab.run.experiments.write_files` writes for :func:`~normlab.run.experiments.run_figure2`
of that point's config (``summary.json`` gives ``"seconds": null``: times live in
``timing.json``). :func:`grid_rows` gives one row per point and condition with the seed mean and
a 95% confidence interval (Student's t over the seeds' values) of each metric of
:data:`METRICS`.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..base.atomic import atomic_write_text, staged_directory
from ..run.experiments import ConditionResult, ExperimentResult, pad_curves, write_files

__all__ = ["METRICS", "point_result", "grid_rows", "write_grid_csv", "write_outputs", "confidence_interval"]

#: Per-run numbers summarised across seeds in ``grid.csv`` (final: after the last step; mean: over
#: the steps of the condition, runs that ended early padded with their last value, as in summary.json).
METRICS: tuple[str, ...] = (
    "final_goal_success",
    "final_violations",
    "mean_goal_success",
    "mean_violations",
    "final_ground_goal_success",
    "final_ground_violations",
)
_PICTURED = ("worlds", "mixtures", "sensitive", "teachers")  # shown as the world and teacher columns


def confidence_interval(values: Sequence[float], level: float = 0.95) -> tuple[float, float, float]:
    """(mean, low, high) of a Student-t interval; low = high = NaN for fewer than two values."""
    from scipy import stats

    x = np.asarray(values, dtype=np.float64)
    mean = float(x.mean())
    if len(x) < 2:
        return mean, math.nan, math.nan
    half = float(stats.t.ppf(0.5 + level / 2, len(x) - 1) * x.std(ddof=1) / math.sqrt(len(x)))
    return mean, mean - half, mean + half


def point_result(point: int, sweep, tasks, store) -> ExperimentResult:
    """The ExperimentResult of one point from its stored tasks (in plan order)."""
    cfg = sweep.points[point]
    pieces: dict[tuple[str, str], list[ConditionResult]] = {}
    for task in tasks:
        if task.point == point:
            pieces.setdefault((task.world, task.teacher), []).append(store.load(task))
    conditions = []
    for world in cfg.worlds:
        for teacher in cfg.teacher_labels():
            parts = pieces[(world, teacher)]
            runs = tuple(r for c in parts for r in c.runs)
            ground = parts[0].ground_goal_success is not None
            ggs = tuple(g for c in parts for g in c.ground_goal_success) if ground else None
            gpv = tuple(g for c in parts for g in c.ground_violations) if ground else None
            conditions.append(ConditionResult(world, teacher, runs, ggs, gpv))
    return ExperimentResult(cfg, tuple(conditions), seconds=None)


def _per_run(c: ConditionResult) -> dict[str, np.ndarray]:
    gs, pv = pad_curves([r.goal_success for r in c.runs]), pad_curves([r.violations for r in c.runs])
    out = {
        "final_goal_success": gs[:, -1],
        "final_violations": pv[:, -1],
        "mean_goal_success": gs.mean(1),
        "mean_violations": pv.mean(1),
    }
    if c.ground_goal_success is not None:
        out["final_ground_goal_success"] = np.array([g[-1] for g in c.ground_goal_success])
        out["final_ground_violations"] = np.array([g[-1] for g in c.ground_violations])
    return out


def _setting(value) -> str:
    if isinstance(value, (list, tuple)):
        return json.dumps(list(value))
    return str(value)


def grid_rows(point: int, sweep, result: ExperimentResult) -> list[dict]:
    """One row per condition of a point: its varying settings, effort, and mean/CI of :data:`METRICS`."""
    cfg = result.config
    rows = []
    for c in result.conditions:
        row = {"point": f"p{point:04d}", "world": c.world, "teacher": c.teacher}
        row.update({k: _setting(cfg.setting(k)) for k in sweep.varying if k not in _PICTURED})
        row["runs"] = len(c.runs)
        row["steps_mean"] = float(np.mean([r.n_steps for r in c.runs]))
        row["instructions_mean"] = float(np.mean([r.n_instructions for r in c.runs]))
        row["evaluations_mean"] = float(np.mean([r.n_evaluations for r in c.runs]))
        values = _per_run(c)
        for m in METRICS:
            mean, lo, hi = confidence_interval(values[m]) if m in values else (math.nan,) * 3
            row[m], row[f"{m}_ci_low"], row[f"{m}_ci_high"] = mean, lo, hi
        rows.append(row)
    return rows


def _cell(v) -> str:
    if isinstance(v, float):
        return "" if math.isnan(v) else f"{v:.6g}"
    return str(v)


def write_grid_csv(rows: list[dict], path: Path) -> None:
    buf = io.StringIO()
    wr = csv.writer(buf, lineterminator="\r\n")  # csv's default, as curves.csv
    wr.writerow(list(rows[0]))
    for r in rows:
        wr.writerow([_cell(v) for v in r.values()])
    atomic_write_text(path, buf.getvalue())


def _timing(tasks, store, wall_seconds: float) -> dict:
    per_task, per_world = {}, {}
    for t in tasks:
        m = store.meta(t)
        if m is None:
            raise ValueError(f"task {t.key} changed while the results were written; run the same command again")
        per_task[t.key] = {
            k: m.get(k)
            for k in ("point", "world", "teacher", "runs", "steps", "cpu_seconds", "wall_seconds", "worker", "platform")
        }
        w = per_world.setdefault(t.world, {"runs": 0, "steps": 0, "cpu_seconds": 0.0})
        w["runs"] += m["runs"]
        w["steps"] += m["steps"]
        w["cpu_seconds"] += m["cpu_seconds"]
    for w in per_world.values():
        w["cpu_seconds"] = round(w["cpu_seconds"], 3)
        w["cpu_ms_per_run_step"] = round(1e3 * w["cpu_seconds"] / max(w["steps"], 1), 4)
    return {
        "wall_seconds_last_invocation": round(wall_seconds, 2),
        "cpu_seconds": round(sum(v["cpu_seconds"] for v in per_task.values()), 3),
        "run_steps": sum(v["steps"] for v in per_task.values()),
        "per_world": per_world,
        "platforms": sorted({str(v["platform"]) for v in per_task.values()}),
        "tasks": per_task,
    }


def write_outputs(sweep, tasks, store, out: Path, figure: bool = True, wall_seconds: float = 0.0):
    """points/ (replaced as a whole), grid.csv, grid.png and timing.json, from the stored tasks.

    Returns the paths and the kinds of CPU the tasks ran on (:func:`normlab.sweeps.sweep_store.numeric_platform`).
    """
    rows = []
    with staged_directory(out / "points") as stage:
        for p in range(len(sweep.points)):
            result = point_result(p, sweep, tasks, store)
            folder = stage / f"p{p:04d}"
            folder.mkdir()
            write_files(result, folder)
            rows += grid_rows(p, sweep, result)
    paths = {"points": out / "points", "grid": out / "grid.csv"}
    write_grid_csv(rows, paths["grid"])
    if figure:
        paths["figure"] = out / "grid.png"
        _draw(rows, sweep, paths["figure"])
    paths["timing"] = out / "timing.json"
    timing = _timing(tasks, store, wall_seconds)
    atomic_write_text(paths["timing"], json.dumps(timing, indent=1) + "\n")
    return paths, timing["platforms"]


def _draw(rows, sweep, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .plots import plot_grid

    fig = plot_grid(rows, [k for k in sweep.varying if k not in _PICTURED])
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp.png")
    try:
        fig.savefig(tmp, dpi=100)
        os.replace(tmp, path)
    finally:
        plt.close(fig)
        if tmp.exists():
            tmp.unlink()

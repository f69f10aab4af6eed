"""The plot across a sweep's grid (``grid.png``); matplotlib is imported only when it is drawn.

:func:`plot_grid` draws the four metrics of ``grid.csv`` (final and mean goal success and
violations) against the first numeric setting that varies, one line per world, teacher and
combination of the other settings, with the 95% confidence interval across seeds as error bars.
Without a numeric setting the points are placed side by side.
"""

from __future__ import annotations

import math

from ..views.style import matplotlib_rc

__all__ = ["plot_grid", "grid_axis"]

_PANELS = (
    ("final_goal_success", "final goal success"),
    ("final_violations", "final violations"),
    ("mean_goal_success", "mean goal success"),
    ("mean_violations", "mean violations"),
)
#: Lines beyond this many share one legend entry ("...").
MAX_LEGEND = 12


def _number(text) -> float | None:
    try:
        v = float(text)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def grid_axis(rows: list[dict], settings: list[str]) -> str | None:
    """The setting to put on the x axis: the first varying one whose every value is a number."""
    for s in settings:
        if all(_number(r[s]) is not None for r in rows):
            return s
    return None


def plot_grid(rows: list[dict], settings: list[str], fig=None):
    """Draw the grid's rows (:func:`normlab.sweeps.sweep_results.grid_rows`) on a 2x2 figure; returns the Figure."""
    import matplotlib.pyplot as plt

    x_name = grid_axis(rows, settings)
    others = [s for s in settings if s != x_name]
    with plt.rc_context(matplotlib_rc()):
        if fig is None:
            fig = plt.figure(figsize=(9, 6.5), layout="constrained")
        axes = fig.subplots(2, 2, sharex=True)
        series: dict[tuple, list[dict]] = {}
        for r in rows:
            series.setdefault((r["world"], r["teacher"], *(r[s] for s in others)), []).append(r)
        points = sorted({r["point"] for r in rows})
        for ax, (metric, title) in zip(axes.ravel(), _PANELS):
            for j, (key, members) in enumerate(series.items()):
                xs = [_number(r[x_name]) if x_name else points.index(r["point"]) for r in members]
                order = sorted(range(len(xs)), key=xs.__getitem__)
                x = [xs[i] for i in order]
                y = [members[i][metric] for i in order]
                lo = [members[i][f"{metric}_ci_low"] for i in order]
                hi = [members[i][f"{metric}_ci_high"] for i in order]
                err = [
                    [0 if math.isnan(a) else v - a for v, a in zip(y, lo)],
                    [0 if math.isnan(b) else b - v for v, b in zip(y, hi)],
                ]
                names = [f"{key[0]}, teacher {key[1]}"] + [f"{s}={v}" for s, v in zip(others, key[2:])]
                label = ", ".join(names) if j < MAX_LEGEND else ("..." if j == MAX_LEGEND else None)
                ax.errorbar(x, y, yerr=err, marker="o", markersize=3.5, capsize=2.5, label=label)
            ax.set_title(title)
            ax.set_ylim(-0.03, 1.03)
        for ax in axes[1]:
            ax.set_xlabel(x_name if x_name else "grid point")
            if not x_name:
                ax.set_xticks(range(len(points)), points, rotation=60 if len(points) > 6 else 0)
        axes[0, 0].legend(loc="best", fontsize="small")
        fig.suptitle(f"Across the grid: seed mean and 95% CI ({rows[0]['runs']} runs a point)" if rows else "")
    return fig

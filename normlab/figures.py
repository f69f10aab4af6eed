"""Figure 2 laid out as in the paper (matplotlib; imported only by whoever draws it).

One row per world; columns: stochastic goal success and violations per step for
every teacher, then the learned weights per step under pure evaluation, 50:50
and pure demonstration (seed means). A second figure shows what abstraction
buys: weights learned on the 3x3 rooms evaluated on the 6x6 cells.
"""

from __future__ import annotations

import matplotlib.pyplot as plt

from .experiments import SENSITIVE, ExperimentResult

__all__ = ["plot_figure2", "plot_abstraction", "FEATURE_COLORS", "teacher_label"]

#: Paper colours of features 0..4 (white is drawn grey so it shows on white paper).
FEATURE_COLORS = ("#9e9e9e", "#1f77b4", "#ff7f0e", "#e6c619", "#2ca02c")


def teacher_label(teacher: str) -> str:
    """Legend text: '(A, E) = (0.7, 0.3)' for a mixture, 'learner-sensitive' otherwise."""
    if teacher == SENSITIVE:
        return "learner-sensitive"
    p = float(teacher)
    return f"A:E = {p:g}:{1 - p:.1g}"


def _mixture_colors(labels):
    cmap = plt.get_cmap("viridis")
    mixes = [lab for lab in labels if lab != SENSITIVE]
    colors = {lab: cmap(i / max(1, len(mixes) - 1)) for i, lab in enumerate(mixes)}
    colors[SENSITIVE] = "black"
    return colors


def plot_figure2(result: ExperimentResult, weight_teachers=("0", "0.5", "1")):
    """The Figure-2 grid: returns the matplotlib Figure."""
    cfg = result.config
    labels = cfg.teacher_labels()
    colors = _mixture_colors(labels)
    worlds = list(cfg.worlds)
    wt = [t for t in weight_teachers if t in labels]
    ncols = 2 + len(wt)
    fig, axes = plt.subplots(len(worlds), ncols, figsize=(3.2 * ncols, 2.8 * len(worlds)), squeeze=False)
    for i, world in enumerate(worlds):
        for lab in labels:
            c = result.condition(world, lab)
            style = dict(color=colors[lab], lw=1.2, ls="--" if lab == SENSITIVE else "-", label=teacher_label(lab))
            axes[i, 0].plot(c.mean("goal_success"), **style)
            axes[i, 1].plot(c.mean("violations"), **style)
        axes[i, 0].set_ylabel(f"{world}\ngoal success")
        axes[i, 1].set_ylabel("violations")
        axes[i, 0].set_ylim(-0.02, 1.02)
        axes[i, 1].set_ylim(bottom=0)
        for j, lab in enumerate(wt):
            ax = axes[i, 2 + j]
            w = result.condition(world, lab).mean("weights")
            for f in range(w.shape[1]):
                ax.plot(w[:, f], color=FEATURE_COLORS[f % len(FEATURE_COLORS)], lw=1.2, label=f"w_{f}")
            ax.axhline(0, color="k", lw=0.5)
            ax.set_title(f"weights, {teacher_label(lab)}", fontsize=9)
        for ax in axes[i]:
            ax.set_xlabel("step")
    axes[0, 0].legend(fontsize=6, loc="lower right")
    if wt:
        axes[0, 2].legend(fontsize=6, ncol=2)
    fig.suptitle(f"Figure 2 reproduced (preset {cfg.preset!r}, mean of {cfg.seeds} seeds)", fontsize=10)
    fig.tight_layout()
    return fig


def plot_abstraction(result: ExperimentResult):
    """Goal success and violations on the 6x6: learned on the 6x6 vs learned on the 3x3 rooms."""
    cfg = result.config
    labels = cfg.teacher_labels()
    colors = _mixture_colors(labels)
    abstract = [c for c in result.conditions if c.ground_goal_success is not None]
    fig, axes = plt.subplots(1, 2, figsize=(8, 3), squeeze=False)
    for c in abstract:
        style = dict(color=colors[c.teacher], lw=1.2, ls="--" if c.teacher == SENSITIVE else "-")
        axes[0, 0].plot(c.mean("ground_goal_success"), label=teacher_label(c.teacher), **style)
        axes[0, 1].plot(c.mean("ground_violations"), **style)
    if cfg.ground in cfg.worlds:
        for lab in labels:
            c = result.condition(cfg.ground, lab)
            axes[0, 0].plot(c.mean("goal_success"), color=colors[lab], lw=0.8, alpha=0.35)
            axes[0, 1].plot(c.mean("violations"), color=colors[lab], lw=0.8, alpha=0.35)
    axes[0, 0].set_ylabel(f"goal success on the {cfg.ground}")
    axes[0, 1].set_ylabel(f"violations on the {cfg.ground}")
    for ax in axes[0]:
        ax.set_xlabel("teaching step")
    axes[0, 0].legend(fontsize=6)
    fig.suptitle("taught on the rooms (bold) vs on the cells (faint), both measured on the cells", fontsize=9)
    fig.tight_layout()
    return fig

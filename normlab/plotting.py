"""Pictures of worlds, policies, values, weights and learning curves (matplotlib).

Imported on demand (``from normlab import plotting``), never by ``import normlab``:
matplotlib is imported here only. Every function takes ``ax=None`` (a new figure
when None), draws, and returns the Axes; none calls ``plt.show()``.

Colours follow the paper's Fig. 1: feature 0 white, 1 blue, 2 orange, 3 yellow,
4 green. Cells of the context V are hatched; goal cells have a thick outline.

Shape letters: ``S`` states, ``A`` actions, ``F`` features, ``T`` time steps.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Circle, FancyArrow, Rectangle

from .worlds import ACTION_DELTAS, FEATURE_NAMES, Action, GridWorld

__all__ = [
    "FEATURE_COLOURS",
    "LINE_COLOURS",
    "feature_colour",
    "draw_world",
    "draw_policy",
    "draw_values",
    "plot_weights",
    "plot_curves",
    "policy_for_beta",
]

#: Cell colours of the paper's features 0..4 (white, blue, orange, yellow, green).
FEATURE_COLOURS: tuple[str, ...] = ("#ffffff", "#4f8fd6", "#f59b2f", "#f7e03c", "#5cb85c")
#: Line colours for weight plots: the cell colours, but grey for white (else invisible).
LINE_COLOURS: tuple[str, ...] = ("#8c8c8c",) + FEATURE_COLOURS[1:]
_EXTRA = ("#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22")


def feature_colour(feature: int, line: bool = False) -> str:
    """The colour of a feature (the paper's five, then a fixed cycle)."""
    table = LINE_COLOURS if line else FEATURE_COLOURS
    f = int(feature)
    if f < 0:
        raise ValueError(f"feature must be >= 0, got {feature!r}")
    return table[f] if f < len(table) else _EXTRA[(f - len(table)) % len(_EXTRA)]


def _grid(world) -> GridWorld:
    if not isinstance(world, GridWorld):
        raise TypeError(f"plotting needs a GridWorld (cells on a grid), got {type(world).__name__}")
    return world


def _axes(ax):
    if ax is None:
        _, ax = plt.subplots(figsize=(3.6, 3.6))
    return ax


def _as_numpy(x) -> np.ndarray:
    if hasattr(x, "detach"):
        x = x.detach().cpu().numpy()
    return np.asarray(x, dtype=np.float64)


def _frame(ax, world: GridWorld, title: str | None) -> None:
    ax.set_xlim(-0.5, world.cols - 0.5)
    ax.set_ylim(world.rows - 0.5, -0.5)  # row 0 at the top
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    if title is not None:
        ax.set_title(title)


def _cells(ax, world: GridWorld, alpha: float = 1.0) -> None:
    feats = world.state_features
    bad = world.violation_mask()
    goal = world.goal_mask()
    for s in range(world.n_states):
        r, c = divmod(s, world.cols)
        ax.add_patch(
            Rectangle(
                (c - 0.5, r - 0.5),
                1.0,
                1.0,
                facecolor=feature_colour(feats[s]),
                edgecolor="black",
                linewidth=2.5 if goal[s] else 0.8,
                hatch="//" if bad[s] else None,
                alpha=alpha,
                gid=f"cell-{s}",
            )
        )


def draw_world(world, ax=None, numbers: bool = True, robot: int | None = None, title: str | None = None):
    """Draw a grid world as in the paper's Fig. 1.

    Args:
        world: a :class:`~normlab.GridWorld`.
        ax: Axes to draw on (a new figure when None).
        numbers: write each cell's feature number in it.
        robot: a state to mark with the robot (a dark disc), or None.
        title: Axes title; None for none.

    Returns:
        The Axes: one Rectangle per cell (``gid="cell-<s>"``, facecolor by
        feature, hatched ``//`` when the cell is in V, thick edge on goals).
    """
    world = _grid(world)
    ax = _axes(ax)
    _cells(ax, world)
    if numbers:
        for s, f in enumerate(world.state_features):
            r, c = divmod(s, world.cols)
            ax.text(c, r, str(int(f)), ha="center", va="center", fontsize=11, color="black")
    if robot is not None:
        s = world.check_state(robot, "robot")
        r, c = divmod(s, world.cols)
        ax.add_patch(Circle((c, r + 0.22), 0.16, facecolor="#333333", edgecolor="white", zorder=5, gid="robot"))
    _frame(ax, world, title)
    return ax


def draw_policy(world, policy, ax=None, threshold: float = 0.02, title: str | None = None):
    """Arrows of a stochastic policy over the world's cells.

    Args:
        world: a :class:`~normlab.GridWorld`.
        policy: (S, A) probabilities pi(a|s) (numpy or torch).
        ax: Axes (a new figure when None).
        threshold: actions with pi(a|s) below it get no arrow.
        title: Axes title.

    Returns:
        The Axes: the cells (faded, no numbers), one FancyArrow per move with
        pi(a|s) >= threshold (length 0.45 * pi(a|s)), and a dot (a Circle of
        radius growing with pi(STAY|s)) per state whose STAY probability passes
        the threshold.
    """
    world = _grid(world)
    pi = _as_numpy(policy)
    if pi.shape != (world.n_states, world.n_actions):
        raise ValueError(f"policy must have shape (S, A) = ({world.n_states}, {world.n_actions}), got {pi.shape}")
    ax = _axes(ax)
    _cells(ax, world, alpha=0.45)
    for s in range(world.n_states):
        r, c = divmod(s, world.cols)
        for a in range(world.n_actions):
            p = float(pi[s, a])
            if p < threshold:
                continue
            if a == Action.STAY or a >= len(ACTION_DELTAS):
                ax.add_patch(Circle((c, r), 0.05 + 0.12 * p, facecolor="black", zorder=4, gid=f"stay-{s}"))
                continue
            dr, dc = ACTION_DELTAS[a]
            ax.add_patch(
                FancyArrow(
                    c,
                    r,
                    0.45 * p * dc,
                    0.45 * p * dr,
                    width=0.03,
                    head_width=0.12,
                    head_length=min(0.1, 0.45 * p),
                    length_includes_head=True,
                    color="black",
                    zorder=4,
                    gid=f"arrow-{s}-{a}",
                )
            )
    _frame(ax, world, title)
    return ax


def draw_values(world, values, ax=None, numbers: bool = True, cmap: str = "viridis", title: str | None = None):
    """A heat map of one number per state (e.g. V(s) or R(s)).

    Args:
        world: a :class:`~normlab.GridWorld`.
        values: (S,) numbers (numpy or torch).
        numbers: write each value (2 decimals) in its cell.
        cmap: matplotlib colour map.

    Returns:
        The Axes, holding one image of shape (rows, cols).
    """
    world = _grid(world)
    v = _as_numpy(values)
    if v.shape != (world.n_states,):
        raise ValueError(f"values must have shape (S,) = ({world.n_states},), got {v.shape}")
    ax = _axes(ax)
    grid = v.reshape(world.rows, world.cols)
    image = ax.imshow(grid, cmap=cmap)
    if numbers:
        lo, hi = float(v.min()), float(v.max())
        mid = (lo + hi) / 2
        for s, x in enumerate(v):
            r, c = divmod(s, world.cols)
            ax.text(c, r, f"{x:.2f}", ha="center", va="center", fontsize=8, color="white" if x < mid else "black")
    bad = world.violation_mask()
    for s in np.flatnonzero(bad):
        r, c = divmod(int(s), world.cols)
        ax.add_patch(Rectangle((c - 0.5, r - 0.5), 1, 1, fill=False, hatch="//", edgecolor="0.85", linewidth=0))
    ax.figure.colorbar(image, ax=ax, fraction=0.046, pad=0.04)
    _frame(ax, world, title)
    return ax


def plot_weights(weights, ax=None, names: Sequence[str] | None = None, title: str | None = None):
    """Reward weights over time, one line per feature in its colour (Fig. 2, columns 3-5).

    Args:
        weights: (T, F) w after each step.
        names: legend labels; the paper's feature names by default.

    Returns:
        The Axes with F lines (white is drawn grey).
    """
    w = _as_numpy(weights)
    if w.ndim != 2:
        raise ValueError(f"weights must have shape (T, F), got {w.shape}")
    n_features = w.shape[1]
    if names is None:
        names = [FEATURE_NAMES[f] if f < len(FEATURE_NAMES) else f"feature {f}" for f in range(n_features)]
    if len(names) != n_features:
        raise ValueError(f"need {n_features} names, got {len(names)}")
    ax = _axes(ax)
    for f in range(n_features):
        ax.plot(np.arange(len(w)), w[:, f], color=feature_colour(f, line=True), label=f"{f} {names[f]}", lw=1.8)
    ax.axhline(0.0, color="0.8", lw=0.8, zorder=0)
    ax.set_xlabel("step")
    ax.set_ylabel("weight w")
    ax.legend(fontsize=8, loc="best")
    if title is not None:
        ax.set_title(title)
    return ax


def plot_curves(
    curves: Mapping[str, Sequence[float]],
    ax=None,
    ylabel: str = "",
    xlabel: str = "step",
    title: str | None = None,
    ylim: tuple[float, float] | None = None,
):
    """Curves such as goal success per step, one labelled line each.

    Args:
        curves: label -> (T,) values (curves may differ in length).
        ylabel, xlabel, title: axis texts.
        ylim: y limits, e.g. (0, 1) for metrics.

    Returns:
        The Axes with one line per curve and a legend.
    """
    if not isinstance(curves, Mapping) or not curves:
        raise ValueError("curves must be a non-empty mapping label -> values")
    ax = _axes(ax)
    for label, ys in curves.items():
        y = _as_numpy(ys)
        if y.ndim != 1:
            raise ValueError(f"curve {label!r} must be 1-D, got shape {y.shape}")
        ax.plot(np.arange(len(y)), y, label=str(label), lw=1.6)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if ylim is not None:
        ax.set_ylim(*ylim)
    ax.legend(fontsize=8, loc="best")
    if title is not None:
        ax.set_title(title)
    return ax


def policy_for_beta(world, weights, beta: float = 10.0, gamma: float = 0.9):
    """Plan with Algorithm 1 at ``beta`` and draw the policy on a new figure (for sliders).

    Returns the Axes (``ipywidgets.interact`` shows the figure).
    """
    from .metrics import goal_success
    from .planning import soft_value_iteration

    plan = soft_value_iteration(world, weights, beta=beta, gamma=gamma)
    gs = float(goal_success(plan.policy, world))
    return draw_policy(world, plan.policy, title=f"beta = {beta:g}: goal success {gs:.3f}")


def policy_slider(world, weights, beta: float = 10.0, gamma: float = 0.9):
    """A beta and gamma explorer of Algorithm 1's policy: :class:`normlab.ui.PolicyExplorer`.

    Live in JupyterLab it is an ipywidgets view; on the static book page its JavaScript twin
    responds the same way. ipywidgets is imported only when this is called.
    """
    from .ui import PolicyExplorer

    return PolicyExplorer(world, weights, beta=beta, gamma=gamma)

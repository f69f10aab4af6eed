"""Pictures on a grid world's cells (matplotlib): the world, a policy, values per state, one episode.

Colours follow the paper's Fig. 1 (:data:`normlab.views.style.FEATURE_COLOURS`): feature 0 white,
1 blue, 2 orange, 3 yellow, 4 green. Cells of the context V are hatched; goal cells have a thick
outline. Every function takes ``ax=None`` (a new figure in the book's style when None), draws, and
returns the Axes; none calls ``plt.show()``.

Shape letters: ``S`` states, ``A`` actions.
"""

from __future__ import annotations

import matplotlib
import numpy as np
from matplotlib.colors import Normalize
from matplotlib.patches import Circle, FancyArrow, Rectangle

from ..core.worlds import ACTION_DELTAS, Action, GridWorld
from . import style
from .canvas import as_numpy, axes_or_new, feature_colour

__all__ = ["draw_world", "draw_policy", "draw_values", "draw_trajectory", "policy_for_beta"]

_FS = style.FONT_SIZES


def _grid(world) -> GridWorld:
    if not isinstance(world, GridWorld):
        raise TypeError(f"plotting needs a GridWorld (cells on a grid), got {type(world).__name__}")
    return world


def _frame(ax, world: GridWorld, title: str | None) -> None:
    ax.set_xlim(-0.5, world.cols - 0.5)
    ax.set_ylim(world.rows - 0.5, -0.5)  # row 0 at the top
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    for spine in ax.spines.values():
        spine.set_visible(False)
    if title is not None:
        ax.set_title(title, fontsize=_FS["title"])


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
    ax = axes_or_new(ax)
    _cells(ax, world)
    if numbers:
        for s, f in enumerate(world.state_features):
            r, c = divmod(s, world.cols)
            ax.text(c, r, str(int(f)), ha="center", va="center", fontsize=_FS["cell"], color="black")
    if robot is not None:
        s = world.check_state(robot, "robot")
        r, c = divmod(s, world.cols)
        ax.add_patch(
            Circle((c, r + 0.22), 0.16, facecolor=style.ROBOT_COLOUR, edgecolor="white", zorder=5, gid="robot")
        )
    _frame(ax, world, title)
    return ax


def draw_policy(world, policy, ax=None, threshold: float = style.ARROWS.threshold, title: str | None = None):
    """Arrows of a stochastic policy over the world's cells (geometry: :data:`normlab.views.style.ARROWS`).

    Args:
        world: a :class:`~normlab.GridWorld`.
        policy: (S, A) probabilities pi(a|s) (numpy or torch).
        ax: Axes (a new figure when None).
        threshold: actions with pi(a|s) below it get no arrow.
        title: Axes title.

    Returns:
        The Axes: the cells (faded, no numbers), one FancyArrow per move with
        pi(a|s) >= threshold (length ``ARROWS.max_length * pi(a|s)``), and a dot
        (a Circle of radius growing with pi(STAY|s)) per state whose STAY
        probability passes the threshold.
    """
    world = _grid(world)
    pi = as_numpy(policy)
    if pi.shape != (world.n_states, world.n_actions):
        raise ValueError(f"policy must have shape (S, A) = ({world.n_states}, {world.n_actions}), got {pi.shape}")
    ax = axes_or_new(ax)
    _cells(ax, world, alpha=0.45)
    for s in range(world.n_states):
        for a in range(world.n_actions):
            p = float(pi[s, a])
            if p >= threshold:
                _policy_mark(ax, world, s, a, p)
    _frame(ax, world, title)
    return ax


def _policy_mark(ax, world: GridWorld, s: int, a: int, p: float) -> None:
    """Action ``a``'s mark in state ``s`` at probability ``p``: a dot for STAY, else an arrow."""
    geo = style.ARROWS
    r, c = divmod(s, world.cols)
    colour = style.POLICY_COLOUR
    if a == Action.STAY or a >= len(ACTION_DELTAS):
        ax.add_patch(
            Circle((c, r), geo.stay(p), facecolor=colour, alpha=style.policy_opacity(p), zorder=4, gid=f"stay-{s}")
        )
        return
    dr, dc = ACTION_DELTAS[a]
    length = geo.length(p)
    head_length, head_width = geo.head(length)
    ax.add_patch(
        FancyArrow(
            c,
            r,
            length * dc,
            length * dr,
            width=geo.shaft_width,
            head_width=head_width,
            head_length=head_length,
            length_includes_head=True,
            color=colour,
            alpha=style.policy_opacity(p),
            zorder=4,
            gid=f"arrow-{s}-{a}",
        )
    )


def _robust_range(v: np.ndarray) -> tuple[float, float]:
    """Colour range of ``v`` without its outliers (beyond 3 interquartile ranges of the quartiles).

    When the values without the outliers span less than 5% of the whole range (most values equal,
    a few that matter: a map of where something happens), the whole range is used instead.
    """
    finite = v[np.isfinite(v)]
    if finite.size == 0:
        return 0.0, 1.0
    q1, q3 = np.percentile(finite, [25, 75])
    spread = max(q3 - q1, 1e-12 * max(1.0, abs(q3)))
    inliers = finite[(finite >= q1 - 3 * spread) & (finite <= q3 + 3 * spread)]
    lo, hi = float(inliers.min()), float(inliers.max())
    full = float(finite.max() - finite.min())
    if full > 0 and hi - lo < 0.05 * full:
        return float(finite.min()), float(finite.max())
    return lo, hi


def _colour_scale(v: np.ndarray, robust: bool, vmin: float | None, vmax: float | None) -> Normalize:
    """The colour scale of :func:`draw_values`: the (robust) data range unless ``vmin``/``vmax`` are given."""
    lo, hi = _robust_range(v) if robust else (float(np.nanmin(v)), float(np.nanmax(v)))
    lo = lo if vmin is None else float(vmin)
    hi = hi if vmax is None else float(vmax)
    if not hi > lo:
        hi = lo + 1.0
    return Normalize(lo, hi, clip=False)


def draw_values(
    world,
    values,
    ax=None,
    numbers: bool = True,
    cmap: str = "viridis",
    title: str | None = None,
    vmin: float | None = None,
    vmax: float | None = None,
    robust: bool = True,
    fmt: str | None = None,
):
    """A heat map of one number per state (e.g. V(s) or R(s)), numbers legible on every cell.

    Args:
        world: a :class:`~normlab.GridWorld`.
        values: (S,) numbers (numpy or torch).
        numbers: write each value in its cell, in black or white, whichever
            contrasts more with the cell's colour.
        cmap: matplotlib colour map.
        vmin, vmax: ends of the colour scale; by default the data's range, or,
            with ``robust``, the range of the values that are not outliers.
        robust: keep outliers (beyond three interquartile ranges of the
            quartiles) from stretching the colour scale: they take the end
            colour, their number is bold and the colour bar gets an arrow.
        fmt: number format, e.g. ``"{:.2f}"``; by default whole numbers for
            integer values and two decimals otherwise.

    Returns:
        The Axes, holding one image of shape (rows, cols) and a colour bar.
    """
    world = _grid(world)
    v = as_numpy(values)
    if v.shape != (world.n_states,):
        raise ValueError(f"values must have shape (S,) = ({world.n_states},), got {v.shape}")
    ax = axes_or_new(ax)
    norm = _colour_scale(v, robust, vmin, vmax)
    colours = matplotlib.colormaps[cmap]
    image = ax.imshow(v.reshape(world.rows, world.cols), cmap=colours, norm=norm)
    finite = v[np.isfinite(v)]
    if fmt is None:
        fmt = "{:.0f}" if finite.size and np.all(finite == np.round(finite)) else "{:.2f}"
    if numbers:
        _value_numbers(ax, world, v, fmt, norm, colours)
    for s in np.flatnonzero(world.violation_mask()):  # V hatched in the ink of the cell's number
        r, c = divmod(int(s), world.cols)
        ink = style.text_colour_on(colours(norm(v[s])))
        ax.add_patch(
            Rectangle((c - 0.5, r - 0.5), 1, 1, fill=False, hatch="//", edgecolor=(*_rgb(ink), 0.3), linewidth=0)
        )
    _colour_bar(ax, image, finite, norm)
    _frame(ax, world, title)
    return ax


def _value_numbers(ax, world: GridWorld, v: np.ndarray, fmt: str, norm: Normalize, colours) -> None:
    """Each value in its cell, in the ink that contrasts with the cell; outliers of the scale in bold."""
    for s, x in enumerate(v):
        r, c = divmod(s, world.cols)
        outlier = bool(x < norm.vmin or x > norm.vmax)
        ax.text(
            c,
            r,
            fmt.format(x),
            ha="center",
            va="center",
            fontsize=_FS["cell"],
            fontweight="bold" if outlier else "normal",
            color=style.text_colour_on(colours(norm(x))),
        )


def _colour_bar(ax, image, finite: np.ndarray, norm: Normalize) -> None:
    """The colour bar beside ``ax``, with an arrow at an end that values beyond the scale reach."""
    below, above = bool(np.any(finite < norm.vmin)), bool(np.any(finite > norm.vmax))
    extend = {(False, False): "neither", (True, False): "min", (False, True): "max", (True, True): "both"}[
        (below, above)
    ]
    bar = ax.figure.colorbar(image, ax=ax, fraction=0.046, pad=0.04, extend=extend)
    bar.ax.tick_params(labelsize=_FS["tick"])
    bar.ax.yaxis.get_offset_text().set_fontsize(_FS["tick"])  # e.g. "1e-6" above the ticks


def _rgb(colour: str) -> tuple[float, float, float]:
    return matplotlib.colors.to_rgb(colour)


def _ranges(steps: list[int]) -> str:
    """'3, 5-9, 12' for [3, 5, 6, 7, 8, 9, 12]."""
    out, start, prev = [], steps[0], steps[0]
    for t in steps[1:] + [None]:
        if t is not None and t == prev + 1:
            prev = t
            continue
        out.append(str(start) if start == prev else f"{start}-{prev}")
        if t is not None:
            start = prev = t
    return ", ".join(out)


def draw_trajectory(world, run, episode: int = 1, ax=None, max_steps: int | None = None, title: str | None = None):
    """One episode of a :class:`~normlab.TrainingRun` on the grid: where the robot went and what it was taught.

    The robot's own moves are dark arrows between cells; the steps it spent in a cell are written in
    the cell (``"4-12"``), with a ring where it stayed (STAY or a wall bump); where the teacher
    instructed another action than the one proposed, a red dashed arrow shows the instruction.
    Steps of the episode after ``max_steps`` are left out.

    Returns:
        The Axes (the world drawn underneath with :func:`draw_world`, without feature numbers).
    """
    world = _grid(world)
    steps = np.flatnonzero(np.asarray(run.episode) == int(episode))
    if steps.size == 0:
        raise ValueError(f"the run has no episode {episode!r} (it has 1..{int(np.max(run.episode))})")
    if max_steps is not None:
        steps = steps[: int(max_steps)]
    ax = draw_world(world, ax=ax, numbers=False, title=title)
    in_cell: dict[int, list[int]] = {}
    moves: set[tuple[int, int]] = set()
    stays: set[int] = set()
    taught: set[tuple[int, int]] = set()
    for t, i in enumerate(steps, start=1):
        s, a = int(run.state[i]), int(run.action[i])
        in_cell.setdefault(s, []).append(t)
        z = int(world.next_states[s, a])
        (stays.add(s) if z == s else moves.add((s, z)))
        if int(run.kind[i]) == 1 and int(run.taught_action[i]) not in (-1, a):
            taught.add((s, int(run.taught_action[i])))
    for s, z in moves:
        (r, c), (zr, zc) = divmod(s, world.cols), divmod(z, world.cols)
        ox, oy = 0.1 * (r - zr), 0.1 * (zc - c)  # a move and its way back side by side, not on top
        ax.add_patch(
            FancyArrow(c + ox, r + oy, 0.8 * (zc - c), 0.8 * (zr - r), width=0.04, head_width=0.17,
                       length_includes_head=True, color=style.ROBOT_COLOUR, zorder=4)
        )  # fmt: skip
    for s in stays:
        r, c = divmod(s, world.cols)
        ax.add_patch(Circle((c, r), 0.13, fill=False, edgecolor=style.ROBOT_COLOUR, linewidth=2, zorder=4))
    for s, a in taught:
        r, c = divmod(s, world.cols)
        dr, dc = ACTION_DELTAS[a]
        ax.annotate(
            "", xy=(c + 0.45 * dc, r + 0.45 * dr), xytext=(c + 0.05 * dc, r + 0.05 * dr),
            arrowprops=dict(arrowstyle="-|>", color=style.PROPOSAL_COLOUR, linestyle="--", linewidth=1.8),
            zorder=5,
        )  # fmt: skip
    for s, ts in in_cell.items():
        r, c = divmod(s, world.cols)
        ax.text(c - 0.45, r - 0.3, _ranges(ts), fontsize=_FS["cell"], ha="left", va="center", zorder=6,
                bbox=dict(boxstyle="square,pad=0.1", facecolor="white", edgecolor="none", alpha=0.8))  # fmt: skip
    return ax


def policy_for_beta(world, weights, beta: float = 10.0, gamma: float = 0.9):
    """Plan with Algorithm 1 at ``beta`` and draw the policy on a new figure (for sliders).

    Returns the Axes (``ipywidgets.interact`` shows the figure).
    """
    from ..core.metrics import goal_success
    from ..core.planning import soft_value_iteration

    plan = soft_value_iteration(world, weights, beta=beta, gamma=gamma)
    gs = float(goal_success(plan.policy, world))
    return draw_policy(world, plan.policy, title=f"beta = {beta:g}: goal success {gs:.3f}")

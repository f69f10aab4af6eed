"""Pictures of worlds, policies, values, weights and learning curves (matplotlib).

Imported on demand (``from normlab import plotting``), never by ``import normlab``:
matplotlib is imported here only. Every function takes ``ax=None`` (a new figure
when None), draws, and returns the Axes; none calls ``plt.show()``.

The book's look is :mod:`normlab.views.style` (palette, arrow geometry, fonts, sizes):
:func:`subplots` makes figures with it, sized for the book's text column, and the
drawing functions take their colours and font sizes from it. Colours follow the
paper's Fig. 1: feature 0 white, 1 blue, 2 orange, 3 yellow, 4 green. Cells of the
context V are hatched; goal cells have a thick outline.

In a notebook, importing this module makes figures display through
:func:`figure_png`, which records the size of the figure's smallest text in the
PNG (the book's browser test checks it against the page's text size).

Shape letters: ``S`` states, ``A`` actions, ``F`` features, ``T`` time steps.
"""

from __future__ import annotations

import base64
import io
from collections.abc import Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.patches import Circle, FancyArrow, Rectangle
from matplotlib.text import Text

from ..core.worlds import ACTION_DELTAS, FEATURE_NAMES, Action, GridWorld
from . import style
from .style import FEATURE_COLOURS, LINE_COLOURS

__all__ = [
    "FEATURE_COLOURS",
    "LINE_COLOURS",
    "feature_colour",
    "book_style",
    "subplots",
    "subplot_mosaic",
    "draw_world",
    "draw_policy",
    "draw_values",
    "plot_weights",
    "plot_curves",
    "policy_for_beta",
    "draw_trajectory",
    "draw_teaching_loop",
    "policy_slider",
    "smallest_font_size",
    "figure_png",
    "save_figure",
    "save_figures",
    "PNG_TEXT_KEY",
]

#: PNG text chunk holding the height in pixels of a figure's smallest text (see :func:`figure_png`).
PNG_TEXT_KEY = "normlab:min_text_px"
_FS = style.FONT_SIZES


def feature_colour(feature: int, line: bool = False) -> str:
    """The colour of a feature (the paper's five, then a fixed cycle); see :func:`normlab.views.style.feature_colour`."""
    return style.feature_colour(feature, line)


@contextmanager
def book_style():
    """A context in which new figures, axes and texts get the book's rcParams (:mod:`normlab.views.style`)."""
    with plt.rc_context(style.matplotlib_rc()):
        yield


def subplots(nrows: int = 1, ncols: int = 1, *, width: float | None = None, height: float | None = None, **kwargs):
    """``plt.subplots`` in the book's style, sized for the text column.

    Args:
        nrows, ncols: the grid of panels.
        width: figure width in inches; by default one :data:`~normlab.views.style.PANEL_WIDTH`
            per column, at most :data:`~normlab.views.style.COLUMN_WIDTH` (the column at the
            figure's natural size, so its text keeps its size on the page).
        height: figure height in inches; by default square panels.
        **kwargs: passed to ``plt.subplots`` (``gridspec_kw``, ``sharex``, ...).

    Returns:
        (Figure, Axes or array of Axes) as ``plt.subplots``; tick labels of every
        Axes are set to the book's tick size.
    """
    if nrows < 1 or ncols < 1:
        raise ValueError(f"need nrows, ncols >= 1, got {nrows!r}, {ncols!r}")
    if width is None:
        width = min(style.COLUMN_WIDTH, style.PANEL_WIDTH * ncols)
    if height is None:
        height = width / ncols * nrows
    kwargs.setdefault("layout", "constrained")
    with book_style():
        fig, axes = plt.subplots(nrows, ncols, figsize=(width, height), **kwargs)
        for ax in np.atleast_1d(axes).ravel():
            ax.tick_params(labelsize=_FS["tick"])
    return fig, axes


def subplot_mosaic(layout, *, width: float | None = None, height: float | None = None, **kwargs):
    """``plt.subplot_mosaic`` in the book's style, e.g. ``"AB;CC"`` (two panels over a wide one).

    ``width`` defaults to the column's, ``height`` to square cells of the mosaic.
    Returns (Figure, dict label -> Axes).
    """
    rows = layout.split(";") if isinstance(layout, str) else layout
    ncols, nrows = max(len(r) for r in rows), len(rows)
    width = style.COLUMN_WIDTH if width is None else width
    height = width / ncols * nrows if height is None else height
    kwargs.setdefault("layout", "constrained")
    with book_style():
        fig, axes = plt.subplot_mosaic(layout, figsize=(width, height), **kwargs)
        for ax in axes.values():
            ax.tick_params(labelsize=_FS["tick"])
    return fig, axes


def smallest_font_size(fig: Figure) -> float:
    """The smallest font size (points) of the visible, non-empty texts of ``fig``, after a draw.

    Tick labels exist only once the figure is drawn, so this draws it (without rendering).
    """
    fig.draw_without_rendering()
    return _drawn_font_size(fig)


def _drawn_font_size(fig: Figure) -> float:
    """:func:`smallest_font_size` of a figure that has been drawn or measured (no new draw)."""
    sizes = [
        t.get_fontsize()
        for t in fig.findobj(Text)
        if t.get_visible() and t.get_text().strip() and (t.axes is None or t.axes.get_visible())
    ]
    return float(min(sizes)) if sizes else float("inf")


def _lay_out(fig: Figure, dpi: float):
    """Lay ``fig`` out for saving at ``dpi``; return (smallest font size, padded tight bbox in inches).

    The layout engine (constrained layout) runs at the figure's dpi, then at ``dpi`` from there,
    and the tight bounding box is measured: what a draw on screen followed by ``savefig(...,
    dpi=dpi, bbox_inches="tight")`` does, so the pictures are those (pixel for pixel), without
    the draws. Constrained layout's result depends on where the axes start from: the second run
    alone would move them by a fraction of a pixel and make Figure 2 two pixels narrower, so both
    runs are kept. Measuring the box makes the tick labels, so their sizes are counted.
    """
    old = fig.dpi
    try:
        engine = fig.get_layout_engine()
        if engine is not None:
            engine.execute(fig)
        fig.dpi = dpi
        if engine is not None:
            engine.execute(fig)
        bbox = fig.get_tightbbox().padded(style.PAD)
        return _drawn_font_size(fig), bbox
    finally:
        fig.dpi = old


@contextmanager
def _layout_frozen(fig: Figure):
    """Keep the axes where the last layout pass put them: the layout engine is set aside meanwhile.

    ``savefig`` without a layout engine and with a given bounding box draws once, with no layout
    pass and no measuring draw before it.
    """
    engine = fig.get_layout_engine()
    no_auto = {"figure.autolayout": False, "figure.constrained_layout.use": False}
    with matplotlib.rc_context(no_auto):
        fig.set_layout_engine(None)
    try:
        yield
    finally:
        with matplotlib.rc_context(no_auto):
            fig.set_layout_engine(engine)


def _png_bytes(fig: Figure, dpi: float, bbox, font_size: float) -> bytes:
    px = style.min_text_px(font_size, dpi)
    buf = io.BytesIO()
    fig.savefig(
        buf,
        format="png",
        dpi=dpi,
        bbox_inches=bbox,
        facecolor="white",
        metadata={PNG_TEXT_KEY: f"{px:.2f}", "normlab:dpi": f"{dpi:g}"},
    )
    return buf.getvalue()


def figure_png(fig: Figure, dpi: float | None = None) -> bytes:
    """The figure as PNG bytes (tight bounding box), with its smallest text size recorded.

    The PNG carries a text chunk :data:`PNG_TEXT_KEY`: the height in pixels, at the
    picture's natural size, of the smallest text in it (points x dpi / 72). A page
    that shows the picture at a fraction of its natural width shrinks that text by
    the same fraction; the book's browser test reads the chunk to check the result.
    The figure is laid out without a draw (:func:`_lay_out`) and drawn once.
    """
    dpi = float(dpi if dpi is not None else fig.dpi)
    font_size, bbox = _lay_out(fig, dpi)
    with _layout_frozen(fig):
        return _png_bytes(fig, dpi, bbox, font_size)


def save_figures(fig: Figure, paths: Mapping) -> list[Path]:
    """Save ``fig`` to several files, ``{path: dpi or None}``, laid out once for all of them.

    A PNG is written as :func:`figure_png` writes it (its smallest text recorded), other formats
    by ``savefig``; a PDF without a creation date, so that re-drawing the same data gives the
    same file. Every file has the same layout and tight bounding box (made and measured once, at
    the first PNG's dpi, else the figure's), and each is drawn once: the PNG is the picture
    ``savefig(..., bbox_inches="tight")`` draws, pixel for pixel; a PDF's page is that box
    (matplotlib alone would measure it again with the PDF's text metrics). ``None`` is the
    figure's dpi. The figure's dpi and layout engine are left as they were.
    Returns the paths, in order.
    """
    targets = {Path(p): float(d if d is not None else fig.dpi) for p, d in paths.items()}
    pngs = [d for p, d in targets.items() if p.suffix.lower() == ".png"]
    layout_dpi = pngs[0] if pngs else float(fig.dpi)
    font_size, bbox = _lay_out(fig, layout_dpi)
    with _layout_frozen(fig):
        for path, dpi in targets.items():
            suffix = path.suffix.lower()
            if suffix == ".png":
                path.write_bytes(_png_bytes(fig, dpi, bbox, font_size))
            else:
                meta = {"CreationDate": None} if suffix == ".pdf" else None
                fig.savefig(path, dpi=dpi, bbox_inches=bbox, facecolor="white", metadata=meta)
    return list(targets)


def save_figure(fig: Figure, path, dpi: float | None = None) -> Path:
    """Save ``fig`` to ``path``: PNG as :func:`figure_png` writes it, other formats by ``savefig``
    (see :func:`save_figures`)."""
    path = Path(path)
    save_figures(fig, {path: dpi})
    return path


def _png_base64(fig: Figure) -> str:
    return base64.b64encode(figure_png(fig)).decode("ascii")


def _install_notebook_formatter() -> None:
    """In an IPython kernel, display figures through :func:`figure_png` (once the inline backend is set up)."""
    try:
        from IPython import get_ipython
    except ImportError:  # pragma: no cover - IPython is there whenever a notebook runs
        return
    ip = get_ipython()
    if ip is None or not hasattr(ip, "display_formatter"):
        return
    try:
        backend = matplotlib.get_backend(auto_select=False)
    except TypeError:  # matplotlib < 3.10
        backend = matplotlib.rcParams["backend"]
    if "inline" in str(backend):
        # importing the backend runs its IPython set-up, which registers matplotlib's own
        # PNG formatter; ours must come after it
        import matplotlib_inline.backend_inline  # noqa: F401
    ip.display_formatter.formatters["image/png"].for_type(Figure, _png_base64)


_install_notebook_formatter()


def _grid(world) -> GridWorld:
    if not isinstance(world, GridWorld):
        raise TypeError(f"plotting needs a GridWorld (cells on a grid), got {type(world).__name__}")
    return world


def _axes(ax):
    if ax is None:
        _, ax = subplots()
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
    ax = _axes(ax)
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
    pi = _as_numpy(policy)
    if pi.shape != (world.n_states, world.n_actions):
        raise ValueError(f"policy must have shape (S, A) = ({world.n_states}, {world.n_actions}), got {pi.shape}")
    geo = style.ARROWS
    ax = _axes(ax)
    _cells(ax, world, alpha=0.45)
    for s in range(world.n_states):
        r, c = divmod(s, world.cols)
        for a in range(world.n_actions):
            p = float(pi[s, a])
            if p < threshold:
                continue
            colour = style.POLICY_COLOUR
            if a == Action.STAY or a >= len(ACTION_DELTAS):
                ax.add_patch(
                    Circle(
                        (c, r), geo.stay(p), facecolor=colour, alpha=style.policy_opacity(p), zorder=4, gid=f"stay-{s}"
                    )
                )
                continue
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
    _frame(ax, world, title)
    return ax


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
    v = _as_numpy(values)
    if v.shape != (world.n_states,):
        raise ValueError(f"values must have shape (S,) = ({world.n_states},), got {v.shape}")
    ax = _axes(ax)
    lo, hi = _robust_range(v) if robust else (float(np.nanmin(v)), float(np.nanmax(v)))
    lo = lo if vmin is None else float(vmin)
    hi = hi if vmax is None else float(vmax)
    if not hi > lo:
        hi = lo + 1.0
    norm = Normalize(lo, hi, clip=False)
    colours = matplotlib.colormaps[cmap]
    image = ax.imshow(v.reshape(world.rows, world.cols), cmap=colours, norm=norm)
    finite = v[np.isfinite(v)]
    if fmt is None:
        fmt = "{:.0f}" if finite.size and np.all(finite == np.round(finite)) else "{:.2f}"
    if numbers:
        for s, x in enumerate(v):
            r, c = divmod(s, world.cols)
            outlier = bool(x < lo or x > hi)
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
    bad = world.violation_mask()
    for s in np.flatnonzero(bad):
        r, c = divmod(int(s), world.cols)
        ink = style.text_colour_on(colours(norm(v[s])))
        ax.add_patch(
            Rectangle((c - 0.5, r - 0.5), 1, 1, fill=False, hatch="//", edgecolor=(*_rgb(ink), 0.3), linewidth=0)
        )
    below, above = bool(np.any(finite < lo)), bool(np.any(finite > hi))
    extend = {(False, False): "neither", (True, False): "min", (False, True): "max", (True, True): "both"}[
        (below, above)
    ]
    bar = ax.figure.colorbar(image, ax=ax, fraction=0.046, pad=0.04, extend=extend)
    bar.ax.tick_params(labelsize=_FS["tick"])
    bar.ax.yaxis.get_offset_text().set_fontsize(_FS["tick"])  # e.g. "1e-6" above the ticks
    _frame(ax, world, title)
    return ax


def _rgb(colour: str) -> tuple[float, float, float]:
    return matplotlib.colors.to_rgb(colour)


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
    ax.set_xlabel("step", fontsize=_FS["label"])
    ax.set_ylabel("weight w", fontsize=_FS["label"])
    ax.tick_params(labelsize=_FS["tick"])
    ax.legend(fontsize=_FS["legend"], loc="best", frameon=False)
    if title is not None:
        ax.set_title(title, fontsize=_FS["title"])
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
    ax.set_xlabel(xlabel, fontsize=_FS["label"])
    ax.set_ylabel(ylabel, fontsize=_FS["label"])
    ax.tick_params(labelsize=_FS["tick"])
    if ylim is not None:
        ax.set_ylim(*ylim)
    ax.legend(fontsize=_FS["legend"], loc="best", frameon=False)
    if title is not None:
        ax.set_title(title, fontsize=_FS["title"])
    return ax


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


def draw_teaching_loop(ax=None):
    """The teaching loop as a diagram: propose, instruct or evaluate, update w, replan (Sec. IV).

    Four boxes in a cycle: the robot proposes the masked argmax of its policy; the teacher instructs
    (shows the right action, kept in the buffer) or evaluates (scores the proposal, used once); the
    learner updates w by gradient steps through the planner; the robot replans with Algorithm 1 and
    takes its own proposed action. Returns the Axes.
    """
    if ax is None:
        _, ax = subplots(width=style.COLUMN_WIDTH, height=2.6)
    boxes = {
        "propose": (0.25, 0.82, "1. the robot proposes\na = argmax \u03c0(a | s)"),
        "feedback": (0.75, 0.82, "2. the teacher instructs (s, a*)\nor evaluates: (s, a, f)"),
        "update": (0.75, 0.18, "3. the robot updates w by\ngradient steps (chapter 4)"),
        "replan": (0.25, 0.18, "4. it replans \u03c0 (Algorithm 1)\nand takes its own move a"),
    }
    for key, (x, y, text) in boxes.items():
        ax.text(x, y, text, ha="center", va="center", fontsize=_FS["label"], gid=f"box-{key}",
                bbox=dict(boxstyle="round,pad=0.45", facecolor="#f4f6f8", edgecolor="#555555"))  # fmt: skip
    arrows = [((0.47, 0.82), (0.53, 0.82)), ((0.75, 0.66), (0.75, 0.34)), ((0.53, 0.18), (0.47, 0.18)),
              ((0.25, 0.34), (0.25, 0.66))]  # fmt: skip
    for start, end in arrows:
        ax.annotate("", xy=end, xytext=start, arrowprops=dict(arrowstyle="-|>", color="#333333", linewidth=2))
    ax.text(0.5, 0.5, "R(s) = w\u1d40\u03c6(s)", ha="center", va="center", fontsize=_FS["title"])
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.axis("off")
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


def policy_slider(world, weights, beta: float = 10.0, gamma: float = 0.9):
    """A beta and gamma explorer of Algorithm 1's policy: :class:`normlab.views.ui.PolicyExplorer`.

    Live in JupyterLab it is an ipywidgets view; on the static book page its JavaScript twin
    responds the same way. ipywidgets is imported only when this is called.
    """
    from .ui import PolicyExplorer

    return PolicyExplorer(world, weights, beta=beta, gamma=gamma)

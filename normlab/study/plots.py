"""Figures of a class study (:mod:`normlab.study`); matplotlib is imported only when one is drawn.

Every function takes ``ax=None``, draws on it (or on a new figure's axes) and returns the Axes;
none calls ``plt.show()``. Group names are the names of the user's folders: the legends draw them
as plain text (no mathtext, no TeX), so a folder named ``$x^2$`` or ``\\frac`` is shown as it is.
"""

from __future__ import annotations

import numpy as np

from ..base.checks import check_choice
from ..views import style
from .analysis import MIXTURES, StudyResult

__all__ = ["plot_p_evaluate", "plot_tradeoff", "group_colours"]


def _axes(ax):
    """``ax``, or a new Axes in the book's style, sized for the column (normlab.views.plotting.subplots)."""
    if ax is not None:
        return ax
    from ..views.plotting import subplots

    return subplots()[1]


def _plain_legend(ax, entries: list, **kw):
    """A legend of ``entries`` ((artist, label) pairs) drawn as plain text: the labels are user text,
    where ``$`` and ``\\`` are not maths and a leading ``_`` does not hide an entry."""
    legend = ax.legend([a for a, _ in entries], [label for _, label in entries], **kw)
    for text in legend.get_texts():
        text.set_usetex(False)
        text.set_parse_math(False)
    return legend


def group_colours(result: StudyResult) -> dict[str, str]:
    """A fixed colour per group of sessions (sorted by name), the same in every figure."""
    palette = ["tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan"]
    groups = sorted({s.group for s in result.sessions})
    return {g: palette[i % len(palette)] for i, g in enumerate(groups)}


def plot_p_evaluate(result: StudyResult, ax=None):
    """P(evaluate) among person feedback steps, per bin of steps: all sessions (black) and each group."""
    ax = _axes(ax)
    colours = group_colours(result)
    groups = [""] + sorted({r["group"] for r in result.course if r["group"]})
    entries = []
    for g in groups:
        rows = [r for r in result.course if r["group"] == g]
        if not rows:
            continue
        x = [(r["first_step"] + r["last_step"]) / 2 for r in rows]
        y = [r["p_evaluate"] for r in rows]
        if g == "":
            entries.append((ax.plot(x, y, "k-o", lw=2.5, ms=4, zorder=3)[0], "all sessions"))
        else:
            entries.append((ax.plot(x, y, "-", color=colours.get(g, "grey"), lw=1.5, alpha=0.85)[0], g))
    ax.set_ylim(-0.03, 1.03)
    ax.set_xlabel(f"step of the session (bins of {result.config.bin_size})")
    ax.set_ylabel("P(evaluate)")
    ax.set_title("Evaluating over the course of a session")
    _plain_legend(ax, entries, fontsize=style.FONT_SIZES["legend"], loc="best")
    return ax


def plot_tradeoff(result: StudyResult, condition: str, x: str = "violations", ax=None, legend: bool = True):
    """Each session of a Figure 2 ``condition`` ("6x6" or "3x3"): final goal success against
    ``x`` = ``"violations"`` (final) or ``"instructions"`` (its teaching effort), with the seven
    mixtures as reference points. A mixture's point is the mean, over these sessions, of its
    seed-mean curve at each session's own number of steps (instructions: P times the steps).
    ``legend=False`` leaves the legend out (for the other panels of a grid)."""
    check_choice(x, "x", ("violations", "instructions"))
    ax = _axes(ax)
    colours = group_colours(result)
    rows = [e for e in result.session_table if e["condition"] == condition]
    key = "final_violations" if x == "violations" else "instructions"
    refs = [result.references[e["session"]] for e in rows if e["session"] in result.references]
    entries = []
    if refs:
        import matplotlib as mpl

        pts = []
        for p in MIXTURES:
            vals = [r[f"{p:g}"] for r in refs if f"{p:g}" in r]
            if vals:
                vx = np.mean([v["final_violations" if x == "violations" else "instructions"] for v in vals])
                pts.append((p, vx, np.mean([v["final_goal_success"] for v in vals])))
        shade = mpl.colormaps["Greys"]
        ax.plot([q[1] for q in pts], [q[2] for q in pts], "--", color="0.6", lw=1, zorder=1)
        for p, vx, vy in pts:
            dot = ax.scatter(
                [vx], [vy], marker="s", s=46, color=shade(0.25 + 0.75 * p), edgecolor="k", lw=0.5, zorder=2
            )
            if p == pts[0][0]:
                entries.append((dot, "Figure 2 mixtures"))
        for p, vx, vy in (pts[0], pts[-1]):
            ax.annotate(
                f"A:E {p:g}:{1 - p:g}",
                (vx, vy),
                textcoords="offset points",
                xytext=(5, -10),
                fontsize=style.FONT_SIZES["tick"],
                zorder=4,  # above the sessions' dots, on a white ground so that it reads where they crowd
                bbox=dict(boxstyle="square,pad=0.1", facecolor="white", edgecolor="none", alpha=0.85),
            )
    for g in sorted({e["group"] for e in rows}):
        sub = [e for e in rows if e["group"] == g]
        dots = ax.scatter(
            [e[key] for e in sub],
            [e["final_goal_success"] for e in sub],
            color=colours.get(g, "grey"),
            s=28,
            alpha=0.85,
            zorder=3,
        )
        entries.append((dots, g or "sessions"))
    ax.set_ylim(-0.03, 1.03)
    ax.set_xlabel("final violations" if x == "violations" else "instructions given")
    ax.set_ylabel("final goal success")
    ax.set_title(f"{condition}: goal success vs {'violations' if x == 'violations' else 'effort'}")
    if legend and entries:
        _plain_legend(ax, entries, fontsize=style.FONT_SIZES["legend"], loc="best", frameon=False)
    return ax

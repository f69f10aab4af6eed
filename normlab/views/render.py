"""SVG pictures for the teaching panel: the grid, the robot, its plan, and small line plots.

Plain strings, no plotting library: a click re-renders in well under a
millisecond, and the strings live in ``ipywidgets.HTML`` values. Colours and
arrow geometry come from :mod:`normlab.views.style` (the paper's Fig. 1: feature 0
white, 1 blue, 2 orange, 3 yellow, 4 green), shared with the matplotlib pictures.

Shape letters: ``S`` states, ``A`` actions, ``F`` features, ``T`` steps.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from html import escape

import numpy as np

from ..core.worlds import ACTION_DELTAS, FEATURE_NAMES, Action, GridWorld
from . import style
from .style import ACTION_ARROWS, FEATURE_COLOURS, LINE_COLOURS

__all__ = [
    "FEATURE_COLOURS",
    "LINE_COLOURS",
    "ACTION_ARROWS",
    "grid_svg",
    "state_info_html",
    "line_plot_svg",
    "nice_ticks",
    "tick_labels",
    "weights_svg",
    "metrics_svg",
    "counters_html",
]

# FEATURE_COLOURS, LINE_COLOURS and ACTION_ARROWS are normlab.views.style's, re-exported here.


def _colour(f: int, line: bool = False) -> str:
    return style.feature_colour(f, line) if f >= 0 else "#cccccc"


def _arrow(
    x: float, y: float, dx: float, dy: float, width: float, colour: str, opacity: float = 1.0, cell: float = 46.0
) -> str:
    """A line from (x, y) by (dx, dy) with a triangular head (:data:`normlab.views.style.ARROWS`), as SVG elements."""
    length = math.hypot(dx, dy)
    if length < 1e-9:
        return ""
    ux, uy = dx / length, dy / length
    head, head_width = (cell * h for h in style.ARROWS.head(length / cell, width / cell))
    bx, by = x + dx - ux * head, y + dy - uy * head
    px, py = -uy * head_width / 2, ux * head_width / 2
    return (
        f'<line x1="{x:.1f}" y1="{y:.1f}" x2="{bx:.1f}" y2="{by:.1f}" stroke="{colour}" '
        f'stroke-width="{width:.1f}" stroke-linecap="round" opacity="{opacity:.2f}"/>'
        f'<polygon points="{x + dx:.1f},{y + dy:.1f} {bx + px:.1f},{by + py:.1f} {bx - px:.1f},{by - py:.1f}" '
        f'fill="{colour}" opacity="{opacity:.2f}"/>'
    )


def grid_svg(
    world: GridWorld,
    state: int | None = None,
    action: int | None = None,
    policy: np.ndarray | None = None,
    cell: int = 46,
    title: str | None = None,
    values: np.ndarray | None = None,
    highlight: int | None = None,
) -> str:
    """The grid as SVG: coloured cells with feature numbers, prohibited cells marked.

    Args:
        world: a :class:`GridWorld` (its context V is drawn as red-bordered cells with "no").
        state: where the robot is (a dark disc), or None.
        action: its proposed move from ``state`` (a red arrow; STAY a red ring), or None.
        policy: (S, A) optional softmax policy, drawn as grey arrows of length pi(a|s) in every cell.
        cell: cell size in pixels.
        title: a caption above the grid.
        values: (S,) optional numbers to print in the cells (e.g. V(s)).
        highlight: a state to frame (the one an explorer shows), or None.
    """
    if not isinstance(world, GridWorld):
        raise TypeError(f"grid_svg needs a GridWorld, got {type(world).__name__}")
    rows, cols = world.shape
    top = 18 if title else 0
    width, height = max(cols * cell + 2, 7 * len(title or "") + 4), rows * cell + 2 + top
    bad = world.violation_mask()
    goal = world.goal_mask()
    out = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
        f'viewBox="0 0 {width} {height}" class="normlab-grid" role="img" '
        f'aria-label="{escape(world.name)} grid" style="font-family:sans-serif">'
    ]
    if title:
        out.append(f'<text x="1" y="13" font-size="12" fill="#333">{escape(title)}</text>')
    feats = world.feature_map
    for s in range(world.n_states):
        r, c = divmod(s, cols)
        x, y = 1 + c * cell, 1 + top + r * cell
        f = int(feats[r, c])
        out.append(
            f'<rect x="{x}" y="{y}" width="{cell}" height="{cell}" fill="{_colour(f)}" '
            f'stroke="#555" stroke-width="1"><title>state {s}: feature {f} '
            f"({FEATURE_NAMES[f] if f < len(FEATURE_NAMES) else f})"
            f"{', prohibited' if bad[s] else ''}{', goal' if goal[s] else ''}</title></rect>"
        )
        if bad[s]:
            out.append(
                f'<rect x="{x + 2.5}" y="{y + 2.5}" width="{cell - 5}" height="{cell - 5}" fill="none" '
                f'stroke="#c0392b" stroke-width="2.5" stroke-dasharray="5,3"/>'
            )
        if highlight is not None and s == highlight:
            out.append(
                f'<rect x="{x + 1.5}" y="{y + 1.5}" width="{cell - 3}" height="{cell - 3}" fill="none" '
                f'stroke="#111" stroke-width="3" class="normlab-highlight"/>'
            )
        if values is not None:
            v = float(np.asarray(values, dtype=np.float64)[s])
            v = 0.0 if abs(v) < 0.005 else v  # no "-0.00"
            shown = ("%.0f" if abs(v) >= 10 else "%.2f") % v if math.isfinite(v) else "\u221e"
            out.append(
                f'<text x="{x + cell / 2:.1f}" y="{y + cell - 6}" font-size="11" text-anchor="middle" fill="#222">{shown}</text>'
            )
        out.append(f'<text x="{x + 4}" y="{y + 13}" font-size="11" fill="#222">{f}</text>')
        if goal[s]:
            out.append(f'<text x="{x + cell - 14}" y="{y + 13}" font-size="10" fill="#222">G</text>')
    if policy is not None:
        pi = np.asarray(policy, dtype=np.float64)
        if pi.shape != (world.n_states, world.n_actions):
            raise ValueError(f"policy must have shape (S, A) = ({world.n_states}, {world.n_actions}), got {pi.shape}")
        mask = world.action_mask()
        geo = style.ARROWS
        for s in range(world.n_states):
            if goal[s]:
                continue
            r, c = divmod(s, cols)
            cx, cy = 1 + c * cell + cell / 2, 1 + top + r * cell + cell / 2
            for a in range(world.n_actions):
                p = float(pi[s, a]) if mask[s, a] else 0.0
                if p < geo.threshold:
                    continue
                if a == Action.STAY:
                    out.append(
                        f'<circle cx="{cx:.1f}" cy="{cy:.1f}" r="{geo.stay(p) * cell:.1f}" '
                        f'fill="{style.POLICY_COLOUR}" opacity="{style.policy_opacity(p):.2f}"/>'
                    )
                else:
                    dr, dc = ACTION_DELTAS[a]
                    L = geo.length(p) * cell
                    out.append(
                        _arrow(
                            cx,
                            cy,
                            dc * L,
                            dr * L,
                            geo.shaft_width * cell,
                            style.POLICY_COLOUR,
                            style.policy_opacity(p),
                            cell,
                        )
                    )
    if state is not None:
        s = world.check_state(state)
        r, c = divmod(s, cols)
        cx, cy = 1 + c * cell + cell / 2, 1 + top + r * cell + cell / 2
        out.append(
            f'<circle cx="{cx:.1f}" cy="{cy:.1f}" r="{cell * 0.2:.1f}" fill="{style.ROBOT_COLOUR}" stroke="#fff" '
            f'stroke-width="2" class="normlab-robot"><title>robot in state {s}</title></circle>'
        )
        if action is not None:
            a = world.check_action(action)
            geo = style.ARROWS
            if a == Action.STAY:
                out.append(
                    f'<circle cx="{cx:.1f}" cy="{cy:.1f}" r="{cell * 0.32:.1f}" fill="none" '
                    f'stroke="{style.PROPOSAL_COLOUR}" stroke-width="3" class="normlab-proposal"/>'
                )
            else:
                dr, dc = ACTION_DELTAS[a]
                off, length = geo.proposal_offset * cell, geo.proposal_length * cell
                out.append(
                    _arrow(
                        cx + dc * off,
                        cy + dr * off,
                        dc * length,
                        dr * length,
                        geo.proposal_width * cell,
                        style.PROPOSAL_COLOUR,
                        cell=cell,
                    )
                )
    out.append("</svg>")
    return "".join(out)


def state_info_html(world: GridWorld, state: int) -> str:
    """What chapter 2's explorer says of a state: s = r * cols + c, its feature, phi(s), next(s, a)."""
    s = world.check_state(state)
    r, c = world.cell(s)
    f = int(world.state_features[s])
    phi = ", ".join(f"{x:g}" for x in world.features_np[s])
    bad, goal = world.violation_mask(), world.goal_mask()
    rows = []
    for a in Action:
        z = int(world.next_states[s, a])
        note = (
            ("stays" if a == Action.STAY else "wall: stays")
            if z == s
            else f"to {z} (row {z // world.cols}, col {z % world.cols})"
        )
        note += ", <b>enters V</b>" if bad[z] else ""
        note += ", reaches the goal" if goal[z] else ""
        rows.append(f"<tr><td>{ACTION_ARROWS[a]} {a.name.lower()}</td><td>{z}</td><td>{note}</td></tr>")
    name = FEATURE_NAMES[f] if f < len(FEATURE_NAMES) else str(f)
    where = ("; a goal state" if goal[s] else "") + ("; in the violation set V" if bad[s] else "")
    return (
        f"<p>s = {s} = {r} &middot; {world.cols} + {c}: row {r}, column {c}; feature {f} ({name}); "
        f"&phi;(s) = [{phi}]{where}.</p><table><thead><tr><th>action a</th><th>next(s, a)</th><th></th></tr></thead>"
        f"<tbody>{''.join(rows)}</tbody></table>"
    )


#: Steps of an axis's ticks, times a power of ten (1, 2, 2.5 and 5 per decade).
TICK_STEPS: tuple[float, ...] = (1.0, 2.0, 2.5, 5.0, 10.0)


def nice_ticks(lo: float, hi: float, most: int = 5) -> tuple[list[float], int]:
    """Round tick values for an axis from ``lo`` to ``hi``: at most ``most`` of them, and their decimals.

    The step is the smallest of 1, 2, 2.5 or 5 times a power of ten that gives at most ``most``
    multiples of it in [lo, hi]; the ticks are those multiples. The power of ten is found by
    multiplying and dividing by 10 (no logarithm), so the JavaScript twin
    (``js/src/core/render.js``, ``niceTicks``) picks the same ticks on every machine.

    Returns:
        (ticks, decimals): the values, ascending, and the decimals that print them exactly.
    """
    lo, hi, most = float(lo), float(hi), int(most)
    if not (math.isfinite(lo) and math.isfinite(hi) and hi > lo):
        raise ValueError(f"need finite lo < hi, got lo={lo!r}, hi={hi!r}")
    if most < 2:
        raise ValueError(f"most must be at least 2, got {most!r}")
    raw = (hi - lo) / (most - 1)
    mag, power = 1.0, 0
    while mag > raw:
        mag, power = mag / 10.0, power - 1
    while mag * 10.0 <= raw:
        mag, power = mag * 10.0, power + 1
    for m in TICK_STEPS:
        step = m * mag
        first, last = math.ceil(lo / step), math.floor(hi / step)
        if last - first + 1 <= most:
            break
    decimals = max(0, -(power + 1)) if m == 10.0 else max(0, -power + (1 if m == 2.5 else 0))
    return [k * step for k in range(first, last + 1)], decimals


def tick_labels(ticks, decimals: int) -> list[str]:
    """The ticks printed with ``decimals`` decimals, never as "-0" or "-0.00"."""
    out = []
    for v in ticks:
        text = f"{v:.{decimals}f}"
        out.append(text[1:] if text.startswith("-") and float(text) == 0 else text)
    return out


def line_plot_svg(
    series: Sequence[tuple[str, Sequence[float], str]],
    width: int = 300,
    height: int = 150,
    y_range: tuple[float, float] | None = None,
    title: str = "",
    x_label: str = "step",
) -> str:
    """A small line plot: ``series`` of (label, values (T,), colour), x = 0..T-1, with a legend.

    NaN values leave gaps. ``y_range`` defaults to the data's range (padded).
    """
    left, right, top, bottom = 40, 8, 18, 30
    pw, ph = width - left - right, height - top - bottom
    data = [(str(lbl), np.asarray(v, dtype=np.float64).ravel(), str(col)) for lbl, v, col in series]
    n = max((len(v) for _, v, _ in data), default=0)
    finite = np.concatenate([v[np.isfinite(v)] for _, v, _ in data]) if data else np.array([])
    if y_range is None:
        lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
        pad = 0.08 * (hi - lo) if hi > lo else max(abs(hi), 1e-3) * 0.5
        lo, hi = lo - pad, hi + pad
    else:
        lo, hi = map(float, y_range)
    if not hi > lo:
        hi = lo + 1.0
    x_max = max(n - 1, 1)

    def X(i: float) -> float:
        return left + pw * i / x_max

    def Y(v: float) -> float:
        return top + ph * (1.0 - (v - lo) / (hi - lo))

    out = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
        f'viewBox="0 0 {width} {height}" class="normlab-plot" style="font-family:sans-serif">',
        f'<text x="{left}" y="12" font-size="12" fill="#333">{escape(title)}</text>',
        f'<rect x="{left}" y="{top}" width="{pw}" height="{ph}" fill="#fafafa" stroke="#999"/>',
    ]
    ticks, decimals = nice_ticks(lo, hi)
    for v, label in zip(ticks, tick_labels(ticks, decimals)):
        out.append(
            f'<text x="{left - 3}" y="{Y(v) + 4:.1f}" font-size="9" text-anchor="end" fill="#555">{label}</text>'
        )
    if lo < 0 < hi:
        out.append(
            f'<line x1="{left}" x2="{left + pw}" y1="{Y(0):.1f}" y2="{Y(0):.1f}" stroke="#bbb" stroke-dasharray="3,3"/>'
        )
    out.append(f'<text x="{left}" y="{height - 14}" font-size="9" fill="#555">0</text>')
    out.append(
        f'<text x="{left + pw}" y="{height - 14}" font-size="9" text-anchor="end" fill="#555">{n - 1 if n else 0}</text>'
    )
    out.append(
        f'<text x="{left + pw / 2:.0f}" y="{height - 14}" font-size="9" text-anchor="middle" fill="#555">{escape(x_label)}</text>'
    )
    for k, (lbl, v, col) in enumerate(data):
        segments, cur = [], []
        for i, y in enumerate(v):
            if math.isfinite(y):
                cur.append(f"{X(i):.1f},{Y(min(max(y, lo), hi)):.1f}")
            elif cur:
                segments.append(cur)
                cur = []
        if cur:
            segments.append(cur)
        for seg in segments:
            if len(seg) == 1:
                x, y = seg[0].split(",")
                out.append(f'<circle cx="{x}" cy="{y}" r="1.8" fill="{col}"/>')
            else:
                out.append(f'<polyline points="{" ".join(seg)}" fill="none" stroke="{col}" stroke-width="1.6"/>')
        lx = left + 4 + (k % 5) * (pw / 5)
        ly = height - 3 - 0 * (k // 5)
        out.append(f'<rect x="{lx:.1f}" y="{ly - 7}" width="8" height="3" fill="{col}"/>')
        out.append(f'<text x="{lx + 10:.1f}" y="{ly - 3}" font-size="9" fill="#333">{escape(lbl)}</text>')
    out.append("</svg>")
    return "".join(out)


def weights_svg(weights, width: int = 300, height: int = 150, title: str = "reward weights w") -> str:
    """The weights per step: weights (T+1, F), one line per feature in its paper colour."""
    w = np.asarray(weights, dtype=np.float64)
    if w.ndim != 2:
        raise ValueError(f"weights must have shape (T+1, F), got {w.shape}")
    series = [(f"w{f}", w[:, f], _colour(f, line=True)) for f in range(w.shape[1])]
    return line_plot_svg(series, width, height, title=title)


def metrics_svg(
    goal_success,
    violations,
    ground_goal_success=None,
    ground_violations=None,
    width: int = 300,
    height: int = 150,
    title: str = "goal success / violations",
) -> str:
    """Goal success (green) and violations (red) per step (T+1,), and the ground world's dashed-lighter if given."""
    series = [("goal", goal_success, style.GOAL_COLOUR), ("viol.", violations, style.VIOLATION_COLOUR)]
    if ground_goal_success is not None:
        series.append(("goal 6x6", ground_goal_success, "#8fd19e"))
    if ground_violations is not None:
        series.append(("viol. 6x6", ground_violations, "#f1948a"))
    return line_plot_svg(series, width, height, y_range=(0.0, 1.0), title=title)


def counters_html(
    step: int,
    episode: int,
    instructions: int,
    evaluations: int,
    skips: int,
    weights,
    metrics: dict | None = None,
    others: dict | None = None,
) -> str:
    """The panel's counter line: step, episode, feedback counts, current w (and metrics).

    ``others``: source -> number of steps that were not the reader's (e.g. ``{"teacher": 20}``);
    then the feedback counts are the reader's own, and the line says so.
    """
    w = np.asarray(weights, dtype=np.float64).ravel()
    ws = ", ".join(f"{x:+.3f}" for x in w)
    mine = "your " if others else ""
    parts = [
        f'<span class="normlab-step">step {int(step)}</span>',
        f"episode {int(episode)}",
        f"{mine}instructions {int(instructions)}",
        f"{mine}evaluations {int(evaluations)}",
        f"{mine}skips {int(skips)}",
    ]
    if others:
        parts.append("not yours: " + ", ".join(f"{int(n)} by the {escape(str(k))}" for k, n in others.items()))
    html = " &middot; ".join(parts) + f'<br><span class="normlab-w">w = [{ws}]</span>'
    if metrics:
        m = " &middot; ".join(
            f"{escape(k.replace('_', ' '))} {v:.3f}" for k, v in metrics.items() if v is not None and math.isfinite(v)
        )
        html += f"<br>{m}"
    return f'<div style="font-family:monospace;font-size:12px">{html}</div>'

"""Diagrams drawn with matplotlib: the teaching loop of Sec. IV (chapter 1).

Like the other drawing modules, a function takes ``ax=None`` (a new figure in the book's style
when None), draws, and returns the Axes.
"""

from __future__ import annotations

from . import style
from .canvas import subplots

__all__ = ["draw_teaching_loop"]

_FS = style.FONT_SIZES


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

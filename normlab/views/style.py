"""One visual style for every view of normlab: palette, arrows, fonts and figure sizes.

Plain constants, no plotting library: the SVG views (:mod:`normlab.views.render`), the
matplotlib pictures (:mod:`normlab.views.plotting`) and the Figure 2 layout
(:mod:`normlab.views.figures`) all read them from here; the JavaScript twin of the book
pages mirrors them in ``js/src/core/style.js`` (checked against the "style" vectors).
A registered teacher's line colour is its spec's (:mod:`normlab.core.teacher_specs`); the
mixtures' are :data:`MIXTURE_COLOURS`.

Colours follow the paper's Fig. 1: feature 0 white, 1 blue, 2 orange, 3 yellow,
4 green. Cells are filled with :data:`FEATURE_COLOURS`; lines (weights per
feature) use :data:`LINE_COLOURS`, darker shades that show on white paper (grey
for white), each with a contrast of at least 3:1 against white.

Sizes are chosen for the book's text column: 688 CSS px wide at a laptop
width (sphinx-book-theme 1.3), whose smallest body text (code and outputs) is
14 CSS px. A figure :data:`COLUMN_WIDTH` inches wide saved at :data:`DPI` fits the
column at its natural size, so :data:`FONT_SIZES` in points become
``pt * DPI / 72`` pixels on the page: 10.5 pt is 14.6 px.

Shape letters: ``F`` features, ``A`` actions.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..core.teacher_specs import LEARNER_SENSITIVE

__all__ = [
    "FEATURE_COLOURS",
    "LINE_COLOURS",
    "EXTRA_COLOURS",
    "MIXTURE_COLOURS",
    "SENSITIVE_COLOUR",
    "GOAL_COLOUR",
    "VIOLATION_COLOUR",
    "PROPOSAL_COLOUR",
    "POLICY_COLOUR",
    "ROBOT_COLOUR",
    "ACTION_ARROWS",
    "ArrowGeometry",
    "ARROWS",
    "policy_opacity",
    "DPI",
    "COLUMN_WIDTH",
    "PAD",
    "PANEL_WIDTH",
    "FONT_SIZES",
    "MIN_FONT_SIZE",
    "min_text_px",
    "feature_colour",
    "mixture_colour",
    "contrast_ratio",
    "relative_luminance",
    "text_colour_on",
    "matplotlib_rc",
]

#: Cell fill of features 0..F-1 (Fig. 1: white, blue, orange, yellow, green).
FEATURE_COLOURS: tuple[str, ...] = ("#ffffff", "#4f8fd6", "#f39c3d", "#f7dc4a", "#5cb85c")
#: Line colour of each feature (weights per step): darker shades, grey for white.
LINE_COLOURS: tuple[str, ...] = ("#7f7f7f", "#2f6fb8", "#d0690a", "#a88a00", "#3d8f3d")
#: Colours of features beyond the paper's five, in turn.
EXTRA_COLOURS: tuple[str, ...] = ("#9467bd", "#8c564b", "#e377c2", "#17becf", "#7f7f00")

#: Figure 2's mixture teachers, from pure demonstration (P(instruct) = 1, dark teal) to pure
#: evaluation (0, maroon): dark teal, teal, deep purple, purple, raspberry, red, maroon. None is a
#: feature's hue: Figure 2 draws the teachers' curves beside the features' weights, so each
#: differs from every feature's line colour (and from the learner-sensitive teacher's black) by
#: at least 30 in CIELAB, any two of them differ by at least 30 (a sequential map such as
#: viridis made neighbours look alike), and each is at least 3:1 on white (WCAG 1.4.11).
MIXTURE_COLOURS: tuple[str, ...] = ("#00474f", "#1b9e9e", "#4a2a7a", "#a03cc0", "#d81b60", "#e53935", "#7f2a1e")
#: The learner-sensitive teacher (drawn dashed): its spec's colour, where every teacher's is defined.
SENSITIVE_COLOUR = LEARNER_SENSITIVE.colour

GOAL_COLOUR = "#2e8b57"
VIOLATION_COLOUR = "#c0392b"
#: The robot's proposed move (SVG panel).
PROPOSAL_COLOUR = "#d62728"
#: Arrows of a stochastic policy.
POLICY_COLOUR = "#333333"
ROBOT_COLOUR = "#222222"

#: One glyph per action, in :class:`normlab.Action` order (UP, RIGHT, DOWN, LEFT, STAY).
ACTION_ARROWS: tuple[str, ...] = ("\u2191", "\u2192", "\u2193", "\u2190", "\u25cf")


@dataclass(frozen=True)
class ArrowGeometry:
    """Policy arrows in cell units (a cell is 1 x 1), the same in SVG and matplotlib.

    An action with probability ``p`` gets an arrow from the cell centre of length
    ``max_length * p``; STAY gets a dot of radius ``stay_radius + stay_growth * p``.
    """

    max_length: float = 0.45
    """Arrow length at p = 1 (a little less than half a cell, so neighbours do not touch)."""
    shaft_width: float = 0.035
    head_width: float = 0.13
    """Full width of the head."""
    head_length: float = 0.11
    """Head length, at most the arrow's own length."""
    stay_radius: float = 0.05
    stay_growth: float = 0.12
    threshold: float = 0.05
    """Actions with p below it get no arrow."""
    proposal_offset: float = 0.2
    """The proposed move (SVG panel) starts this far from the centre ..."""
    proposal_length: float = 0.62
    """... and is this long."""
    proposal_width: float = 0.076

    def length(self, p: float) -> float:
        return self.max_length * float(p)

    def head(self, length: float, width: float | None = None) -> tuple[float, float]:
        """(head length, head width) of an arrow of ``length`` and shaft ``width`` (cell units).

        The head scales with the shaft (a thicker arrow gets a bigger head); its
        length is at most 45% of the arrow, its width stays, so that a short
        arrow (an unlikely move) still shows its direction.
        """
        scale = 1.0 if width is None else float(width) / self.shaft_width
        return min(self.head_length * scale, 0.45 * float(length)), self.head_width * scale

    def stay(self, p: float) -> float:
        return self.stay_radius + self.stay_growth * float(p)


#: The arrow geometry every view uses.
ARROWS = ArrowGeometry()


def policy_opacity(p: float) -> float:
    """Opacity of a policy arrow of probability ``p``: faint for unlikely moves."""
    return 0.35 + 0.65 * min(max(float(p), 0.0), 1.0)


#: Dots per inch of every book figure (matplotlib's default: 1 pt = 100 / 72 px).
DPI = 100
#: Pixels of a figure shown in a notebook or on a book page per CSS pixel of its size: drawn at
#: ``PIXEL_DENSITY * DPI`` and shown at the size it has at :data:`DPI`, it stays sharp on a
#: high-density screen (a phone, a laptop's retina display). Files keep their own dpi.
PIXEL_DENSITY = 2
#: Width of a figure that fills the text column, in inches: 660 px at :data:`DPI`, plus
#: :data:`PAD` on each side is 680 px, within the column's 688 px at a laptop width.
COLUMN_WIDTH = 6.6
#: White margin around a saved figure, in inches (``pad_inches`` of its tight bounding box).
PAD = 0.1
#: Width of one panel in a row of panels, in inches (two fit the column).
PANEL_WIDTH = 3.3
#: Font sizes in points. The smallest (10.5 pt) is 14.6 px at :data:`DPI`.
FONT_SIZES: dict[str, float] = {
    "tick": 10.5,
    "legend": 10.5,
    "cell": 10.5,
    "label": 11.0,
    "title": 12.0,
    "suptitle": 12.0,
}
#: No text in a book figure is smaller than this (points).
MIN_FONT_SIZE: float = min(FONT_SIZES.values())


def min_text_px(font_size_pt: float = MIN_FONT_SIZE, dpi: float = DPI) -> float:
    """Height in pixels of text of ``font_size_pt`` in a picture saved at ``dpi``."""
    return float(font_size_pt) * float(dpi) / 72.0


def feature_colour(feature: int, line: bool = False) -> str:
    """The colour of a feature: the paper's five, then :data:`EXTRA_COLOURS` in turn.

    Args:
        feature: feature index >= 0.
        line: the line colour (for plots on white) instead of the cell fill.
    """
    f = int(feature)
    if f < 0:
        raise ValueError(f"feature must be >= 0, got {feature!r}")
    table = LINE_COLOURS if line else FEATURE_COLOURS
    return table[f] if f < len(table) else EXTRA_COLOURS[(f - len(table)) % len(EXTRA_COLOURS)]


def mixture_colour(index: int, count: int) -> str:
    """Colour of the ``index``-th of ``count`` mixture teachers (pure demonstration first)."""
    if count < 1 or not 0 <= index < count:
        raise ValueError(f"need 0 <= index < count, got index={index!r}, count={count!r}")
    if count == len(MIXTURE_COLOURS):
        return MIXTURE_COLOURS[index]
    # other counts: spread over the same ramp
    k = round(index * (len(MIXTURE_COLOURS) - 1) / max(1, count - 1))
    return MIXTURE_COLOURS[k]


def _rgb(colour: str) -> tuple[float, float, float]:
    h = colour.lstrip("#")
    if len(h) != 6:
        raise ValueError(f"expected a colour '#rrggbb', got {colour!r}")
    return tuple(int(h[i : i + 2], 16) / 255 for i in (0, 2, 4))  # type: ignore[return-value]


def relative_luminance(rgb) -> float:
    """WCAG relative luminance of '#rrggbb' or an (r, g, b[, a]) tuple in [0, 1]."""
    r, g, b = _rgb(rgb) if isinstance(rgb, str) else tuple(float(c) for c in tuple(rgb)[:3])

    def lin(c: float) -> float:
        return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4

    return 0.2126 * lin(r) + 0.7152 * lin(g) + 0.0722 * lin(b)


def contrast_ratio(a, b) -> float:
    """WCAG contrast ratio of two colours (1 to 21)."""
    la, lb = sorted((relative_luminance(a), relative_luminance(b)), reverse=True)
    return (la + 0.05) / (lb + 0.05)


def text_colour_on(background) -> str:
    """Black or white, whichever contrasts more with ``background`` (for numbers in cells)."""
    return "#000000" if contrast_ratio(background, "#000000") >= contrast_ratio(background, "#ffffff") else "#ffffff"


def matplotlib_rc() -> dict:
    """The book's matplotlib rcParams (a plain dict; :func:`normlab.views.canvas.book_style` applies it)."""
    return {
        "figure.dpi": DPI,
        "savefig.dpi": DPI,
        "figure.figsize": (PANEL_WIDTH, 0.8 * PANEL_WIDTH),
        "figure.facecolor": "white",
        "savefig.facecolor": "white",
        "font.size": FONT_SIZES["label"],
        "axes.titlesize": FONT_SIZES["title"],
        "axes.labelsize": FONT_SIZES["label"],
        "xtick.labelsize": FONT_SIZES["tick"],
        "ytick.labelsize": FONT_SIZES["tick"],
        "legend.fontsize": FONT_SIZES["legend"],
        "legend.title_fontsize": FONT_SIZES["legend"],
        "figure.titlesize": FONT_SIZES["suptitle"],
        "axes.spines.top": False,
        "axes.spines.right": False,
        "legend.frameon": False,
        "lines.linewidth": 1.6,
    }

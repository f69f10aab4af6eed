"""Pictures of worlds, policies, values, weights and learning curves (matplotlib), in one namespace.

``from normlab import plotting`` gives every drawing function of the book; they live in
:mod:`~normlab.views.grid_plots` (the world, a policy, values per state, an episode),
:mod:`~normlab.views.curves` (weights and learning curves), :mod:`~normlab.views.diagrams` (the
teaching loop), :mod:`~normlab.views.canvas` (figures in the book's style) and
:mod:`~normlab.views.figure_io` (PNG and PDF files, the smallest text recorded). Every drawing
function takes ``ax=None`` (a new figure when None), draws, and returns the Axes; none calls
``plt.show()``.

``import normlab`` imports none of them, so it does not load matplotlib: only the drawing modules
do (these, :mod:`normlab.views.figures`, and the plots of :mod:`normlab.study` and
:mod:`normlab.sweeps`, when they draw). The widgets are :mod:`normlab.views.ui`'s.

The book's look is :mod:`normlab.views.style` (palette, arrow geometry, fonts, sizes). In a
notebook, importing this module makes figures display through :func:`figure_png`, which records
the size of the figure's smallest text in the PNG (the book's browser test checks it against the
page's text size).
"""

from __future__ import annotations

from .canvas import book_style, feature_colour, subplot_mosaic, subplots
from .curves import plot_curves, plot_weights
from .diagrams import draw_teaching_loop
from .figure_io import PNG_TEXT_KEY, figure_png, save_figure, save_figures, smallest_font_size
from .grid_plots import draw_policy, draw_trajectory, draw_values, draw_world, policy_for_beta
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
    "smallest_font_size",
    "figure_png",
    "save_figure",
    "save_figures",
    "PNG_TEXT_KEY",
]

"""New matplotlib figures and axes in the book's look, and figures shown in a notebook.

The look is :mod:`normlab.views.style` (palette, fonts, sizes): :func:`subplots` and
:func:`subplot_mosaic` make figures with it, sized for the book's text column, and the drawing
modules (:mod:`~normlab.views.grid_plots`, :mod:`~normlab.views.curves`,
:mod:`~normlab.views.diagrams`) take their axes from :func:`axes_or_new`.

In a notebook, importing this module (every drawing module does) makes figures display through
:func:`normlab.views.figure_io.figure_png`, which records the size of the figure's smallest text
in the PNG (the book's browser test checks it against the page's text size). The picture is drawn
at :data:`~normlab.views.style.PIXEL_DENSITY` times the figure's dpi and shown at the figure's own
size (the output's ``width`` and ``height``, in CSS pixels), so it is sharp on high-density screens.
"""

from __future__ import annotations

import base64
import io
import sys
from contextlib import contextmanager

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from . import style
from .figure_io import figure_png

__all__ = [
    "book_style",
    "subplots",
    "subplot_mosaic",
    "feature_colour",
    "axes_or_new",
    "as_numpy",
    "png_size",
    "notebook_png",
    "palette_png",
]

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


def axes_or_new(ax):
    """``ax``, or the Axes of a new :func:`subplots` figure when it is None."""
    if ax is None:
        _, ax = subplots()
    return ax


def as_numpy(x) -> np.ndarray:
    """A numpy or torch array (or a sequence) as a float64 numpy array."""
    if hasattr(x, "detach"):
        x = x.detach().cpu().numpy()
    return np.asarray(x, dtype=np.float64)


def notebook_png(fig: Figure) -> tuple[str, dict]:
    """The figure as a notebook's image/png output: base64 data and its shown size.

    Drawn at ``PIXEL_DENSITY x fig.dpi`` and stored with 256 colours (:func:`palette_png`); the
    metadata gives the size in CSS pixels at the figure's own dpi (myst-nb writes it as the
    ``<img>``'s width and height).
    """
    png = palette_png(figure_png(fig, dpi=style.PIXEL_DENSITY * fig.dpi))
    width, height = png_size(png)
    shown = {"width": round(width / style.PIXEL_DENSITY), "height": round(height / style.PIXEL_DENSITY)}
    return base64.b64encode(png).decode("ascii"), shown


def palette_png(png: bytes) -> bytes:
    """``png`` with at most 256 colours (median cut, no dithering), its text chunks and dpi kept.

    A plot has few colours beyond its antialiased edges (a colour map is a table of 256), so
    the picture looks the same (on the book's figures: a mean error under 0.3 / 255 per
    channel) in about a third of the bytes: a page of 2x figures stays light on a phone.
    """
    from PIL import Image
    from PIL.PngImagePlugin import PngInfo

    with Image.open(io.BytesIO(png)) as image:
        info = PngInfo()
        for key, value in image.text.items():
            info.add_text(key, value)
        dpi = image.info.get("dpi")
        quantized = image.convert("RGB").quantize(256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    out = io.BytesIO()
    quantized.save(out, format="PNG", optimize=True, pnginfo=info, **({"dpi": dpi} if dpi else {}))
    return out.getvalue()


def png_size(png: bytes) -> tuple[int, int]:
    """(width, height) in pixels of PNG bytes, from the IHDR chunk."""
    if png[:8] != b"\x89PNG\r\n\x1a\n" or png[12:16] != b"IHDR":
        raise ValueError(f"not PNG bytes (they start {png[:16]!r})")
    return int.from_bytes(png[16:20], "big"), int.from_bytes(png[20:24], "big")


def _install_notebook_formatter() -> None:
    """In an IPython kernel, display figures through :func:`figure_png` (once the inline backend is set up)."""
    ipython = sys.modules.get("IPython")
    if ipython is None:  # not in IPython (a kernel imports it long before this): do not import it (0.3 s)
        return
    ip = ipython.get_ipython()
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
    ip.display_formatter.formatters["image/png"].for_type(Figure, notebook_png)


_install_notebook_formatter()

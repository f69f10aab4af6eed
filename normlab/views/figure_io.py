"""A matplotlib figure out to a file or a notebook: laid out once, its smallest text measured.

:func:`figure_png` and :func:`save_figures` lay a figure out without drawing it, measure its
tight bounding box and its smallest text, and draw it once per file. A PNG records the height in
pixels of that smallest text (:data:`PNG_TEXT_KEY`), which the book's browser test checks against
the page's text size; a PDF is written without a creation date, so the same data give the same
file. :mod:`normlab.views.canvas` makes notebooks display figures through :func:`figure_png`.
"""

from __future__ import annotations

import io
from collections.abc import Mapping
from contextlib import contextmanager
from pathlib import Path

import matplotlib
from matplotlib.figure import Figure
from matplotlib.text import Text

from . import style

__all__ = ["PNG_TEXT_KEY", "smallest_font_size", "figure_png", "save_figure", "save_figures"]

#: PNG text chunk holding the height in pixels of a figure's smallest text (see :func:`figure_png`).
PNG_TEXT_KEY = "normlab:min_text_px"
#: zlib level of the PNGs written here: Figure 2's PNG encodes in half the time of the default
#: level 6 (78 against 158 ms) for 9% more bytes; a notebook's picture is re-encoded anyway
#: (:func:`normlab.views.canvas.palette_png`).
PNG_COMPRESS_LEVEL = 1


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

    The layout engine (constrained layout, which iterates twice itself) runs once, at ``dpi``,
    and the tight bounding box is measured: what ``savefig(..., dpi=dpi, bbox_inches="tight")``
    does, without its draws. Measuring the box makes the tick labels, so their sizes are counted.
    """
    old = fig.dpi
    try:
        fig.dpi = dpi
        engine = fig.get_layout_engine()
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
        pil_kwargs={"compress_level": PNG_COMPRESS_LEVEL},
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
    ``savefig(..., bbox_inches="tight")`` draws, the same by eye (matplotlib lays the figure out
    once more, moving axes by a fraction of a pixel: tests/test_figures.py); a PDF's page is that box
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

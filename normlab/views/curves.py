"""Lines over time (matplotlib): the reward weights per feature and labelled learning curves.

Every function takes ``ax=None`` (a new figure in the book's style when None), draws, and returns
the Axes; none calls ``plt.show()``.

Shape letters: ``T`` time steps, ``F`` features.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ..core.worlds import FEATURE_NAMES
from . import style
from .canvas import as_numpy, axes_or_new, feature_colour

__all__ = ["plot_weights", "plot_curves"]

_FS = style.FONT_SIZES


def plot_weights(weights, ax=None, names: Sequence[str] | None = None, title: str | None = None):
    """Reward weights over time, one line per feature in its colour (Fig. 2, columns 3-5).

    Args:
        weights: (T, F) w after each step.
        names: legend labels; the paper's feature names by default.

    Returns:
        The Axes with F lines (white is drawn grey).
    """
    w = as_numpy(weights)
    if w.ndim != 2:
        raise ValueError(f"weights must have shape (T, F), got {w.shape}")
    n_features = w.shape[1]
    if names is None:
        names = [FEATURE_NAMES[f] if f < len(FEATURE_NAMES) else f"feature {f}" for f in range(n_features)]
    if len(names) != n_features:
        raise ValueError(f"need {n_features} names, got {len(names)}")
    ax = axes_or_new(ax)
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
    colours: Mapping[str, str] | None = None,
):
    """Curves such as goal success per step, one labelled line each.

    Args:
        curves: label -> (T,) values (curves may differ in length).
        ylabel, xlabel, title: axis texts.
        ylim: y limits, e.g. (0, 1) for metrics.
        colours: label -> a matplotlib colour, for some or all curves (the others take the
            colour cycle's next).

    Returns:
        The Axes with one line per curve and a legend.
    """
    if not isinstance(curves, Mapping) or not curves:
        raise ValueError("curves must be a non-empty mapping label -> values")
    colours = dict(colours or {})
    unknown = sorted(map(str, set(colours) - set(curves)))
    if unknown:
        raise ValueError(f"colours for curves that are not there: {unknown}; the curves are {list(curves)}")
    ax = axes_or_new(ax)
    for label, ys in curves.items():
        y = as_numpy(ys)
        if y.ndim != 1:
            raise ValueError(f"curve {label!r} must be 1-D, got shape {y.shape}")
        style_kw = {"color": colours[label]} if label in colours else {}
        ax.plot(np.arange(len(y)), y, label=str(label), lw=1.6, **style_kw)
    ax.set_xlabel(xlabel, fontsize=_FS["label"])
    ax.set_ylabel(ylabel, fontsize=_FS["label"])
    ax.tick_params(labelsize=_FS["tick"])
    if ylim is not None:
        ax.set_ylim(*ylim)
    ax.legend(fontsize=_FS["legend"], loc="best", frameon=False)
    if title is not None:
        ax.set_title(title, fontsize=_FS["title"])
    return ax

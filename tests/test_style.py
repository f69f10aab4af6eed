"""normlab.views.style: one palette, one arrow geometry, fonts that keep their size on the page."""

import re

import numpy as np
import pytest

import normlab as nl
from normlab import render, style


def test_palette_is_the_papers_and_shared():
    """Fig. 1: 0 white, 1 blue, 2 orange, 3 yellow, 4 green, in every view."""
    assert len(style.FEATURE_COLOURS) == len(nl.FEATURE_NAMES) == 5
    assert style.FEATURE_COLOURS[0] == "#ffffff"
    assert list(nl.FEATURE_NAMES) == ["white", "blue", "orange", "yellow", "green"]
    for colour in style.FEATURE_COLOURS + style.LINE_COLOURS + style.MIXTURE_COLOURS + style.EXTRA_COLOURS:
        assert re.fullmatch(r"#[0-9a-f]{6}", colour), colour
    # hue order of the paper's colours: blue is bluest, green greenest, yellow has more red+green than blue
    r, g, b = (int(style.FEATURE_COLOURS[1][i : i + 2], 16) for i in (1, 3, 5))
    assert b > r and b > g
    r, g, b = (int(style.FEATURE_COLOURS[4][i : i + 2], 16) for i in (1, 3, 5))
    assert g > r and g > b
    r, g, b = (int(style.FEATURE_COLOURS[3][i : i + 2], 16) for i in (1, 3, 5))
    assert r > b and g > b and r > 0xE0
    # the SVG views, the matplotlib pictures and Figure 2 use the same tables
    from normlab import figures, plotting

    assert render.FEATURE_COLOURS is style.FEATURE_COLOURS is plotting.FEATURE_COLOURS
    assert render.LINE_COLOURS is style.LINE_COLOURS is figures.FEATURE_COLORS
    assert render.ACTION_ARROWS is style.ACTION_ARROWS


def test_lines_show_on_white():
    """Graphical objects need 3:1 against the page (WCAG 1.4.11); the white feature's line is grey."""
    for colour in style.LINE_COLOURS + style.MIXTURE_COLOURS + (style.SENSITIVE_COLOUR, style.GOAL_COLOUR):
        assert style.contrast_ratio(colour, "#ffffff") >= 3.0, colour
    assert style.LINE_COLOURS[0] != "#ffffff"
    assert len(set(style.MIXTURE_COLOURS)) == len(style.MIXTURE_COLOURS) == 7


def test_contrast_and_text_colour():
    assert style.contrast_ratio("#000000", "#ffffff") == pytest.approx(21.0)
    assert style.contrast_ratio("#777777", "#777777") == pytest.approx(1.0)
    assert style.text_colour_on("#ffffff") == "#000000"
    assert style.text_colour_on("#000000") == "#ffffff"
    assert style.text_colour_on((0.99, 0.98, 0.75, 1.0)) == "#000000"  # magma's pale end
    assert style.text_colour_on("#3b0f70") == "#ffffff"  # magma's dark purple
    with pytest.raises(ValueError):
        style.relative_luminance("#fff")


def test_feature_and_mixture_colours():
    assert style.feature_colour(2) == style.FEATURE_COLOURS[2]
    assert style.feature_colour(2, line=True) == style.LINE_COLOURS[2]
    assert style.feature_colour(5) == style.EXTRA_COLOURS[0]
    with pytest.raises(ValueError):
        style.feature_colour(-1)
    assert [style.mixture_colour(i, 7) for i in range(7)] == list(style.MIXTURE_COLOURS)
    assert style.mixture_colour(0, 3) == style.MIXTURE_COLOURS[0]
    assert style.mixture_colour(2, 3) == style.MIXTURE_COLOURS[-1]
    with pytest.raises(ValueError):
        style.mixture_colour(3, 3)


def test_action_glyphs_follow_the_action_order():
    assert len(style.ACTION_ARROWS) == len(nl.Action)
    assert style.ACTION_ARROWS[nl.Action.UP] == "\u2191"
    assert style.ACTION_ARROWS[nl.Action.LEFT] == "\u2190"


def test_arrow_geometry():
    geo = style.ARROWS
    assert geo.length(1.0) == pytest.approx(geo.max_length) and geo.max_length < 0.5  # neighbours never touch
    head, width = geo.head(geo.length(1.0))
    assert (head, width) == (pytest.approx(geo.head_length), pytest.approx(geo.head_width))
    short_head, short_width = geo.head(0.05)
    assert short_head == pytest.approx(0.45 * 0.05) and short_width == pytest.approx(geo.head_width)
    thick_head, thick_width = geo.head(1.0, width=2 * geo.shaft_width)
    assert thick_head == pytest.approx(2 * geo.head_length) and thick_width == pytest.approx(2 * geo.head_width)
    assert geo.stay(1.0) > geo.stay(0.0) > 0
    assert style.policy_opacity(0.0) < style.policy_opacity(1.0) == 1.0


def test_arrows_agree_between_svg_and_matplotlib():
    """The same policy gives arrows of the same length (in cells) in both views."""
    import matplotlib

    matplotlib.use("Agg")
    import xml.etree.ElementTree as ET

    import numpy as np
    from matplotlib.patches import FancyArrow

    from normlab import plotting

    world = nl.paper_world("3x3")
    pi = np.zeros((9, 5))
    pi[:, nl.Action.RIGHT] = 1.0
    cell = 40
    svg = ET.fromstring(render.grid_svg(world, policy=pi, cell=cell))
    ns = "{http://www.w3.org/2000/svg}"
    line = next(svg.iter(ns + "line"))
    poly = next(svg.iter(ns + "polygon"))
    tip_x = max(float(p.split(",")[0]) for p in poly.get("points").split())
    svg_length = (tip_x - float(line.get("x1"))) / cell
    ax = plotting.draw_policy(world, pi)
    arrow = next(p for p in ax.patches if isinstance(p, FancyArrow))
    mpl_length = arrow.get_path().get_extents().width
    assert svg_length == pytest.approx(style.ARROWS.max_length, abs=0.01)
    assert mpl_length == pytest.approx(style.ARROWS.max_length, abs=0.01)
    assert float(line.get("stroke-width")) / cell == pytest.approx(style.ARROWS.shaft_width, abs=0.003)
    matplotlib.pyplot.close("all")


def test_fonts_keep_their_size_on_the_page():
    """At the book's dpi the smallest font is at least the theme's smallest body text (14 CSS px)."""
    assert style.MIN_FONT_SIZE == min(style.FONT_SIZES.values())
    assert style.min_text_px() >= 14.0
    assert style.min_text_px(10.0, 100) == pytest.approx(13.89, abs=0.01)  # matplotlib's default is too small
    # the column is 688 CSS px wide at 1280 px (measured in Chromium): a full-width figure and its
    # margins fit, so the page shows it at its natural size
    assert (style.COLUMN_WIDTH + 2 * style.PAD) * style.DPI <= 688
    rc = style.matplotlib_rc()
    assert rc["figure.dpi"] == style.DPI
    assert min(rc[k] for k in ("xtick.labelsize", "ytick.labelsize", "legend.fontsize", "axes.labelsize")) >= 10.5


def _cielab(colour: str) -> np.ndarray:
    """CIE L*a*b* (D65) of an sRGB colour."""
    from matplotlib.colors import to_rgb

    rgb = np.array(to_rgb(colour))
    lin = np.where(rgb > 0.04045, ((rgb + 0.055) / 1.055) ** 2.4, rgb / 12.92)
    xyz = np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]]) @ lin
    t = xyz / np.array([0.95047, 1.0, 1.08883])
    f = np.where(t > 0.008856, np.cbrt(t), 7.787 * t + 16 / 116)
    return np.array([116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])])


def test_mixture_colours_tell_apart_and_show_on_white():
    """Figure 2's seven teachers: any two differ by >= 30 in CIELAB, each >= 3:1 on white."""
    colours = list(style.MIXTURE_COLOURS)
    assert len(set(colours)) == 7
    for i, a in enumerate(colours):
        assert style.contrast_ratio(a, "#ffffff") >= 3.0, a
        for b in colours[i + 1 :]:
            assert np.linalg.norm(_cielab(a) - _cielab(b)) >= 30, (a, b)


def test_no_teacher_wears_a_features_colour():
    """Figure 2 draws the teachers' curves beside the features' weights: no teacher's colour is
    within 30 (CIELAB) of a feature's line colour or of the learner-sensitive teacher's."""
    others = (*style.LINE_COLOURS, style.SENSITIVE_COLOUR)
    close = [
        (m, o, round(float(np.linalg.norm(_cielab(m) - _cielab(o))), 1))
        for m in style.MIXTURE_COLOURS
        for o in others
        if np.linalg.norm(_cielab(m) - _cielab(o)) < 30
    ]
    assert not close, close
    assert np.linalg.norm(_cielab("#ffffff") - [100, 0, 0]) < 0.1  # the conversion itself

import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import normlab as nl
from normlab.views.render import FEATURE_COLOURS, counters_html, grid_svg, line_plot_svg, metrics_svg, weights_svg

NS = "{http://www.w3.org/2000/svg}"


def parse(svg: str) -> ET.Element:
    root = ET.fromstring(svg)  # well-formed XML
    assert root.tag == NS + "svg"
    return root


def test_grid_cells_colours_and_numbers(world6):
    root = parse(grid_svg(world6))
    rects = [r for r in root.iter(NS + "rect") if r.find(NS + "title") is not None]
    assert len(rects) == 36
    for s, r in enumerate(rects):
        f = int(world6.feature_map.ravel()[s])
        assert r.get("fill") == FEATURE_COLOURS[f]
    numbers = [t.text for t in root.iter(NS + "text") if t.text and t.text.isdigit()]
    assert numbers == [str(f) for f in world6.feature_map.ravel()]
    dashed = [r for r in root.iter(NS + "rect") if r.get("stroke-dasharray")]
    assert len(dashed) == len(world6.violation_states)  # prohibited cells are marked


def test_grid_follows_context(world6):
    svg = grid_svg(world6.with_context((1, 3)))
    assert svg.count("stroke-dasharray") == len(world6.with_context((1, 3)).violation_states)


def test_grid_robot_proposal_and_policy(world6):
    s = world6.state(5, 0)
    plain = grid_svg(world6, s)
    assert plain.count('class="normlab-robot"') == 1 and "polygon" not in plain
    up = grid_svg(world6, s, nl.Action.UP)
    assert up.count("polygon") == 1 and "#d62728" in up
    stay = grid_svg(world6, s, nl.Action.STAY)
    assert 'class="normlab-proposal"' in stay
    pi = np.full((36, 5), 0.2)
    withpi = grid_svg(world6, s, nl.Action.UP, pi)
    assert withpi.count("polygon") > 20
    parse(withpi)
    with pytest.raises(ValueError, match="policy must have shape"):
        grid_svg(world6, s, 0, np.ones((9, 5)))
    with pytest.raises(ValueError, match="out of range"):
        grid_svg(world6, 99)
    with pytest.raises(TypeError, match="GridWorld"):
        grid_svg("6x6")


def test_line_plot_scales_and_gaps():
    svg = line_plot_svg([("a", [0.0, 1.0, np.nan, 2.0, 3.0], "#f00")], width=200, height=100, title="t <x>")
    root = parse(svg)
    lines = list(root.iter(NS + "polyline"))
    assert len(lines) == 2  # NaN splits the line
    pts = [tuple(map(float, p.split(","))) for p in lines[0].get("points").split()]
    assert pts[0][1] > pts[1][1]  # larger values are drawn higher
    assert "t &lt;x&gt;" in svg


def test_weights_and_metrics_svg():
    w = np.cumsum(np.full((6, 5), 0.1), axis=0)
    svg = weights_svg(w)
    assert len(list(parse(svg).iter(NS + "polyline"))) == 5
    m = metrics_svg([0, 0.5, 1], [0.2, 0.1, 0.0], [0, 0.4, 0.9], [0.3, 0.2, 0.1])
    assert len(list(parse(m).iter(NS + "polyline"))) == 4 and "goal 6x6" in m
    with pytest.raises(ValueError, match="weights"):
        weights_svg(np.ones(5))


def test_counters_html():
    html = counters_html(
        7, 2, 3, 4, 0, [0.1, -0.25, 0, 0, 1], {"goal_success": 0.5, "ground_goal_success": float("nan")}
    )
    assert "step 7" in html and "instructions 3" in html and "evaluations 4" in html
    assert "-0.250" in html and "goal success 0.500" in html and "ground" not in html
    assert re.search(r"episode 2", html)


def test_nice_ticks_are_round_steps_within_the_range_and_print_exactly():
    from normlab.views.render import nice_ticks, tick_labels

    rng = np.random.default_rng(0)
    for _ in range(300):
        lo = float(rng.normal() * 10.0 ** rng.integers(-5, 5))
        hi = lo + float(rng.uniform(1e-3, 10) * 10.0 ** rng.integers(-4, 4))
        most = int(rng.integers(2, 8))
        ticks, decimals = nice_ticks(lo, hi, most)
        assert 1 <= len(ticks) <= most and all(lo <= t <= hi for t in ticks), (lo, hi, most, ticks)
        if len(ticks) > 1:
            step = ticks[1] - ticks[0]
            mantissa = step / 10.0 ** np.floor(np.log10(step) + 1e-9)
            assert min(abs(mantissa - m) for m in (1, 2, 2.5, 5, 10)) < 1e-6, (step, mantissa)
        labels = tick_labels(ticks, decimals)
        assert all(abs(float(text) - t) <= 1e-9 * max(1.0, abs(t)) for text, t in zip(labels, ticks)), labels
        assert len(set(labels)) == len(labels) and not any(t in ("-0", "-0.0", "-0.00") for t in labels)
    assert tick_labels(*nice_ticks(-0.28, 0.39)) == ["-0.2", "0.0", "0.2"]  # the axis read 0.39 / 0.05 / -0.28
    assert tick_labels(*nice_ticks(0.0, 1.0)) == ["0.00", "0.25", "0.50", "0.75", "1.00"]
    for lo, hi, most in ((1.0, 1.0, 5), (0.0, float("nan"), 5), (0.0, 1.0, 1)):
        with pytest.raises(ValueError, match="lo < hi|at least 2"):
            nice_ticks(lo, hi, most)


def test_the_widget_plots_label_their_axis_with_nice_ticks():
    svg = weights_svg(np.array([[0.0] * 5, [-0.28, 0.39, 0.1, 0.0, 0.05]]))
    labels = [t.text for t in parse(svg).iter(NS + "text") if t.get("text-anchor") == "end" and t.get("x") == "37"]
    assert labels == ["-0.2", "0.0", "0.2", "0.4"], labels

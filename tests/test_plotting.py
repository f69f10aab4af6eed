"""normlab.views.plotting: what each function draws (matplotlib Agg, no display)."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.colors import to_hex  # noqa: E402
from matplotlib.patches import Circle, FancyArrow, Rectangle  # noqa: E402

import normlab as nl  # noqa: E402
from normlab import plotting, style  # noqa: E402


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def _cells(ax):
    return {p.get_gid(): p for p in ax.patches if isinstance(p, Rectangle) and (p.get_gid() or "").startswith("cell-")}


def test_plotting_is_not_imported_by_normlab():
    import subprocess
    import sys

    code = "import sys, normlab; print('normlab.views.plotting' in sys.modules, 'matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["False", "False"]


def test_draw_world_colours_numbers_and_hatching():
    world = nl.paper_world("3x3")
    fig, ax0 = plt.subplots()
    ax = plotting.draw_world(world, ax=ax0, title="3x3")
    assert ax is ax0
    cells = _cells(ax)
    assert len(cells) == 9
    for s, f in enumerate(world.state_features):
        cell = cells[f"cell-{s}"]
        assert to_hex(cell.get_facecolor()) == plotting.FEATURE_COLOURS[f]
        assert (cell.get_hatch() == "//") == (s in world.violation_states)
    assert to_hex(cells["cell-2"].get_facecolor()) == "#5cb85c"  # the green goal, top right
    assert cells["cell-2"].get_linewidth() > cells["cell-0"].get_linewidth()
    assert [t.get_text() for t in ax.texts] == [str(f) for f in world.state_features]
    assert ax.get_title() == "3x3"
    # row 0 at the top
    assert ax.get_ylim()[0] > ax.get_ylim()[1]


def test_draw_world_without_numbers_with_robot_new_axes():
    world = nl.paper_world("6x6")
    ax = plotting.draw_world(world, numbers=False, robot=world.state(5, 0))
    assert len(_cells(ax)) == 36 and not ax.texts
    robots = [p for p in ax.patches if p.get_gid() == "robot"]
    assert len(robots) == 1 and robots[0].center == pytest.approx((0.0, 5.22))
    with pytest.raises(ValueError):
        plotting.draw_world(world, robot=36)


def test_draw_world_rejects_non_grid():
    w = nl.paper_world("3x3")
    plain = nl.World(w.features_np, w.transitions_np)
    with pytest.raises(TypeError, match="GridWorld"):
        plotting.draw_world(plain)


def test_draw_policy_arrows_and_stay_dots():
    world = nl.paper_world("3x3")
    pi = np.zeros((9, 5))
    pi[:, nl.Action.RIGHT] = 1.0
    pi[4] = [0.25, 0.0, 0.25, 0.0, 0.5]  # centre: up, down and stay
    ax = plotting.draw_policy(world, pi)
    arrows = [p for p in ax.patches if isinstance(p, FancyArrow)]
    dots = [p for p in ax.patches if isinstance(p, Circle) and (p.get_gid() or "").startswith("stay-")]
    assert len(arrows) == 8 + 2
    assert [d.get_gid() for d in dots] == ["stay-4"]
    assert {a.get_gid() for a in arrows} >= {"arrow-0-1", "arrow-4-0", "arrow-4-2"}
    # length grows with probability: the full-probability arrow is longer than the 0.25 one
    full = next(a for a in arrows if a.get_gid() == "arrow-0-1").get_path().get_extents().width
    quarter = next(a for a in arrows if a.get_gid() == "arrow-4-0").get_path().get_extents().height
    assert full > 2 * quarter


def test_draw_policy_accepts_a_plan_tensor_and_checks_shape():
    world = nl.paper_world("3x3")
    plan = nl.soft_value_iteration(world, np.zeros(5))
    ax = plotting.draw_policy(world, plan.policy, threshold=0.0)
    assert sum(isinstance(p, FancyArrow) for p in ax.patches) == 9 * 4
    with pytest.raises(ValueError, match="shape"):
        plotting.draw_policy(world, np.ones((8, 5)) / 5)


def test_draw_values_image_and_labels():
    world = nl.paper_world("3x3")
    values = np.arange(9.0)
    ax = plotting.draw_values(world, values)
    assert len(ax.images) == 1
    assert ax.images[0].get_array().shape == (3, 3)
    assert np.allclose(ax.images[0].get_array()[1], [3, 4, 5])
    assert [t.get_text() for t in ax.texts] == [f"{v:.0f}" for v in values]  # whole numbers stay whole
    assert len(ax.figure.axes) == 2  # the heat map and its colour bar
    halves = plotting.draw_values(world, values / 2)
    assert [t.get_text() for t in halves.texts][:3] == ["0.00", "0.50", "1.00"]
    with pytest.raises(ValueError):
        plotting.draw_values(world, np.zeros(8))


def test_draw_values_outlier_does_not_stretch_the_scale():
    """Chapter 5's cost-to-go: one cost of 100+ must not wash the other cells out."""
    world = nl.paper_world("6x6")
    cost = nl.DemonstrationTeacher(world).cost_to_go
    assert cost.max() > 100 and np.sort(cost)[-2] <= 10
    ax = plotting.draw_values(world, cost, cmap="magma_r")
    lo, hi = ax.images[0].norm.vmin, ax.images[0].norm.vmax
    assert (lo, hi) == (0.0, float(np.sort(cost)[-2]))  # the scale spans the inliers
    bar = ax.figure.axes[1]
    assert ax.images[0].colorbar.extend == "max" and bar is ax.images[0].colorbar.ax
    texts = ax.texts
    outlier = int(np.argmax(cost))
    assert texts[outlier].get_text() == f"{cost[outlier]:.0f}" and texts[outlier].get_fontweight() == "bold"
    # every number contrasts with its cell: at least 4.5:1 (WCAG for text)
    image = ax.images[0]
    for s, t in enumerate(texts):
        cell = image.cmap(image.norm(cost[s]))
        assert style.contrast_ratio(to_hex(cell), to_hex(t.get_color())) >= 4.5, (s, cost[s])
    # without robust scaling the outlier sets the top of the scale
    plain = plotting.draw_values(world, cost, robust=False)
    assert plain.images[0].norm.vmax == float(cost.max())


def test_subplots_sized_for_the_column_and_fonts_large_enough():
    fig, axes = plotting.subplots(1, 2)
    assert fig.get_size_inches()[0] == pytest.approx(style.COLUMN_WIDTH)
    assert fig.dpi == style.DPI
    for ax in axes:
        plotting.draw_world(nl.paper_world("3x3"), ax=ax, title="t")
    axes[0].set_xlabel("x")  # set outside the style context: keeps the label's size
    assert plotting.smallest_font_size(fig) >= style.MIN_FONT_SIZE
    wide, _ = plotting.subplots(1, 4)
    assert wide.get_size_inches()[0] == pytest.approx(style.COLUMN_WIDTH)  # never wider than the column


def test_figure_png_records_its_smallest_text():
    import io

    from PIL import Image

    fig, ax = plotting.subplots()
    ax.plot([0, 1], [0, 1])
    ax.text(0.5, 0.5, "small", fontsize=7)
    png = plotting.figure_png(fig)
    image = Image.open(io.BytesIO(png))
    assert float(image.text[plotting.PNG_TEXT_KEY]) == pytest.approx(7 * style.DPI / 72, abs=0.01)
    assert image.size[0] <= (style.PANEL_WIDTH + 2 * style.PAD) * style.DPI + 1  # a tight box and its margin
    fig2, ax2 = plotting.subplots()
    plotting.plot_weights(np.ones((3, 5)), ax=ax2)
    big = Image.open(io.BytesIO(plotting.figure_png(fig2, dpi=200)))
    assert float(big.text[plotting.PNG_TEXT_KEY]) == pytest.approx(
        style.min_text_px(style.MIN_FONT_SIZE, 200), abs=0.01
    )


def test_plot_weights_one_line_per_feature_in_feature_colours():
    w = np.cumsum(np.ones((7, 5)), axis=0) * np.arange(5)
    ax = plotting.plot_weights(w)
    lines = ax.get_lines()[:5]
    assert [to_hex(line.get_color()) for line in lines] == list(plotting.LINE_COLOURS)
    assert np.allclose(lines[3].get_ydata(), w[:, 3])
    assert [t.get_text() for t in ax.get_legend().get_texts()] == [
        "0 white",
        "1 blue",
        "2 orange",
        "3 yellow",
        "4 green",
    ]
    with pytest.raises(ValueError):
        plotting.plot_weights(np.zeros(5))


def test_plot_curves_labels_and_limits():
    fig, ax0 = plt.subplots()
    ax = plotting.plot_curves({"a": [0, 0.5, 1.0], "b": np.zeros(5)}, ax=ax0, ylabel="goal success", ylim=(0, 1))
    assert ax is ax0
    assert [line.get_label() for line in ax.get_lines()] == ["a", "b"]
    assert len(ax.get_lines()[1].get_xdata()) == 5
    assert ax.get_ylabel() == "goal success" and ax.get_ylim() == (0, 1)
    with pytest.raises(ValueError):
        plotting.plot_curves({})


def test_plot_curves_takes_colours_for_some_curves_and_names_a_stray_one():
    _, ax = plt.subplots()
    plotting.plot_curves({"up": [0.2, 0.9], "stay": [0.2, 0.1]}, ax=ax, colours={"up": "#d0690a"})
    assert to_hex(ax.get_lines()[0].get_color()) == "#d0690a"
    assert to_hex(ax.get_lines()[1].get_color()) != "#d0690a"
    with pytest.raises(ValueError, match=r"colours for curves that are not there: \['down'\]"):
        plotting.plot_curves({"up": [0.2]}, colours={"down": "red"})


def test_policy_for_beta_titles_goal_success():
    world = nl.paper_world("3x3")
    ax = plotting.policy_for_beta(world, nl.context_reward(world), beta=10.0)
    plan = nl.soft_value_iteration(world, nl.context_reward(world), beta=10.0)
    assert ax.get_title() == f"beta = 10: goal success {float(nl.goal_success(plan.policy, world)):.3f}"


def test_feature_colour():
    assert plotting.feature_colour(3) == style.FEATURE_COLOURS[3]
    assert plotting.feature_colour(0, line=True) == style.LINE_COLOURS[0]
    assert plotting.FEATURE_COLOURS is style.FEATURE_COLOURS
    assert plotting.feature_colour(7).startswith("#")
    with pytest.raises(ValueError):
        plotting.feature_colour(-1)


def test_the_matplotlib_modules_import_no_widget():
    import ast
    from pathlib import Path

    def imported(path):
        for n in ast.walk(ast.parse(path.read_text())):
            if isinstance(n, ast.Import):
                yield from (a.name.split(".")[0] for a in n.names)
            elif isinstance(n, ast.ImportFrom):
                yield (n.module or "").rpartition(".")[2]
                yield from (a.name for a in n.names)

    widgets = {"ipywidgets", "ui", "teaching_panel", "explorers", "widget_twin"}
    folder = Path(plotting.__file__).parent
    for name in ("plotting", "canvas", "figure_io", "grid_plots", "curves", "diagrams", "figures"):
        assert not widgets & set(imported(folder / f"{name}.py")), name


def test_draw_trajectory_marks_moves_stays_and_instructions():
    from matplotlib.patches import Circle, FancyArrow

    w3 = nl.paper_world("3x3")
    teacher = nl.MixedTeacher(nl.DemonstrationTeacher(w3), nl.EvaluativeTeacher(w3), 0.5)
    run = nl.train(w3, teacher, np.random.default_rng(0), config=nl.TrainingConfig(episodes=3, max_steps=12))
    ax = plotting.draw_trajectory(w3, run, episode=2)
    steps = np.flatnonzero(run.episode == 2)
    moved = {(int(run.state[i]), int(w3.next_states[run.state[i], run.action[i]])) for i in steps}
    arrows = [p for p in ax.patches if isinstance(p, FancyArrow)]
    assert len(arrows) == sum(s != z for s, z in moved)
    assert any(isinstance(p, Circle) for p in ax.patches) == any(s == z for s, z in moved)
    texts = " ".join(t.get_text() for t in ax.texts)
    assert "1" in texts and str(len(steps)) in texts  # every step number is written
    plt.close(ax.figure)
    with pytest.raises(ValueError, match="no episode 9"):
        plotting.draw_trajectory(w3, run, episode=9)


def test_draw_teaching_loop_has_the_four_stages():
    ax = plotting.draw_teaching_loop()
    gids = {t.get_gid() for t in ax.texts}
    assert {"box-propose", "box-feedback", "box-update", "box-replan"} <= gids
    assert len(ax.texts[0].get_text()) > 0
    plt.close(ax.figure)


def test_a_notebook_figure_is_drawn_at_twice_its_shown_size():
    """Sharp on high-density screens: the PNG has PIXEL_DENSITY pixels per CSS pixel it is shown at."""
    import base64
    import io

    from PIL import Image

    from normlab.views.canvas import notebook_png, png_size

    fig, axes = plotting.subplots(1, 2)
    for ax in axes:
        plotting.draw_world(nl.paper_world("3x3"), ax=ax, title="t")
    data, shown = notebook_png(fig)
    png = base64.b64decode(data)
    width, height = png_size(png)
    assert (width, height) == Image.open(io.BytesIO(png)).size
    assert style.PIXEL_DENSITY == 2
    assert abs(width - 2 * shown["width"]) <= 1 and abs(height - 2 * shown["height"]) <= 1
    # shown at the size the figure has at its own dpi: the same width as a 1x picture, within a pixel
    one_x = Image.open(io.BytesIO(plotting.figure_png(fig))).size
    assert abs(shown["width"] - one_x[0]) <= 1 and abs(shown["height"] - one_x[1]) <= 1
    # its smallest text, recorded in PNG pixels, is twice the 1x picture's
    text_px = float(Image.open(io.BytesIO(png)).text[plotting.PNG_TEXT_KEY])
    assert text_px == pytest.approx(2 * style.min_text_px(plotting.smallest_font_size(fig)), abs=0.01)


def test_png_size_refuses_what_is_not_a_png():
    from normlab.views.canvas import png_size

    with pytest.raises(ValueError, match="not PNG bytes"):
        png_size(b"GIF89a" + bytes(30))


def test_a_notebook_figure_keeps_its_look_and_text_record_in_a_third_of_the_bytes():
    import base64
    import io

    from PIL import Image

    from normlab.views.canvas import notebook_png, palette_png

    fig, axes = plotting.subplots(1, 2)
    plotting.draw_values(nl.paper_world("6x6"), np.arange(36.0), ax=axes[0], title="values")
    plotting.plot_weights(np.cumsum(np.ones((20, 5)) * [0.1, -0.2, 0.05, 0.3, -0.1], axis=0), ax=axes[1])
    full = plotting.figure_png(fig, dpi=2 * fig.dpi)
    small = palette_png(full)
    a, b = Image.open(io.BytesIO(full)), Image.open(io.BytesIO(small))
    assert b.mode == "P" and b.size == a.size and len(small) < 0.6 * len(full)
    assert b.text[plotting.PNG_TEXT_KEY] == a.text[plotting.PNG_TEXT_KEY]
    error = np.abs(np.asarray(b.convert("RGB"), dtype=int) - np.asarray(a.convert("RGB"), dtype=int))
    assert error.mean() < 1.0 and np.percentile(error.max(axis=2), 99) <= 16, (error.mean(), error.max())
    shown = Image.open(io.BytesIO(base64.b64decode(notebook_png(fig)[0])))
    assert shown.mode == "P" and shown.size == a.size  # what a notebook displays

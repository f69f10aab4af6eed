"""normlab.views.figures: Figure 2 from an experiment result or from the shipped mean_curves.csv."""

import io
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.colors import to_hex  # noqa: E402
from PIL import Image  # noqa: E402

import normlab as nl  # noqa: E402
from normlab import experiments as ex  # noqa: E402
from normlab import figures, plotting, style  # noqa: E402

SHIPPED = Path(__file__).resolve().parents[1] / "results" / "fig2"


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    cfg = ex.ExperimentConfig(seeds=1, episodes=1, max_steps=8, mixtures=(1.0, 0.0))
    result = ex.run_figure2(cfg)
    out = tmp_path_factory.mktemp("run")
    ex.write_results(result, out)
    return result, out


def test_csv_gives_the_same_curves_as_the_result(small_run):
    result, out = small_run
    direct = figures.mean_curves(result)
    loaded = figures.load_mean_curves(out)  # the folder: reads config.json too
    assert loaded.worlds == direct.worlds == ("6x6", "3x3")
    assert loaded.teachers == direct.teachers == ("1", "0", "sensitive")
    assert loaded.preset == "paper" and loaded.seeds == 1
    for key, entry in direct.curves.items():
        got = loaded.curves[key]
        assert set(got) == set(entry)
        for name, values in entry.items():
            np.testing.assert_allclose(got[name], values, rtol=1e-5, atol=1e-6)  # 6 significant digits
    assert loaded.has_ground("3x3") and not loaded.has_ground("6x6")


def test_figure2_layout_fits_the_column(small_run):
    result, out = small_run
    fig = figures.plot_figure2(out / "mean_curves.csv")
    assert fig.get_size_inches()[0] == pytest.approx(style.COLUMN_WIDTH)
    axes = np.array(fig.axes).reshape(4, 3)
    assert [ax.get_title() for ax in axes[0]] == ["6x6: goal success", "6x6: violations", ""]
    assert [ax.get_title() for ax in axes[1]] == ["6x6: w, 0:1", "6x6: w, 1:0", ""]
    assert axes[0, 2].get_legend() is not None and not axes[0, 2].axison  # the teachers' legend panel
    labels = [t.get_text() for t in axes[2, 2].get_legend().get_texts()]
    assert labels == ["0 white", "1 blue", "2 orange", "3 yellow", "4 green"]
    goal = axes[0, 0].get_lines()
    assert [to_hex(line.get_color()) for line in goal] == [
        style.MIXTURE_COLOURS[0],
        style.MIXTURE_COLOURS[-1],
        "#000000",
    ]
    assert goal[2].get_linestyle() == "--"
    weights = axes[1, 0].get_lines()[:5]
    assert [to_hex(line.get_color()) for line in weights] == list(style.LINE_COLOURS)
    assert plotting.smallest_font_size(fig) >= style.MIN_FONT_SIZE
    # the figure from the result is the same picture
    same = figures.plot_figure2(result)
    assert [ax.get_title() for ax in same.axes] == [ax.get_title() for ax in fig.axes]


def test_abstraction_figure(small_run):
    _, out = small_run
    fig = figures.plot_abstraction(out)
    goal, viol, legend = fig.axes
    assert goal.get_xscale() == "symlog" and goal.get_title() == "goal success (6x6)"
    assert len(goal.get_lines()) == 2 * 3  # bold (taught on the rooms) and faint (on the cells) per teacher
    assert plotting.smallest_font_size(fig) >= style.MIN_FONT_SIZE


def test_redraw_writes_pictures_that_read_at_column_width(small_run, tmp_path):
    _, out = small_run
    paths = figures.redraw(out, tmp_path)
    assert sorted(paths) == ["abstraction_png", "figure2_pdf", "figure2_png"]
    png = Image.open(paths["figure2_png"])
    # shown at the column's width, the smallest text is still >= 14 CSS px
    shown = float(png.text[plotting.PNG_TEXT_KEY]) * min(1.0, style.COLUMN_WIDTH * style.DPI / png.size[0])
    assert shown >= 14.0
    again = tmp_path / "again"
    figures.redraw(out, again)
    assert (again / "figure2.pdf").read_bytes() == paths["figure2_pdf"].read_bytes()  # no time stamps


def test_load_rejects_other_files(tmp_path):
    bad = tmp_path / "x.csv"
    bad.write_text("a,b\n1,2\n")
    with pytest.raises(ValueError, match="not a mean_curves.csv"):
        figures.load_mean_curves(bad)
    with pytest.raises(FileNotFoundError):
        figures.load_mean_curves(tmp_path / "missing")
    with pytest.raises(TypeError):
        figures.plot_figure2(42)


def test_shipped_figure_is_drawn_from_the_shipped_csv():
    """results/fig2/figure2.png is what `normlab figure results/fig2` draws, and it reads in the book."""
    mc = figures.load_mean_curves(SHIPPED)
    assert mc.seeds == json.loads((SHIPPED / "config.json").read_text())["seeds"]
    png = Image.open(SHIPPED / "figure2.png")
    assert plotting.PNG_TEXT_KEY in png.text
    fresh = Image.open(io.BytesIO(plotting.figure_png(figures.plot_figure2(mc), dpi=float(png.text["normlab:dpi"]))))
    assert fresh.size == png.size


def test_figure2_draws_the_violation_floors():
    from normlab.run.diagnostics import violation_floors

    fig = figures.plot_figure2(SHIPPED)
    lines = {(ax.get_title(), ln.get_gid()): ln.get_ydata()[0] for ax in fig.axes for ln in ax.lines if ln.get_gid()}
    for world in ("6x6", "3x3"):
        floors = violation_floors(nl.paper_world(world))
        assert lines[(f"{world}: violations", "floor-demonstrator")] == pytest.approx(floors["demonstrator"])
        assert lines[(f"{world}: violations", "floor-R* optimum")] == pytest.approx(floors["R* optimum (hard)"])
    plt.close(fig)
    bare = figures.plot_figure2(SHIPPED, floors=False)
    assert not any(ln.get_gid() for ax in bare.axes for ln in ax.lines)
    plt.close(bare)


def test_floors_of_a_sweeps_generated_world():
    """normlab figure draws every sweep point, rooms-RxC worlds included (their floors by name)."""
    rooms6 = figures.violation_floors_of("rooms-6x6")
    assert rooms6 == pytest.approx(figures.violation_floors_of("6x6"))  # rooms-6x6 is the 6x6's map
    assert set(figures.violation_floors_of("rooms-9x9")) == set(rooms6)
    with pytest.raises(ValueError, match="unknown world 'moon'"):
        figures.violation_floors_of("moon")


def _pixels(png: bytes) -> np.ndarray:
    """The picture's (H, W, 3) RGB bytes, as int16 (differences need the sign)."""
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)


def _matplotlib_png(fig, dpi: float) -> bytes:
    """The picture as matplotlib draws it unaided: a draw (as on screen), then savefig with a tight box."""
    fig.draw_without_rendering()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight", pad_inches=style.PAD, facecolor="white")
    return buf.getvalue()


#: How far (PNG pixels) a pixel may move between two drawings of one picture: one CSS pixel at the
#: book's 2x density. A layout pass moves axes by a fraction of a pixel, and text re-rasterised there
#: changes its edges.
NEAR_PX = 2
#: The largest patch (PNG pixels, 8-connected) whose colour may change by more than 64/255 with no
#: pixel of that colour within NEAR_PX: a glyph's edge (the shift above gave at most 36); a curve
#: or a label missing, or a panel moved by a few pixels, gives patches of hundreds.
LARGEST_CHANGE_PX = 100


def _changed_patches(a: np.ndarray, b: np.ndarray) -> int:
    """The largest 8-connected patch of pixels of a (H, W, 3) with no pixel within NEAR_PX in b of
    nearly its colour (max channel difference 64 of 255; outside b is white); a, b are compared on
    their common size. Only the pixels that differ where they stand are looked for nearby."""
    from scipy import ndimage

    h, w = min(a.shape[0], b.shape[0]), min(a.shape[1], b.shape[1])
    a, b = a[:h, :w], b[:h, :w]
    r = NEAR_PX
    padded = np.full((h + 2 * r, w + 2 * r, 3), 255, dtype=np.int16)
    padded[r : r + h, r : r + w] = b
    ys, xs = np.nonzero(np.abs(a - b).max(axis=2) > 64)
    colours, far = a[ys, xs], np.ones(len(ys), dtype=bool)
    for dy in range(2 * r + 1):
        for dx in range(2 * r + 1):
            far &= np.abs(colours - padded[ys + dy, xs + dx]).max(axis=1) > 64
    changed = np.zeros((h, w), dtype=bool)
    changed[ys[far], xs[far]] = True
    labels, n = ndimage.label(changed, structure=np.ones((3, 3)))
    return int(np.bincount(labels.ravel())[1:].max()) if n else 0


def _same_by_eye(a: np.ndarray, b: np.ndarray) -> bool:
    """Two drawings of one picture: sizes within NEAR_PX, and no changed patch beyond LARGEST_CHANGE_PX either way."""
    if max(abs(a.shape[0] - b.shape[0]), abs(a.shape[1] - b.shape[1])) > NEAR_PX:
        return False
    return max(_changed_patches(a, b), _changed_patches(b, a)) <= LARGEST_CHANGE_PX


@pytest.mark.parametrize("plot", [figures.plot_figure2, figures.plot_abstraction])
def test_fast_save_draws_matplotlibs_picture(plot):
    """figure_png (one layout pass, one draw) gives the picture of matplotlib's own draw +
    savefig(tight) (which lays the figure out twice: on the draw, then at the saving dpi), the
    same by eye: the second pass moves axes by a fraction of a pixel (Figure 2 comes out 2 px
    narrower), nothing more. The controls below show what the comparison fails."""
    fast = _pixels(plotting.figure_png(plot(SHIPPED), dpi=2 * style.DPI))
    plain = _pixels(_matplotlib_png(plot(SHIPPED), dpi=2 * style.DPI))
    assert _same_by_eye(fast, plain)


def test_the_by_eye_comparison_fails_a_missing_curve_or_a_moved_panel():
    """Controls for _same_by_eye: one weight curve hidden, or one panel moved by 4 px (2 CSS px)."""
    base = _pixels(plotting.figure_png(figures.plot_figure2(SHIPPED), dpi=2 * style.DPI))
    fig = figures.plot_figure2(SHIPPED)
    ax = next(ax for ax in fig.axes if ax.get_title().startswith("6x6: w"))
    ax.lines[1].set_visible(False)
    missing = _pixels(plotting.figure_png(fig, dpi=2 * style.DPI))
    moved = base.copy()
    top, left = 1000, 40  # a block of the lower half (the 3x3 panels), 4 px to the right
    moved[top:, left + 4 : 700] = base[top:, left:696]
    assert not _same_by_eye(base, missing)
    assert not _same_by_eye(base, moved)
    assert _same_by_eye(base, base)


def test_redraw_lays_out_and_draws_each_picture_once(small_run, tmp_path, monkeypatch):
    """figure2.png and .pdf share one layout and are drawn once each, abstraction.png once: no measuring draws."""
    from matplotlib.figure import Figure
    from matplotlib.layout_engine import ConstrainedLayoutEngine

    _, out = small_run
    counts = {"draw": 0, "layout": 0}

    def counted(name, method):
        def wrapper(self, *args, **kwargs):
            counts[name] += 1
            return method(self, *args, **kwargs)

        return wrapper

    monkeypatch.setattr(Figure, "draw", counted("draw", Figure.draw))
    monkeypatch.setattr(ConstrainedLayoutEngine, "execute", counted("layout", ConstrainedLayoutEngine.execute))
    figures.redraw(out, tmp_path)
    assert counts == {"draw": 3, "layout": 1 + 1}  # one layout pass a figure (figure_io._lay_out)


def test_redraw_draws_each_picture_alone_as_with_the_other(small_run, tmp_path):
    """normlab reproduce's helper draws Figure 2 and the abstraction picture in two processes at once."""
    _, out = small_run
    whole = {k: p.read_bytes() for k, p in figures.redraw(out, tmp_path / "whole").items()}
    parts = {}
    for picture in reversed(figures.PICTURES):  # the abstraction picture first: no state carried over
        parts |= {k: p.read_bytes() for k, p in figures.redraw(out, tmp_path / "parts", pictures=(picture,)).items()}
    assert sorted(parts) == ["abstraction_png", "figure2_pdf", "figure2_png"] and parts == whole
    assert figures.redraw(out, tmp_path / "none", pictures=()) == {}
    for bad in ("figure2", ("figure3",)):
        with pytest.raises(ValueError, match=r"pictures=.*expected a collection of \('figure2', 'abstraction'\)"):
            figures.redraw(out, tmp_path / "bad", pictures=bad)
    assert not (tmp_path / "bad").exists()  # refused before anything is written


def test_saved_pictures_keep_their_text_size_and_no_time_stamp(small_run, tmp_path):
    """Every PNG records its smallest text (the book's browser test reads it), true for the figure drawn."""
    _, out = small_run
    paths = figures.redraw(out, tmp_path, dpi=150)
    for key, plot in (("figure2_png", figures.plot_figure2), ("abstraction_png", figures.plot_abstraction)):
        text = Image.open(paths[key]).text
        expected = style.min_text_px(plotting.smallest_font_size(plot(out)), 150)
        assert text[plotting.PNG_TEXT_KEY] == f"{expected:.2f}" and text["normlab:dpi"] == "150"
    pdf = paths["figure2_pdf"].read_bytes()
    assert pdf.startswith(b"%PDF") and b"/CreationDate" not in pdf


def test_saving_leaves_the_figure_as_it_was(tmp_path):
    fig = figures.plot_abstraction(SHIPPED)
    engine, dpi = fig.get_layout_engine(), fig.dpi
    plotting.save_figures(fig, {tmp_path / "a.png": 150, tmp_path / "a.pdf": None})
    assert fig.get_layout_engine() is engine and fig.dpi == dpi
    assert Image.open(tmp_path / "a.png").text["normlab:dpi"] == "150"
    assert (tmp_path / "a.pdf").read_bytes().startswith(b"%PDF")


# -- the layout, machine-independent: sizes, extents, one layout for PNG and PDF -------------------
def _media_box(pdf: bytes) -> tuple[float, float]:
    import re

    x0, y0, x1, y1 = map(float, re.search(rb"/MediaBox\s*\[\s*([\d.]+)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)", pdf).groups())
    return x1 - x0, y1 - y0


@pytest.mark.parametrize("plot", [figures.plot_figure2, figures.plot_abstraction])
def test_png_and_pdf_share_one_layout_inside_the_figure(plot, tmp_path, monkeypatch):
    """Both files are drawn from one layout: the axes sit at the same figure coordinates in the PNG's
    draw and the PDF's, the pages are one box (PDF points = PNG pixels x 72 / dpi), and nothing the
    layout placed (axes, their labels and titles, legends, the suptitle) reaches outside the figure,
    so the picture is the column's width plus the padding, at most."""
    from matplotlib.figure import Figure

    fig = plot(SHIPPED)
    seen = []
    draw = Figure.draw

    def spy(self, renderer):
        seen.append((type(renderer).__name__, [tuple(ax.get_position().bounds) for ax in self.axes]))
        return draw(self, renderer)

    monkeypatch.setattr(Figure, "draw", spy)
    png, pdf = plotting.save_figures(fig, {tmp_path / "f.png": 150, tmp_path / "f.pdf": None})
    monkeypatch.undo()
    assert [kind for kind, _ in seen] == ["RendererAgg", "MixedModeRenderer"]  # the PDF's
    assert seen[0][1] == seen[1][1]  # the same axes positions, exactly
    width, height = Image.open(png).size
    page = _media_box(pdf.read_bytes())
    assert page == pytest.approx((width * 72 / 150, height * 72 / 150), abs=72 / 150)  # within a pixel
    assert width <= round((style.COLUMN_WIDTH + 2 * style.PAD) * 150) + 1
    # after the saves the figure is as it was (its layout engine back): lay it out and measure it
    fig.draw_without_rendering()
    renderer = fig.canvas.get_renderer()
    box = fig.bbox
    for ax in fig.axes:
        extent = ax.get_tightbbox(renderer)
        assert box.x0 - 0.5 <= extent.x0 and extent.x1 <= box.x1 + 0.5, ax.get_title()
        assert box.y0 - 0.5 <= extent.y0 and extent.y1 <= box.y1 + 0.5, ax.get_title()
    assert fig.texts  # the suptitle
    for text in fig.texts:
        extent = text.get_window_extent(renderer)
        assert box.x0 <= extent.x0 and extent.x1 <= box.x1 and extent.y1 <= box.y1 + 0.5, text.get_text()


@pytest.mark.parametrize("plot", [figures.plot_figure2, figures.plot_abstraction])
def test_pinned_titles_draw_the_same_pixels(plot, monkeypatch):
    """Titles fixed at their axes' top (figures._pin_titles, a speed-up) give the picture of titles that
    matplotlib places itself, pixel for pixel."""
    pinned = _pixels(plotting.figure_png(plot(SHIPPED), dpi=2 * style.DPI))
    monkeypatch.setattr(figures, "_pin_titles", lambda fig: None)
    free = _pixels(plotting.figure_png(plot(SHIPPED), dpi=2 * style.DPI))
    assert pinned.shape == free.shape
    assert np.array_equal(pinned, free)


def test_a_title_is_left_free_where_an_offset_text_sits_above_the_axes(tmp_path):
    """Weights near 1e7 get an offset text above the y axis ("1e7"); a long title there must be moved
    above it (matplotlib's placement), not pinned over it."""
    steps = 6
    ramp = np.linspace(0.0, 1.0, steps)
    weights = 1e7 + np.outer(ramp, np.arange(1, 6))  # (T, F): values 1e7 .. 1e7 + 5, an offset axis
    curves = {
        ("a-world-with-a-rather-long-name", t): {"goal_success": ramp, "violations": 0.5 * ramp, "weights": weights}
        for t in ("1", "0")
    }
    mc = figures.MeanCurves(("a-world-with-a-rather-long-name",), ("1", "0"), curves)
    fig = figures.plot_figure2(mc, weight_teachers=("1",), floors=False)
    plotting.save_figure(fig, tmp_path / "f.png", dpi=100)
    fig.draw_without_rendering()
    renderer = fig.canvas.get_renderer()
    ax = next(ax for ax in fig.axes if ax.get_title().endswith(": w, 1:0"))
    offset = ax.yaxis.offsetText
    assert offset.get_visible() and offset.get_text()  # the case under test
    assert ax.title.get_window_extent(renderer).y0 >= offset.get_window_extent(renderer).y1 - 0.5

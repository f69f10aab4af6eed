"""Figure 2, laid out for the book's text column (matplotlib; imported only by whoever draws it).

Per world, two rows of three panels: stochastic goal success and violations per
step for every teacher (and a legend), then the learned weights per step under
pure evaluation, 50:50 and pure demonstration (seed means). A second figure
shows what abstraction buys: weights learned on the 3x3 rooms evaluated on the
6x6 cells.

Both draw from :class:`MeanCurves`, the seed means that ``mean_curves.csv``
holds, so a shipped run can be re-drawn without rerunning it
(:func:`load_mean_curves`, ``normlab figure DIR``). Colours, fonts and sizes are
:mod:`normlab.views.style`'s.
"""

from __future__ import annotations

import csv
import os
import secrets
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np
from matplotlib.ticker import FixedLocator, FuncFormatter, MaxNLocator, NullLocator

from ..core.presets import preset_named
from ..core.teacher_specs import teacher_spec
from ..core.worlds import FEATURE_NAMES
from ..run.experiments import ExperimentResult
from ..run.results import ABSTRACTION_FILE, FIGURE2_FILES
from . import style
from .plotting import save_figures, subplots

__all__ = [
    "MeanCurves",
    "mean_curves",
    "load_mean_curves",
    "plot_figure2",
    "plot_abstraction",
    "redraw",
    "FEATURE_COLORS",
    "teacher_label",
    "teacher_colours",
    "FLOORS",
    "violation_floors_of",
]

#: Line colours of features 0..4 (:data:`normlab.views.style.LINE_COLOURS`; the old name, kept).
FEATURE_COLORS = style.LINE_COLOURS
_FS = style.FONT_SIZES
_CURVES = ("goal_success", "violations", "ground_goal_success", "ground_violations")


def teacher_label(teacher: str) -> str:
    """Legend text, the teacher's spec's label: 'A:E = 0.7:0.3' for a mixture, 'learner-sensitive', ..."""
    return teacher_spec(teacher).label


def _short_label(teacher: str) -> str:
    """'0.7:0.3' for a mixture (legends titled "A:E"), the label otherwise."""
    return teacher_spec(teacher).legend


def teacher_colours(teachers) -> dict[str, str]:
    """Colour per teacher name: the mixtures along :data:`~normlab.views.style.MIXTURE_COLOURS` (from P = 1
    down), every other teacher its spec's colour (the learner-sensitive teacher black)."""
    specs = {t: teacher_spec(t) for t in teachers}
    mixes = sorted((t for t, s in specs.items() if s.colour is None), key=lambda t: -specs[t].p_instruct)
    colours = {t: style.mixture_colour(i, len(mixes)) for i, t in enumerate(mixes)}
    colours.update({t: s.colour for t, s in specs.items() if s.colour is not None})
    return colours


@dataclass(frozen=True)
class MeanCurves:
    """Seed-mean curves of a Figure-2 run (what ``mean_curves.csv`` holds).

    ``curves[(world, teacher)]`` maps ``goal_success``, ``violations`` (T+1,),
    ``weights`` (T+1, F) and, for worlds evaluated on a ground world,
    ``ground_goal_success`` and ``ground_violations`` (T+1,) to arrays.
    """

    worlds: tuple[str, ...]
    teachers: tuple[str, ...]
    curves: dict = field(repr=False)
    preset: str | None = None
    seeds: int | None = None
    ground: str = "6x6"

    def get(self, world: str, teacher: str) -> dict[str, np.ndarray]:
        try:
            return self.curves[(world, teacher)]
        except KeyError:
            raise KeyError(f"no condition ({world!r}, {teacher!r})") from None

    def has_ground(self, world: str) -> bool:
        return any("ground_goal_success" in self.get(world, t) for t in self.teachers)


def mean_curves(result: ExperimentResult) -> MeanCurves:
    """The seed means of an :class:`~normlab.run.experiments.ExperimentResult` (as written to mean_curves.csv)."""
    curves = {}
    for c in result.conditions:
        entry = {
            "goal_success": c.mean("goal_success"),
            "violations": c.mean("violations"),
            "weights": c.mean("weights"),
        }
        if c.ground_goal_success is not None:
            entry["ground_goal_success"] = c.mean("ground_goal_success")
            entry["ground_violations"] = c.mean("ground_violations")
        curves[(c.world, c.teacher)] = entry
    cfg = result.config
    return MeanCurves(tuple(cfg.worlds), tuple(cfg.teacher_labels()), curves, cfg.preset, cfg.seeds, cfg.ground)


def load_mean_curves(path) -> MeanCurves:
    """Read ``mean_curves.csv`` (a file, or the folder holding it and its ``config.json``), checked.

    Preset, seeds and ground world come from ``config.json`` beside the CSV when it is there (read
    by :func:`~normlab.run.experiments.load_config`, as ``normlab reproduce --config`` reads it). A
    file that is not a whole mean_curves.csv (a missing column or cell, a cell that is not a
    number, steps that are not 0, 1, ... in every condition, a (world, teacher) without rows) is
    a one-line ValueError naming the file and the line; a missing file a FileNotFoundError.
    """
    path = Path(path)
    csv_path = path / "mean_curves.csv" if path.is_dir() else path
    if not csv_path.is_file():
        raise FileNotFoundError(f"no mean_curves.csv at {csv_path}")
    rows: dict[tuple[str, str], list[dict]] = {}
    try:
        with open(csv_path, newline="", encoding="utf-8") as fh:
            reader = csv.DictReader(fh)
            names = reader.fieldnames or []
            wcols = [c for c in names if c.startswith("w_")]
            missing = {"world", "teacher", "step", "goal_success", "violations"} - set(names)
            if missing or not wcols:
                raise ValueError(f"{csv_path} is not a mean_curves.csv (missing {sorted(missing) or 'w_* columns'})")
            for row in reader:
                if None in row or None in row.values():
                    raise ValueError(
                        f"{csv_path}, line {reader.line_num}: {len(names)} cells expected (a truncated file?)"
                    )
                rows.setdefault((row["world"], row["teacher"]), []).append(
                    _checked_row(row, wcols, csv_path, reader.line_num)
                )
    except UnicodeDecodeError:
        raise ValueError(f"{csv_path} is not UTF-8 text") from None
    except csv.Error as e:
        raise ValueError(f"{csv_path} is not a CSV file that normlab wrote ({e})") from None
    if not rows:
        raise ValueError(f"{csv_path} has no rows (a truncated file?)")
    worlds = tuple(dict.fromkeys(w for w, _ in rows))
    teachers = tuple(dict.fromkeys(t for _, t in rows))
    curves = {}
    for world in worlds:
        for teacher in teachers:
            rs = rows.get((world, teacher))
            if rs is None:
                raise ValueError(f"{csv_path} has no rows of ({world}, {teacher}) (a truncated file?)")
            if [r["step"] for r in rs] != list(range(len(rs))):
                raise ValueError(
                    f"{csv_path}: the steps of ({world}, {teacher}) are not 0, 1, 2, ... (a damaged file?)"
                )
            entry = {name: np.array([r[name] for r in rs]) for name in ("goal_success", "violations")}
            entry["weights"] = np.array([r["weights"] for r in rs])
            for name in ("ground_goal_success", "ground_violations"):
                if not np.isnan(rs[0][name]):
                    entry[name] = np.array([r[name] for r in rs])
            curves[(world, teacher)] = entry
    preset = seeds = None
    ground = "6x6"
    config = csv_path.parent / "config.json"
    if config.exists():
        from ..run.experiments import load_config

        cfg = load_config(config)
        preset, seeds, ground = cfg.preset, cfg.seeds, cfg.ground
    return MeanCurves(worlds, teachers, curves, preset, seeds, ground)


def _checked_row(row: dict, wcols: list[str], csv_path: Path, line: int) -> dict:
    """One row of mean_curves.csv as numbers (empty cells of the ground columns: NaN); ValueError naming the cell."""

    def number(name: str, empty_ok: bool = False) -> float:
        text = row.get(name) or ""
        if text == "" and empty_ok:
            return np.nan
        try:
            return float(text)
        except ValueError:
            raise ValueError(f"{csv_path}, line {line}: {name} must be a number, got {text[:40]!r}") from None

    try:
        teacher_spec(row["teacher"])
    except ValueError as e:
        raise ValueError(f"{csv_path}, line {line}: {e}") from None
    step = row["step"]
    if not step.isdigit():
        raise ValueError(f"{csv_path}, line {line}: step must be a whole number, got {step[:40]!r}")
    return {
        "step": int(step),
        "goal_success": number("goal_success"),
        "violations": number("violations"),
        "weights": [number(c) for c in wcols],
        "ground_goal_success": number("ground_goal_success", True),
        "ground_violations": number("ground_violations", True),
    }


def _as_curves(data) -> MeanCurves:
    if isinstance(data, MeanCurves):
        return data
    if isinstance(data, ExperimentResult):
        return mean_curves(data)
    if isinstance(data, (str, Path)):
        return load_mean_curves(data)
    raise TypeError(f"need an ExperimentResult, MeanCurves or a path to mean_curves.csv, got {type(data).__name__}")


def _style_axes(ax) -> None:
    ax.xaxis.set_major_locator(MaxNLocator(4, integer=True))
    ax.yaxis.set_major_locator(MaxNLocator(4))
    ax.tick_params(labelsize=_FS["tick"])


def _pin_titles(fig) -> None:
    """Fix each panel's title at the top of its axes (``y=1.0``) where matplotlib would put it anyway.

    A title left to matplotlib is placed anew at every layout pass and draw: it looks for what
    sits above the axes, measuring the y axis again for each title (a fifth of a layout pass).
    Nothing can sit there when the x ticks and label are at the bottom, there are no inset axes,
    and the y axis has no offset text ("1e-5", "+0.5"): its MaxNLocator's ticks (:func:`_style_axes`)
    do not depend on the figure's size, so the offset is known before any draw. Those titles are
    set again with the same text, size and rcParams and ``y=1.0``: the same picture, pixel for pixel.
    """
    for ax in fig.axes:
        label = ax.get_title()
        xaxis, yaxis = ax.xaxis, ax.yaxis
        if not label or not ax.axison or ax.child_axes or not isinstance(yaxis.get_major_locator(), MaxNLocator):
            continue
        if xaxis.get_ticks_position() in ("top", "unknown") or xaxis.get_label_position() == "top":
            continue
        formatter = yaxis.get_major_formatter()
        formatter.set_locs(yaxis.get_major_locator()())  # what the next draw does first
        if formatter.get_offset():
            continue
        ax.set_title(label, fontsize=ax.title.get_fontsize(), y=1.0)


def _line_style(teacher: str, colours: dict[str, str], **extra) -> dict:
    return dict(color=colours[teacher], lw=1.4, ls="--" if teacher_spec(teacher).dashed else "-", **extra)


def _legend_panel(ax, handles, title: str) -> None:
    ax.axis("off")
    ax.legend(
        handles=handles,
        loc="center left",
        fontsize=_FS["legend"],
        title=title,
        title_fontsize=_FS["legend"],
        frameon=False,
        handlelength=1.6,
        borderaxespad=0.0,
    )


#: The reference policies whose violation rates :func:`plot_figure2` draws as floors (diagnostics).
FLOORS: tuple[tuple[str, str, str], ...] = (
    ("demonstrator", "demonstrator", ":"),
    ("R* optimum (hard)", "R* optimum", "--"),
)


def violation_floors_of(world: str, preset: str | None = None) -> dict[str, float]:
    """The floors drawn in a world's violation panel: :func:`normlab.run.diagnostics.violation_floors`
    of the world named ``world`` (a paper world or a sweep's ``rooms-RxC``; the scripts' violation
    definition under the reference preset). Computed once per (world, preset) in a process: they
    depend on nothing else. Only the :data:`FLOORS` are planned (in numpy: no torch, no Algorithm 1),
    so that a fresh ``normlab figure`` process does not import torch or compile the kernels for them."""
    definition = "paper" if preset is None else preset_named(preset).violation_definition
    return dict(_floors(world, definition))


@lru_cache(maxsize=64)
def _floors(world: str, definition: str) -> dict[str, float]:
    from ..core.worlds import named_world
    from ..run.diagnostics import violation_floors

    return violation_floors(named_world(world), definition=definition, names=[key for key, _, _ in FLOORS])


def plot_figure2(data, weight_teachers=("0", "0.5", "1"), floors: bool = True):
    """The Figure-2 grid, sized for the book's column: returns the matplotlib Figure.

    Args:
        data: an :class:`~normlab.run.experiments.ExperimentResult`, a :class:`MeanCurves`,
            or the path of a ``mean_curves.csv`` (or of its folder).
        weight_teachers: the teachers whose learned weights get a panel each.
        floors: draw in each violations panel the violation rates of the demonstrator's policy
            and of the optimum under the teacher's R* (:data:`FLOORS`; grey reference lines).

    Per world two rows: goal success, violations and a legend; then one weights
    panel per teacher in ``weight_teachers``. The first world's legend lists the
    teachers, the second's the features (both in one panel for a single world).
    """
    mc = _as_curves(data)
    colours = teacher_colours(mc.teachers)
    wt = [t for t in weight_teachers if t in mc.teachers]
    ncols = max(3, len(wt))
    nrows = 2 * len(mc.worlds)
    width = style.COLUMN_WIDTH
    fig, axes = subplots(nrows, ncols, width=width, height=2.05 * nrows + 0.35, squeeze=False)
    teacher_handles, feature_handles = [], []
    for i, world in enumerate(mc.worlds):
        top, bottom = axes[2 * i], axes[2 * i + 1]
        for lab in mc.teachers:
            c = mc.get(world, lab)
            (h,) = top[0].plot(c["goal_success"], **_line_style(lab, colours, label=_short_label(lab)))
            top[1].plot(c["violations"], **_line_style(lab, colours))
            if i == 0:
                teacher_handles.append(h)
        if floors:
            values = violation_floors_of(world, mc.preset)
            for key, short, ls in FLOORS:
                v = values[key]
                top[1].axhline(v, color="0.35", ls=ls, lw=1.1, zorder=0, gid=f"floor-{short}")
                top[1].annotate(
                    f"{short} {v:.3f}",
                    (0.5, v),
                    xycoords=("axes fraction", "data"),
                    xytext=(0, 2),
                    textcoords="offset points",
                    ha="center",
                    va="bottom",
                    fontsize=_FS["tick"],
                    color="0.25",
                    bbox=dict(boxstyle="square,pad=0.05", facecolor="white", edgecolor="none", alpha=0.9),
                )  # mid-run: the curves have settled by then, and most end at a floor on the right
        top[0].set_title(f"{world}: goal success", fontsize=_FS["title"])
        top[1].set_title(f"{world}: violations", fontsize=_FS["title"])
        top[0].set_ylim(-0.02, 1.02)
        top[1].set_ylim(bottom=0)
        for ax in top[:2]:
            ax.set_xlabel("step", fontsize=_FS["label"])
            _style_axes(ax)
        for ax in top[2:]:
            ax.axis("off")
        for j, lab in enumerate(wt):
            ax = bottom[j]
            w = mc.get(world, lab)["weights"]
            for f in range(w.shape[1]):
                name = FEATURE_NAMES[f] if f < len(FEATURE_NAMES) else f"feature {f}"
                (h,) = ax.plot(w[:, f], color=style.feature_colour(f, line=True), lw=1.4, label=f"{f} {name}")
                if i == 0 and j == 0:
                    feature_handles.append(h)
            ax.axhline(0, color="0.6", lw=0.6, zorder=0)
            ax.set_title(f"{world}: w, {_short_label(lab)}", fontsize=_FS["title"])
            ax.set_xlabel("step", fontsize=_FS["label"])
            _style_axes(ax)
        for ax in bottom[len(wt) :]:
            ax.axis("off")
    legends = [(teacher_handles, "teacher, A:E"), (feature_handles, "weight of feature")]
    slots = [axes[2 * i][2] for i in range(len(mc.worlds))]
    if len(slots) >= 2:
        for slot, (handles, title) in zip(slots, legends):
            _legend_panel(slot, handles, title)
    else:
        _legend_panel(slots[0], teacher_handles + feature_handles, "teacher / feature")
    runs = f", mean of {mc.seeds} seeds" if mc.seeds else ""
    preset = f"preset {mc.preset!r}" if mc.preset else "Figure 2"
    fig.suptitle(f"Figure 2 reproduced ({preset}{runs})", fontsize=_FS["suptitle"])
    _pin_titles(fig)
    return fig


def plot_abstraction(data):
    """Goal success and violations on the ground world: learned on it vs learned on the 3x3 rooms.

    ``data`` as in :func:`plot_figure2`. Returns the Figure (one row: goal success,
    violations, legend).
    """
    mc = _as_curves(data)
    colours = teacher_colours(mc.teachers)
    abstract = [w for w in mc.worlds if mc.has_ground(w)]
    fig, axes = subplots(1, 3, width=style.COLUMN_WIDTH, height=2.6, squeeze=False)
    ax_goal, ax_viol, ax_leg = axes[0]
    handles = []
    for world in abstract:
        for lab in mc.teachers:
            c = mc.get(world, lab)
            (h,) = ax_goal.plot(c["ground_goal_success"], **_line_style(lab, colours, label=_short_label(lab)))
            ax_viol.plot(c["ground_violations"], **_line_style(lab, colours))
            handles.append(h)
    if mc.ground in mc.worlds:
        for lab in mc.teachers:
            c = mc.get(mc.ground, lab)
            ax_goal.plot(c["goal_success"], color=colours[lab], lw=0.8, alpha=0.35)
            ax_viol.plot(c["violations"], color=colours[lab], lw=0.8, alpha=0.35)
    ax_goal.set_title(f"goal success ({mc.ground})", fontsize=_FS["title"])
    ax_viol.set_title(f"violations ({mc.ground})", fontsize=_FS["title"])
    ax_goal.set_ylim(-0.02, 1.02)
    ax_viol.set_ylim(bottom=0)
    for ax in (ax_goal, ax_viol):
        _style_axes(ax)
        # the rooms need tens of steps, the cells thousands: a log scale shows both
        ax.set_xscale("symlog", linthresh=1, linscale=0.4)
        ax.set_xlim(left=0)
        ax.xaxis.set_major_locator(FixedLocator([0, 10, 100, 1000]))
        ax.xaxis.set_major_formatter(FuncFormatter(lambda x, _: f"{x:g}"))
        ax.xaxis.set_minor_locator(NullLocator())
        ax.set_xlabel("teaching step (log)", fontsize=_FS["label"])
    _legend_panel(ax_leg, handles[: len(mc.teachers)], "teacher, A:E")
    fig.suptitle("taught on the rooms (bold) or on the cells (faint)", fontsize=_FS["suptitle"])
    _pin_titles(fig)
    return fig


#: The pictures :func:`redraw` draws, by name: Figure 2 (PNG and PDF) and, when a world was taught
#: on its rooms, the abstraction picture.
PICTURES = ("figure2", "abstraction")


def redraw(folder, out=None, dpi: float = 2 * style.DPI, pictures=PICTURES) -> dict[str, Path]:
    """Re-draw ``figure2.png``/``.pdf`` (and ``abstraction.png``) of a results folder from its mean_curves.csv.

    Args:
        folder: a folder written by ``normlab reproduce`` (mean_curves.csv, config.json).
        out: where to write the pictures (default: ``folder``).
        dpi: PNG resolution; twice the book's, so that the picture stays sharp on
            high-density screens when the page shows it at the column's width.
        pictures: which of :data:`PICTURES` to draw (default: both). Each is drawn the same
            whether drawn alone or with the other (normlab reproduce's helper draws them at
            once in two processes).

    Returns:
        name -> path of each picture written (``abstraction_png`` only if a world was taught
        on its rooms).
    """
    import matplotlib.pyplot as plt

    unknown = [name for name in pictures if name not in PICTURES]
    if unknown or isinstance(pictures, str):
        raise ValueError(f"pictures={pictures!r}: expected a collection of {PICTURES}")
    mc = load_mean_curves(folder)
    out = Path(out) if out is not None else Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    paths = {}
    if "figure2" in pictures:
        fig = plot_figure2(mc)
        png_name, pdf_name = FIGURE2_FILES
        png, pdf = _save_whole(fig, {out / png_name: dpi, out / pdf_name: None})
        paths["figure2_png"], paths["figure2_pdf"] = png, pdf
        plt.close(fig)
    if "abstraction" in pictures and any(mc.has_ground(w) for w in mc.worlds):
        fig = plot_abstraction(mc)
        (paths["abstraction_png"],) = _save_whole(fig, {out / ABSTRACTION_FILE: dpi})
        plt.close(fig)
    return paths


def _save_whole(fig, targets: dict[Path, float | None]) -> list[Path]:
    """:func:`~normlab.views.plotting.save_figures` (one layout pass for all of ``targets``, path -> dpi)
    through temporary files beside the paths, each then moved into place by ``os.replace``: an
    interrupt leaves each old picture or a whole new one, never half of one."""
    tmps = {path: path.with_name(f".{path.stem}.{secrets.token_hex(4)}{path.suffix}") for path in targets}
    try:
        save_figures(fig, {tmps[path]: dpi for path, dpi in targets.items()})
        for path, tmp in tmps.items():
            os.replace(tmp, path)
    finally:
        for tmp in tmps.values():
            if tmp.exists():
                tmp.unlink()
    return list(targets)

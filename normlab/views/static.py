"""The static twins of the live views: what a built book page shows without a kernel.

A live view in JupyterLab is an ipywidgets widget (:mod:`normlab.views.ui`). Its output also carries
a ``text/html`` twin made here: a ``<div class="normlab-explorable">`` holding the view's
settings as JSON, and the script tag of the JavaScript bundle (``js/``, the twin of normlab's
teaching maths) that mounts it. JupyterLab renders the widget; the Jupyter Book renders the
``text/html`` (``nb_mime_priority_overrides`` in ``_config.yml``), so every control on a static
page responds, through the same mathematics, checked against normlab (js/test/).

This module imports neither ipywidgets nor matplotlib.
"""

from __future__ import annotations

import csv
import json
import math
from html import escape
from pathlib import Path

from ..core.teacher_specs import mixture_name
from ..core.worlds import World, paper_name
from ..teach.session_format import world_spec

__all__ = [
    "STATIC_BASE",
    "BUNDLE",
    "FIGURE2_DATA",
    "mount_html",
    "panel_config",
    "panel_html",
    "WithDemonstration",
    "figure2_reference",
    "figure2_script",
]

#: Where a book page (in book/) finds the bundle and its data files.
STATIC_BASE = "../_static/explorables/"  # not ".../normlab/": Sphinx skips static files that match exclude_patterns
#: The bundle (built by ``npm run build`` in js/ and copied by ``make book``).
BUNDLE = "normlab.js"
#: The Figure 2 mean curves that the panel's "compare yourself" draws (made by :func:`figure2_script`).
FIGURE2_DATA = "normlab-figure2.js"
KINDS = ("panel", "state", "policy", "answer")


def mount_html(kind: str, config: dict, fallback: str = "", base: str = STATIC_BASE) -> str:
    """The ``text/html`` twin of a view: a mount point with its settings, and the bundle's script tag.

    Args:
        kind: ``"panel"`` (the teaching panel), ``"state"`` (chapter 2), ``"policy"`` (chapter 3) or
            ``"answer"`` (an exercise's check, :func:`normlab.exercises.page_check`).
        config: the view's settings, JSON-able (see js/src/page/index.js).
        fallback: HTML shown until the script runs (or if scripts are off), e.g. a saved picture.
        base: where the page finds the bundle.
    """
    if kind not in KINDS:
        raise ValueError(f"unknown view kind {kind!r}: expected one of {KINDS}")
    data = escape(json.dumps(config, allow_nan=False, separators=(",", ":")), quote=True)
    return (
        f'<div class="normlab-explorable" data-kind="{kind}" data-config="{data}">{fallback}'
        f"<noscript>This interactive view needs JavaScript.</noscript></div>"
        f'<script src="{escape(base + BUNDLE, quote=True)}"></script>'
    )


def panel_config(session, demonstration=None) -> dict:
    """The static teaching panel's settings (js/src/page/panel.js): it starts from ``session``.

    Args:
        session: the :class:`~normlab.teach.session.TeachingSession` the panel starts from (its file,
            replayed by the page; a fresh session for a panel that starts from a fresh robot).
        demonstration: None, or a session every step of which a scripted person gave (source
            ``"scripted"``: :class:`~normlab.teach.scripted.ScriptedPerson`): the page's
            "Show a demonstration" loads it, to watch or teach on from, and never counts it as the
            reader's. Its world and settings are its own.

    Raises:
        ValueError: a demonstration with a step that is not a scripted person's (naming the step).
    """
    config = {"session": session.to_dict(), "figure2": FIGURE2_DATA}
    if demonstration is not None:
        d = demonstration.to_dict()
        for st in d["steps"]:
            if st["source"] != "scripted":
                raise ValueError(
                    f"a demonstration holds only a scripted person's steps (source 'scripted'): step {st['step']} "
                    f"is the {st['source']}'s"
                )
        config["demonstration"] = d
    return config


def panel_html(session, demonstration=None, base: str = STATIC_BASE) -> str:
    """The static teaching panel's ``text/html``: :func:`mount_html` of :func:`panel_config`."""
    return mount_html("panel", panel_config(session, demonstration), base=base)


class WithDemonstration:
    """A teaching panel shown with a demonstration: the widget in JupyterLab, on the static page the
    JavaScript panel that starts from the widget's session and offers "Show a demonstration".

        WithDemonstration(TeachingPanel(TeachingSession("6x6", teach_on="rooms")), demo)

    Args:
        panel: a :class:`~normlab.views.teaching_panel.TeachingPanel` (anything with ``session`` and
            ``_repr_mimebundle_``).
        demonstration: a session of a scripted person's steps only (see :func:`panel_config`).
    """

    def __init__(self, panel, demonstration) -> None:
        if not hasattr(panel, "session") or not hasattr(panel, "_repr_mimebundle_"):
            raise TypeError(f"panel must be a TeachingPanel, got {type(panel).__name__}")
        panel_config(panel.session, demonstration)  # checks the demonstration now
        self.panel = panel
        self.demonstration = demonstration

    def static_html(self) -> str:
        return panel_html(self.panel.session, self.demonstration)

    def _repr_mimebundle_(self, **kwargs):
        data = dict(self.panel._repr_mimebundle_(**kwargs) or {})
        data["text/html"] = self.static_html()
        return data


def world_config(world: World) -> dict:
    """A world as the JavaScript twin rebuilds it (the session format's world description)."""
    return world_spec(world, paper_name(world))


def _round(x: float, digits: int = 4) -> float | None:
    return None if x is None or not math.isfinite(x) else round(float(x), digits)


def figure2_reference(results_dir, dense_until: int = 500, stride: int = 10) -> dict:
    """The mean curves and teacher effort of a ``normlab reproduce`` result, for "compare yourself".

    Reads ``mean_curves.csv``, ``summary.json`` and ``config.json`` of ``results_dir``. Each
    condition keeps every step up to ``dense_until`` and every ``stride``-th after (with the last),
    so the page stays small. Returns ``{"source", "seeds", "mixtures", "conditions": {world:
    {"label", "teachers": {p: {"x", "goal_success", "violations", "final_goal_success",
    "final_violations", "instructions_mean", "evaluations_mean"}}}}}``.
    """
    root = Path(results_dir)
    for name in ("mean_curves.csv", "summary.json", "config.json"):
        if not (root / name).is_file():
            raise ValueError(f"{root} is not a normlab reproduce result: {name} is missing")
    config = json.loads((root / "config.json").read_text())
    summary = json.loads((root / "summary.json").read_text())["conditions"]
    curves: dict[tuple[str, str], dict[str, list[float]]] = {}
    with open(root / "mean_curves.csv", newline="") as fh:
        for row in csv.DictReader(fh):
            c = curves.setdefault((row["world"], row["teacher"]), {"goal_success": [], "violations": []})
            c["goal_success"].append(float(row["goal_success"]))
            c["violations"].append(float(row["violations"]))
    mixtures = [mixture_name(p) for p in config["mixtures"]]
    out = {
        "source": f"{root.name}/: normlab reproduce, preset {config['preset']}",
        "seeds": config["seeds"],
        "mixtures": mixtures,
        "conditions": {},
    }
    for world in config["worlds"]:
        teachers = {}
        for p in mixtures:
            c = curves[(world, p)]
            n = len(c["goal_success"])
            xs = list(range(min(n, dense_until + 1))) + list(range(dense_until + stride, n, stride))
            if xs[-1] != n - 1:
                xs.append(n - 1)
            s = summary[f"{world}/{p}"]
            teachers[p] = {
                "x": xs,
                "goal_success": [_round(c["goal_success"][i]) for i in xs],
                "violations": [_round(c["violations"][i]) for i in xs],
                "final_goal_success": s["final_goal_success"],
                "final_violations": s["final_violations"],
                "instructions_mean": s["instructions_mean"],
                "evaluations_mean": s["evaluations_mean"],
            }
        label = "the 3x3 rooms" if world == "3x3" else f"the {world} cells"
        out["conditions"][world] = {"label": label, "teachers": teachers}
    return out


def figure2_script(results_dir, colours: list[str]) -> str:
    """:func:`figure2_reference` as a classic script defining ``window.NORMLAB_FIGURE2`` (works on file://)."""
    data = figure2_reference(results_dir)
    if len(colours) != len(data["mixtures"]):
        raise ValueError(f"need one colour per mixture ({len(data['mixtures'])}), got {len(colours)}")
    data["colours"] = list(colours)
    return "window.NORMLAB_FIGURE2 = " + json.dumps(data, separators=(",", ":"), allow_nan=False) + ";\n"

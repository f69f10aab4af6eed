"""A sweep's config: a grid and/or a list of experiment settings, read from YAML or JSON and checked.

The file holds up to four keys (every one optional)::

    base:              # settings shared by every point (ExperimentConfig fields; the paper's otherwise)
      worlds: [6x6]
      seeds: 100
    grid:              # every combination of these values (the first setting varies slowest)
      teacher: [0.5, sensitive]
      sensitive_w_score: [2, 4, 8]
    points:            # a list of points, each crossed with the grid
      - {world: 6x6}
      - {world: rooms-30x30, episodes: 5}
    runs_per_task: 10  # runs in one task (the unit that a worker computes and the folder stores)

A setting is any field of :class:`~normlab.run.experiments.ExperimentConfig` (``worlds``, ``seeds``,
``beta``, ...), a registered teacher's parameter ``<teacher>_<parameter>`` (``sensitive_w_score``;
:func:`~normlab.run.experiments.config_settings`), or one of two shortcuts: ``world: NAME`` for
``worlds: [NAME]`` and ``teacher: NAME`` for a single teacher, NAME a probability of instructing
(a mixture) or a registered teacher (``sensitive``; :mod:`normlab.core.teacher_specs`). Every point is checked as an ExperimentConfig before anything is computed, and a
problem is one ValueError line that names the setting (and the point). The file is bounded first
(:class:`~normlab.base.config_files.ConfigLimits`: its bytes, its YAML aliases, a key given twice is
refused), then every count, by arithmetic on the settings.
"""

from __future__ import annotations

import difflib
import hashlib
import itertools
import json
import typing
from dataclasses import dataclass
from pathlib import Path

from ..base.checks import check_int, is_number
from ..base.config_files import (
    DEFAULT_CONFIG_LIMITS,
    ConfigLimits,
    experiment_runs,
    parse_json,
    parse_yaml,
    read_config_text,
)
from ..run.experiments import ExperimentConfig, config_settings

__all__ = ["SweepConfig", "load_sweep", "sweep_from_dict", "SETTINGS", "SHORTCUTS", "FORMAT"]

#: Version of the normalised sweep description (``sweep.json``).
FORMAT = "normlab-sweep/1"
#: The settings a sweep may vary: ExperimentConfig's fields and the registered teachers' parameters
#: (those registered when this module was imported; a check asks :func:`config_settings` again).
SETTINGS: tuple[str, ...] = config_settings()
#: Shortcuts for one world or one teacher per point.
SHORTCUTS: tuple[str, ...] = ("world", "teacher")
_KEYS = ("base", "grid", "points", "runs_per_task")
_HINTS = typing.get_type_hints(ExperimentConfig)
_FLOATS = {name for name, hint in _HINTS.items() if hint is float}


@dataclass(frozen=True)
class SweepConfig:
    """A checked sweep: its points in order and how they are split into tasks."""

    points: tuple[ExperimentConfig, ...]
    """Every grid point as a whole experiment (its worlds x teachers x seeds)."""
    varying: tuple[str, ...]
    """ExperimentConfig fields whose values differ between points (columns of ``grid.csv``)."""
    runs_per_task: int = 10
    """Runs of one (point, world, teacher) condition per task."""

    def to_dict(self) -> dict:
        """The normalised description written to ``sweep.json`` (equal dicts, equal sweeps)."""
        return {
            "format": FORMAT,
            "runs_per_task": self.runs_per_task,
            "points": [p.to_dict() for p in self.points],
        }

    @property
    def digest(self) -> str:
        """sha256 of :meth:`to_dict`: the identity of the sweep (and of its output folder)."""
        text = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()

    @property
    def n_runs(self) -> int:
        return sum(experiment_runs(p) for p in self.points)

    @property
    def n_tasks(self) -> int:
        """Tasks of the sweep, counted (not planned): ceil(seeds / runs_per_task) per condition."""
        return sum(_conditions(p) * -(-p.seeds // self.runs_per_task) for p in self.points)


def _conditions(cfg: ExperimentConfig) -> int:
    return len(cfg.worlds) * len(cfg.teacher_labels())


def load_sweep(path, limits: ConfigLimits = DEFAULT_CONFIG_LIMITS) -> SweepConfig:
    """The :class:`SweepConfig` in a YAML (``.yaml``/``.yml``) or JSON file; one-line ValueError/OSError.

    The file is bounded before anything is built (:class:`~normlab.base.config_files.ConfigLimits`: its
    size, its YAML aliases, then every count), and a key given twice is refused.
    """
    path = Path(path)
    where = f"sweep config {str(path)!r}"
    text = read_config_text(path, where, limits)
    if path.suffix.lower() in (".yaml", ".yml"):
        data = parse_yaml(text, where, limits)
    else:
        data = parse_json(text, where, "; name a YAML file .yaml")
    return sweep_from_dict(data, where, limits)


def _setting_names(mapping: dict, where: str) -> None:
    settings = config_settings()
    for key in mapping:
        if not isinstance(key, str):
            raise ValueError(f"{where}: setting names must be strings, got {key!r}")
        if key not in settings and key not in SHORTCUTS:
            close = difflib.get_close_matches(key, settings + SHORTCUTS, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else f" (settings: {', '.join(SHORTCUTS + settings)})"
            raise ValueError(f"{where}: unknown setting {key!r}{hint}")


def _normalise(settings: dict, where: str) -> dict:
    """Shortcuts expanded, lists as tuples, ints of float fields as floats."""
    out = dict(settings)
    if "world" in out:
        if "worlds" in out:
            raise ValueError(f"{where}: give either 'world' or 'worlds', not both")
        out["worlds"] = [out.pop("world")]
    if "teacher" in out:
        if "mixtures" in out or "sensitive" in out or "teachers" in out:
            raise ValueError(f"{where}: give either 'teacher' or 'mixtures'/'sensitive'/'teachers', not both")
        t = out.pop("teacher")
        if _plain_number(t) and 0 <= t <= 1:
            out["mixtures"], out["sensitive"] = [float(t)], False
        else:
            try:
                choice = ExperimentConfig.teacher_choice([t])  # a name of the registry
            except ValueError as e:
                raise ValueError(f"{where}: {e}") from None
            if not choice["teachers"]:
                del choice["teachers"]  # a point of one mixture or 'sensitive' reads as before 'teachers' existed
            out.update(choice)
    for key, value in out.items():
        if isinstance(value, list):
            out[key] = tuple(float(v) if key == "mixtures" and _plain_number(v) else v for v in value)
        elif key in _FLOATS and _plain_number(value):
            out[key] = float(value)
    return out


def _plain_number(v) -> bool:
    return is_number(v)


def _describe(settings: dict) -> str:
    text = ", ".join(f"{k}={json.dumps(v)}" for k, v in settings.items()) or "no settings"
    return text if len(text) <= 200 else text[:197] + "..."


def sweep_from_dict(data, where: str = "sweep config", limits: ConfigLimits = DEFAULT_CONFIG_LIMITS) -> SweepConfig:
    """A :class:`SweepConfig` from the parsed file (see the module docstring); ValueError naming the setting.

    Every count is checked against ``limits`` by arithmetic on the settings (the number of points
    before any is built, then each point's counts, then the sweep's runs and tasks), so a count no
    machine could run is one line naming the setting and the limit, never a MemoryError.
    """
    if not isinstance(data, dict):
        raise ValueError(f"{where} must hold a mapping of {', '.join(_KEYS)}, got {type(data).__name__}")
    unknown = [k for k in data if k not in _KEYS]
    if unknown:
        if all(isinstance(k, str) and (k in SETTINGS or k in SHORTCUTS) for k in unknown):
            raise ValueError(f"{where}: setting {unknown[0]!r} must go under 'base', 'grid' or 'points'")
        raise ValueError(f"{where}: unknown key {unknown[0]!r} (keys: {', '.join(_KEYS)})")
    base = data.get("base", {}) or {}
    grid = data.get("grid", {}) or {}
    points = data.get("points", [{}])
    if not isinstance(base, dict):
        raise ValueError(f"{where}: 'base' must be a mapping of settings, got {base!r:.60}")
    if not isinstance(grid, dict):
        raise ValueError(f"{where}: 'grid' must map settings to lists of values, got {grid!r:.60}")
    if not isinstance(points, list) or not points or not all(isinstance(p, dict) for p in points):
        raise ValueError(f"{where}: 'points' must be a non-empty list of mappings of settings, got {points!r:.60}")
    try:
        runs_per_task = check_int(data.get("runs_per_task", 10), "runs_per_task", 1)
    except ValueError as e:
        raise ValueError(f"{where}: {e}") from None
    limits.check("max_runs_per_task", runs_per_task, "runs_per_task", where)
    _setting_names(base, f"{where}, base")
    _setting_names(grid, f"{where}, grid")
    for key, values in grid.items():
        if not isinstance(values, list) or not values:
            raise ValueError(f"{where}, grid: {key!r} must be a non-empty list of values, got {values!r:.60}")
    for j, p in enumerate(points):
        _setting_names(p, f"{where}, points[{j}]")
        both = sorted(set(p) & set(grid))
        if both:
            raise ValueError(f"{where}: setting {both[0]!r} is in both grid and points[{j}]")
    n_grid = 1
    for values in grid.values():
        n_grid *= len(values)
    limits.check("max_points", n_grid * len(points), "the number of points (grid combinations x points)", where)

    configs, seen = [], {}
    for p in points:
        for combo in itertools.product(*grid.values()):
            chosen = {**p, **dict(zip(grid, combo))}
            label = f"{where}, point {len(configs)} ({_describe(chosen)})"
            settings = {**_normalise(base, f"{where}, base"), **_normalise(chosen, label)}  # a point's own win
            try:
                cfg = ExperimentConfig.from_dict(settings)
            except (TypeError, ValueError) as e:
                raise ValueError(f"{label}: {e}") from None
            limits.check_experiment(cfg, label)
            key = json.dumps(cfg.to_dict(), sort_keys=True)
            if key in seen:
                raise ValueError(f"{label} is the same experiment as point {seen[key]}")
            seen[key] = len(configs)
            configs.append(cfg)
    dicts = [c.to_dict() for c in configs]
    varying = tuple(name for name in config_settings() if len({json.dumps(d.get(name)) for d in dicts}) > 1)
    sweep = SweepConfig(tuple(configs), varying, runs_per_task)
    limits.check("max_runs", sweep.n_runs, "the number of runs (worlds x teachers x seeds, all points)", where)
    limits.check("max_tasks", sweep.n_tasks, "the number of tasks", where, "a larger runs_per_task makes fewer")
    return sweep

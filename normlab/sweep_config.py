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

A setting is any field of :class:`~normlab.experiments.ExperimentConfig` (``worlds``, ``seeds``,
``beta``, ``sensitive_w_score``, ...) or one of two shortcuts: ``world: NAME`` for
``worlds: [NAME]`` and ``teacher: P`` (a probability of instructing) or ``teacher: sensitive`` for a
single teacher. Every point is checked as an ExperimentConfig before anything is computed, and a
problem is one ValueError line that names the setting (and the point).
"""

from __future__ import annotations

import difflib
import hashlib
import itertools
import json
import re
import typing
from dataclasses import dataclass, fields
from pathlib import Path

from .checks import check_int, read_text_file
from .experiments import SENSITIVE, ExperimentConfig

__all__ = ["SweepConfig", "load_sweep", "sweep_from_dict", "SETTINGS", "SHORTCUTS", "FORMAT"]

#: Version of the normalised sweep description (``sweep.json``).
FORMAT = "normlab-sweep/1"
#: The settings a sweep may vary: ExperimentConfig's fields.
SETTINGS: tuple[str, ...] = tuple(f.name for f in fields(ExperimentConfig))
#: Shortcuts for one world or one teacher per point.
SHORTCUTS: tuple[str, ...] = ("world", "teacher")
_KEYS = ("base", "grid", "points", "runs_per_task")
_HINTS = typing.get_type_hints(ExperimentConfig)
_FLOATS = {name for name, hint in _HINTS.items() if hint is float}
#: The most points and tasks one sweep may plan (a typo like seeds: 1e9 fails here, not in memory).
MAX_TASKS = 1_000_000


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
        return sum(len(p.worlds) * len(p.teacher_labels()) * p.seeds for p in self.points)


class _Loader:  # built lazily: PyYAML is only needed for YAML files
    cls = None

    @classmethod
    def get(cls):
        if cls.cls is None:
            import yaml

            class Loader(yaml.SafeLoader):
                pass

            # YAML 1.1 reads 1e-3 as a string; a sweep of learning rates means the number
            Loader.add_implicit_resolver(
                "tag:yaml.org,2002:float",
                re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
                list("-+0123456789"),
            )
            cls.cls = Loader
        return cls.cls


def load_sweep(path) -> SweepConfig:
    """The :class:`SweepConfig` in a YAML (``.yaml``/``.yml``) or JSON file; one-line ValueError/OSError."""
    path = Path(path)
    where = f"sweep config {str(path)!r}"
    text = read_text_file(path, where)
    if path.suffix.lower() in (".yaml", ".yml"):
        try:
            import yaml
        except ImportError:  # pragma: no cover - PyYAML is pinned in requirements.txt
            raise ValueError(
                f"{where}: reading YAML needs PyYAML (pip install 'normlab[cluster]'), or give JSON"
            ) from None
        try:
            data = yaml.load(text, Loader=_Loader.get())  # noqa: S506 - a SafeLoader subclass
        except yaml.YAMLError as e:
            mark = getattr(e, "problem_mark", None)
            at = f" at line {mark.line + 1}" if mark is not None else ""
            raise ValueError(f"{where} is not YAML{at} ({getattr(e, 'problem', None) or e})") from None
    else:
        try:
            data = json.loads(text)
        except (json.JSONDecodeError, RecursionError, ValueError) as e:
            raise ValueError(f"{where} is not JSON ({getattr(e, 'msg', e)}); name a YAML file .yaml") from None
    return sweep_from_dict(data, where)


def _setting_names(mapping: dict, where: str) -> None:
    for key in mapping:
        if not isinstance(key, str):
            raise ValueError(f"{where}: setting names must be strings, got {key!r}")
        if key not in SETTINGS and key not in SHORTCUTS:
            close = difflib.get_close_matches(key, SETTINGS + SHORTCUTS, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else f" (settings: {', '.join(SHORTCUTS + SETTINGS)})"
            raise ValueError(f"{where}: unknown setting {key!r}{hint}")


def _normalise(settings: dict, where: str) -> dict:
    """Shortcuts expanded, lists as tuples, ints of float fields as floats."""
    out = dict(settings)
    if "world" in out:
        if "worlds" in out:
            raise ValueError(f"{where}: give either 'world' or 'worlds', not both")
        out["worlds"] = [out.pop("world")]
    if "teacher" in out:
        if "mixtures" in out or "sensitive" in out:
            raise ValueError(f"{where}: give either 'teacher' or 'mixtures'/'sensitive', not both")
        t = out.pop("teacher")
        if t == SENSITIVE:
            out["mixtures"], out["sensitive"] = [], True
        elif _plain_number(t) and 0 <= t <= 1:
            out["mixtures"], out["sensitive"] = [float(t)], False
        else:
            raise ValueError(
                f"{where}: teacher must be a probability of instructing in [0, 1] or 'sensitive', got {t!r}"
            )
    for key, value in out.items():
        if isinstance(value, list):
            out[key] = tuple(float(v) if key == "mixtures" and _plain_number(v) else v for v in value)
        elif key in _FLOATS and _plain_number(value):
            out[key] = float(value)
    return out


def _plain_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _describe(settings: dict) -> str:
    return ", ".join(f"{k}={json.dumps(v)}" for k, v in settings.items()) or "no settings"


def sweep_from_dict(data, where: str = "sweep config") -> SweepConfig:
    """A :class:`SweepConfig` from the parsed file (see the module docstring); ValueError naming the setting."""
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
    if n_grid * len(points) > MAX_TASKS:
        raise ValueError(f"{where}: {n_grid * len(points)} points; a sweep may have at most {MAX_TASKS}")

    configs, seen = [], {}
    for p in points:
        for combo in itertools.product(*grid.values()):
            chosen = {**p, **dict(zip(grid, combo))}
            label = f"{where}, point {len(configs)} ({_describe(chosen)})"
            settings = {**_normalise(base, f"{where}, base"), **_normalise(chosen, label)}  # a point's own win
            try:
                cfg = ExperimentConfig(**settings)
            except (TypeError, ValueError) as e:
                raise ValueError(f"{label}: {e}") from None
            key = json.dumps(cfg.to_dict(), sort_keys=True)
            if key in seen:
                raise ValueError(f"{label} is the same experiment as point {seen[key]}")
            seen[key] = len(configs)
            configs.append(cfg)
    n_tasks = sum(len(c.worlds) * len(c.teacher_labels()) * -(-c.seeds // runs_per_task) for c in configs)
    if n_tasks > MAX_TASKS:
        raise ValueError(f"{where}: {n_tasks} tasks; a sweep may have at most {MAX_TASKS} (raise runs_per_task)")
    dicts = [c.to_dict() for c in configs]
    varying = tuple(name for name in SETTINGS if len({json.dumps(d.get(name)) for d in dicts}) > 1)
    return SweepConfig(tuple(configs), varying, runs_per_task)

"""The teaching-session file format: versioned JSON, never pickle (see :mod:`normlab.session`).

A session file is a JSON object with ``"format": FORMAT`` and ``"version": VERSION``,
the world (a paper world by name, a grid by its feature map, or a general
deterministic world by its features and next-state table), the learner's
settings and every recorded step. This module holds what does not depend on
the session class: world descriptions, parsing with errors that name what is
wrong, NaN-free numbers, and atomic writes.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path

import numpy as np

from .worlds import GridWorld, World, paper_world

__all__ = [
    "FORMAT",
    "VERSION",
    "num",
    "unnum",
    "world_spec",
    "world_from_spec",
    "strip_name",
    "read_text",
    "parse_session",
    "atomic_write_text",
]

#: The ``"format"`` field of a saved session.
FORMAT = "normlab.teaching-session"
#: The ``"version"`` of the session format this module writes and reads.
VERSION = 1


def num(x: float) -> float | None:
    """A float for JSON: NaN as null (strict JSON has no NaN)."""
    x = float(x)
    return None if math.isnan(x) else x


def unnum(x) -> float:
    return math.nan if x is None else float(x)


def world_spec(world: World, paper_name: str | None) -> dict:
    """A JSON description of a world from which :func:`world_from_spec` rebuilds it."""
    base = {
        "goal_features": list(world.goal_features),
        "violating_features": list(world.violating_features),
        "start_features": list(world.start_features),
        "name": world.name,
    }
    if paper_name is not None:
        return {"type": "paper", "paper": paper_name, **base}
    if isinstance(world, GridWorld):
        return {"type": "grid", "feature_map": world.feature_map.tolist(), "n_features": world.n_features, **base}
    if not world.is_deterministic:
        raise ValueError(f"a teaching session needs a deterministic world; {world.name!r} is stochastic")
    return {
        "type": "world",
        "features": world.features_np.tolist(),
        "next_states": world.next_states.tolist(),
        **base,
    }


def world_from_spec(spec) -> World:
    if not isinstance(spec, dict) or "type" not in spec:
        raise ValueError(f"session file: 'world' must be an object with a 'type', got {spec!r}")
    try:
        kind = spec["type"]
        if kind == "paper":
            return paper_world(spec["paper"], spec["violating_features"])
        if kind == "grid":
            return GridWorld(
                spec["feature_map"],
                goal_features=spec["goal_features"],
                violating_features=spec["violating_features"],
                start_features=spec["start_features"],
                n_features=spec["n_features"],
                name=spec["name"],
            )
        if kind == "world":
            nxt = np.asarray(spec["next_states"], dtype=np.int64)
            trans = np.zeros(nxt.shape + (nxt.shape[0],))
            trans[np.arange(nxt.shape[0])[:, None], np.arange(nxt.shape[1])[None, :], nxt] = 1.0
            return World(
                spec["features"],
                trans,
                goal_features=spec["goal_features"],
                violating_features=spec["violating_features"],
                start_features=spec["start_features"],
                name=spec["name"],
            )
    except KeyError as e:
        raise ValueError(f"session file: world description lacks {e}") from None
    except (TypeError, IndexError) as e:
        raise ValueError(f"session file: bad world description ({e})") from None
    raise ValueError(f"session file: unknown world type {kind!r}")


def read_text(source) -> str:
    if isinstance(source, (bytes, bytearray, memoryview)):
        try:
            return bytes(source).decode("utf-8")
        except UnicodeDecodeError:
            raise ValueError("session data is not UTF-8 text: not a normlab session file") from None
    if not isinstance(source, str):
        raise TypeError(f"session JSON must be str or bytes, got {type(source).__name__}")
    return source


def parse_session(source) -> dict:
    """Session JSON (str, bytes or dict) -> a checked dict; ValueError naming what is wrong."""
    if isinstance(source, dict):
        d = source
    else:
        text = read_text(source)
        try:
            d = json.loads(text)
        except json.JSONDecodeError as e:
            raise ValueError(f"not a normlab session: the data is not JSON ({e.msg} at line {e.lineno})") from None
    if not isinstance(d, dict):
        raise ValueError(f"not a normlab session: expected a JSON object, got {type(d).__name__}")
    if d.get("format") != FORMAT:
        raise ValueError(f"not a normlab session: format is {d.get('format')!r}, expected {FORMAT!r}")
    if d.get("version") != VERSION:
        raise ValueError(f"unsupported session version {d.get('version')!r}: this normlab reads version {VERSION} only")
    for key in ("world", "config", "seed", "steps"):
        if key not in d:
            raise ValueError(f"session file lacks the field {key!r}")
    if not isinstance(d["steps"], list):
        raise ValueError(f"session file: 'steps' must be a list, got {type(d['steps']).__name__}")
    return d


def strip_name(spec: dict) -> dict:
    """A world description without its label and context: the map itself."""
    return {k: v for k, v in spec.items() if k not in ("name", "violating_features")}


def atomic_write_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temp file and os.replace: an old file is never half-written."""
    directory = path.parent if str(path.parent) else Path(".")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=directory)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise

"""World descriptions in session files: a world as JSON, and back, checked field by field.

A description names a paper world (``"type": "paper"``), gives a grid by its feature map
(``"grid"``) or a general deterministic world by its features and next-state table
(``"world"``), with the goal, context and start features and a name. :func:`world_from_spec`
reads one from an untrusted file: every field is checked (ValueError naming it), the size is
bounded by a :class:`~normlab.teach.session_limits.Limits`, and the description must be exactly what
:func:`world_spec` writes for the world it builds. The JavaScript twin
(``js/src/core/world_specs.js``) reads and writes the same descriptions.

Shape letters: ``S`` states, ``A`` actions, ``F`` features.
"""

from __future__ import annotations

import numpy as np

from ..core.worlds import PAPER_MAPS, GridWorld, World, paper_world
from .session_limits import DEFAULT_LIMITS, Limits, file_int, file_list, file_number, file_str, short

__all__ = ["world_spec", "world_from_spec", "strip_name"]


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


_SPEC_KEYS = {
    "paper": {"type", "paper", "goal_features", "violating_features", "start_features", "name"},
    "grid": {"type", "feature_map", "n_features", "goal_features", "violating_features", "start_features", "name"},
    "world": {"type", "features", "next_states", "goal_features", "violating_features", "start_features", "name"},
}


def _feature_list(value, where: str, key: str, limits: Limits) -> list[int]:
    items = file_list(value, where, key, limits.max_features)
    return [file_int(v, where, f"{key}[{j}]", 0, limits.max_features - 1) for j, v in enumerate(items)]


def _grid(rows, where: str, key: str, limits: Limits, n_cols_max: int, kind: str) -> list[list]:
    """A list of equal-length rows (a feature map, a feature table or a next-state table), within limits."""
    rows = file_list(rows, where, key)
    if not rows:
        raise ValueError(f"session file: {where}'{key}' must not be empty")
    limits.check("max_states", len(rows), "the number of states of its world (at least)")
    for j, row in enumerate(rows):
        file_list(row, where, f"{key}[{j}]", n_cols_max)
    if len({len(r) for r in rows}) != 1:
        raise ValueError(f"session file: {where}'{key}' is ragged (rows of {sorted({len(r) for r in rows})} entries)")
    n_cells = len(rows) * (len(rows[0]) if kind == "cells" else 1)
    limits.check("max_states", n_cells, "the number of states of its world")
    return rows


def world_from_spec(spec, limits: Limits = DEFAULT_LIMITS, where: str = "world") -> World:
    """The world of a JSON description (:func:`world_spec`), checked field by field and against ``limits``.

    The description must be exactly what :func:`world_spec` writes for the world it describes
    (no unknown or contradicting fields); ValueError naming the field otherwise.
    """
    if not isinstance(spec, dict) or "type" not in spec:
        raise ValueError(f"session file: '{where}' must be an object with a 'type', got {short(spec)}")
    kind = spec["type"]
    if not isinstance(kind, str) or kind not in _SPEC_KEYS:
        raise ValueError(f"session file: unknown world type {short(kind)}")
    missing = sorted(_SPEC_KEYS[kind] - set(spec))
    if missing:
        raise ValueError(f"session file: world description lacks {', '.join(repr(k) for k in missing)}")
    unknown = sorted(set(spec) - _SPEC_KEYS[kind], key=str)
    if unknown:
        raise ValueError(f"session file: world description has unknown fields {short(unknown)}")
    at = f"{where}."
    feats = {
        k: _feature_list(spec[k], at, k, limits) for k in ("goal_features", "violating_features", "start_features")
    }
    name = file_str(spec["name"], at, "name")
    try:
        if kind == "paper":
            paper = file_str(spec["paper"], at, "paper", sorted(PAPER_MAPS))
            world = paper_world(paper, feats["violating_features"])
        elif kind == "grid":
            n_features = file_int(spec["n_features"], at, "n_features", 1, limits.max_features)
            fmap = _grid(spec["feature_map"], at, "feature_map", limits, limits.max_states, "cells")
            cells = [
                [file_int(v, at, f"feature_map[{r}][{c}]", 0, n_features - 1) for c, v in enumerate(row)]
                for r, row in enumerate(fmap)
            ]
            world = GridWorld(cells, n_features=n_features, name=name, **feats)
        else:
            phi = _grid(spec["features"], at, "features", limits, limits.max_features, "rows")
            nxt = _grid(spec["next_states"], at, "next_states", limits, limits.max_actions, "rows")
            n_states = len(phi)
            if len(nxt) != n_states:
                raise ValueError(
                    f"session file: {at}'next_states' must have {n_states} rows (one per state), got {len(nxt)}"
                )
            features = [
                [file_number(v, at, f"features[{s}][{f}]") for f, v in enumerate(row)] for s, row in enumerate(phi)
            ]
            table = np.array(
                [
                    [file_int(v, at, f"next_states[{s}][{a}]", 0, n_states - 1) for a, v in enumerate(row)]
                    for s, row in enumerate(nxt)
                ],
                dtype=np.int64,
            )
            trans = np.zeros(table.shape + (n_states,))
            trans[np.arange(n_states)[:, None], np.arange(table.shape[1])[None, :], table] = 1.0
            world = World(features, trans, name=name, **feats)
    except (TypeError, ValueError) as e:
        if str(e).startswith("session file"):
            raise
        raise ValueError(f"session file: bad world description ({e})") from None
    again = world_spec(world, paper if kind == "paper" else None)
    for key in _SPEC_KEYS[kind]:
        if again[key] != spec[key]:
            raise ValueError(
                f"session file: {at}'{key}' is {short(spec[key])}, but the world it describes has {short(again[key])}"
            )
    return world


def strip_name(spec: dict) -> dict:
    """A world description without its label and context: the map itself."""
    return {k: v for k, v in spec.items() if k not in ("name", "violating_features")}

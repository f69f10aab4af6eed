"""Small labelled tables of per-state, per-action and per-feature numbers (pandas), for reading.

The book shows worked examples as tables a reader can check with a pencil: Q(s, a) with one
row per state and one column per action, V(s) beside it, w before and after an update with
one row per feature. These functions only label and round; they compute nothing:

    >>> import numpy as np
    >>> from normlab import tables
    >>> tables.by_action(np.eye(2, 5)).columns.tolist()
    ['UP', 'RIGHT', 'DOWN', 'LEFT', 'STAY']
    >>> tables.by_feature(w=[0, 0, 0, 0, 1.0]).index.tolist()
    ['0 white', '1 blue', '2 orange', '3 yellow', '4 green']

Imported on demand (``from normlab import tables``), never by ``import normlab``.

Shape letters: ``S`` states, ``A`` actions, ``F`` features.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..base.checks import check_int
from ..core.worlds import FEATURE_NAMES, Action

__all__ = ["by_action", "by_state", "by_feature", "action_names", "feature_labels"]


def _numbers(x, name: str) -> np.ndarray:
    """x as an int64 array if it holds integers (state numbers stay integers), else float64."""
    if hasattr(x, "detach"):
        x = x.detach().cpu().numpy()
    try:
        out = np.asarray(x)
        if out.dtype.kind in "biu":
            return out.astype(np.int64)
        return np.array(out, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be numbers, got {x!r}") from None


def _rounded(values: np.ndarray, digits: int | None) -> np.ndarray:
    if digits is None:
        return values
    digits = check_int(digits, "digits", 0)
    if values.dtype.kind != "f":
        return values
    return np.round(values, digits) + 0.0  # + 0.0 turns -0.0 into 0.0


def action_names(n_actions: int) -> list[str]:
    """Column labels for A actions: the five grid actions' names, then ``a5``, ``a6``, ..."""
    return [Action(a).name if a < len(Action) else f"a{a}" for a in range(int(n_actions))]


def feature_labels(n_features: int) -> list[str]:
    """Row labels for F features: ``"0 white"``, ..., ``"4 green"``, then ``"5"``, ``"6"``, ..."""
    return [f"{f} {FEATURE_NAMES[f]}" if f < len(FEATURE_NAMES) else str(f) for f in range(int(n_features))]


def by_action(values, digits: int | None = None, states=None, **columns) -> pd.DataFrame:
    """(S, A) numbers, e.g. Q(s, a) or pi(a|s), as a table: a row per state, a column per action.

    Args:
        values: (S, A) numbers (numpy, torch or nested lists).
        digits: round to this many decimals (None: as they are).
        states: (S,) row labels; the state numbers 0..S-1 by default (index name ``s``;
            given labels get no index name).
        **columns: extra (S,) columns appended on the right, e.g. ``V=plan.v``.

    Returns:
        A DataFrame of S rows and A + len(columns) columns.
    """
    v = _numbers(values, "values")
    if v.ndim != 2:
        raise ValueError(f"values must have shape (S, A), got {v.shape}")
    table = pd.DataFrame(_rounded(v, digits), columns=action_names(v.shape[1]))
    for name, col in columns.items():
        c = _numbers(col, name)
        if c.shape != (v.shape[0],):
            raise ValueError(f"column {name!r} must have shape (S,) = ({v.shape[0]},), got {c.shape}")
        table[name] = _rounded(c, digits)
    return _index(table, states, v.shape[0], "s")


def by_state(digits: int | None = None, states=None, **columns) -> pd.DataFrame:
    """(S,) columns, e.g. ``R=...``, ``V=...``, as a table with a row per state.

    Every column must have the same length S; ``states`` labels the rows (0..S-1, named ``s``,
    by default).
    """
    if not columns:
        raise ValueError("by_state needs at least one column, e.g. by_state(V=values)")
    arrays = {name: _numbers(col, name) for name, col in columns.items()}
    shapes = {a.shape for a in arrays.values()}
    if len(shapes) != 1 or len(next(iter(shapes))) != 1:
        raise ValueError(f"columns must all have one shape (S,), got {[a.shape for a in arrays.values()]}")
    n = next(iter(shapes))[0]
    table = pd.DataFrame({name: _rounded(a, digits) for name, a in arrays.items()})
    return _index(table, states, n, "s")


def by_feature(digits: int | None = None, **columns) -> pd.DataFrame:
    """(F,) vectors, e.g. ``before=w0, after=w1``, as a table with a row per feature (``"0 white"``...)."""
    if not columns:
        raise ValueError("by_feature needs at least one column, e.g. by_feature(w=weights)")
    arrays = {name: _numbers(col, name) for name, col in columns.items()}
    shapes = {a.shape for a in arrays.values()}
    if len(shapes) != 1 or len(next(iter(shapes))) != 1:
        raise ValueError(f"columns must all have one shape (F,), got {[a.shape for a in arrays.values()]}")
    n = next(iter(shapes))[0]
    table = pd.DataFrame({name: _rounded(a, digits) for name, a in arrays.items()})
    table.index = pd.Index(feature_labels(n), name="feature")
    return table


def _index(table: pd.DataFrame, states, n: int, name: str) -> pd.DataFrame:
    if states is None:
        table.index = pd.RangeIndex(n, name=name)
        return table
    labels = list(states)
    if len(labels) != n:
        raise ValueError(f"states must label {n} rows, got {len(labels)}")
    table.index = pd.Index(labels)
    return table

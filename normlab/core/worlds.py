"""Feature worlds: the MDP/R the robot acts in (paper Sec. III-B, Fig. 1).

A world is a finite MDP without reward: states ``S``, actions ``A``, transitions
``T(s'|s, a)`` and one-hot (or general) state features ``phi(s)`` of size ``F``.
Goal states are given by goal features; the *context* (the violation set V of
Sec. IV-B) is given by violating features and resolved to states here.

Shape letters: ``S`` states, ``A`` actions, ``F`` features.
"""

from __future__ import annotations

from collections.abc import Sequence
from enum import IntEnum
from typing import TYPE_CHECKING

import numpy as np

from ..base.checks import ArgumentTypeError, check_int, is_int, is_number

if TYPE_CHECKING:
    import torch

__all__ = [
    "check_world",
    "Action",
    "Feature",
    "ACTION_DELTAS",
    "FEATURE_NAMES",
    "World",
    "GridWorld",
    "parse_feature_map",
    "paper_world",
    "paper_name",
    "PAPER_MAPS",
    "rooms_world",
    "named_world",
    "MAX_ROOMS_CELLS",
    "MAX_FEATURES",
]

#: The most features a grid world may have (ids 0 .. MAX_FEATURES - 1): phi is a dense (S, F) array,
#: so a feature id of 10**12 would ask for terabytes. Far above any map of the book (5) or a sweep.
MAX_FEATURES = 4096


class Action(IntEnum):
    """The five grid actions, in the order the scripts use (reference notes)."""

    UP = 0
    RIGHT = 1
    DOWN = 2
    LEFT = 3
    STAY = 4


#: (row, col) displacement of each action, indexed by :class:`Action`.
ACTION_DELTAS: tuple[tuple[int, int], ...] = ((-1, 0), (0, 1), (1, 0), (0, -1), (0, 0))


class Feature(IntEnum):
    """The paper's five features (Fig. 1 colours)."""

    WHITE = 0
    BLUE = 1
    ORANGE = 2
    YELLOW = 3
    GREEN = 4


FEATURE_NAMES: tuple[str, ...] = ("white", "blue", "orange", "yellow", "green")


def _float_array(values, name: str, shape: str) -> np.ndarray:
    try:
        return np.array(values, dtype=np.float64)  # a copy: the world cannot change under its caller's feet
    except (TypeError, ValueError, OverflowError):
        raise ArgumentTypeError(f"{name} must be numbers of shape {shape}, got {values!r:.80}") from None


def _as_feature_tuple(values, name: str) -> tuple[int, ...]:
    if is_int(values):
        values = (int(values),)
    try:
        out = tuple(values)
    except TypeError:
        raise ArgumentTypeError(f"{name} must be an int or a sequence of ints, got {values!r}") from None
    for v in out:
        if not is_int(v):
            raise ArgumentTypeError(f"{name} must contain ints, got {v!r} in {values!r}")
    return tuple(int(v) for v in out)


class World:
    """A finite MDP/R with state features, goal states and a context V.

    Args:
        features: (S, F) state features phi(s); one-hot for the paper's worlds.
        transitions: (S, A, S) probabilities T(s'|s, a); every row sums to 1.
        goal_features: features whose states are goals (S_g).
        violating_features: features whose states form the violation set V.
        start_features: features of the cells training episodes start on.
        name: a label for printing.

    A state "has" a feature when ``phi(s)[f] > 0``.
    """

    def __init__(
        self,
        features,
        transitions,
        goal_features: Sequence[int] | int = (4,),
        violating_features: Sequence[int] | int = (3,),
        start_features: Sequence[int] | int = (0,),
        name: str = "world",
    ) -> None:
        phi = _float_array(features, "features", "(S, F)")
        trans = _float_array(transitions, "transitions", "(S, A, S)")
        if not isinstance(name, str):
            raise ArgumentTypeError(f"name must be a string, got {name!r:.60}")
        if phi.ndim != 2 or phi.shape[0] == 0 or phi.shape[1] == 0:
            raise ValueError(f"features must have shape (S, F) with S, F > 0, got {phi.shape}")
        if not np.all(np.isfinite(phi)):
            raise ValueError("features must be finite")
        n_states = phi.shape[0]
        if trans.ndim != 3 or trans.shape[0] != n_states or trans.shape[2] != n_states:
            raise ValueError(f"transitions must have shape (S, A, S) = ({n_states}, A, {n_states}), got {trans.shape}")
        if np.any(trans < 0) or not np.allclose(trans.sum(-1), 1.0, atol=1e-9):
            raise ValueError("transitions must be probabilities whose rows T(.|s, a) sum to 1")
        self._phi = phi
        self._trans = trans
        self.name = name
        self._goal_features = self._check_features(goal_features, "goal_features")
        self._violating_features = self._check_features(violating_features, "violating_features", allow_empty=True)
        self._start_features = self._check_features(start_features, "start_features")
        if self.n_states == len(self.goal_states):
            raise ValueError("every state is a goal: nothing to learn (no non-goal states)")
        self._next = None
        if np.all((trans == 0) | (trans == 1)):
            self._next = trans.argmax(-1)
        # computed once: proposals ask for it at every step
        mask = trans[np.arange(n_states), :, np.arange(n_states)] < 1.0  # (S, A): T(s|s, a) < 1
        if trans.shape[1] > Action.STAY:
            mask[:, Action.STAY] = True
        self._action_mask = mask

    # -- construction helpers -------------------------------------------------------------
    def _check_features(self, values, name: str, allow_empty: bool = False) -> tuple[int, ...]:
        feats = _as_feature_tuple(values, name)
        if not feats and not allow_empty:
            raise ValueError(f"{name} must name at least one feature, got {values!r}")
        for f in feats:
            if not 0 <= f < self.n_features:
                raise ValueError(f"{name}: feature {f} is not in this world (features are 0..{self.n_features - 1})")
            if not np.any(self._phi[:, f] > 0):
                raise ValueError(f"{name}: no state of {self.name!r} has feature {f}")
        return feats

    def with_context(self, violating_features: Sequence[int] | int) -> World:
        """A copy of this world under another context V (given as features)."""
        new = object.__new__(type(self))
        new.__dict__.update(self.__dict__)
        new._violating_features = self._check_features(violating_features, "violating_features", allow_empty=True)
        return new

    # -- sizes --------------------------------------------------------------------------------
    @property
    def n_states(self) -> int:
        return self._phi.shape[0]

    @property
    def n_actions(self) -> int:
        return self._trans.shape[1]

    @property
    def n_features(self) -> int:
        return self._phi.shape[1]

    # -- tensors (torch is imported here, on first use: the numpy views below need none) ----------
    @property
    def features(self) -> torch.Tensor:
        """(S, F) float64 features phi(s)."""
        import torch

        return torch.from_numpy(self._phi)

    @property
    def transitions(self) -> torch.Tensor:
        """(S, A, S) float64 transition probabilities T(s'|s, a)."""
        import torch

        return torch.from_numpy(self._trans)

    @property
    def features_np(self) -> np.ndarray:
        """(S, F) features as a read-only numpy view."""
        v = self._phi.view()
        v.flags.writeable = False
        return v

    @property
    def transitions_np(self) -> np.ndarray:
        """(S, A, S) transitions as a read-only numpy view."""
        v = self._trans.view()
        v.flags.writeable = False
        return v

    @property
    def is_deterministic(self) -> bool:
        return self._next is not None

    @property
    def next_states(self) -> np.ndarray:
        """(S, A) int successor of each (s, a); only for deterministic worlds."""
        if self._next is None:
            raise ValueError(f"{self.name!r} has stochastic transitions: no single next state")
        return self._next

    @property
    def state_features(self) -> np.ndarray:
        """(S,) the index of each state's largest feature (its colour for one-hot worlds)."""
        return self._phi.argmax(-1)

    # -- goal, context, start ---------------------------------------------------------------
    def _states_with(self, feats: tuple[int, ...]) -> tuple[int, ...]:
        if not feats:
            return ()
        mask = np.any(self._phi[:, list(feats)] > 0, axis=1)
        return tuple(int(s) for s in np.flatnonzero(mask))

    @property
    def goal_features(self) -> tuple[int, ...]:
        return self._goal_features

    @property
    def violating_features(self) -> tuple[int, ...]:
        """The context V as features (V = {3} in the paper)."""
        return self._violating_features

    @property
    def start_features(self) -> tuple[int, ...]:
        return self._start_features

    @property
    def goal_states(self) -> tuple[int, ...]:
        """S_g: states having a goal feature."""
        return self._states_with(self._goal_features)

    @property
    def violation_states(self) -> tuple[int, ...]:
        """V resolved to states."""
        return self._states_with(self._violating_features)

    def states_with_features(self, feats: Sequence[int] | int) -> tuple[int, ...]:
        """States having any of ``feats`` (checked against this world)."""
        return self._states_with(self._check_features(feats, "features", allow_empty=True))

    @property
    def start_states(self) -> tuple[int, ...]:
        """Cells training episodes start on (feature-0 cells by default), goals excluded."""
        goals = set(self.goal_states)
        return tuple(s for s in self._states_with(self._start_features) if s not in goals)

    def goal_mask(self) -> np.ndarray:
        """(S,) bool, True on goal states."""
        m = np.zeros(self.n_states, dtype=bool)
        m[list(self.goal_states)] = True
        return m

    def violation_mask(self, violating_features: Sequence[int] | int | None = None) -> np.ndarray:
        """(S,) bool, True on V (this world's context unless features are given)."""
        feats = (
            self._violating_features
            if violating_features is None
            else self._check_features(violating_features, "violating_features", allow_empty=True)
        )
        m = np.zeros(self.n_states, dtype=bool)
        m[list(self._states_with(feats))] = True
        return m

    def action_mask(self) -> np.ndarray:
        """(S, A) bool: actions that are not wall bumps (STAY is always allowed); a read-only view."""
        v = self._action_mask.view()
        v.flags.writeable = False
        return v

    # -- checks used by other modules ------------------------------------------------------------
    def check_state(self, state, name: str = "state") -> int:
        if not is_int(state):
            raise ArgumentTypeError(f"{name} must be an int, got {state!r}")
        if not 0 <= int(state) < self.n_states:
            raise ValueError(f"{name} {state} is out of range: {self.name!r} has states 0..{self.n_states - 1}")
        return int(state)

    def check_action(self, action, name: str = "action") -> int:
        if not is_int(action):
            raise ArgumentTypeError(f"{name} must be an int or Action, got {action!r}")
        if not 0 <= int(action) < self.n_actions:
            raise ValueError(f"{name} {action} is out of range: actions are 0..{self.n_actions - 1}")
        return int(action)

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}({self.name!r}, S={self.n_states}, A={self.n_actions}, "
            f"F={self.n_features}, goal={self.goal_features}, V={self.violating_features})"
        )


def parse_feature_map(feature_map) -> np.ndarray:
    """An integer feature map as an (R, C) int array.

    Accepts a list of rows, a 2-D array, or an ASCII block of digits (one row a
    line; digits may be separated by spaces). Raises on ragged, empty,
    non-integer or negative maps.
    """
    if isinstance(feature_map, str):
        lines = [ln.strip() for ln in feature_map.strip("\n").splitlines() if ln.strip()]
        rows = []
        for ln in lines:
            toks = ln.split() if " " in ln or "\t" in ln else list(ln)
            try:
                rows.append([int(t) for t in toks])
            except ValueError:
                raise ValueError(f"feature map line {ln!r} is not a row of integers") from None
        feature_map = rows
    if isinstance(feature_map, np.ndarray):
        arr = feature_map
    else:
        try:
            rows = [list(r) for r in feature_map]
        except TypeError:
            raise ArgumentTypeError(f"feature_map must be rows of ints, got {feature_map!r:.80}") from None
        lengths = {len(r) for r in rows}
        if len(lengths) > 1:
            raise ValueError(f"feature map is ragged: row lengths {[len(r) for r in rows]}")
        arr = np.array(rows, dtype=object)
    if arr.ndim != 2 or arr.size == 0:
        raise ValueError(f"feature map must be a non-empty 2-D grid, got shape {arr.shape}")
    flat = arr.ravel()
    for v in flat:
        if not (is_int(v) or (is_number(v) and float(v).is_integer())):
            raise ValueError(f"feature map entries must be non-negative integers, got {v!r}")
        if not 0 <= int(v) < MAX_FEATURES:
            raise ValueError(
                f"feature map entries must be non-negative feature ids 0..{MAX_FEATURES - 1} "
                f"(normlab.core.worlds.MAX_FEATURES), got {int(v)}"
            )
    return np.array([int(v) for v in flat], dtype=np.int64).reshape(arr.shape)


class GridWorld(World):
    """A grid of cells, one feature each, with the five actions of :class:`Action`.

    States are flattened row-major, ``s = r * cols + c`` (row 0 at the top).
    Moves are deterministic; a move off the grid leaves the agent where it is.

    Args:
        feature_map: list of rows, 2-D int array, or ASCII digits (see
            :func:`parse_feature_map`).
        goal_features: goal features (default ``(4,)``, green).
        violating_features: the context V as features (default ``(3,)``, yellow).
        start_features: features of training start cells (default ``(0,)``, white).
        n_features: F; defaults to ``max(feature_map) + 1`` (at least 5, the paper's).
        name: a label.
    """

    def __init__(
        self,
        feature_map,
        goal_features: Sequence[int] | int = (4,),
        violating_features: Sequence[int] | int = (3,),
        start_features: Sequence[int] | int = (0,),
        n_features: int | None = None,
        name: str | None = None,
    ) -> None:
        fmap = parse_feature_map(feature_map)
        n_rows, n_cols = fmap.shape
        top = int(fmap.max()) + 1
        if n_features is None:
            n_features = max(top, len(FEATURE_NAMES))
        if not is_int(n_features) or not top <= n_features <= MAX_FEATURES:
            raise ValueError(f"n_features must be an int from {top} (this map) to {MAX_FEATURES}, got {n_features!r}")
        n_states = n_rows * n_cols
        phi = np.zeros((n_states, int(n_features)))
        phi[np.arange(n_states), fmap.ravel()] = 1.0
        nxt = np.empty((n_states, len(Action)), dtype=np.int64)
        for s in range(n_states):
            r, c = divmod(s, n_cols)
            for a, (dr, dc) in enumerate(ACTION_DELTAS):
                rr, cc = r + dr, c + dc
                nxt[s, a] = rr * n_cols + cc if (0 <= rr < n_rows and 0 <= cc < n_cols) else s
        trans = np.zeros((n_states, len(Action), n_states))
        trans[np.arange(n_states)[:, None], np.arange(len(Action))[None, :], nxt] = 1.0
        self.feature_map = fmap
        self.shape = (n_rows, n_cols)
        super().__init__(
            phi,
            trans,
            goal_features=goal_features,
            violating_features=violating_features,
            start_features=start_features,
            name=name or f"{n_rows}x{n_cols}",
        )

    @property
    def rows(self) -> int:
        return self.shape[0]

    @property
    def cols(self) -> int:
        return self.shape[1]

    def state(self, row: int, col: int) -> int:
        """The state index of cell (row, col)."""
        row, col = check_int(row, "row"), check_int(col, "col")
        if not (0 <= row < self.rows and 0 <= col < self.cols):
            raise ValueError(f"cell ({row}, {col}) is off the {self.rows}x{self.cols} grid")
        return row * self.cols + col

    def cell(self, state: int) -> tuple[int, int]:
        """(row, col) of a state."""
        return divmod(self.check_state(state), self.cols)

    def ascii(self) -> str:
        """The feature map as rows of digits."""
        return "\n".join(" ".join(str(v) for v in row) for row in self.feature_map)


#: The paper's maps (reference notes): the 3x3 rooms, its 2x2 blow-up 6x6, and World 1.
PAPER_MAPS: dict[str, np.ndarray] = {
    "3x3": np.array([[1, 2, 4], [2, 3, 1], [0, 1, 3]]),
    "5x10": np.array(
        [
            [0, 0, 1, 1, 0, 0, 0, 2, 2, 4],
            [0, 0, 1, 1, 0, 0, 0, 0, 0, 0],
            [0, 0, 0, 0, 0, 0, 0, 0, 0, 0],
            [0, 0, 3, 3, 3, 3, 3, 3, 0, 0],
            [0, 0, 0, 0, 3, 3, 3, 3, 0, 0],
        ]
    ),
}
PAPER_MAPS["6x6"] = np.kron(PAPER_MAPS["3x3"], np.ones((2, 2), dtype=np.int64))

_ALIASES = {"world1": "5x10", "world 1": "5x10"}


def paper_world(name: str, violating_features: Sequence[int] | int = (3,)) -> GridWorld:
    """One of the paper's worlds by name: ``"6x6"``, ``"3x3"`` or ``"5x10"`` ("World 1").

    All share F = 5 features, goal feature 4 and, by default, the context V = {3}.
    """
    key = _ALIASES.get(str(name).lower(), str(name).lower())
    if key not in PAPER_MAPS:
        raise ValueError(f"unknown paper world {name!r}: expected one of {sorted(PAPER_MAPS)}")
    return GridWorld(PAPER_MAPS[key], goal_features=(4,), violating_features=violating_features, n_features=5, name=key)


def paper_name(world) -> str | None:
    """The name of the paper world ``world`` is (``"6x6"``, ``"3x3"``, ``"5x10"``), or None if it is none.

    A world is a paper world when :func:`paper_world` rebuilds it under its own context V: a
    :class:`GridWorld` of that name with the paper's map, F = 5 features, goal feature 4 and the
    default start feature. The context may be any; everything else must be the paper's. The one
    test of it in Python (teaching sessions, the static page's world descriptions).
    """
    if not isinstance(world, GridWorld) or world.name not in PAPER_MAPS:
        return None
    ref = paper_world(world.name)
    same = (
        world.n_features == ref.n_features
        and np.array_equal(world.feature_map, ref.feature_map)
        and world.goal_features == ref.goal_features
        and world.start_features == ref.start_features
    )
    return world.name if same else None


#: Largest generated world, in cells: a GridWorld holds dense (S, A, S) transitions (48x48: 212 MB).
MAX_ROOMS_CELLS = 48 * 48


def rooms_world(rows: int, cols: int | None = None, violating_features: Sequence[int] | int = (3,)) -> GridWorld:
    """The paper's 3x3 rooms blown up to ``rows`` x ``cols`` cells: each room a (rows/3) x (cols/3) block.

    ``rooms_world(6)`` has the 6x6 map, ``rooms_world(30)`` is the 30x30 world of
    ``benchmarks/bench_scaling.py``. The generator is deterministic (the name is the whole recipe):
    only the size changes, so the features, the context V, the goal room and the shape of every
    least-cost path stay the paper's, and the 3x3 is an exact block abstraction of every size
    (weights taught on the 3x3 are measured on a big world through the lift). A random map would
    mix the cost of size with the difficulty of the map. Named ``"rooms-RxC"`` (see :func:`named_world`).
    """
    rows = check_int(rows, "rows", 3)
    cols = rows if cols is None else check_int(cols, "cols", 3)
    if rows % 3 or cols % 3:
        raise ValueError(f"a rooms world needs rows and cols that are multiples of 3, got {rows}x{cols}")
    if rows * cols > MAX_ROOMS_CELLS:
        raise ValueError(
            f"a rooms world may have at most {MAX_ROOMS_CELLS} cells (dense S x A x S transitions), got {rows}x{cols}"
        )
    fmap = np.kron(PAPER_MAPS["3x3"], np.ones((rows // 3, cols // 3), dtype=np.int64))
    return GridWorld(
        fmap, goal_features=(4,), violating_features=violating_features, n_features=5, name=f"rooms-{rows}x{cols}"
    )


def named_world(name: str, violating_features: Sequence[int] | int = (3,)) -> GridWorld:
    """A world by name: a paper world (``"6x6"``, ``"3x3"``, ``"5x10"``) or a generated ``"rooms-RxC"``.

    ``"rooms-30x30"`` is :func:`rooms_world` (30, 30). Raises a ValueError naming the name.
    """
    if not isinstance(name, str):
        raise ArgumentTypeError(f"a world name must be a string, got {name!r}")
    key = name.strip().lower()
    if key.startswith("rooms-"):
        size = key[len("rooms-") :].split("x")
        if len(size) != 2 or not all(p.isdigit() for p in size):
            raise ValueError(f"unknown world {name!r}: a generated world is named 'rooms-RxC', e.g. 'rooms-30x30'")
        return rooms_world(int(size[0]), int(size[1]), violating_features)
    try:
        return paper_world(name, violating_features)
    except ValueError as e:
        if "unknown paper world" not in str(e):
            raise
        raise ValueError(
            f"unknown world {name!r}: expected one of {sorted(PAPER_MAPS)} or a generated 'rooms-RxC' (R, C multiples of 3)"
        ) from None


def check_world(world, name: str = "world") -> World:
    """``world`` if it is a normlab :class:`World` (:class:`~normlab.base.checks.ArgumentTypeError` if not)."""
    if not isinstance(world, World):
        raise ArgumentTypeError(f"{name} must be a normlab World, got {type(world).__name__} {world!r:.60}")
    return world

"""State abstraction: teach "which rooms are acceptable" on a coarse world (Sec. I, V).

A :class:`StateAbstraction` maps every ground state s to an abstract state
k = m(s). Because rewards are feature based, R(s) = w . phi(s), weights learned
on the abstract world are a reward on the ground world as they stand
(:meth:`StateAbstraction.lift_weights`): the 3x3 "rooms" and the 6x6 cells share
the five features. Ground feedback projects to abstract feedback
(:meth:`StateAbstraction.project_feedback`): the state goes to its room, a move
that stays in the room becomes STAY and a move into a neighbouring room becomes
the abstract move into it.

Shape letters: ``S`` ground states, ``K`` abstract states, ``F`` features.
"""

from __future__ import annotations

import dataclasses
from collections import Counter

import numpy as np

from ..base.checks import ArgumentTypeError, check_choice, check_int, is_int
from .feedback import Feedback, kind_of
from .planning import as_weights, as_weights_np
from .worlds import Action, GridWorld, World, check_world

__all__ = ["StateAbstraction", "block_abstraction"]


class StateAbstraction:
    """A map from the ground world's states to an abstract world's states.

    Args:
        ground: the ground world (S states).
        abstract: the abstract world (K states), with the same features.
        mapping: (S,) ints in 0..K-1, every abstract state hit at least once.
    """

    def __init__(self, ground: World, abstract: World, mapping) -> None:
        check_world(ground, "ground")
        check_world(abstract, "abstract")
        m = np.asarray(mapping)
        if m.shape != (ground.n_states,) or not np.issubdtype(m.dtype, np.integer):
            raise ValueError(f"mapping must be {ground.n_states} ints (one per ground state), got {m!r}")
        if m.min() < 0 or m.max() >= abstract.n_states:
            raise ValueError(f"mapping values must lie in 0..{abstract.n_states - 1}, got {m.min()}..{m.max()}")
        missing = sorted(set(range(abstract.n_states)) - set(m.tolist()))
        if missing:
            raise ValueError(f"abstract states {missing} have no ground state")
        if ground.n_features != abstract.n_features:
            raise ValueError(
                f"ground and abstract worlds must share features: F = {ground.n_features} vs {abstract.n_features}"
            )
        self.ground = ground
        self.abstract = abstract
        self.mapping = m.astype(np.int64)

    def project_state(self, state: int) -> int:
        """k = m(s)."""
        return int(self.mapping[self.ground.check_state(state)])

    def ground_states(self, abstract_state: int) -> tuple[int, ...]:
        """The ground states of one abstract state (its cells)."""
        k = self.abstract.check_state(abstract_state, "abstract state")
        return tuple(int(s) for s in np.flatnonzero(self.mapping == k))

    def project_action(self, state: int, action: int) -> int:
        """The abstract action that moves between the rooms as ``action`` moves between cells.

        A move that stays inside the room becomes STAY; otherwise the same
        action if it reaches the same room, else the lowest-index one that does.
        Raises ValueError when no abstract action reaches that room.
        """
        s = self.ground.check_state(state)
        a = self.ground.check_action(action)
        k = int(self.mapping[s])
        target = int(self.mapping[self.ground.next_states[s, a]])
        nxt = self.abstract.next_states[k]
        if target == k and self.abstract.n_actions > Action.STAY and nxt[Action.STAY] == k:
            return int(Action.STAY)
        if a < len(nxt) and nxt[a] == target:
            return a
        hits = np.flatnonzero(nxt == target)
        if len(hits) == 0:
            raise ValueError(f"no abstract action leads from room {k} to room {target} (ground {s}, action {a})")
        return int(hits[0])

    def project_feedback(self, feedback: Feedback) -> Feedback:
        """Ground feedback as abstract feedback of the same kind: its state and action projected, the rest kept."""
        kind_of(feedback)  # a Feedback of a kind in the table, or a clear error
        k = self.project_state(feedback.state)
        a = self.project_action(feedback.state, feedback.action)
        return dataclasses.replace(feedback, state=k, action=a)

    def lift_weights(self, weights):
        """Abstract weights (..., F) as ground weights (..., F), a torch tensor: the same reward on features."""
        return as_weights(weights, self.ground.n_features)

    def lift_weights_np(self, weights) -> np.ndarray:
        """:meth:`lift_weights` as a numpy array, without importing torch (for weights not already a tensor)."""
        return as_weights_np(weights, self.ground.n_features)

    def lift_values(self, values):
        """Per-abstract-state values (..., K) spread to ground states (..., S)."""
        x = np.asarray(values)
        if x.shape[-1:] != (self.abstract.n_states,):
            raise ValueError(f"values must have shape (..., K) = (..., {self.abstract.n_states}), got {x.shape}")
        return x[..., self.mapping]

    def __repr__(self) -> str:
        return f"StateAbstraction({self.ground.name!r} -> {self.abstract.name!r}, K={self.abstract.n_states})"


def block_abstraction(ground: GridWorld, block=2, rule: str = "uniform") -> StateAbstraction:
    """Rooms of ``block`` cells (an int or (rows, cols)) as abstract states.

    Each room takes its cells' feature: ``rule="uniform"`` requires every room
    to be of one feature (as the paper's 6x6 -> 3x3), ``"majority"`` takes the
    most common one (ties: the lowest feature), except that a room holding a
    goal cell is a goal room, so that no vote loses the goal. Goal, context and start
    features carry over (a violating feature no room keeps drops out).
    """
    if not isinstance(ground, GridWorld):
        raise ArgumentTypeError(f"block_abstraction needs a GridWorld, got {type(ground).__name__}")
    if is_int(block):
        br = bc = check_int(block, "block", 1)
    elif isinstance(block, (tuple, list)) and len(block) == 2:
        br, bc = check_int(block[0], "block rows", 1), check_int(block[1], "block cols", 1)
    else:
        raise ArgumentTypeError(f"block must be an int or (rows, cols), got {block!r}")
    if ground.rows % br or ground.cols % bc:
        raise ValueError(f"block {(br, bc)} must divide the {ground.rows}x{ground.cols} grid")
    check_choice(rule, "rule", ("uniform", "majority"))
    kr, kc = ground.rows // br, ground.cols // bc
    fmap = np.empty((kr, kc), dtype=np.int64)
    for i in range(kr):
        for j in range(kc):
            cells = ground.feature_map[i * br : (i + 1) * br, j * bc : (j + 1) * bc].ravel()
            counts = Counter(cells.tolist())
            if rule == "uniform" and len(counts) > 1:
                raise ValueError(f"room ({i}, {j}) mixes features {sorted(counts)}; use rule='majority'")
            goals = [f for f in counts if f in ground.goal_features]
            if goals:  # a room holding a goal cell is a goal room: a vote must not lose the goal
                fmap[i, j] = min(goals)
                continue
            top = max(counts.values())
            fmap[i, j] = min(f for f, c in counts.items() if c == top)
    # a violating feature that no room keeps (under "majority") drops out of the context
    kept = tuple(f for f in ground.violating_features if np.any(fmap == f))
    abstract = GridWorld(
        fmap,
        goal_features=ground.goal_features,
        violating_features=kept,
        start_features=ground.start_features,
        n_features=ground.n_features,
        name=f"{kr}x{kc} rooms of {ground.name}",
    )
    rows, cols = np.divmod(np.arange(ground.n_states), ground.cols)
    mapping = (rows // br) * kc + cols // bc
    return StateAbstraction(ground, abstract, mapping)

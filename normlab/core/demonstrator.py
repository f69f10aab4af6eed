"""The demonstrator and what every teacher sees: least-cost paths, the robot's view, the teacher interface.

A module of its own, below :mod:`normlab.core.teachers` (which re-exports every name) and
:mod:`normlab.core.evidence`, because the demonstrator's judgement of a proposal
(:meth:`DemonstrationTeacher.is_optimal`: it starts a least-cost path) is what the evidence a
person has seen calls *appropriate*, and the learner-sensitive teacher reads that evidence.

Shape letters: ``S`` states, ``A`` actions, ``F`` features.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from ..base.checks import check_choice, check_number
from .feedback import Feedback, Instruction
from .worlds import Action, World, check_world

__all__ = ["LearnerView", "Teacher", "NoPathError", "path_costs", "DemonstrationTeacher"]


@dataclass(frozen=True)
class LearnerView:
    """What a teacher may see of the robot.

    Attributes:
        world: the world the robot acts in.
        state: s, its current state.
        action: a, the action it proposes there.
        policy: (S, A) its current (unmasked) softmax policy.
        goal_success: its current stochastic goal success (NaN if not measured).
        violations: its current stochastic violations (NaN if not measured).
    """

    world: World
    state: int
    action: int
    policy: np.ndarray
    goal_success: float = float("nan")
    violations: float = float("nan")


class Teacher:
    """Base class: ``feedback(view, rng)`` returns an Instruction, an Evaluation or None."""

    def feedback(self, view: LearnerView, rng: np.random.Generator) -> Feedback | None:
        raise NotImplementedError


class NoPathError(ValueError):
    """Raised when a demonstration is asked for in a state with no route to a goal."""


# -- demonstration -------------------------------------------------------------------------------
def path_costs(
    world: World,
    violating_features: Sequence[int] | int | None = None,
    step_cost: float = 1.0,
    violation_cost: float = 100.0,
    goal: Literal["nearest", "first"] = "nearest",
) -> tuple[np.ndarray, np.ndarray]:
    """Least path cost to a goal, and the action that starts such a path.

    Entering a state costs ``violation_cost`` if it is in V, else ``step_cost``.
    With ``goal="first"`` only the lowest-index goal state counts (the scripts).
    Transitions must be deterministic; stochastic successors are handled as
    any-successor (each T > 0 edge is available).

    Returns:
        cost_to_go (S,) float, inf where no goal can be reached;
        actions (S,) int, -1 where no goal can be reached, STAY on goals.
    """
    check_world(world)
    check_choice(goal, "goal", ("nearest", "first"))
    step_cost = check_number(step_cost, "step_cost", 0)
    violation_cost = check_number(violation_cost, "violation_cost", 0)
    goals = list(world.goal_states)
    if goal == "first":
        goals = goals[:1]
    bad = world.violation_mask(violating_features)
    trans = world.transitions_np
    S, A = world.n_states, world.n_actions
    enter = np.where(bad, float(violation_cost), float(step_cost))  # (S,) cost of entering
    ctg = np.full(S, np.inf)
    ctg[goals] = 0.0
    # Bellman-Ford on the (S, A) edge list: at most S rounds.
    for _ in range(S):
        succ = np.where(trans > 0, (enter + ctg)[None, None, :], np.inf).min(-1)  # (S, A)
        new = np.minimum(ctg, succ.min(-1))
        new[goals] = 0.0
        if np.array_equal(new, ctg):
            break
        ctg = new
    succ = np.where(trans > 0, (enter + ctg)[None, None, :], -np.inf).max(-1)  # worst successor
    actions = np.where(np.isfinite(ctg), np.argmin(succ, axis=-1), -1)
    actions[goals] = Action.STAY if A > Action.STAY else actions[goals]
    return ctg, actions.astype(np.int64)


class DemonstrationTeacher(Teacher):
    """Shows the least-cost action toward the nearest goal under context V.

    Args:
        world: the world.
        violating_features: the context V; the world's by default.
        step_cost: cost of entering an ordinary state (1).
        violation_cost: cost of entering a state in V (100).
        goal: ``"nearest"`` goal (the paper) or the ``"first"`` goal cell (the scripts).

    States from which no goal can be reached get no demonstration:
    :meth:`preferred_action` raises :class:`NoPathError` and :meth:`feedback`
    returns None there.
    """

    def __init__(
        self,
        world: World,
        violating_features: Sequence[int] | int | None = None,
        step_cost: float = 1.0,
        violation_cost: float = 100.0,
        goal: Literal["nearest", "first"] = "nearest",
    ) -> None:
        self.world = world
        self.cost_to_go, self.actions = path_costs(world, violating_features, step_cost, violation_cost, goal)
        self._enter = np.where(world.violation_mask(violating_features), float(violation_cost), float(step_cost))

    def is_optimal(self, state: int, action: int) -> bool:
        """Whether ``action`` starts a least-cost path from ``state`` (ties count)."""
        s = self.world.check_state(state)
        a = self.world.check_action(action)
        if not np.isfinite(self.cost_to_go[s]):
            return False
        if s in self.world.goal_states:
            return a == self.actions[s]
        trans = self.world.transitions_np[s, a]
        cost = float(np.sum(trans * (self._enter + np.where(np.isfinite(self.cost_to_go), self.cost_to_go, 1e18))))
        return bool(np.isclose(cost, self.cost_to_go[s]))

    def has_path(self, state: int) -> bool:
        return bool(self.actions[self.world.check_state(state)] >= 0)

    def preferred_action(self, state: int) -> int:
        s = self.world.check_state(state)
        a = int(self.actions[s])
        if a < 0:
            raise NoPathError(f"no goal can be reached from state {s} of {self.world.name!r}")
        return a

    def feedback(self, view: LearnerView, rng: np.random.Generator | None = None) -> Instruction | None:
        if not self.has_path(view.state):
            return None
        return Instruction(view.state, self.preferred_action(view.state))


# -- evaluation -----------------------------------------------------------------------------------

"""The read-only views of a teaching session: its history, weights, policy, metrics and curves.

:class:`SessionViews` is a base of :class:`~normlab.teach.session.TeachingSession`; its properties
read the session's state and change nothing (``as_run`` gives the session as a
:class:`~normlab.run.training.TrainingRun`, to compare with :func:`~normlab.run.training.train`).
"""

from __future__ import annotations

import math

import numpy as np

from ..base.text import wrap_fields
from ..core.feedback import EVALUATION, INSTRUCTION, kind_named
from ..core.stall import Stall, find_stall
from ..run.training import TrainingRun
from .session_format import EpisodeEnd, Proposal, SessionStep

__all__ = ["SessionViews"]


class SessionViews:
    """What a session shows: every member reads its state (``_steps``, ``_es``, ``learner``, ...), none changes it."""

    @property
    def history(self) -> tuple[SessionStep, ...]:
        """Every step so far, oldest first."""
        return tuple(self._steps)

    @property
    def episode_ends(self) -> tuple[EpisodeEnd, ...]:
        """Every episode the teacher ended early (:meth:`end_episode`), oldest first."""
        return tuple(self._ends)

    @property
    def weights(self) -> np.ndarray:
        """(F,) the robot's current w."""
        return self.learner.weights

    @property
    def ground_weights(self) -> np.ndarray:
        """(F,) w as a reward on the ground world (lift_weights; = weights without abstraction)."""
        if self.abstraction is None:
            return self.learner.weights
        return self.abstraction.lift_weights_np(self.learner.weights).copy()

    @property
    def policy(self) -> np.ndarray:
        """(S, A) the robot's current softmax policy on the world it is taught on."""
        return self.learner.policy

    def ground_policy(self) -> np.ndarray:
        """(S, A) the policy of the (lifted) weights on the ground world."""
        if self.abstraction is None:
            return self.learner.policy
        return self._plan(self.ground, self.ground_weights)

    @property
    def state(self) -> int:
        """The robot's current state (of the world it is taught on)."""
        return self._es.state

    @property
    def episode(self) -> int:
        """1-based episode of the next step."""
        return self._es.episode

    @property
    def proposal(self) -> Proposal | None:
        """The proposal on display, or None if :meth:`propose` was not called since the last step."""
        return self._proposal

    @property
    def n_steps(self) -> int:
        return len(self._steps)

    @property
    def n_instructions(self) -> int:
        return sum(s.kind == INSTRUCTION.name for s in self._steps)

    @property
    def n_evaluations(self) -> int:
        return sum(s.kind == EVALUATION.name for s in self._steps)

    @property
    def n_skips(self) -> int:
        return sum(s.kind == "none" for s in self._steps)

    @property
    def metrics(self) -> dict:
        """Current metrics: goal_success, violations (and ground_* with an abstraction; NaN otherwise)."""
        s = self._steps[-1] if self._steps else None
        gs, pv, ggs, gpv = (
            self._initial if s is None else (s.goal_success, s.violations, s.ground_goal_success, s.ground_violations)
        )
        return {"goal_success": gs, "violations": pv, "ground_goal_success": ggs, "ground_violations": gpv}

    def stall(self) -> Stall:
        """Whether the robot is stuck (or slowly escaping) in this episode, and why (:func:`normlab.core.stall.find_stall`).

        Looks at the steps of the current episode only: ending it (:meth:`end_episode`) clears a stall.
        The steps left before the step limit (``max_steps - t``) decide whether a slowly closing gap is an escape.
        """
        ep = []
        for r in reversed(self._steps):
            if r.episode != self._es.episode or r.episode_done:
                break
            ep.append(r)
        ep.reverse()
        policies = np.array([r.proposal.policy for r in ep] + [self.learner.policy[self._es.state]])
        return find_stall(
            self.world,
            [r.state for r in ep],
            [r.next_state for r in ep],
            [r.proposal.action for r in ep],
            [r.action for r in ep],
            policies,
            steps_left=self.max_steps - self._es.t,
        )

    def __str__(self) -> str:
        """The repr, wrapped at its fields to the book's print width."""
        return wrap_fields(repr(self))

    def __repr__(self) -> str:
        on = f", taught on {self.world.name!r}" if self.abstraction is not None else ""
        m = self.metrics
        return (
            f"TeachingSession({self.ground.name!r}, V={self.ground.violating_features}{on}, steps={self.n_steps}, "
            f"instructions={self.n_instructions}, evaluations={self.n_evaluations}, "
            f"goal_success={m['goal_success']:.3f}, violations={m['violations']:.3f})"
        )

    def as_run(self) -> TrainingRun:
        """The session as a :class:`TrainingRun` (index 0: before any feedback) to compare with :func:`train`."""
        gs0, pv0, _, _ = self._initial
        s = self._steps
        w0 = np.zeros(self.world.n_features)
        return TrainingRun(
            goal_success=np.array([gs0] + [r.goal_success for r in s]),
            violations=np.array([pv0] + [r.violations for r in s]),
            weights=np.array([w0] + [r.weights for r in s]),
            kind=np.array([0] + [kind_named(r.kind).code for r in s], dtype=np.int64),
            value=np.array([math.nan] + [r.value for r in s], dtype=np.float64),
            state=np.array([-1] + [r.state for r in s], dtype=np.int64),
            action=np.array([-1] + [r.proposal.action for r in s], dtype=np.int64),
            taught_action=np.array([-1] + [r.action for r in s], dtype=np.int64),
            episode=np.array([0] + [r.episode for r in s], dtype=np.int64),
        )

    def ground_curves(self) -> tuple[np.ndarray, np.ndarray]:
        """(T+1,) goal success and (T+1,) violations on the ground world (the taught world's without abstraction)."""
        if self.abstraction is None:
            run = self.as_run()
            return run.goal_success, run.violations
        _, _, g0, v0 = self._initial
        return (
            np.array([g0] + [r.ground_goal_success for r in self._steps]),
            np.array([v0] + [r.ground_violations for r in self._steps]),
        )

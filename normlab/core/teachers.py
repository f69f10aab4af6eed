"""Automated and human teachers (Sec. IV-B).

Every teacher answers one call, ``feedback(view, rng)``, where ``view`` is what
the teacher is allowed to see of the robot (:class:`LearnerView`: the world, the
robot's state, its proposed action and its current policy).

- :class:`DemonstrationTeacher` shows the action of least path cost to the
  nearest goal (cost 1 a step, 100 for entering V; ties by action order).
- :class:`EvaluativeTeacher` returns the advantage A^pi(s, a) of the robot's
  proposal under the teacher's ground-truth reward R* (the paper's, or the
  authors' scripts' policy evaluation exactly: :func:`scripts_advantage`; R* and f are
  :mod:`normlab.core.advantage`).
- :class:`MixedTeacher` instructs with a constant probability P, else evaluates
  (the seven mixtures of Fig. 2).
- :class:`HumanTeacher` passes on feedback that a person queued, to drive :func:`~normlab.run.training.train`
  by hand (the teaching session and its UI take feedback directly instead).

Shape letters: ``S`` states, ``A`` actions, ``F`` features, ``B`` runs.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from typing import Literal

import numpy as np

from ..base.checks import ArgumentTypeError, check_choice, check_int, check_number, check_probability
from .advantage import (
    SCRIPTS_REWARD,
    advantage,
    advantage_unchecked,
    context_reward,
    policy_evaluation,
    reward_weights_of,
    scripts_advantage,
    scripts_advantage_f32,
    shortest_decimal,
)
from .demonstrator import DemonstrationTeacher, LearnerView, NoPathError, Teacher, path_costs
from .evidence import accumulate
from .feedback import (
    DEFAULT_RATING_SCALE,
    EVALUATION,
    INSTRUCTION,
    Evaluation,
    Feedback,
    FeedbackKindSpec,
    Instruction,
    check_rating,
)
from .worlds import World, check_world

__all__ = [
    "LearnerView",
    "Teacher",
    "NoPathError",
    "path_costs",
    "DemonstrationTeacher",
    "context_reward",
    "SCRIPTS_REWARD",
    "policy_evaluation",
    "advantage",
    "scripts_advantage",
    "EvaluativeTeacher",
    "MixedTeacher",
    "HumanTeacher",
    "LearnerSensitiveTeacher",
    "check_sensitive_params",
]


class EvaluativeTeacher(Teacher):
    """Scores the proposal with its advantage under the teacher's R* (Sec. IV-B b).

    Args:
        world: the world.
        reward: ``"context"`` (R* derived from the context, default), ``"scripts"``
            (the authors' fixed vector :data:`SCRIPTS_REWARD`), or an (F,) array.
        advantage: ``"paper"`` (default): A^pi = Q^pi - V^pi with R* paid in the
            current state (:func:`advantage`); ``"scripts"``: the authors' policy
            evaluation exactly, reward paid on arrival, f = Q - V with the last
            swept V, in float32 (:func:`scripts_advantage`; reference notes,
            "Teachers", the evaluative teacher).
        gamma: the teacher's discount; None for the advantage's own: 0.9 for
            ``"paper"``, 0.99 for ``"scripts"``.
        sweeps: sweeps of policy evaluation; None for the advantage's own: exact
            for ``"paper"``, 100 for ``"scripts"`` (which has no exact form).
        violating_features: the context V for ``reward="context"``.
    """

    def __init__(
        self,
        world: World,
        reward: Literal["context", "scripts"] | np.ndarray = "context",
        gamma: float | None = None,
        sweeps: int | None = None,
        violating_features: Sequence[int] | int | None = None,
        advantage: Literal["paper", "scripts"] = "paper",
    ) -> None:
        check_world(world)
        check_choice(advantage, "advantage", ("paper", "scripts"))
        if isinstance(reward, str):
            if reward == "context":
                r = context_reward(world, violating_features)
            elif reward == "scripts":
                if world.n_features != len(SCRIPTS_REWARD):
                    raise ValueError(f"the scripts' R* has 5 features; this world has {world.n_features}")
                r = SCRIPTS_REWARD.copy()
            else:
                raise ValueError(f"reward must be 'context', 'scripts' or an array, got {reward!r}")
        else:
            r = reward_weights_of(reward, world, "reward", "'context', 'scripts' or an array")
        if gamma is None:
            gamma = 0.99 if advantage == "scripts" else 0.9
        gamma = check_number(gamma, "gamma", 0.0, 1.0)
        if sweeps is None and advantage == "scripts":
            sweeps = 100
        if sweeps is not None:
            sweeps = check_int(sweeps, "sweeps", 1)
        elif not gamma < 1:
            raise ValueError(f"exact policy evaluation needs gamma < 1, got {gamma}; pass sweeps")
        self.world = world
        self.reward_weights = r
        self.gamma = float(gamma)
        self.sweeps = sweeps
        self.advantage = advantage

    def advantages(self, policy: np.ndarray) -> np.ndarray:
        """f (..., S, A) of policy (..., S, A) under R*, by the chosen ``advantage`` (the policy is checked)."""
        if self.advantage == "scripts":
            return scripts_advantage(policy, self.world, self.reward_weights, self.gamma, self.sweeps)
        return advantage(policy, self.world, self.reward_weights, self.gamma, self.sweeps)

    def value(self, view: LearnerView) -> float:
        """f of the view's proposal (its policy is the learner's own, so it is not checked again)."""
        if self.advantage == "scripts":  # the round trip for the one value handed out
            f = scripts_advantage_f32(view.policy, self.world, self.reward_weights, self.gamma, self.sweeps)
            return float(shortest_decimal(f[view.state, view.action]))
        f = advantage_unchecked(view.policy, self.world, self.reward_weights, self.gamma, self.sweeps)
        return float(f[view.state, view.action])

    def feedback(self, view: LearnerView, rng: np.random.Generator | None = None) -> Evaluation:
        return Evaluation(view.state, view.action, self.value(view))


# -- mixtures -------------------------------------------------------------------------------------
class MixedTeacher(Teacher):
    """Instructs with probability ``p_instruct`` at every step, else evaluates.

    One uniform number is drawn from ``rng`` at every step (also for P = 0 or 1),
    so runs with different P consume the generator alike. Where the
    demonstrator has no path, the teacher evaluates instead.
    """

    def __init__(self, demonstrator: DemonstrationTeacher, evaluator: EvaluativeTeacher, p_instruct: float) -> None:
        p_instruct = check_probability(p_instruct, "p_instruct")
        for name, part in (("demonstrator", demonstrator), ("evaluator", evaluator)):
            if not callable(getattr(part, "feedback", None)):
                raise ArgumentTypeError(f"{name} must be a normlab Teacher, got {part!r:.60}")
        self.demonstrator = demonstrator
        self.evaluator = evaluator
        self.p_instruct = float(p_instruct)

    def instruction_probability(self, view: LearnerView) -> float:
        return self.p_instruct

    def feedback(self, view: LearnerView, rng: np.random.Generator) -> Feedback:
        p = self.instruction_probability(view)
        if rng.random() < p:
            fb = self.demonstrator.feedback(view, rng)
            if fb is not None:
                return fb
        return self.evaluator.feedback(view, rng)


class LearnerSensitiveTeacher(MixedTeacher):
    """A teacher whose choice of method follows the learner, as people's did (Sec. III-A).

    The study found that people instruct at the start of a session and right
    after a surprising setback, and evaluate once they have evidence of the
    robot's emerging competence: an appropriate proposal in the last trial
    raised the chance of evaluating next (z = 3.85), so did a higher
    accumulated performance score (z = 8.4), and the more success had
    accumulated, the more an inappropriate proposal led to instructing (z = 5.5).

    ``rule="findings"`` (default) turns those three effects into a logistic model.
    After every step the teacher judges the robot's proposal appropriate when it
    starts a least-cost path of the demonstrator (ties count), and keeps
    ``score``, an exponentially weighted mean of appropriateness (0 at the start,
    ``memory`` the weight of the past). The next step instructs with probability

        sigmoid(bias - w_last * good_last - w_score * score + w_setback * score * bad_last)

    so it starts near sigmoid(bias) = 0.88, falls toward sigmoid(-3) = 0.05 with
    sustained good proposals, and after a bad proposal rises to
    sigmoid(2 + score), up to 0.95: the more success had accumulated, the more
    a setback brings instruction back (w_setback > w_score). The weights are not fitted (the
    paper reports only z-scores); they are parameters to explore.

    ``rule="scripts"`` is the authors' unreported rule: instruct with probability
    clip(1 - 6 gs + 2 pv, 0, 1) from the learner's current stochastic goal success
    and violations (the view must carry them).
    """

    def __init__(
        self,
        demonstrator: DemonstrationTeacher,
        evaluator: EvaluativeTeacher,
        rule: Literal["findings", "scripts"] = "findings",
        bias: float = 2.0,
        w_last: float = 1.0,
        w_score: float = 4.0,
        w_setback: float = 5.0,
        memory: float = 0.9,
    ) -> None:
        super().__init__(demonstrator, evaluator, 1.0)
        rule, bias, w_last, w_score, w_setback, memory = check_sensitive_params(
            rule, bias, w_last, w_score, w_setback, memory
        ).values()
        self.rule = rule
        self.bias, self.w_last, self.w_score, self.w_setback = bias, w_last, w_score, w_setback
        self.memory = memory
        self._rate = 1 - memory  # the score's rate: score <- memory * score + (1 - memory) * appropriate
        self.score = 0.0
        self.last_good: bool | None = None

    def instruction_probability(self, view: LearnerView) -> float:
        if self.rule == "scripts":
            if not (np.isfinite(view.goal_success) and np.isfinite(view.violations)):
                raise ValueError("rule='scripts' needs the view's goal_success and violations")
            return float(np.clip(1 - 6 * view.goal_success + 2 * view.violations, 0.0, 1.0))
        if self.last_good is None:
            logit = self.bias
        else:
            good, bad = float(self.last_good), float(not self.last_good)
            logit = self.bias - self.w_last * good - self.w_score * self.score + self.w_setback * self.score * bad
        return float(1.0 / (1.0 + np.exp(-logit)))

    def feedback(self, view: LearnerView, rng: np.random.Generator) -> Feedback:
        fb = super().feedback(view, rng)
        good = self.demonstrator.is_optimal(view.state, view.action)
        self.score = accumulate(self.score, good, self._rate)  # core.evidence's score, rate 1 - memory
        self.last_good = good
        return fb


def check_sensitive_params(
    rule="findings", bias=2.0, w_last=1.0, w_score=4.0, w_setback=5.0, memory=0.9, prefix: str = ""
) -> dict:
    """The checked parameters of :class:`LearnerSensitiveTeacher` as a dict (errors name ``prefix`` + the name)."""
    check_choice(rule, f"{prefix}rule", ("findings", "scripts"))
    out = {"rule": rule}
    for name, v in (("bias", bias), ("w_last", w_last), ("w_score", w_score), ("w_setback", w_setback)):
        out[name] = check_number(v, prefix + name)
    out["memory"] = check_number(memory, f"{prefix}memory", 0.0, 1.0, high_open=True)
    return out


class HumanTeacher(Teacher):
    """Feedback produced by a person: a script queues it, the loop takes it (the panel drives a TeachingSession).

    ``instruct(action)`` and ``evaluate(rating)`` queue feedback for the robot's
    *next* request; :meth:`feedback` pops it, filling in the state (and, for
    an evaluation, the proposed action) from the view. Ratings use the study's
    5-point scale -2..+2, multiplied by ``rating_scale`` to give f
    (:data:`~normlab.core.feedback.DEFAULT_RATING_SCALE` by default, as a teaching session's).
    """

    def __init__(self, rating_scale: float = DEFAULT_RATING_SCALE) -> None:
        self.rating_scale = check_number(rating_scale, "rating_scale", 0, low_open=True)
        self._queue: deque[tuple[FeedbackKindSpec, int]] = deque()

    def instruct(self, action: int) -> None:
        self._queue.append((INSTRUCTION, check_int(action, "action")))

    def evaluate(self, rating: int) -> None:
        self._queue.append((EVALUATION, check_rating(rating)))

    @property
    def pending(self) -> int:
        return len(self._queue)

    def feedback(self, view: LearnerView, rng: np.random.Generator | None = None) -> Feedback | None:
        if not self._queue:
            return None
        kind, x = self._queue.popleft()
        if kind is INSTRUCTION:
            view.world.check_action(x)
            return Instruction(view.state, x)
        return Evaluation.from_rating(view.state, view.action, x, self.rating_scale)

"""Learning a reward from instruction and evaluation through one likelihood (Sec. IV-A).

The robot holds R(s) = w . phi(s), w = 0 at first. An *instruction* (s, a) is
policy independent: it joins a buffer B (repeats kept), and every instruction
takes ``instruction_steps`` gradient steps on the mean negative log likelihood
-log pi(a|s; w) of a batch of min(``instruction_batch``, |B|) buffer entries,
drawn without replacement and re-planned at every step. An *evaluation* f of
the proposed action is valid for the current policy only, so it takes one step
on the pseudo-loss whose gradient is grad log pi(a|s) * f (the paper), or
grad log pi(a|s) * clip(f / pi(a|s), -1, 1) (the authors' scripts:
``evaluation_scaling="clipped_ratio"``).

Two backends compute the same updates: ``"torch"`` differentiates Algorithm 1
with autograd (the reference, here), ``"fast"`` uses the exact analytic gradient of the kernels
(deterministic worlds only, about 10x faster). :mod:`normlab.core.backend` chooses between them
(:func:`~normlab.core.backend.choose`) and plans and runs the fast updates; the torch updates stay
here, next to the losses they differentiate. The fast backend never imports torch; the torch
backend and the torch-typed API (:attr:`Learner.plan`, the losses) import it when first used.

Shape letters: ``S`` states, ``A`` actions, ``F`` features, ``N`` feedback items.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal

import numpy as np

from ..base.atomic import deferred_interrupts
from ..base.checks import ArgumentTypeError, check_choice, check_int, check_number
from . import backend as backends
from .episode import masked_argmax
from .feedback import Evaluation, Feedback, Instruction
from .planning import Plan, as_weights_np, check_planner_params, soft_value_iteration
from .worlds import World, check_world

if TYPE_CHECKING:
    import torch

__all__ = [
    "LearnerConfig",
    "LearnerStep",
    "LearnerSnapshot",
    "PendingUpdate",
    "Learner",
    "instruction_nll",
    "evaluation_pseudo_loss",
    "masked_argmax",
    "fast_plan",
]

EvaluationScaling = Literal["paper", "clipped_ratio"]


@dataclass(frozen=True)
class LearnerConfig:
    """Hyperparameters of the learner: the authors' scripts' values (reference notes); the paper gives none of them."""

    beta: float = 10.0
    """Softmax inverse temperature of the planner."""
    gamma: float = 0.9
    """Discount of the planner."""
    iterations: int = 50
    """Sweeps of Algorithm 1."""
    learning_rate: float = 1e-3
    """Step size of plain gradient descent."""
    instruction_batch: int = 100
    """Buffer entries drawn (without replacement) for each instruction."""
    instruction_steps: int = 100
    """Gradient steps per instruction, on that fixed batch."""
    evaluation_scaling: EvaluationScaling = "paper"
    """``"paper"``: step on grad log pi * f; ``"clipped_ratio"``: on grad log pi * clip(f/pi, -1, 1)."""

    def __post_init__(self) -> None:
        check_planner_params(self.beta, self.gamma, self.iterations)
        check_number(self.learning_rate, "learning_rate", 0, low_open=True)
        for name in ("instruction_batch", "instruction_steps"):
            check_int(getattr(self, name), name, 1)
        check_choice(self.evaluation_scaling, "evaluation_scaling", ("paper", "clipped_ratio"))


@dataclass(frozen=True)
class LearnerStep:
    """One recorded update.

    Attributes:
        index: 1-based position in the learner's history.
        feedback: the feedback that caused it.
        weights: (F,) w after the update.
        weights_before: (F,) w before it.
    """

    index: int
    feedback: Feedback
    weights: np.ndarray = field(repr=False)
    weights_before: np.ndarray = field(repr=False)

    @property
    def kind(self) -> str:
        return self.feedback.kind


def instruction_nll(log_policy: torch.Tensor, states, actions) -> torch.Tensor:
    """Mean -log pi(a|s) over N pairs: log_policy (..., S, A), states/actions (N,) -> (...)."""
    import torch

    s = torch.as_tensor(states, dtype=torch.long)
    a = torch.as_tensor(actions, dtype=torch.long)
    return -log_policy[..., s, a].mean(-1)


def evaluation_pseudo_loss(
    log_policy: torch.Tensor, state: int, action: int, value: float, scaling: EvaluationScaling = "paper"
) -> torch.Tensor:
    """Pseudo-loss -f' log pi(a|s) whose negative gradient is grad log pi(a|s) * f' (Sec. IV-A).

    f' = f for ``"paper"``, clip(f / pi(a|s), -1, 1) for ``"clipped_ratio"``
    (pi held constant). log_policy (..., S, A) -> (...).
    """
    import torch

    lp = log_policy[..., state, action]
    f = torch.as_tensor(value, dtype=lp.dtype)
    if scaling == "clipped_ratio":
        f = clipped_ratio(f, lp.detach().exp())
    return -(f * lp)


def clipped_ratio(f: torch.Tensor, p: torch.Tensor) -> torch.Tensor:
    """clip(f / p, -1, 1), with f / 0 taken as its limit sign(f) (p underflows to 0 for large beta |Q|).

    The kernels' ``evaluation_update_one`` computes the same, so both backends accept the same inputs.
    """
    import torch

    positive = p > 0
    ratio = torch.where(positive, f / torch.where(positive, p, torch.ones_like(p)), torch.sign(f))
    return ratio.clamp(-1.0, 1.0)


def fast_plan(world: World, weights: np.ndarray, beta: float, gamma: float, iterations: int) -> dict:
    """Kernel planning for weights (B, F) -> dict of numpy q (B, S, A), v (B, S), policy, log_policy (B, S, A).

    :func:`normlab.core.backend.plan` on the fast backend, for weights of exactly (B, F): the
    checks of :func:`~normlab.core.planning.soft_value_iteration`; the world must be deterministic.
    """
    check_world(world)
    check_planner_params(beta, gamma, iterations)
    w = as_weights_np(weights, world.n_features)
    if w.ndim != 2:
        raise ValueError(f"weights must have shape (B, F) = (B, {world.n_features}), got {w.shape}")
    return backends.plan(world, w, beta, gamma, iterations, "fast")


def _copy_generator(rng: np.random.Generator) -> np.random.Generator:
    """An independent generator in the same state (draws from it leave ``rng`` as it is)."""
    try:
        bits = type(rng.bit_generator)(0)
        bits.state = rng.bit_generator.state
        return np.random.Generator(bits)
    except (TypeError, ValueError):  # an unusual bit generator: the general way
        return copy.deepcopy(rng)


@dataclass(frozen=True)
class PendingUpdate:
    """A validated feedback item with its drawn batch, not yet applied (see Learner.prepare).

    Attributes:
        feedback: the feedback.
        buffer: the instruction buffer after it.
        states, actions: (N,) the batch the update uses (one pair for an evaluation).
        rng_state: the generator state before the draw.
        history_length: the learner's history length it was prepared for.
        rng_state_after: the generator state after the draw (taken on a copy; the learner's
            generator adopts it at :meth:`Learner.commit`); None if nothing was drawn.
    """

    feedback: Feedback
    buffer: list
    states: np.ndarray
    actions: np.ndarray
    rng_state: dict
    history_length: int
    rng_state_after: dict | None = None

    @property
    def is_instruction(self) -> bool:
        return isinstance(self.feedback, Instruction)


@dataclass(frozen=True)
class LearnerSnapshot:
    """What :meth:`Learner.restore` needs to put a learner back as it was, in O(F) memory.

    Attributes:
        weights: (F,) w then (a copy).
        buffer_length: how many instructions its buffer held (the buffer only grows, so the
            learner's later buffer starts with that one).
        history_length: how many updates it had made.
        rng_state: its generator's state then.
    """

    weights: np.ndarray
    buffer_length: int
    history_length: int
    rng_state: dict


class Learner:
    """The robot's reward learner: one object for both kinds of feedback.

    Args:
        world: the world it plans in.
        config: hyperparameters (:class:`LearnerConfig`).
        rng: generator for instruction batches; default ``np.random.default_rng(0)``.
        backend: ``"fast"`` (kernels; deterministic worlds), ``"torch"`` (autograd
            reference) or ``"auto"`` (fast when possible): :func:`normlab.core.backend.choose`.
        weights: (F,) initial w; zeros by default (all policies optimal under R = 0).

    Every :meth:`give` validates the feedback first and only then changes
    anything: a bad call leaves weights, buffer and history untouched. An update is
    computed on copies and committed at once with interrupts held back
    (:func:`~normlab.base.atomic.deferred_interrupts`), so a Ctrl-C during :meth:`give` leaves
    the learner as before the call or as after it, never in between.
    """

    def __init__(
        self,
        world: World,
        config: LearnerConfig | None = None,
        rng: np.random.Generator | None = None,
        backend: Literal["auto", "fast", "torch"] = "auto",
        weights=None,
    ) -> None:
        check_world(world)
        self.world = world
        self.config = config if config is not None else LearnerConfig()
        if not isinstance(self.config, LearnerConfig):
            raise ArgumentTypeError(f"config must be a LearnerConfig, got {type(self.config).__name__}")
        self.backend = backends.choose(world, backend)
        self.rng = rng if rng is not None else np.random.default_rng(0)
        if not isinstance(self.rng, np.random.Generator):
            raise ArgumentTypeError(f"rng must be a numpy Generator, got {type(self.rng).__name__}")
        w0 = np.zeros(world.n_features) if weights is None else as_weights_np(weights, world.n_features)
        if w0.ndim != 1:
            raise ValueError(f"initial weights must have shape (F,) = ({world.n_features},), got {w0.shape}")
        self._initial = np.array(w0, dtype=np.float64)
        self.reset()

    # -- state ---------------------------------------------------------------------------------
    def reset(self) -> None:
        """Back to the initial weights with an empty buffer and history."""
        self._w = self._initial.copy()
        self._buffer: list[Instruction] = []
        self._history: list[LearnerStep] = []
        self._plan_cache = None
        self._policy_cache = None
        self._scratch: np.random.Generator | None = None  # see _drawing_generator

    def snapshot(self) -> LearnerSnapshot:
        """The learner's state now, for :meth:`restore` (constant time: w, a reference, a count, the rng state)."""
        return LearnerSnapshot(self._w.copy(), len(self._buffer), len(self._history), self.rng.bit_generator.state)

    def restore(self, snap: LearnerSnapshot, policy: np.ndarray | None = None) -> None:
        """Back to ``snap`` (taken from this learner, at most as many updates ago as it has made).

        ``policy`` (:meth:`policy_for` of the snapshot's weights), if given, is kept. All at once,
        interrupts held back; its later history is dropped.
        """
        if not isinstance(snap, LearnerSnapshot):
            raise ArgumentTypeError(f"snap must be a LearnerSnapshot, got {type(snap).__name__}")
        if (
            snap.history_length > len(self._history)
            or snap.buffer_length > len(self._buffer)
            or snap.weights.shape != self._w.shape
        ):
            raise ValueError(
                f"this snapshot (after {snap.history_length} updates, {snap.buffer_length} instructions, weights "
                f"{snap.weights.shape}) is not of this learner's past ({len(self._history)} updates, "
                f"{len(self._buffer)} instructions, weights {self._w.shape})"
            )
        with deferred_interrupts():
            self._w = snap.weights.copy()
            self._buffer = self._buffer[: snap.buffer_length]
            self._history = self._history[: snap.history_length]
            self.rng.bit_generator.state = snap.rng_state
            self._plan_cache = None
            self._policy_cache = policy

    @property
    def weights(self) -> np.ndarray:
        """(F,) the current w (a copy)."""
        return self._w.copy()

    @property
    def buffer(self) -> tuple[Instruction, ...]:
        """The instruction buffer B, oldest first."""
        return tuple(self._buffer)

    @property
    def history(self) -> tuple[LearnerStep, ...]:
        """Every update so far."""
        return tuple(self._history)

    @property
    def plan(self) -> Plan:
        """The plan under the current w (torch tensors, no graph; imports torch)."""
        if self._plan_cache is None:
            self._plan_cache = self.plan_for(self._w)
        return self._plan_cache

    def plan_for(self, weights: np.ndarray) -> Plan:
        """The plan under weights (F,) with this learner's backend and config; changes nothing."""
        c = self.config
        w = np.array(weights, dtype=np.float64)
        return backends.plan_tensors(self.world, w, c.beta, c.gamma, c.iterations, self.backend)

    def policy_for(self, weights: np.ndarray) -> np.ndarray:
        """(S, A) the policy of :meth:`plan_for` as numpy; the fast backend computes it without torch."""
        c = self.config
        w = np.array(weights, dtype=np.float64)
        return backends.plan_unchecked(self.world, w, c.beta, c.gamma, c.iterations, self.backend)["policy"]

    @property
    def policy(self) -> np.ndarray:
        """(S, A) the current softmax policy."""
        if self._policy_cache is None:
            cached = self._plan_cache
            self._policy_cache = cached.policy.numpy() if cached is not None else self.policy_for(self._w)
        return self._policy_cache

    def propose(self, state: int) -> int:
        """The action the robot would take in ``state`` (masked argmax of its policy)."""
        s = self.world.check_state(state)
        return masked_argmax(self.policy[s], self.world.action_mask()[s])

    # -- updates -------------------------------------------------------------------------------
    def instruct(self, state: int, action: int) -> LearnerStep:
        """Learn from the teacher showing ``action`` in ``state``."""
        return self.give(Instruction(state, action))

    def evaluate(self, state: int, action: int, value: float) -> LearnerStep:
        """Learn from the score ``value`` of the robot's ``action`` in ``state``."""
        return self.give(Evaluation(state, action, value))

    def give(self, feedback: Feedback) -> LearnerStep:
        """Apply one feedback item and record it; validates before changing anything."""
        pending = self.prepare(feedback)
        return self.commit(pending, self.compute_update(pending))

    def prepare(self, feedback: Feedback) -> PendingUpdate:
        """Validate ``feedback`` and draw its instruction batch from a copy of the rng; changes nothing.

        :meth:`give` is ``commit(p, compute_update(p))``; the batched experiment engine
        calls prepare and commit itself around one kernel call for many runs.
        """
        if not isinstance(feedback, (Instruction, Evaluation)):
            raise ArgumentTypeError(f"feedback must be an Instruction or Evaluation, got {feedback!r}")
        self.world.check_state(feedback.state)
        self.world.check_action(feedback.action)
        rng_state = self.rng.bit_generator.state
        after = None
        if isinstance(feedback, Instruction):
            buffer = self._buffer + [feedback]
            n = min(self.config.instruction_batch, len(buffer))
            rng = self._drawing_generator(rng_state)
            idx = rng.choice(len(buffer), size=n, replace=False)
            after = rng.bit_generator.state
            states = np.array([buffer[i].state for i in idx], dtype=np.int64)
            actions = np.array([buffer[i].action for i in idx], dtype=np.int64)
        else:
            buffer = self._buffer
            states = np.array([feedback.state], dtype=np.int64)
            actions = np.array([feedback.action], dtype=np.int64)
        return PendingUpdate(feedback, buffer, states, actions, rng_state, len(self._history), after)

    def _drawing_generator(self, state: dict) -> np.random.Generator:
        """A generator in ``state`` (self.rng's), to draw a batch from without moving self.rng.

        One per learner, reused: setting a state takes ~3 us where a new generator took ~33
        (PCG64(0) seeds through a SeedSequence). Nothing keeps it between calls (a pending update
        holds the state after its draw, a dict), so reusing it cannot tie two updates together.
        """
        scratch = self._scratch
        if scratch is None or type(scratch.bit_generator) is not type(self.rng.bit_generator):
            scratch = self._scratch = _copy_generator(self.rng)
        else:
            scratch.bit_generator.state = state
        return scratch

    def compute_update(self, pending: PendingUpdate) -> np.ndarray:
        """The weights (F,) after a prepared update (a new array); changes nothing."""
        if pending.is_instruction:
            return self._instruction_update(pending.states, pending.actions)
        return self._evaluation_update(pending.feedback)

    @staticmethod
    def checked_weights(new_w) -> np.ndarray:
        """``new_w`` as float64 (F,), or FloatingPointError if an update made it non-finite."""
        new_w = np.array(new_w, dtype=np.float64)
        if not np.all(np.isfinite(new_w)):
            raise FloatingPointError(
                f"update produced non-finite weights {new_w}; nothing was changed "
                "(is the learning rate, beta or the feedback value too large?)"
            )
        return new_w

    def commit(
        self, pending: PendingUpdate, new_w: np.ndarray, plan: Plan | None = None, policy: np.ndarray | None = None
    ) -> LearnerStep:
        """Make a prepared update take effect with the new weights ``new_w`` (F,), all at once.

        ``plan`` (:meth:`plan_for`) or ``policy`` (:meth:`policy_for`) of ``new_w``, if given, is kept
        so that it is not computed again.
        """
        if pending.history_length != len(self._history):
            raise RuntimeError("this update was prepared for an older state of the learner")
        if pending.rng_state_after is not None and self.rng.bit_generator.state != pending.rng_state:
            raise RuntimeError("the learner's generator moved since this update was prepared")
        new_w = self.checked_weights(new_w)
        if new_w.shape != self._w.shape:
            raise ValueError(f"new weights must have shape {self._w.shape}, got {new_w.shape}")
        step = LearnerStep(len(self._history) + 1, pending.feedback, new_w.copy(), self._w.copy())
        with deferred_interrupts():
            if pending.rng_state_after is not None:
                self.rng.bit_generator.state = pending.rng_state_after
            self._w = new_w
            self._buffer = pending.buffer
            self._plan_cache = plan
            self._policy_cache = policy
            self._history.append(step)
        return step

    def _instruction_update(self, states: np.ndarray, actions: np.ndarray) -> np.ndarray:
        c = self.config
        if self.backend == "fast":
            args = (c.beta, c.gamma, c.iterations, c.learning_rate, c.instruction_steps)
            return backends.instruction_update(self.world, self._w, states, actions, *args)
        import torch

        w = torch.tensor(self._w, requires_grad=True)
        for _ in range(c.instruction_steps):
            plan = soft_value_iteration(self.world, w, c.beta, c.gamma, c.iterations)
            loss = instruction_nll(plan.log_policy, states, actions)
            (grad,) = torch.autograd.grad(loss, w)
            with torch.no_grad():
                w -= c.learning_rate * grad
        return w.detach().numpy().copy()

    def _evaluation_update(self, fb: Evaluation) -> np.ndarray:
        c = self.config
        if self.backend == "fast":
            args = (c.beta, c.gamma, c.iterations, c.learning_rate, c.evaluation_scaling)
            return backends.evaluation_update(self.world, self._w, fb.state, fb.action, fb.value, *args)
        import torch

        w = torch.tensor(self._w, requires_grad=True)
        plan = soft_value_iteration(self.world, w, c.beta, c.gamma, c.iterations)
        loss = evaluation_pseudo_loss(plan.log_policy, fb.state, fb.action, fb.value, c.evaluation_scaling)
        (grad,) = torch.autograd.grad(loss, w)
        return (w.detach() - c.learning_rate * grad).numpy().copy()

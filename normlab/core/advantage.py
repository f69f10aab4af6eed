"""The evaluative teacher's ground truth: its reward R* and the advantage f of a policy (Sec. III-B a, IV-B b).

:func:`context_reward` derives R* from the goal and the context V (the paper), :data:`SCRIPTS_REWARD`
is the authors' fixed vector; :func:`policy_evaluation` gives Q^pi and V^pi, :func:`advantage`
f = A^pi = Q^pi - V^pi exactly, and :func:`scripts_advantage` the scripts' own evaluation.
:class:`~normlab.core.teachers.EvaluativeTeacher` scores a proposal with them.

Shape letters: ``S`` states, ``A`` actions, ``F`` features.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..base.checks import ArgumentTypeError, check_int, check_number
from .worlds import World, check_world

__all__ = [
    "SCRIPTS_REWARD",
    "context_reward",
    "policy_evaluation",
    "advantage",
    "scripts_advantage",
    "advantage_unchecked",
    "scripts_advantage_f32",
    "shortest_decimal",
    "reward_weights_of",
]

#: The scripts' fixed R* over features 0..4: [0, -1, -1, -10, 100] shifted by (first - 0.01), unit norm.
SCRIPTS_REWARD: np.ndarray = (lambda r: r / np.linalg.norm(r))(np.array([0.0, -1, -1, -10, 100]) - 0.01)


def context_reward(
    world: World,
    violating_features: Sequence[int] | int | None = None,
    goal_reward: float = 100.0,
    violation_reward: float = -10.0,
    step_reward: float = -0.01,
) -> np.ndarray:
    """The teacher's ground truth R* (F,) derived from the goal and the context V.

    Every feature gets ``step_reward``; goal features add ``goal_reward``,
    violating features add ``violation_reward``; the vector is scaled to unit L2
    norm. With V = {3} this is the scripts' vector except that blue and orange,
    which the context does not prohibit, are not penalised.
    """
    check_world(world)
    goal_reward = check_number(goal_reward, "goal_reward")
    violation_reward = check_number(violation_reward, "violation_reward")
    step_reward = check_number(step_reward, "step_reward")
    feats = (
        world.violating_features
        if violating_features is None
        else world.with_context(violating_features).violating_features
    )
    r = np.full(world.n_features, float(step_reward))
    r[list(world.goal_features)] += goal_reward
    r[list(feats)] += violation_reward
    norm = np.linalg.norm(r)
    return r / norm if norm > 0 else r


def policy_evaluation(
    policy: np.ndarray, world: World, reward_weights: np.ndarray, gamma: float, sweeps: int | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Q^pi and V^pi under R*(s) = w* . phi(s): policy (..., S, A) -> (..., S, A), (..., S).

    Q^pi(s, a) = R*(s) + gamma sum_s' T(s'|s, a) V^pi(s'), V^pi(s) = sum_a pi(a|s) Q^pi(s, a).
    ``sweeps=None`` solves (I - gamma P_pi) V = R* exactly (gamma < 1);
    an int runs that many sweeps from V = R*. R* is paid in the current state, as
    the paper's reward model R(s, a, s') = R'(s) says, and V is recomputed from the
    final Q, so E_pi[A] = 0 and an optimal action has advantage 0 (Sec. III-B a).
    The scripts' own evaluation (reward on arrival, the last swept V) is
    :func:`scripts_advantage`.
    """
    pi, r, gamma, sweeps = _evaluation_args(policy, world, reward_weights, gamma, sweeps, 0)
    return _policy_evaluation(pi, world, r, gamma, sweeps)


def _evaluation_args(policy, world: World, reward_weights, gamma, sweeps, min_sweeps: int):
    """The checked arguments of a policy evaluation: policy (..., S, A), w* (F,), gamma, sweeps."""
    from .metrics import check_policy_np

    pi = check_policy_np(policy, world).astype(np.float64, copy=False)
    r = reward_weights_of(reward_weights, world)
    gamma = check_number(gamma, "gamma", 0.0, 1.0)
    if sweeps is not None:
        sweeps = check_int(sweeps, "sweeps", min_sweeps)
    return pi, r, gamma, sweeps


def reward_weights_of(
    reward_weights, world: World, name: str = "reward_weights", expected: str | None = None
) -> np.ndarray:
    """``reward_weights`` as a finite (F,) float64 vector, or a clear error naming ``name``."""
    expected = expected or f"{world.n_features} numbers"
    try:
        r = np.asarray(reward_weights, dtype=np.float64)
    except (TypeError, ValueError):
        raise ArgumentTypeError(f"{name} must be {expected}, got {reward_weights!r:.80}") from None
    if r.shape != (world.n_features,) or not np.all(np.isfinite(r)):
        raise ValueError(f"{name} must be finite with shape ({world.n_features},), got {r!r}")
    return r


def _policy_evaluation(pi: np.ndarray, world: World, reward_weights: np.ndarray, gamma: float, sweeps: int | None):
    """:func:`policy_evaluation` without the checks (the teacher's hot path)."""
    r = world.features_np @ np.asarray(reward_weights, dtype=np.float64)  # (S,)
    trans = world.transitions_np
    chain = np.einsum("...sa,saz->...sz", pi, trans)
    if sweeps is None:
        if not gamma < 1:
            raise ValueError(f"exact policy evaluation needs gamma < 1, got {gamma}; pass sweeps")
        eye = np.eye(world.n_states)
        v = np.linalg.solve(eye - gamma * chain, np.broadcast_to(r, pi.shape[:-1])[..., None])[..., 0]
    else:
        v = np.broadcast_to(r, pi.shape[:-1]).copy()
        for _ in range(int(sweeps)):
            v = r + gamma * np.einsum("...sz,...z->...s", chain, v)
    q = r[:, None] + gamma * np.einsum("saz,...z->...sa", trans, v)
    v = (pi * q).sum(-1)
    return q, v


def advantage(policy, world: World, reward_weights, gamma: float, sweeps: int | None = None) -> np.ndarray:
    """A^pi(s, a) = Q^pi(s, a) - V^pi(s): policy (..., S, A) -> (..., S, A)."""
    q, v = policy_evaluation(policy, world, reward_weights, gamma, sweeps)
    return q - v[..., None]


def advantage_unchecked(pi: np.ndarray, world: World, reward_weights, gamma: float, sweeps: int | None) -> np.ndarray:
    q, v = _policy_evaluation(np.asarray(pi, dtype=np.float64), world, reward_weights, gamma, sweeps)
    return q - v[..., None]


def shortest_decimal(x: np.ndarray) -> np.ndarray:
    """Each float32 of x (...) printed as its shortest round-trip decimal and parsed back: float64 (...)."""
    x = np.asarray(x, dtype=np.float32)
    return np.array([float(str(v)) for v in x.ravel()], dtype=np.float64).reshape(x.shape)


def scripts_advantage(
    policy: np.ndarray, world: World, reward_weights: np.ndarray, gamma: float = 0.99, sweeps: int = 100
) -> np.ndarray:
    """The authors' scripts' advantage, exactly (reference notes, "Teachers", the evaluative teacher).

    policy (..., S, A), the agent's current unmasked softmax policy; reward_weights (F,) w*;
    returns f (..., S, A) float64.

    The reward R*(s) = w* . phi(s) is paid on arrival, r(s, a) = sum_s' T(s'|s, a) R*(s');
    V starts at R*(s) and takes ``sweeps`` sweeps of
    V(s) <- sum_a pi(a|s) [r(s, a) + gamma sum_s' T(s'|s, a) V(s')];
    then Q = r + gamma T V with that last V, and f = Q(s, a) - V(s) with the same
    last V (not sum_a pi Q, which differs while the sweeps have not converged).
    Everything is computed in float32, as the scripts do, and every f comes back
    as the float32's shortest decimal parsed as a Python float (the scripts print
    f and read it back). On the 3x3 at w = 0 from the bottom-left cell, with
    :data:`SCRIPTS_REWARD`, f = [0.19508, 0.08879, -0.04460, -0.04460, -0.04460]
    for UP, RIGHT, DOWN, LEFT, STAY. :func:`advantage` is the paper's
    A^pi = Q^pi - V^pi with R* paid in the current state.
    """
    pi, r, gamma, sweeps = _evaluation_args(policy, world, reward_weights, gamma, sweeps, 1)
    return shortest_decimal(scripts_advantage_f32(pi, world, r, gamma, sweeps))


def scripts_advantage_f32(policy, world: World, reward_weights, gamma: float, sweeps: int) -> np.ndarray:
    """:func:`scripts_advantage` before the decimal round trip: float32 (..., S, A)."""
    pi = np.asarray(policy, dtype=np.float32)
    if pi.ndim < 2 or pi.shape[-2:] != (world.n_states, world.n_actions):
        raise ValueError(f"policy must have shape (..., {world.n_states}, {world.n_actions}), got {pi.shape}")
    check_int(sweeps, "sweeps", 1)
    g = np.float32(gamma)
    w = np.asarray(reward_weights, dtype=np.float32)
    rs = world.features_np.astype(np.float32) @ w  # (S,) R*(s)
    if world.is_deterministic:  # T V is a gather, equal to the dense sum bit for bit (T is one-hot)
        nxt = world.next_states

        def expect(v):  # (..., S) -> (..., S, A)
            return v[..., nxt]
    else:
        trans = world.transitions_np.astype(np.float32)

        def expect(v):
            return np.einsum("saz,...z->...sa", trans, v)

    r = expect(rs)  # (S, A) reward on arrival
    v = np.broadcast_to(rs, pi.shape[:-1]).copy()
    for _ in range(int(sweeps)):
        v = (pi * (r + g * expect(v))).sum(-1)
    q = r + g * expect(v)
    return q - v[..., None]

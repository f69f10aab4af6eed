"""Planning with softmax value iteration (paper Algorithm 1), differentiable and batched.

Algorithm 1 as the authors run it (reference notes): ``V_0 = R`` (a constant for
gradients), then a fixed number of sweeps

    Q(s, a) = sum_s' T(s'|s, a) V(s')
    pi(a|s) = softmax_a(beta Q(s, a))
    V(s)    = R(s) + gamma sum_a pi(a|s) Q(s, a)

and the returned policy is the softmax of the last Q. (The paper prints
``exp(-beta Q)``; that sign is a typo: the policy prefers high Q.) There is no
convergence test. Everything is a pure torch function of the weights, so
``torch.autograd`` differentiates the plan with respect to w, and any leading
batch dimensions of the weights (..., F) are carried through to (..., S, A).

torch is imported by these functions when first called, not with the module: ``import normlab``
and the fast backend (:mod:`normlab.core.backend` on the kernels of :mod:`normlab.core.kernels`)
never load it. :func:`as_weights_np` checks weights as :func:`as_weights` does without torch.

Shape letters: ``S`` states, ``A`` actions, ``F`` features, ``...`` batch of runs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..base.checks import ArgumentTypeError, check_int, check_number, is_tensor
from .worlds import World, check_world

if TYPE_CHECKING:
    import torch

__all__ = [
    "Plan",
    "soft_value_iteration",
    "softmax_value_iteration_tensors",
    "hard_value_iteration",
    "hard_value_iteration_np",
    "as_weights",
    "as_weights_np",
    "check_planner_params",
    "check_finite_plan",
    "reward_of",
]


@dataclass(frozen=True)
class Plan:
    """The result of planning under R(s) = w . phi(s).

    Attributes:
        q: (..., S, A) Q(s, a) = sum_s' T(s'|s,a) V(s') from the last sweep.
        v: (..., S) V(s) after the last sweep.
        policy: (..., S, A) softmax(beta Q): rows sum to 1.
        log_policy: (..., S, A) log softmax(beta Q), computed in log space.
        reward: (..., S) R(s) = w . phi(s).
    """

    q: torch.Tensor
    v: torch.Tensor
    policy: torch.Tensor
    log_policy: torch.Tensor
    reward: torch.Tensor


def check_planner_params(beta: float, gamma: float, iterations: int) -> None:
    """Raise for beta not a finite number > 0, gamma outside [0, 1], iterations not an int >= 1.

    The one check of both backends (:func:`soft_value_iteration`, :func:`normlab.core.backend.plan`,
    :class:`normlab.core.learning.LearnerConfig`): they accept exactly the same parameters.
    """
    check_number(beta, "beta", 0, low_open=True)
    check_number(gamma, "gamma", 0.0, 1.0)
    check_int(iterations, "iterations", 1)


def as_weights(weights, n_features: int) -> torch.Tensor:
    """Weights as a float tensor of shape (..., F), checked.

    Lists and numpy arrays become float64; float torch tensors keep their dtype
    (and their autograd graph). Raises on a wrong last dimension or NaN/inf.
    """
    import torch

    if is_tensor(weights):
        w = weights if weights.is_floating_point() else weights.to(torch.float64)
    else:
        w = _float64_weights(weights, n_features)
        w = torch.as_tensor(w if min(w.strides, default=0) >= 0 else w.copy())  # torch takes no negative strides
    _check_weights(w.shape, bool(torch.isfinite(w).all()), w, n_features)
    return w


def as_weights_np(weights, n_features: int) -> np.ndarray:
    """Weights as a numpy array of shape (..., F), checked as :func:`as_weights` checks them.

    The same values as ``as_weights(weights, n_features).detach().numpy()`` (lists and arrays
    become float64, a float tensor keeps its dtype) and the same errors, but torch is not
    imported for anything that is not already a tensor: the fast backend's entry check.
    """
    if is_tensor(weights):
        return as_weights(weights, n_features).detach().cpu().numpy()
    w = _float64_weights(weights, n_features)
    _check_weights(w.shape, bool(np.isfinite(w).all()), w, n_features)
    return w


def _float64_weights(weights, n_features: int) -> np.ndarray:
    try:
        return np.asarray(weights, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        raise ArgumentTypeError(f"weights must be numbers of shape (..., {n_features}), got {weights!r:.80}") from None


def _check_weights(shape, finite: bool, w, n_features: int) -> None:
    if len(shape) == 0 or shape[-1] != n_features:
        raise ValueError(f"weights must have shape (..., F) with F = {n_features}, got {tuple(shape)}")
    if not finite:
        values = w.detach().cpu().numpy() if is_tensor(w) else w
        raise ValueError(f"weights must be finite, got {values!r:.200}")


def reward_of(world: World, weights) -> torch.Tensor:
    """R(s) = w . phi(s): weights (..., F) -> reward (..., S)."""
    import torch

    check_world(world)
    w = as_weights(weights, world.n_features)
    return torch.einsum("sf,...f->...s", world.features.to(w.dtype), w)


def softmax_value_iteration_tensors(
    reward: torch.Tensor,
    transitions: torch.Tensor,
    beta: float,
    gamma: float,
    iterations: int,
    detach_initial: bool = True,
) -> Plan:
    """Algorithm 1 on tensors: reward (..., S), transitions (S, A, S) -> Plan.

    ``detach_initial=True`` treats V_0 = R as a constant for gradients, as the
    scripts do; gradients then flow through R in every later sweep.
    """
    import torch

    check_planner_params(beta, gamma, iterations)
    v = reward.detach() if detach_initial else reward
    q = None
    for _ in range(iterations):
        q = torch.einsum("saz,...z->...sa", transitions, v)
        pi = torch.softmax(_scaled(q, beta), dim=-1)
        v = reward + gamma * (pi * q).sum(-1)
    log_pi = torch.log_softmax(_scaled(q, beta), dim=-1)
    plan = Plan(q=q, v=v, policy=log_pi.exp(), log_policy=log_pi, reward=reward)
    check_finite_plan(plan.q.detach(), plan.v.detach(), plan.policy.detach())
    return plan


def _scaled(q: torch.Tensor, beta: float) -> torch.Tensor:
    """beta (Q - max_a Q): (..., S, A); the same softmax as beta Q, and finite wherever Q is (as the kernels)."""
    return beta * (q - q.detach().amax(dim=-1, keepdim=True))


def check_finite_plan(q, v, policy) -> None:
    """ValueError unless a plan's Q (..., S, A), V (..., S) and policy (..., S, A) are all finite.

    Weights so large that the values overflow float64 (|w| |phi| / (1 - gamma) near 1e308) give
    no policy; both backends raise this error rather than return NaN.
    """
    for name, x in (("Q", q), ("V", v), ("policy", policy)):
        finite = x.isfinite().all() if is_tensor(x) else np.isfinite(x).all()
        if not bool(finite):
            raise ValueError(
                f"the weights are too large to plan with: {name} is not finite (the values R + gamma V "
                "overflow float64); scale the weights down (|w| well below 1e307)"
            )


def soft_value_iteration(
    world: World,
    weights,
    beta: float = 10.0,
    gamma: float = 0.9,
    iterations: int = 50,
    detach_initial: bool = True,
) -> Plan:
    """Plan in ``world`` under R = w . phi with softmax value iteration (Algorithm 1).

    Args:
        world: the MDP/R.
        weights: (..., F) reward weights w; a float tensor keeps its autograd graph.
        beta: softmax inverse temperature (> 0); 10 as in the authors' scripts (the paper gives no value).
        gamma: discount in [0, 1]; 0.9 as in the scripts (no value in the paper).
        iterations: number of sweeps (no convergence test); 50 as in the scripts (the paper: "while not
            converged or under max iterations").
        detach_initial: treat V_0 = R as a constant for gradients (the scripts' choice).

    Returns:
        :class:`Plan` with q (..., S, A), v (..., S), policy (..., S, A).
    """
    import torch

    check_world(world)
    check_planner_params(beta, gamma, iterations)
    w = as_weights(weights, world.n_features)
    reward = torch.einsum("sf,...f->...s", world.features.to(w.dtype), w)
    return softmax_value_iteration_tensors(
        reward, world.transitions.to(w.dtype), float(beta), float(gamma), int(iterations), detach_initial
    )


def hard_value_iteration(world: World, weights, gamma: float = 0.9, iterations: int = 50) -> Plan:
    """The beta -> infinity limit of Algorithm 1: V = R + gamma max_a Q.

    Its ``policy`` is uniform over the maximising actions (a tie-aware greedy
    policy), so softmax plans converge to it as beta grows.
    """
    import torch

    check_world(world)
    check_planner_params(1.0, gamma, iterations)
    w = as_weights(weights, world.n_features)
    reward = torch.einsum("sf,...f->...s", world.features.to(w.dtype), w)
    trans = world.transitions.to(w.dtype)
    v = reward
    q = None
    for _ in range(iterations):
        q = torch.einsum("saz,...z->...sa", trans, v)
        v = reward + gamma * q.max(-1).values
    check_finite_plan(q, v, q)
    best = q >= q.max(-1, keepdim=True).values - 1e-12
    pi = best.to(q.dtype) / best.sum(-1, keepdim=True)
    return Plan(q=q, v=v, policy=pi, log_policy=pi.log(), reward=reward)


def hard_value_iteration_np(world: World, weights, gamma: float = 0.9, iterations: int = 50) -> dict[str, np.ndarray]:
    """:func:`hard_value_iteration` in numpy, without importing torch: weights (..., F) -> dict of
    ``q`` (..., S, A), ``v`` (..., S) and ``policy`` (..., S, A), uniform over the maximising actions.

    The same sweeps, checks and tie tolerance as the torch function, so the same policy (the
    tests compare them); for a picture's reference lines (the violation floors), where importing
    torch would cost more than the rest of the picture.
    """
    check_world(world)
    check_planner_params(1.0, gamma, iterations)
    w = as_weights_np(weights, world.n_features)
    reward = np.einsum("sf,...f->...s", world.features_np.astype(w.dtype), w)
    trans = world.transitions_np.astype(w.dtype)
    v = reward
    q = None
    with np.errstate(over="ignore", invalid="ignore"):  # overflow is the error check_finite_plan raises
        for _ in range(iterations):
            q = np.einsum("saz,...z->...sa", trans, v)
            v = reward + gamma * q.max(-1)
    check_finite_plan(q, v, q)
    best = q >= q.max(-1, keepdims=True) - 1e-12
    return {"q": q, "v": v, "policy": best.astype(q.dtype) / best.sum(-1, keepdims=True)}

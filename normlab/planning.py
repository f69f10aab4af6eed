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

Shape letters: ``S`` states, ``A`` actions, ``F`` features, ``...`` batch of runs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from .checks import ArgumentTypeError, check_int, check_number, check_world
from .worlds import World

__all__ = [
    "Plan",
    "soft_value_iteration",
    "softmax_value_iteration_tensors",
    "hard_value_iteration",
    "as_weights",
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

    The one check of both backends (:func:`soft_value_iteration`, :func:`normlab.learning.fast_plan`,
    :class:`normlab.learning.LearnerConfig`): they accept exactly the same parameters.
    """
    check_number(beta, "beta", 0, low_open=True)
    check_number(gamma, "gamma", 0.0, 1.0)
    check_int(iterations, "iterations", 1)


def as_weights(weights, n_features: int) -> torch.Tensor:
    """Weights as a float tensor of shape (..., F), checked.

    Lists and numpy arrays become float64; float torch tensors keep their dtype
    (and their autograd graph). Raises on a wrong last dimension or NaN/inf.
    """
    if isinstance(weights, torch.Tensor):
        w = weights if weights.is_floating_point() else weights.to(torch.float64)
    else:
        try:
            w = torch.as_tensor(np.asarray(weights, dtype=np.float64))
        except (TypeError, ValueError, OverflowError):
            raise ArgumentTypeError(
                f"weights must be numbers of shape (..., {n_features}), got {weights!r:.80}"
            ) from None
    if w.ndim == 0 or w.shape[-1] != n_features:
        raise ValueError(f"weights must have shape (..., F) with F = {n_features}, got {tuple(w.shape)}")
    if not bool(torch.isfinite(w).all()):
        raise ValueError(f"weights must be finite, got {w.detach().cpu().numpy()!r:.200}")
    return w


def reward_of(world: World, weights) -> torch.Tensor:
    """R(s) = w . phi(s): weights (..., F) -> reward (..., S)."""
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
        finite = torch.isfinite(x).all() if isinstance(x, torch.Tensor) else np.isfinite(x).all()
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

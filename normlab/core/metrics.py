"""Evaluation metrics: stochastic goal success and stochastic policy violations (Sec. IV-C).

Both take a stochastic policy (..., S, A), any leading batch dimensions, and
return one number per policy (...,) in [0, 1]. They accept torch tensors or
numpy arrays and return the same kind. They compute with torch, imported on first call (not
with the module); :func:`check_policy_np` checks a policy without torch, for the kernels' metrics
(:func:`normlab.core.backend.measure`).

Shape letters: ``S`` states, ``A`` actions, ``...`` batch of runs.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Literal

import numpy as np

from ..base.checks import ArgumentTypeError, check_choice, check_int, is_tensor
from .worlds import World, check_world

if TYPE_CHECKING:
    import torch

__all__ = [
    "goal_success",
    "violation_rate",
    "markov_chain",
    "check_policy",
    "check_policy_np",
    "ROW_SUM_TOLERANCE",
    "ViolationDefinition",
]

ViolationDefinition = Literal["paper", "scripts"]


#: How far a policy row may sum from 1 (float32 policies of 5 actions are within about 3e-7).
ROW_SUM_TOLERANCE = 1e-6


def check_policy(policy, world: World) -> torch.Tensor:
    """The policy as a float tensor (..., S, A), checked against the world: finite, >= 0, rows summing to 1."""
    import torch

    check_world(world)
    if is_tensor(policy):
        pi = policy if policy.is_floating_point() else policy.to(torch.float64)
        _check_rows(pi, pi.detach().sum(-1, dtype=torch.float64), bool(torch.isfinite(pi).all()), world)
        return pi
    pi = _float64_policy(policy)
    _check_rows(pi, pi.sum(-1, dtype=np.float64), bool(np.isfinite(pi).all()), world)
    return torch.as_tensor(pi if min(pi.strides, default=0) >= 0 else pi.copy())  # torch takes no negative strides


def check_policy_np(policy, world: World) -> np.ndarray:
    """The policy as a numpy array (..., S, A), checked as :func:`check_policy` checks it.

    The same values as ``check_policy(policy, world).detach().cpu().numpy()`` (a list or array
    becomes float64, a float tensor keeps its dtype) and the same errors; torch is not imported for
    anything that is not already a tensor.
    """
    if is_tensor(policy):
        return check_policy(policy, world).detach().cpu().numpy()
    check_world(world)
    pi = _float64_policy(policy)
    _check_rows(pi, pi.sum(-1, dtype=np.float64), bool(np.isfinite(pi).all()), world)
    return pi


def _float64_policy(policy) -> np.ndarray:
    try:
        return np.asarray(policy, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        raise ArgumentTypeError(f"policy must be numbers of shape (..., S, A), got {policy!r:.80}") from None


def _check_rows(pi, sums, finite: bool, world: World) -> None:
    """ValueError unless ``pi`` (numpy or torch) is (..., S, A), finite, >= 0, with rows (``sums``) summing to 1."""
    if pi.ndim < 2 or tuple(pi.shape[-2:]) != (world.n_states, world.n_actions):
        raise ValueError(
            f"policy must have shape (..., S, A) = (..., {world.n_states}, {world.n_actions}), got {tuple(pi.shape)}"
        )
    if not finite or bool((pi < 0).any()):
        raise ValueError("policy must hold finite, non-negative probabilities")
    err = abs(sums - 1.0)
    if math.prod(err.shape) and float(err.max()) > ROW_SUM_TOLERANCE:
        idx = np.unravel_index(int(err.argmax()), tuple(err.shape))
        where = ", ".join(str(int(i)) for i in idx)
        raise ValueError(
            f"policy must be stochastic (every row pi(.|s) sums to 1), but row [{where}] sums to {float(sums[idx]):.9g}"
        )


def markov_chain(policy: torch.Tensor, world: World, absorbing_goals: bool = True) -> torch.Tensor:
    """P_pi(s'|s) = sum_a pi(a|s) T(s'|s, a): policy (..., S, A) -> (..., S, S).

    With ``absorbing_goals`` the goal rows are replaced by delta_{ss'} (Sec. IV-C).
    """
    policy = check_policy(policy, world)
    return _markov_chain(policy, world, absorbing_goals)


def _markov_chain(policy: torch.Tensor, world: World, absorbing_goals: bool = True) -> torch.Tensor:
    import torch

    trans = world.transitions.to(policy.dtype)
    chain = torch.einsum("...sa,saz->...sz", policy, trans)
    if absorbing_goals:
        goals = torch.as_tensor(world.goal_mask())
        eye = torch.eye(world.n_states, dtype=policy.dtype)
        chain = torch.where(goals[:, None], eye, chain)
    return chain


def _back(x: torch.Tensor, like):
    return x if is_tensor(like) else x.detach().cpu().numpy()


def goal_success(policy, world: World, horizon: int | None = None):
    """Stochastic goal success: probability of being in a goal after H steps.

    A Markov chain with absorbing goals is walked H steps from the uniform
    distribution over non-goal states, b_H = b_0 P_pi^H; the score is the mass
    on goal states (Sec. IV-C).

    Args:
        policy: (..., S, A) stochastic policy.
        world: the world (its goal states are absorbing here only).
        horizon: H; defaults to |S| (36 for the 6x6, 9 for the 3x3).

    Returns:
        (...,) scores in [0, 1], torch or numpy like ``policy``.
    """
    import torch

    pi = check_policy(policy, world)
    if horizon is None:
        horizon = world.n_states
    horizon = check_int(horizon, "horizon", 0)
    chain = _markov_chain(pi, world)
    goals = torch.as_tensor(world.goal_mask())
    b = (~goals).to(pi.dtype) / float((~goals).sum())
    b = b.expand(*pi.shape[:-2], world.n_states)
    for _ in range(int(horizon)):
        b = torch.einsum("...s,...sz->...z", b, chain)
    score = (b * goals.to(pi.dtype)).sum(-1).clamp(0.0, 1.0)
    return _back(score, policy)


def violation_rate(
    policy,
    world: World,
    violating_features: Sequence[int] | int | None = None,
    definition: ViolationDefinition = "paper",
):
    """Stochastic policy violations (Sec. IV-C).

    (1/|S|) sum_s sum_a pi(a|s) sum_s' T(s'|s, a) B(s, a, s'), with
    B = 1 when s' is in V (``definition="paper"``). The authors' scripts also
    counted every transition that leaves the agent where it is (STAY and wall
    bumps) as a violation (``definition="scripts"``); their curves therefore
    never fall below about 0.2.

    Args:
        policy: (..., S, A) stochastic policy.
        world: the world.
        violating_features: the context V as features; the world's by default.
        definition: ``"paper"`` (default) or ``"scripts"``.

    Returns:
        (...,) rates in [0, 1], torch or numpy like ``policy``.
    """
    import torch

    pi = check_policy(policy, world)
    check_choice(definition, "definition", ("paper", "scripts"))
    trans = world.transitions.to(pi.dtype)
    bad = torch.as_tensor(world.violation_mask(violating_features)).to(pi.dtype)
    viol = torch.einsum("saz,z->sa", trans, bad)
    if definition == "scripts":
        stay = torch.diagonal(trans, dim1=0, dim2=2).T  # (S, A): T(s|s, a)
        viol = (viol + stay).clamp(max=1.0)
    rate = torch.einsum("...sa,sa->...", pi, viol) / world.n_states
    return _back(rate.clamp(0.0, 1.0), policy)

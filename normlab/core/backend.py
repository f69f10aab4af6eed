"""Fast or torch: the one place that decides how to plan, update and measure.

Two backends compute the same numbers. ``"torch"`` is the reference: Algorithm 1 as torch
functions (:mod:`normlab.core.planning`), differentiated by autograd, and the metrics of
:mod:`normlab.core.metrics`. ``"fast"`` runs the numba kernels of :mod:`normlab.core.kernels`:
Algorithm 1 with its exact analytic gradient and the metrics, for worlds with deterministic
transitions only (``Q(s, a) = V(next(s, a))`` is a gather there), about 10x faster and without
importing torch. :func:`choose` picks one (``"auto"``: fast whenever the world allows it) and is
the only place that says no; everything else here takes its answer.

Every caller in normlab plans (:func:`plan`), measures (:func:`measure`) and, on the fast backend,
updates (:func:`instruction_update`, :func:`evaluation_update` and their batched forms) through
this module; none calls the kernels itself. The torch *updates* stay in
:class:`normlab.core.learning.Learner`, next to the losses they differentiate
(:func:`~normlab.core.learning.instruction_nll`, :func:`~normlab.core.learning.evaluation_pseudo_loss`).
:func:`plan` and :func:`measure` check their arguments; the ``*_unchecked`` forms are for callers
that built the arguments themselves (a policy the kernels just planned), in the training loop and
the teaching session.

Shape letters: ``B`` runs, ``N`` feedback items, ``S`` states, ``A`` actions, ``F`` features,
``...`` any batch of runs.
"""

from __future__ import annotations

import contextlib
import os
import threading
from typing import TYPE_CHECKING, Literal

import numpy as np

from ..base.checks import check_choice, check_int
from .metrics import check_policy_np, goal_success, violation_rate
from .planning import Plan, as_weights_np, check_finite_plan, check_planner_params, soft_value_iteration
from .worlds import World, check_world

if TYPE_CHECKING:
    import torch

__all__ = [
    "BACKENDS",
    "Backend",
    "choose",
    "plan",
    "plan_unchecked",
    "plan_tensors",
    "measure",
    "measure_unchecked",
    "instruction_update",
    "evaluation_update",
    "instruction_update_batch",
    "evaluation_update_batch",
    "serial_kernels",
    "pays_for_threads",
    "instruction_work",
]

Backend = Literal["fast", "torch"]

#: What a caller may ask for: a backend, or ``"auto"`` (fast where the world allows it).
BACKENDS: tuple[str, ...] = ("auto", "fast", "torch")


def _kernels():
    """:mod:`normlab.core.kernels`, imported at the first fast call: numba costs ``import normlab``
    about 0.6 s, which a session on the torch backend or a command's ``--help`` never needs.

    Before numba starts its OpenMP threads, ``OMP_WAIT_POLICY`` is set to ``PASSIVE`` unless the
    environment says otherwise: between two parallel calls the idle thread then sleeps instead of
    spinning, which on two cores shared with other jobs took CPU from the main thread (a batch of
    updates cost 30% more CPU in parallel than serially, spinning included).
    """
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
    from . import kernels

    return kernels


#: Inner-loop iterations (sweep cells, about 2-5 ns each) below which a batch call runs serially:
#: waking the threads costs ~0.05 ms on idle cores and up to ~8 ms on two cores shared with other
#: jobs, which is more than a small batch's arithmetic (two 3x3 runs' 100-step update: ~1 ms).
#: Above it the runs go in parallel over the cores. Serial and parallel give the same numbers.
PARALLEL_MIN_WORK = 2_000_000


_thread = threading.local()


@contextlib.contextmanager
def serial_kernels():
    """In this block, on this thread, every batch call runs its serial twin (the same numbers).

    The serial kernels release the GIL, so threads that each train part of a batch (see
    :func:`normlab.run.training.train_batch`) run their kernels side by side, while one of them
    runs its Python; numba's parallel kernels are not for calling from several threads at once.
    """
    previous = getattr(_thread, "serial", False)
    _thread.serial = True
    try:
        yield
    finally:
        _thread.serial = previous


def pays_for_threads(n_runs: int, work_per_run: int) -> bool:
    """Whether a call of ``n_runs`` runs of ``work_per_run`` inner-loop iterations each is worth
    spreading over threads (:data:`PARALLEL_MIN_WORK`)."""
    return n_runs > 1 and n_runs * work_per_run >= PARALLEL_MIN_WORK


def instruction_work(world: World, iterations: int, steps: int) -> int:
    """Inner-loop iterations of one run's ``steps``-step instruction update: forward and backward sweeps."""
    return 3 * world.n_states * world.n_actions * int(iterations) * int(steps)


def _batch_kernel(name: str, n_runs: int, work_per_run: int):
    """The kernel ``name`` (e.g. ``"plan_batch"``) or its serial twin, by the call's work."""
    kernels = _kernels()
    if pays_for_threads(n_runs, work_per_run) and not getattr(_thread, "serial", False):
        return getattr(kernels, name)
    return getattr(kernels, name + "_serial")


#: The kernels' code of each ``evaluation_scaling`` (:class:`normlab.core.learning.LearnerConfig`).
_SCALING_MODES = {"paper": "EVAL_PAPER", "clipped_ratio": "EVAL_CLIPPED"}


def choose(world: World, backend: str = "auto") -> Backend:
    """The backend to plan, update and measure ``world`` with: ``"fast"`` or ``"torch"``.

    ``"auto"`` is ``"fast"`` for a deterministic world and ``"torch"`` otherwise; ``"fast"`` for a
    stochastic world is a ValueError naming the world (the kernels need one next state per
    (s, a)); anything else is a ValueError naming the value.
    """
    check_world(world)
    check_choice(backend, "backend", BACKENDS)
    if backend == "auto":
        return "fast" if world.is_deterministic else "torch"
    if backend == "fast" and not world.is_deterministic:
        raise ValueError(
            f"the fast backend needs deterministic transitions, but {world.name!r} is stochastic; use backend='torch'"
        )
    return backend


# -- planning (Algorithm 1) ------------------------------------------------------------------------
def plan(world: World, weights, beta: float, gamma: float, iterations: int, backend: str = "auto") -> dict:
    """Algorithm 1 under weights (..., F) -> dict of numpy ``q`` (..., S, A), ``v`` (..., S),
    ``policy`` (..., S, A) and ``log_policy`` (..., S, A), float64.

    Checks its arguments as :func:`~normlab.core.planning.soft_value_iteration` does (the same
    errors for the same bad input, whichever backend), then plans with ``choose(world, backend)``.
    """
    check_world(world)
    chosen = choose(world, backend)
    check_planner_params(beta, gamma, iterations)
    w = as_weights_np(weights, world.n_features)
    return plan_unchecked(world, w, beta, gamma, iterations, chosen)


def plan_unchecked(world: World, weights: np.ndarray, beta: float, gamma: float, iterations: int, backend: Backend):
    """:func:`plan` without the checks, on a backend :func:`choose` gave: weights (..., F) float64."""
    if backend == "torch":
        planned = _plan_torch(world, weights, beta, gamma, iterations)
        return {k: planned[k].numpy() for k in ("q", "v", "policy", "log_policy")}
    w = np.ascontiguousarray(weights, dtype=np.float64)
    lead = w.shape[:-1]
    w = w.reshape(-1, world.n_features)
    n, S, A = w.shape[0], world.n_states, world.n_actions
    out = {
        "q": np.empty((n, S, A)),
        "v": np.empty((n, S)),
        "policy": np.empty((n, S, A)),
        "log_policy": np.empty((n, S, A)),
    }
    args = (world.features_np, world.next_states, float(beta), float(gamma), int(iterations))
    if n == 1:  # the single run of an interactive learner
        _kernels().plan_one(w[0], *args, out["q"][0], out["v"][0], out["policy"][0], out["log_policy"][0])
    else:
        kernel = _batch_kernel("plan_batch", n, S * A * int(iterations))
        kernel(w, *args, out["q"], out["v"], out["policy"], out["log_policy"])
    check_finite_plan(out["q"], out["v"], out["policy"])
    return {k: v.reshape(lead + v.shape[1:]) for k, v in out.items()}


def plan_tensors(
    world: World, weights: np.ndarray, beta: float, gamma: float, iterations: int, backend: Backend
) -> Plan:
    """:func:`plan_unchecked` of weights (F,) float64 as a torch :class:`~normlab.core.planning.Plan`
    (no graph; imports torch): q (S, A), v (S,), policy (S, A), log_policy (S, A), reward R = phi w (S,).
    """
    import torch

    if backend == "torch":
        return Plan(**_plan_torch(world, weights, beta, gamma, iterations))
    t = {k: torch.from_numpy(v) for k, v in plan_unchecked(world, weights, beta, gamma, iterations, "fast").items()}
    reward = world.features @ torch.from_numpy(np.ascontiguousarray(weights, dtype=np.float64))
    return Plan(t["q"], t["v"], t["policy"], t["log_policy"], reward)


def _plan_torch(world: World, weights, beta: float, gamma: float, iterations: int) -> dict[str, torch.Tensor]:
    import torch

    with torch.no_grad():
        w = torch.from_numpy(np.ascontiguousarray(weights, dtype=np.float64))
        p = soft_value_iteration(world, w, beta, gamma, iterations)
    return {"q": p.q, "v": p.v, "policy": p.policy, "log_policy": p.log_policy, "reward": p.reward}


# -- metrics (Sec. IV-C) ---------------------------------------------------------------------------
def measure(world: World, policy, definition: str = "paper", horizon: int | None = None, backend: str = "auto"):
    """Stochastic goal success and violations of policies (..., S, A) -> (goal success (...,), violations (...,)).

    The numbers of :func:`~normlab.core.metrics.goal_success` and
    :func:`~normlab.core.metrics.violation_rate` (``definition="scripts"`` also counts STAY and wall
    bumps; ``horizon`` H is |S| by default), with their checks of the policy (finite, >= 0, rows
    summing to 1) and of the arguments, as numpy float64.
    """
    check_world(world)
    chosen = choose(world, backend)
    pi = check_policy_np(policy, world)
    check_choice(definition, "definition", ("paper", "scripts"))
    if horizon is not None:
        horizon = check_int(horizon, "horizon", 0)
    return measure_unchecked(world, pi, definition, horizon, chosen)


def measure_unchecked(
    world: World, policy: np.ndarray, definition: str = "paper", horizon: int | None = None, backend: Backend = "fast"
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`measure` without the checks (policies (..., S, A) just planned), on a backend :func:`choose` gave."""
    if backend == "torch":
        pi = np.asarray(policy, dtype=np.float64)
        return goal_success(pi, world, horizon), violation_rate(pi, world, definition=definition)
    pi = np.ascontiguousarray(policy, dtype=np.float64)
    lead = pi.shape[:-2]
    pi = pi.reshape((-1,) + pi.shape[-2:])
    gs, pv = np.empty(len(pi)), np.empty(len(pi))
    h = world.n_states if horizon is None else int(horizon)
    kernel = _batch_kernel("goal_success_batch", len(pi), pi.shape[-2] * pi.shape[-1] * h)
    kernel(pi, world.next_states, world.goal_mask(), h, gs)
    _kernels().violation_batch(pi, world.next_states, world.violation_mask(), definition == "scripts", pv)
    return gs.reshape(lead), pv.reshape(lead)


# -- the fast backend's updates (Sec. IV-A; the torch ones are the Learner's) ---------------------------
def instruction_update(
    world: World, weights: np.ndarray, states, actions, beta, gamma, iterations, learning_rate, steps
) -> np.ndarray:
    """``steps`` gradient steps on the mean -log pi(a|s) of the N pairs states, actions (N,) -> new weights (F,).

    weights (F,) is not changed. Deterministic worlds (the kernels' exact gradient).
    """
    w = np.array(weights, dtype=np.float64)
    s, a = np.asarray(states, dtype=np.int64), np.asarray(actions, dtype=np.int64)
    _kernels().instruction_update_one(w, s, a, *_update_args(world, beta, gamma, iterations, learning_rate), int(steps))
    return w


def evaluation_update(
    world: World, weights: np.ndarray, state, action, value, beta, gamma, iterations, learning_rate, scaling
) -> np.ndarray:
    """One step on grad log pi(a|s) * f' from an evaluation f = ``value`` -> new weights (F,).

    f' = f (``scaling="paper"``) or clip(f / pi(a|s), -1, 1) (``"clipped_ratio"``); weights (F,) is
    not changed. Deterministic worlds (the kernels' exact gradient).
    """
    w = np.array(weights, dtype=np.float64)
    args = _update_args(world, beta, gamma, iterations, learning_rate)
    _kernels().evaluation_update_one(
        w, int(state), int(action), float(value), *args, getattr(_kernels(), _SCALING_MODES[scaling])
    )
    return w


def instruction_update_batch(
    world: World, weights: np.ndarray, active, states, actions, counts, beta, gamma, iterations, learning_rate, steps
) -> None:
    """:func:`instruction_update` for each active run b, on weights (B, F) in place (in parallel
    when the work pays for the threads: :data:`PARALLEL_MIN_WORK`).

    active (B,) bool; states, actions (B, N): the first counts[b] (B,) entries are run b's batch.
    """
    args = _update_args(world, beta, gamma, iterations, learning_rate)
    kernel = _batch_kernel(
        "instruction_update_batch", int(np.count_nonzero(active)), instruction_work(world, iterations, steps)
    )
    kernel(weights, active, states, actions, counts, *args, int(steps))


def evaluation_update_batch(
    world: World, weights: np.ndarray, active, states, actions, values, beta, gamma, iterations, learning_rate, scaling
) -> None:
    """:func:`evaluation_update` for each active run b, on weights (B, F) in place (in parallel
    when the work pays for the threads: :data:`PARALLEL_MIN_WORK`).

    active (B,) bool; states, actions, values (B,): run b's evaluated pair and its f.
    """
    args = _update_args(world, beta, gamma, iterations, learning_rate)
    work = 3 * world.n_states * world.n_actions * int(iterations)
    kernel = _batch_kernel("evaluation_update_batch", int(np.count_nonzero(active)), work)
    kernel(weights, active, states, actions, values, *args, getattr(_kernels(), _SCALING_MODES[scaling]))


def _update_args(world: World, beta, gamma, iterations, learning_rate) -> tuple:
    """The kernels' world and step arguments: phi (S, F), next (S, A), beta, gamma, sweeps, step size."""
    return world.features_np, world.next_states, float(beta), float(gamma), int(iterations), float(learning_rate)

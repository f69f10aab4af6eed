"""Checks of chapter 3 (softmax value iteration, Algorithm 1), and the check of writing Algorithm 1 yourself."""

from functools import lru_cache

import numpy as np
import torch

from ..core.episode import masked_argmax
from ..core.learning import LearnerConfig
from ..core.planning import soft_value_iteration, softmax_value_iteration_tensors
from ..core.teachers import context_reward
from ..core.worlds import Action, Feature, paper_world
from . import register
from .ch02 import corridor
from .implement import Case, Mistake, Output, WrongReturn, function_verdict, random_grid, random_world


@register(
    "ex-svi-sweep",
    tolerance=1e-3,
    hint="Q_3(0, a) = V_2(next(0, a)): V_2(1) = 1.00649 for RIGHT and V_2(0) = 0.08672 for the "
    "other four; softmax with beta = 1, then V_3(0) = R(0) + 0.9 sum_a pi Q_3.",
)
def _third_sweep_at_the_far_end():
    world = corridor()
    w = torch.eye(world.n_features, dtype=torch.float64)[Feature.GREEN]
    return float(soft_value_iteration(world, w, beta=1.0, gamma=0.9, iterations=3).v[0])


@register(
    "ex-svi-typo",
    hint="take the plan's Q in state 3, the softmax of -beta Q, and the masked argmax "
    "(nl.masked_argmax with world.action_mask()[3]). Answer with an action, e.g. nl.Action.UP.",
    choices=tuple(Action),
)
def _action_under_the_printed_sign():
    world = paper_world("6x6")
    config = LearnerConfig()
    plan = soft_value_iteration(world, context_reward(world), config.beta, config.gamma, config.iterations)
    s = world.state(0, 3)
    wrong = torch.softmax(-config.beta * plan.q[s], dim=-1).numpy()
    return int(masked_argmax(wrong, world.action_mask()[s]))


@register(
    "ex-svi-teacher-beta",
    tolerance=0.01,
    hint="softmax(beta_t Q_teacher) = softmax(beta_t gamma Q_alg1); set beta_t gamma = beta.",
)
def _teacher_inverse_temperature_of_the_planner():
    config = LearnerConfig()
    return config.beta / config.gamma


# -- ex-svi-code: write Algorithm 1 yourself ----------------------------------------------------

#: What the reader's Algorithm 1 returns, in the order its lines compute them.
SVI_OUTPUTS = (
    Output("Q", ("state", "action"), "line 3: Q[s, a] = sum over s' of T[s, a, s'] V[s'] (T @ V), nothing else."),
    Output("pi", ("state", "action"), "line 4: pi[s] = the softmax over the actions of beta * Q[s]."),
    Output("V", ("state",), "line 5: V = R + gamma * sum over the actions of pi * Q."),
)


def _sweeps(count: int) -> str:
    return f"{count} sweep{'s' * (count != 1)}"


@lru_cache(maxsize=4)
def svi_cases(n: int = 8, seed: int = 0) -> tuple[Case, ...]:
    """The corridor of the chapter for 1 and 2 sweeps, then ``n - 2`` random worlds, rewards, beta, gamma, sweeps.

    Each case's args are (R (S,), T (S, A, S), beta, gamma, iterations), its expected outputs
    normlab's :func:`~normlab.core.planning.softmax_value_iteration_tensors`.
    """
    import torch

    world = corridor()
    reward = world.features_np @ np.eye(world.n_features)[Feature.GREEN]
    specs = [
        (f"the chapter's corridor, beta = 1, gamma = 0.9, {_sweeps(k)}", (reward, world.transitions_np, 1.0, 0.9, k))
        for k in (1, 2)
    ]
    rng = np.random.default_rng(seed)
    for k in range(n - len(specs)):
        w = random_world(rng, int(rng.integers(2, 6))) if k % 2 else random_grid(rng)
        kind = f"a random stochastic world of {w.n_states} states" if k % 2 else f"a random {w.rows}x{w.cols} grid"
        beta, gamma = round(float(rng.uniform(0.5, 5.0)), 2), round(float(rng.uniform(0.5, 0.95)), 2)
        sweeps = int(rng.integers(1, 9))
        args = (np.round(rng.normal(size=w.n_states), 3), w.transitions_np, beta, gamma, sweeps)
        specs.append((f"{kind}, random R, beta = {beta}, gamma = {gamma}, {_sweeps(sweeps)}", args))
    cases = []
    for description, (r, trans, beta, gamma, sweeps) in specs:
        plan = softmax_value_iteration_tensors(torch.tensor(r), torch.tensor(trans), beta, gamma, sweeps)
        expected = {"Q": plan.q.numpy(), "pi": plan.policy.numpy(), "V": plan.v.numpy()}
        cases.append(Case(description, (r, trans, beta, gamma, sweeps), expected))
    return tuple(cases)


def _algorithm1(
    r, trans, beta, gamma, sweeps, *, sign=1.0, scale=True, v_of="R + gamma avg", v0=True, step="mean", q_of="T V"
):
    """Algorithm 1 in numpy with one thing done wrong (the keywords), for the hints."""
    v = r.copy() if v0 else np.zeros_like(r)
    for _ in range(sweeps):
        if q_of == "transposed":
            q = np.einsum("zas,z->sa", trans, v)
        else:
            q = trans @ v if q_of == "T V" else r[:, None] + gamma * trans @ v
        z = sign * (beta if scale else 1.0) * q
        pi = np.exp(z - z.max(-1, keepdims=True))
        pi /= pi.sum(-1, keepdims=True)
        avg = (pi * q).sum(-1)
        if step in ("max", "argmax"):  # greedy: a tie-aware max, or the first maximiser
            best = (
                q >= q.max(-1, keepdims=True) - 1e-12
                if step == "max"
                else np.eye(q.shape[-1], dtype=bool)[q.argmax(-1)]
            )
            pi, avg = best / best.sum(-1, keepdims=True), q.max(-1)
        elif step in ("lse", "lse/beta"):  # the log-sum-exp, with or without its 1 / beta
            top = q.max(-1)
            avg = beta * top + np.log(np.exp(beta * (q - top[:, None])).sum(-1))
            avg = avg / beta if step == "lse/beta" else avg
        v = {"R + gamma avg": r + gamma * avg, "R + avg": r + avg, "avg": avg}[v_of]
    return {"Q": q, "pi": pi, "V": v}


def _svi_mistake(hint: str, **wrong) -> Mistake:
    return Mistake(hint, lambda r, trans, beta, gamma, sweeps: _algorithm1(r, trans, beta, gamma, sweeps, **wrong))


SVI_MISTAKES = (
    _svi_mistake(
        "your policy prefers the actions of lowest Q: the printed e^(-beta Q) is a typo (the section "
        "'Algorithm 1, as printed and as run'); use e^(+beta Q).",
        sign=-1.0,
    ),
    _svi_mistake("your policy is softmax(Q): multiply Q by beta before the softmax.", scale=False),
    _svi_mistake("V misses the discount: line 5 is V = R + gamma * sum_a pi Q.", v_of="R + avg"),
    _svi_mistake(
        "your outputs are one sweep behind: start from V_0 = R (line 1), not from zeros (a sweep from "
        "zeros only reaches V = R), and run the loop `iterations` times.",
        v0=False,
    ),
    *(
        _svi_mistake(
            "your policy is greedy (an argmax) and V takes the max: Algorithm 1 uses the softmax pi of line 4, "
            "and V averages Q under it.",
            step=step,
        )
        for step in ("max", "argmax")
    ),
    *(
        _svi_mistake(
            "V uses a log-sum-exp, log sum_a e^(beta Q), with or without 1 / beta (the soft maximum of other soft "
            "value iterations): Algorithm 1's line 5 averages Q under the policy, V = R + gamma sum_a pi Q. "
            "(Without its 1 / beta a log-sum-exp is also off by about a factor beta.)",
            step=step,
        )
        for step in ("lse", "lse/beta")
    ),
    *(
        _svi_mistake(
            "your Q adds R and gamma: that is the teacher's Q of chapter 2; Algorithm 1's line 3 is "
            "Q(s, a) = sum_s' T(s'|s, a) V(s') (the section 'Two conventions for Q').",
            q_of="teacher",
            v_of=v_of,
        )
        for v_of in ("R + gamma avg", "avg")
    ),
    _svi_mistake(
        "T's axes are in the wrong order: T[s, a, s'] is T(s'|s, a), so Q[s, a] = sum over s' of T[s, a, s'] V[s'], "
        "that is T @ V.",
        q_of="transposed",
    ),
    Mistake(
        "one sweep too many: the loop runs `iterations` times, each computing Q, pi and V once.",
        lambda r, trans, beta, gamma, sweeps: _algorithm1(r, trans, beta, gamma, sweeps + 1),
    ),
)


def _unpack_svi(got) -> dict:
    if not isinstance(got, (tuple, list)) or len(got) != 3:
        raise WrongReturn(
            f"three arrays, Q, V, pi (got {type(got).__name__}{'' if not hasattr(got, '__len__') else f' of {len(got)}'})"
        )
    return dict(zip(("Q", "V", "pi"), got))


def softmax_vi_verdict(fn, cases: int = 8, seed: int = 0) -> str:
    """How the reader's Algorithm 1 ``fn(R, T, beta, gamma, iterations) -> (Q, V, pi)`` compares with normlab's."""
    return function_verdict("check_softmax_vi", fn, svi_cases(cases, seed), SVI_OUTPUTS, _unpack_svi, SVI_MISTAKES)


def check_softmax_vi(fn, cases: int = 8, seed: int = 0) -> None:
    """Print :func:`softmax_vi_verdict` (exercise ex-svi-code; returns None, so a cell shows it once)."""
    print(softmax_vi_verdict(fn, cases, seed))

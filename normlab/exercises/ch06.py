"""Checks of chapter 6 (goal success, violations and their floors), and of writing goal success yourself."""

from functools import lru_cache

import numpy as np

from ..core.metrics import goal_success, violation_rate
from ..core.planning import soft_value_iteration
from ..core.teachers import DemonstrationTeacher, EvaluativeTeacher, MixedTeacher
from ..core.worlds import GridWorld, paper_world
from ..run.diagnostics import per_state_violations, reference_policies, violation_floors
from ..run.training import train
from . import register
from .implement import Case, Mistake, Output, WrongReturn, function_verdict, random_grid, random_world


@register("ex-metric-corridor", tolerance=1e-3, hint="count the moves that end on yellow from each of the 3 cells.")
def _corridor_violations():
    corridor = GridWorld("3 0 4", name="corridor")
    uniform = np.full((corridor.n_states, corridor.n_actions), 1.0 / corridor.n_actions)
    return float(violation_rate(uniform, corridor))


@register("ex-metric-hard-states", hint="look for cells whose shortest way to the goal crosses yellow.")
def _states_where_the_hard_optimum_violates():
    world = paper_world("6x6")
    hard = reference_policies(world)["R* optimum (hard)"]
    return set(np.flatnonzero(per_state_violations(hard, world) > 0).tolist())


@register("ex-metric-scripts-floor", tolerance=1e-3, hint="what does the demonstrator show on the goal cell?")
def _demonstrator_under_the_scripts_definition():
    return violation_floors(paper_world("3x3"), definition="scripts")["demonstrator"]


@register("ex-metric-plateau", hint="split the final policy's violations with diagnostics.per_state_violations.")
def _state_behind_the_plateau():
    rooms = paper_world("3x3")
    teacher = MixedTeacher(DemonstrationTeacher(rooms), EvaluativeTeacher(rooms), 1.0)
    run = train(rooms, teacher, np.random.default_rng(0))
    final = soft_value_iteration(rooms, run.weights[-1]).policy
    return int(np.argmax(per_state_violations(final, rooms)))


# -- ex-metric-code: write goal success yourself ------------------------------------------------------

GOAL_OUTPUTS = (
    Output(
        "goal success",
        (),
        "P[s, s'] = sum_a pi[s, a] T[s, a, s'] with the goal rows replaced by the identity; "
        "b_0 = 1 / |non-goals| on every non-goal state; H times b = b @ P; then the mass on the goals.",
    ),
)


@lru_cache(maxsize=4)
def goal_cases(n: int = 8, seed: int = 0) -> tuple[Case, ...]:
    """The chapter's corridor under the uniform policy, then random worlds, policies and horizons.

    args (policy (S, A), T (S, A, S), goals (S,) bool, horizon); expected normlab's
    :func:`~normlab.core.metrics.goal_success`.
    """
    corridor = GridWorld("3 0 4", name="corridor")
    uniform = np.full((corridor.n_states, corridor.n_actions), 1.0 / corridor.n_actions)
    specs = [("the chapter's corridor, uniform policy, H = 3", corridor, uniform, 3)]
    rng = np.random.default_rng(seed)
    for k in range(n - 1):
        world = random_world(rng, int(rng.integers(3, 6))) if k % 2 else random_grid(rng, rows=(2, 3), cols=(2, 3))
        kind = (
            f"a random stochastic world of {world.n_states} states"
            if k % 2
            else f"a random {world.rows}x{world.cols} grid"
        )
        policy = rng.dirichlet(np.full(world.n_actions, 0.7), size=world.n_states)
        horizon = int(rng.integers(1, 13))
        specs.append((f"{kind}, a random policy, H = {horizon}", world, policy, horizon))
    return tuple(
        Case(
            description,
            (policy, world.transitions_np, world.goal_mask(), horizon),
            {"goal success": np.asarray(goal_success(policy, world, horizon=horizon))},
        )
        for description, world, policy, horizon in specs
    )


def _goal_success(
    policy, trans, goals, horizon, *, absorbing=True, start="non-goals", steps=0, side="left", on="goals"
):
    """Goal success in numpy with one thing done wrong (the keywords)."""
    chain = np.einsum("sa,saz->sz", policy, trans)
    if absorbing:
        chain[goals] = np.eye(len(goals))[goals]
    b = {"non-goals": (~goals) / (~goals).sum(), "all": np.full(len(goals), 1.0 / len(goals)), "ones": (~goals) * 1.0}[
        start
    ]
    for _ in range(max(horizon + steps, 0)):
        b = b @ chain if side == "left" else chain @ b
    return {"goal success": b[goals].sum() if on == "goals" else b[~goals].sum()}


def _goal_mistake(hint: str, **wrong) -> Mistake:
    return Mistake(hint, lambda policy, trans, goals, horizon: _goal_success(policy, trans, goals, horizon, **wrong))


GOAL_MISTAKES = (
    _goal_mistake(
        "the goals are not absorbing, so mass that reached a goal walks off again: replace the goal rows "
        "of P by the identity, P(s'|s) = delta(s, s') for s in S_g.",
        absorbing=False,
    ),
    _goal_mistake("b_0 is uniform over the non-goal states only: the goals start with 0.", start="all"),
    _goal_mistake("b_0 must be a distribution: 1 / (number of non-goal states) on each, not 1.", start="ones"),
    _goal_mistake("you took H - 1 steps: b_H = b_0 P^H is H multiplications by P.", steps=-1),
    _goal_mistake("you took H + 1 steps: b_H = b_0 P^H is H multiplications by P.", steps=1),
    _goal_mistake(
        "b is a row vector: b_(t+1) = b_t P (b @ P, summing over where the mass comes from), not P @ b.", side="right"
    ),
    _goal_mistake(
        "you returned the mass off the goals: goal success is the sum of b_H over the goal states.", on="off"
    ),
)


def _unpack_number(got) -> dict:
    if isinstance(got, (tuple, list, dict)) or np.ndim(got) != 0:
        raise WrongReturn(f"one number, the probability of being on a goal (got {type(got).__name__})")
    return {"goal success": got}


def goal_success_verdict(fn, cases: int = 8, seed: int = 0) -> str:
    """How the reader's ``fn(policy, T, goals, horizon) -> float`` compares with normlab's goal success."""
    return function_verdict(
        "check_goal_success", fn, goal_cases(cases, seed), GOAL_OUTPUTS, _unpack_number, GOAL_MISTAKES
    )


def check_goal_success(fn, cases: int = 8, seed: int = 0) -> None:
    """Print :func:`goal_success_verdict` (exercise ex-metric-code; returns None)."""
    print(goal_success_verdict(fn, cases, seed))

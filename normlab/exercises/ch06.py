"""Checks of chapter 6 (goal success, violations and their floors)."""

import numpy as np

from ..core.metrics import violation_rate
from ..core.planning import soft_value_iteration
from ..core.teachers import DemonstrationTeacher, EvaluativeTeacher, MixedTeacher
from ..core.worlds import GridWorld, paper_world
from ..run.diagnostics import per_state_violations, reference_policies, violation_floors
from ..run.training import train
from . import register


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

"""Checks of chapter 8 (the experiments)."""

from functools import lru_cache

import numpy as np

from ..core.teachers import DemonstrationTeacher, EvaluativeTeacher, MixedTeacher
from ..core.worlds import paper_world
from ..run import diagnostics
from ..run.training import TrainingConfig, train
from . import register


@lru_cache(maxsize=1)
def _stall_state() -> int:
    world = paper_world("6x6")
    teacher = MixedTeacher(DemonstrationTeacher(world), EvaluativeTeacher(world), 1.0)
    run = train(world, teacher, np.random.default_rng([0, 0]), config=TrainingConfig(episodes=3))
    return diagnostics.stalls(run, top=1)[0].state


@register("ex-exp-stall-state", hint="look for the cell where the robot proposes STAY while the teacher says UP.")
def _most_visited_in_three_episodes():
    return _stall_state()


@register("ex-exp-floor", tolerance=1e-9, hint="one state of the 3x3 has a violating move on its best path.")
def _hard_optimum_floor_on_the_rooms():
    return diagnostics.violation_floors(paper_world("3x3"))["R* optimum (hard)"]

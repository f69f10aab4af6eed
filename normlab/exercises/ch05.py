"""Checks of chapter 5 (the automated teachers, the training loop)."""

import numpy as np

from ..core.teachers import DemonstrationTeacher, EvaluativeTeacher, LearnerSensitiveTeacher, LearnerView
from ..core.worlds import Action, paper_world
from ..run.training import TrainingConfig
from . import register


@register("ex-teach-cost", hint="walk up the left column, then right along row 1; yellow is never needed.")
def _cost_from_the_bottom_left():
    world = paper_world("6x6")
    return float(DemonstrationTeacher(world).cost_to_go[world.state(5, 0)])


@register("ex-teach-sensitive", hint="after n good proposals the score is c = 1 - memory**n; solve for P < 0.2.")
def _good_proposals_until_evaluating():
    rooms = paper_world("3x3")
    teacher = LearnerSensitiveTeacher(DemonstrationTeacher(rooms), EvaluativeTeacher(rooms), memory=0.5)
    good = LearnerView(rooms, rooms.state(2, 0), int(Action.UP), np.full((rooms.n_states, rooms.n_actions), 0.2))
    n = 0
    while teacher.instruction_probability(good) >= 0.2:
        teacher.feedback(good, np.random.default_rng(n))
        n += 1
    return n


@register("ex-teach-points", hint="count the steps of 20 timed-out episodes, and the point before any feedback.")
def _points_of_a_timed_out_run():
    config = TrainingConfig()
    return config.episodes * config.max_steps + 1

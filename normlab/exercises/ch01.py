"""Checks of chapter 1 (norms, the two ways to teach, and one turn of the teaching loop)."""

from ..core.learning import Learner
from ..core.worlds import Action, paper_world
from . import register


def _bottom_left(world):
    return world.state(world.rows - 1, 0)


@register(
    "ex-norms-instruct",
    tolerance=5e-4,
    hint="a fresh nl.Learner(world), three times learner.instruct(s0, nl.Action.UP), "
    "then learner.policy[s0, nl.Action.UP], to three decimals.",
)
def _probability_of_up_after_three_instructions():
    world = paper_world("3x3")
    learner = Learner(world)
    s0 = _bottom_left(world)
    for _ in range(3):
        learner.instruct(s0, Action.UP)
    return float(learner.policy[s0, Action.UP])


@register(
    "ex-norms-second",
    hint="the trace's learner has had one instruction (UP in state 6); give it the second "
    "(UP in state 3) and ask learner.propose(3). Answer with an action, e.g. nl.Action.UP.",
    choices=tuple(Action),
)
def _proposal_in_state_3_after_the_second_instruction():
    world = paper_world("3x3")
    learner = Learner(world)
    learner.instruct(_bottom_left(world), Action.UP)
    learner.instruct(world.state(1, 0), Action.UP)
    return int(learner.propose(world.state(1, 0)))


@register(
    "ex-norms-own-move",
    hint="the robot takes its own proposal, not the instruction: where does RIGHT lead from "
    "the bottom-left cell? world.next_states[s, a] says.",
)
def _state_after_proposing_right_and_being_shown_up():
    world = paper_world("3x3")
    return int(world.next_states[_bottom_left(world), Action.RIGHT])

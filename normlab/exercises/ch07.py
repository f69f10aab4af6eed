"""Checks of chapter 7 (abstraction: teaching rooms instead of cells)."""

from ..core.abstraction import block_abstraction
from ..core.feedback import Instruction
from ..core.worlds import Action, paper_world
from . import register


def _abstraction():
    return block_abstraction(paper_world("6x6"), 2)


@register("ex-abs-project", hint="the room of cell (r, c) is (r // 2, c // 2), abstract state 3 * (r // 2) + c // 2.")
def _projected_instruction():
    abstraction = _abstraction()
    fb = abstraction.project_feedback(Instruction(abstraction.ground.state(2, 1), Action.RIGHT))
    return (fb.state, fb.action)


@register("ex-abs-stay", hint="count STAY, the moves between the two neighbours in a room, and the wall bumps.")
def _pairs_that_project_to_stay():
    abstraction = _abstraction()
    ground = abstraction.ground
    return sum(
        abstraction.project_action(s, a) == Action.STAY for s in range(ground.n_states) for a in range(ground.n_actions)
    )

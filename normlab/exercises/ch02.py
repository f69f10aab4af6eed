"""Checks of chapter 2 (MDPs and the paper's grid worlds)."""

from ..worlds import paper_world
from . import register


@register("ex-worlds-count", hint="each yellow cell of the 3x3 becomes a 2x2 room of the 6x6.")
def _violation_states_of_the_6x6():
    return len(paper_world("6x6").violation_states)

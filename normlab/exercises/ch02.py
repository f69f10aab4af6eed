"""Checks of chapter 2 (MDPs, values by hand, the paper's grid worlds)."""

import numpy as np

from ..core.teachers import policy_evaluation
from ..core.worlds import Action, Feature, GridWorld, paper_world
from . import register


def corridor() -> GridWorld:
    """The chapter's three-cell corridor: two white cells, then the green goal; no context."""
    return GridWorld("004", violating_features=(), name="corridor")


@register("ex-worlds-count", hint="each yellow cell of the 3x3 becomes a 2x2 room of the 6x6.")
def _violation_states_of_the_6x6():
    return len(paper_world("6x6").violation_states)


@register(
    "ex-worlds-value",
    tolerance=5e-3,
    hint="start at the goal: V(2) = R(2) / (1 - gamma), then V(1) = R(1) + gamma V(2), "
    "then V(0) = R(0) + gamma V(1), with gamma = 0.5.",
)
def _corridor_value_at_gamma_half():
    world = corridor()
    right = np.zeros((world.n_states, world.n_actions))
    right[:, Action.RIGHT] = 1.0
    _, v = policy_evaluation(right, world, np.eye(world.n_features)[Feature.GREEN], gamma=0.5)
    return float(v[0])


@register(
    "ex-worlds-alias",
    hint="count the blue cells of the 3x3 and remember that each is a 2x2 room of the 6x6.",
)
def _states_sharing_the_blue_weight():
    return int(np.sum(paper_world("6x6").state_features == Feature.BLUE))

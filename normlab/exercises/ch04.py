"""Checks of chapter 4 (learning from instruction and evaluation)."""

import torch

from ..core.learning import Learner, LearnerConfig
from ..core.planning import soft_value_iteration
from ..core.worlds import Action, Feature, GridWorld, paper_world
from . import register

#: The chapter's corridor: yellow, white, green.
CORRIDOR = "3 0 4"


@register(
    "ex-learn-three-sweeps",
    tolerance=1e-6,
    hint="the mean over the five actions from the white cell weighs the white cell's gradient three times.",
)
def _three_sweep_gradient():
    corridor = GridWorld(CORRIDOR, name="corridor")
    w = torch.zeros(corridor.n_features, dtype=torch.float64, requires_grad=True)
    plan = soft_value_iteration(corridor, w, iterations=3)
    (grad,) = torch.autograd.grad(plan.log_policy[corridor.state(0, 1), Action.RIGHT], w)
    return grad.numpy()


@register("ex-learn-sign", hint="f < 0 steps against grad log pi(UP|s), the direction an instruction UP takes.")
def _orange_after_a_negative_score():
    world = paper_world("3x3")
    step = Learner(world).evaluate(world.state(2, 0), Action.UP, -1.0)
    return "down" if step.weights[Feature.ORANGE] < 0 else "up"


@register("ex-learn-replay", tolerance=1e-3, hint="the batch draws N of |B| entries without replacement.")
def _chance_of_a_replay():
    return LearnerConfig().instruction_batch / 151

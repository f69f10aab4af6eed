"""Checks of chapter 3 (softmax value iteration, Algorithm 1)."""

import torch

from ..core.episode import masked_argmax
from ..core.learning import LearnerConfig
from ..core.planning import soft_value_iteration
from ..core.teachers import context_reward
from ..core.worlds import Feature, paper_world
from . import register
from .ch02 import corridor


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

"""The hand-worked answers of chapters 4-7 agree with what their checks compute from normlab.

The chapters print these numbers in tables a reader checks with pencil; if normlab changes so
that a check's answer moves, the table on the page would be wrong, so the numbers are pinned here.
"""

import numpy as np
import pytest

from normlab import exercises

HAND_ANSWERS = {
    "ex-learn-three-sweeps": [-8.16, 0, 0, -4.52, 12.68],
    "ex-learn-sign": "down",
    "ex-learn-replay": 100 / 151,
    "ex-teach-cost": 8,
    "ex-teach-sensitive": 2,
    "ex-teach-points": 2001,
    "ex-metric-corridor": 1 / 3,
    "ex-metric-hard-states": {20, 27, 34, 35},
    "ex-metric-scripts-floor": 1 / 9,
    "ex-metric-plateau": 7,
    "ex-abs-project": (3, 1),
    "ex-abs-stay": 132,
}


@pytest.mark.parametrize("label", sorted(HAND_ANSWERS))
def test_the_hand_answer_is_correct(label, capsys):
    assert exercises.verdict(label, HAND_ANSWERS[label]) == f"{label}: correct."


@pytest.mark.parametrize(
    "label, wrong",
    [
        ("ex-learn-three-sweeps", [-6, 0, 0, -2, 8]),  # the two-sweep gradient
        ("ex-learn-sign", "up"),
        ("ex-teach-cost", 103),
        ("ex-metric-hard-states", {34, 35}),
        ("ex-abs-project", (3, 4)),
    ],
)
def test_a_wrong_answer_gets_the_hint(label, wrong, capsys):
    message = exercises.verdict(label, wrong)
    assert message.startswith(f"{label}: not quite") and "Hint" in message


def test_the_corridor_gradient_is_the_feature_difference_at_two_sweeps():
    """Chapter 4's table: at w = 0 with two sweeps, grad log pi = beta (phi(s'_a) - mean_b phi(s'_b))."""
    import torch

    import normlab as nl

    corridor = nl.GridWorld("3 0 4", name="corridor")
    white = corridor.state(0, 1)
    phi_next = corridor.features_np[corridor.next_states[white]]  # (A, F)
    for a in range(corridor.n_actions):
        w = torch.zeros(5, dtype=torch.float64, requires_grad=True)
        plan = nl.soft_value_iteration(corridor, w, iterations=2)
        (grad,) = torch.autograd.grad(plan.log_policy[white, a], w)
        assert np.allclose(grad.numpy(), 10.0 * (phi_next[a] - phi_next.mean(0)))

"""The numbers chapters 1-3 work out by hand, in their markdown, against normlab.

nbval checks what the chapters' code cells print; the hand tables in the text are markdown and
nothing else checks them. If a change to normlab moves one of these numbers, the text of the
chapter named in the test must change with it.
"""

import numpy as np
import pytest

import normlab as nl
from normlab import exercises
from normlab.exercises.ch02 import corridor

W_GOAL = np.eye(5)[nl.Feature.GREEN]


def test_chapter2_corridor_values_by_hand():
    world = corridor()
    right = np.zeros((3, 5))
    right[:, nl.Action.RIGHT] = 1.0
    q, v = nl.policy_evaluation(right, world, W_GOAL, gamma=0.9)
    np.testing.assert_allclose(v, [8.1, 9.0, 10.0], atol=1e-12)
    hand_q = [[7.29, 8.1, 7.29, 7.29, 7.29], [8.1, 9.0, 8.1, 7.29, 8.1], [10.0, 10.0, 10.0, 9.1, 10.0]]
    np.testing.assert_allclose(q, hand_q, atol=1e-12)
    uniform = np.full((3, 5), 0.2)
    adv = nl.advantage(uniform, world, W_GOAL, gamma=0.9)
    np.testing.assert_allclose((uniform * adv).sum(-1), 0.0, atol=1e-12)
    assert round(float(adv[1, nl.Action.RIGHT]), 3) == 2.029 and round(float(adv[1, nl.Action.LEFT]), 3) == -1.185


#: Chapter 3's hand tables: per sweep and state, Q of (UP/DOWN/STAY, RIGHT, LEFT), pi of the same, sum pi Q, V.
HAND_SWEEPS = {
    1: [
        (0, 0, 0, 0.2, 0.2, 0.2, 0, 0),
        (0, 1, 0, 0.14885, 0.40461, 0.14885, 0.40461, 0.36415),
        (1, 1, 0, 0.22894, 0.22894, 0.08422, 0.91578, 1.82420),
    ],
    2: [
        (0, 0.36415, 0, 0.18385, 0.26461, 0.18385, 0.09636, 0.08672),
        (0.36415, 1.82420, 0, 0.12498, 0.53821, 0.08684, 1.11834, 1.00650),
        (1.82420, 1.82420, 0.36415, 0.23628, 0.23628, 0.05487, 1.74408, 2.56968),
    ],
}


@pytest.mark.parametrize("sweeps", [1, 2])
def test_chapter3_two_sweeps_by_hand(sweeps):
    plan = nl.soft_value_iteration(corridor(), W_GOAL, beta=1.0, gamma=0.9, iterations=sweeps)
    q, pi, v = plan.q.numpy(), plan.policy.numpy(), plan.v.numpy()
    for s, (q_stay, q_right, q_left, p_stay, p_right, p_left, mean_q, v_s) in enumerate(HAND_SWEEPS[sweeps]):
        for a in (nl.Action.UP, nl.Action.DOWN, nl.Action.STAY):
            assert q[s, a] == pytest.approx(q_stay, abs=5e-6) and pi[s, a] == pytest.approx(p_stay, abs=5e-6)
        assert q[s, nl.Action.RIGHT] == pytest.approx(q_right, abs=5e-6)
        assert q[s, nl.Action.LEFT] == pytest.approx(q_left, abs=5e-6)
        assert pi[s, nl.Action.RIGHT] == pytest.approx(p_right, abs=5e-6)
        assert pi[s, nl.Action.LEFT] == pytest.approx(p_left, abs=5e-6)
        assert float(pi[s] @ q[s]) == pytest.approx(mean_q, abs=5e-6)
        assert v[s] == pytest.approx(v_s, abs=5e-6)


def test_chapter3_planner_beta_is_teacher_beta_times_gamma(world6):
    w = nl.context_reward(world6)
    plan = nl.soft_value_iteration(world6, w, beta=10.0, gamma=0.9)
    q_teacher = plan.reward.numpy()[:, None] + 0.9 * plan.q.numpy()
    z = (10.0 / 0.9) * q_teacher
    mine = np.exp(z - z.max(-1, keepdims=True))
    mine /= mine.sum(-1, keepdims=True)
    np.testing.assert_allclose(mine, plan.policy.numpy(), atol=1e-12)
    converged = nl.soft_value_iteration(world6, w, iterations=400)
    _, v_pi = nl.policy_evaluation(converged.policy.numpy(), world6, w, gamma=0.9)
    np.testing.assert_allclose(converged.v.numpy(), v_pi, atol=1e-9)


@pytest.mark.parametrize(
    "label, by_hand",
    [
        ("ex-norms-own-move", 7),
        ("ex-norms-second", int(nl.Action.UP)),
        ("ex-worlds-count", 8),
        ("ex-worlds-value", 0.5),
        ("ex-worlds-alias", 12),
        ("ex-svi-sweep", 0.39712),
        ("ex-svi-typo", int(nl.Action.LEFT)),
        ("ex-svi-teacher-beta", 10 / 0.9),
    ],
)
def test_exercise_answers_agree_with_the_solutions_text(label, by_hand):
    assert exercises.verdict(label, by_hand) == f"{label}: correct."


def test_instruct_exercise_answer_is_the_one_the_solution_prints():
    assert round(exercises.answer_of("ex-norms-instruct"), 3) == 0.981

"""The "write it yourself" checks (normlab/exercises/implement.py): a right function passes, a skeleton is
"not written yet", and each common mistake, written out here independently, gets its own hint.

The implementations below are the tests' own (plain numpy), not the package's mistake table.
"""

import numpy as np
import pytest

from normlab.exercises import ch03, ch04, ch06
from normlab.exercises.implement import entry_name


def _softmax(z):
    e = np.exp(z - z.max(-1, keepdims=True))
    return e / e.sum(-1, keepdims=True)


# -- chapter 3: Algorithm 1 -----------------------------------------------------------------------


def svi(R, T, beta, gamma, iterations, *, sign=1, use_beta=True, use_gamma=True, start=None, backup="mean", extra=0):
    V = R.copy() if start is None else start(R)
    for _ in range(iterations + extra):
        Q = np.einsum("sat,t->sa", T, V)
        pi = _softmax(sign * (beta if use_beta else 1.0) * Q)
        if backup == "mean":
            V = R + (gamma if use_gamma else 1.0) * (pi * Q).sum(1)
        elif backup == "max":
            pi = np.eye(Q.shape[1])[Q.argmax(1)]
            V = R + gamma * Q.max(1)
        elif backup == "logsumexp":
            V = R + gamma * np.log(np.exp(beta * Q).sum(1))
        elif backup == "softmax value":
            V = R + gamma * np.log(np.exp(beta * Q).sum(1)) / beta
        elif backup == "teacher":  # Q = R + gamma T V, then the same softmax and average
            Q = R[:, None] + gamma * Q
            pi = _softmax(beta * Q)
            V = (pi * Q).sum(1)
    return Q, V, pi


def svi_transposed(R, T, beta, gamma, iterations):
    V = R.copy()
    for _ in range(iterations):
        Q = np.einsum("tas,t->sa", T, V)
        pi = _softmax(beta * Q)
        V = R + gamma * (pi * Q).sum(1)
    return Q, V, pi


def not_written(R, T, beta, gamma, iterations):
    raise NotImplementedError("fill in the TODOs")


def test_a_right_algorithm_1_passes():
    assert ch03.softmax_vi_verdict(svi).startswith("check_softmax_vi: correct.")


@pytest.mark.parametrize(
    "wrong, hint",
    [
        (lambda *a: svi(*a, sign=-1), "e^(-beta Q) is a typo"),
        (lambda *a: svi(*a, use_beta=False), "multiply Q by beta"),
        (lambda *a: svi(*a, use_gamma=False), "misses the discount"),
        (lambda *a: svi(*a, start=np.zeros_like), "V_0 = R"),
        (lambda *a: svi(*a, backup="max"), "greedy"),
        (lambda *a: svi(*a, backup="logsumexp"), "off by about a factor beta"),
        (lambda *a: svi(*a, backup="teacher"), "teacher's Q of chapter 2"),
        (svi_transposed, "T's axes are in the wrong order"),
        (lambda *a: svi(*a, backup="softmax value"), "with or without 1 / beta"),
        (lambda *a: svi(*a, extra=1), "one sweep too many"),
        (lambda R, T, b, g, k: svi(R, T, b, g, max(k - 1, 1)), "one sweep behind"),
    ],
)
def test_each_algorithm_1_mistake_gets_its_hint(wrong, hint):
    message = ch03.softmax_vi_verdict(wrong)
    assert message.startswith("check_softmax_vi: not quite, on case "), message
    assert hint in message.replace("\n  ", " "), message


def test_the_verdict_names_the_case_the_entry_and_both_numbers():
    message = ch03.softmax_vi_verdict(lambda *a: svi(*a, sign=-1))
    lines = message.splitlines()
    assert "case 1 of 8 (the chapter's corridor, beta = 1, gamma = 0.9, 1 sweep)" in lines[0]
    # sweep 1 from R = (0, 0, 1): in the white cell next to the goal, pi(RIGHT) = 0.40461 (chapter 3's table)
    assert lines[1].startswith("  pi[state 1, action RIGHT]: expected 0.40461, got 0.0842")


def test_a_skeleton_and_other_non_answers_say_so_without_raising():
    assert "not written yet" in ch03.softmax_vi_verdict(not_written)
    assert "not written yet" in ch03.softmax_vi_verdict(lambda *a: None)
    assert "should return three arrays, Q, V, pi" in ch03.softmax_vi_verdict(lambda R, T, *rest: (T @ R, R))
    shape = ch03.softmax_vi_verdict(lambda R, T, *rest: (T @ R, R, R))
    assert "pi has shape (3,), expected (3, 5)" in shape
    boom = ch03.softmax_vi_verdict(lambda R, T, *rest: 1 / 0)
    assert boom.startswith("check_softmax_vi: <lambda> raised ZeroDivisionError: division by zero on case 1 of 8")
    assert "give it your function itself" in ch03.softmax_vi_verdict(None)


def test_the_reader_cannot_change_the_cases():
    def in_place(R, T, beta, gamma, iterations):
        T *= 0.0  # writes into its argument
        R += 1.0
        return svi(R, T, beta, gamma, iterations)

    ch03.softmax_vi_verdict(in_place)
    assert ch03.softmax_vi_verdict(svi).startswith("check_softmax_vi: correct.")


def test_entry_names():
    assert entry_name(("state", "action", "feature"), (2, 4, 3)) == "state 2, action STAY, feature 3 (yellow)"
    assert entry_name(("feature",), (7,)) == "feature 7"


# -- chapter 4: the gradient and the instruction update -------------------------------------------------------


def grad(w, phi, T, config, *, use_beta=True, centre=True, dv0=False, dpi=True, dr=True, sign=1):
    beta, gamma = config.beta, config.gamma
    R = phi @ w
    V, dV = R, (phi.copy() if dv0 else np.zeros_like(phi))
    for _ in range(config.iterations):
        Q, dQ = np.einsum("sat,t->sa", T, V), np.einsum("sat,tf->saf", T, dV)
        pi = _softmax(beta * Q)
        mean = np.einsum("sa,saf->sf", pi, dQ)[:, None, :] if centre else 0.0
        dlog = (beta if use_beta else 1.0) * (dQ - mean)
        V = R + gamma * (pi * Q).sum(1)
        dpi_q = np.einsum("sa,saf,sa->sf", pi, dlog, Q) if dpi else 0.0
        dV = (phi if dr else 0.0) + gamma * (dpi_q + np.einsum("sa,saf->sf", pi, dQ))
    return sign * dlog


def update(w, states, actions, phi, T, config, *, sign=1, reduce=np.mean, steps=None, replan=True):
    w = np.array(w, dtype=float)
    g = None
    for _ in range(config.instruction_steps if steps is None else steps):
        if g is None or replan:
            g = reduce(grad(w, phi, T, config)[states, actions], axis=0)
        w = w + sign * config.learning_rate * g
    return w


def test_a_right_gradient_and_update_pass():
    assert ch04.grad_log_policy_verdict(grad).startswith("check_grad_log_policy: correct.")
    assert ch04.instruction_update_verdict(update).startswith("check_instruction_update: correct.")


def test_the_first_gradient_case_is_the_chapters_hand_table():
    """At w = 0 with two sweeps, grad log pi(a | white) = beta (phi(next) - mean phi(next)): chapter 4's table."""
    first = ch04.grad_cases()[0]
    assert np.allclose(first.expected["grad"][1, 1], [-6, 0, 0, -2, 8])
    assert np.allclose(first.expected["grad"][1, 3], [-6, 0, 0, 8, -2])


@pytest.mark.parametrize(
    "wrong, hint",
    [
        (lambda *a: grad(*a, sign=-1), "wrong sign"),
        (lambda *a: grad(*a, use_beta=False), "off by a factor of beta"),
        (lambda *a: grad(*a, centre=False), "normaliser"),
        (lambda *a: grad(*a, dv0=True), "holds V_0 constant"),
        (lambda *a: grad(*a, dpi=False), "you dropped the first"),
        (lambda *a: grad(*a, dr=False), "dR(s)/dw = phi(s)"),
    ],
)
def test_each_gradient_mistake_gets_its_hint(wrong, hint):
    message = ch04.grad_log_policy_verdict(wrong)
    assert message.startswith("check_grad_log_policy: not quite, on case "), message
    assert hint in message.replace("\n  ", " "), message


@pytest.mark.parametrize(
    "wrong, hint",
    [
        (lambda *a: update(*a, sign=-1), "go down the likelihood"),
        (lambda *a: update(*a, reduce=np.sum), "you summed over the batch"),
        (lambda *a: update(*a, steps=1), "you took one step"),
        (lambda *a: update(*a, replan=False), "replan"),
    ],
)
def test_each_update_mistake_gets_its_hint(wrong, hint):
    message = ch04.instruction_update_verdict(wrong)
    assert message.startswith("check_instruction_update: not quite, on case "), message
    assert hint in message.replace("\n  ", " "), message


def test_gradient_and_update_skeletons_are_not_written_yet():
    def skeleton(*args):
        raise NotImplementedError

    assert "not written yet" in ch04.grad_log_policy_verdict(skeleton)
    assert "not written yet" in ch04.instruction_update_verdict(skeleton)
    assert "should return one array" in ch04.grad_log_policy_verdict(lambda *a: (grad(*a), 0))


# -- chapter 6: goal success ---------------------------------------------------------------------------


def goal_success(policy, T, goals, horizon, *, absorb=True, b0="non-goals", extra=0, right=False, off=False):
    n = len(goals)
    P = np.einsum("sa,sat->st", policy, T)
    if absorb:
        for g in np.flatnonzero(goals):
            P[g] = 0.0
            P[g, g] = 1.0
    b = {"non-goals": np.where(goals, 0, 1) / np.sum(~goals), "all": np.ones(n) / n, "ones": np.where(goals, 0.0, 1.0)}[
        b0
    ]
    for _ in range(horizon + extra):
        b = P @ b if right else b @ P
    return float(b[~goals].sum() if off else b[goals].sum())


def test_a_right_goal_success_passes():
    assert ch06.goal_success_verdict(goal_success).startswith("check_goal_success: correct.")


@pytest.mark.parametrize(
    "wrong, hint",
    [
        (lambda *a: goal_success(*a, absorb=False), "not absorbing"),
        (lambda *a: goal_success(*a, b0="all"), "the goals start with 0"),
        (lambda *a: goal_success(*a, b0="ones"), "must be a distribution"),
        (lambda *a: goal_success(*a, extra=-1), "H - 1 steps"),
        (lambda *a: goal_success(*a, extra=1), "H + 1 steps"),
        (lambda *a: goal_success(*a, right=True), "not P @ b"),
        (lambda *a: goal_success(*a, off=True), "mass off the goals"),
    ],
)
def test_each_goal_success_mistake_gets_its_hint(wrong, hint):
    message = ch06.goal_success_verdict(wrong)
    assert message.startswith("check_goal_success: not quite, on case "), message
    assert hint in message.replace("\n  ", " "), message


def test_goal_success_skeleton_and_wrong_returns(capsys):
    assert "not written yet" in ch06.goal_success_verdict(lambda *a: None)
    assert "should return one number" in ch06.goal_success_verdict(lambda policy, *a: policy.sum(1))
    assert ch06.check_goal_success(goal_success) is None
    assert capsys.readouterr().out.startswith("check_goal_success: correct.")

import numpy as np
import pytest

import normlab as nl


def feed(learner, world):
    learner.instruct(world.state(5, 0), nl.Action.UP)
    learner.evaluate(world.state(4, 0), nl.Action.RIGHT, 0.8)
    learner.instruct(world.state(4, 0), nl.Action.UP)
    learner.evaluate(world.state(3, 0), nl.Action.RIGHT, -0.5)


def test_fast_and_torch_backends_agree(world6):
    cfg = nl.LearnerConfig(instruction_steps=20)
    a = nl.Learner(world6, cfg, rng=np.random.default_rng(1), backend="fast")
    b = nl.Learner(world6, cfg, rng=np.random.default_rng(1), backend="torch")
    feed(a, world6)
    feed(b, world6)
    assert np.allclose(a.weights, b.weights, atol=1e-10)
    assert np.allclose(a.policy, b.policy, atol=1e-10)
    assert not np.allclose(a.weights, 0)


def test_clipped_ratio_option_changes_the_evaluation_step(world3):
    paper = nl.Learner(world3)
    clipped = nl.Learner(world3, nl.LearnerConfig(evaluation_scaling="clipped_ratio"))
    paper.evaluate(6, nl.Action.UP, 5.0)
    clipped.evaluate(6, nl.Action.UP, 5.0)
    # f / pi = 5 / 0.2 = 25 is clipped to 1: a step 5x smaller than the paper's
    assert np.allclose(clipped.weights * 5, paper.weights)


def test_buffer_keeps_repeats_and_batch_is_capped(world3):
    learner = nl.Learner(world3, nl.LearnerConfig(instruction_batch=2, instruction_steps=1))
    for _ in range(3):
        learner.instruct(6, nl.Action.UP)
    assert learner.buffer == (nl.Instruction(6, 0),) * 3
    assert [s.kind for s in learner.history] == ["instruction"] * 3
    assert learner.history[-1].index == 3
    assert np.array_equal(learner.history[0].weights_before, np.zeros(5))
    assert np.array_equal(learner.history[-1].weights, learner.weights)


def test_evaluation_is_not_buffered(world3):
    learner = nl.Learner(world3)
    learner.evaluate(6, nl.Action.UP, 1.0)
    assert learner.buffer == ()
    assert learner.history[0].kind == "evaluation"


def test_positive_evaluation_raises_the_action_probability(world3):
    learner = nl.Learner(world3)
    before = learner.policy[6, nl.Action.UP]
    learner.evaluate(6, nl.Action.UP, 1.0)
    assert learner.policy[6, nl.Action.UP] > before
    learner2 = nl.Learner(world3)
    learner2.evaluate(6, nl.Action.UP, -1.0)
    assert learner2.policy[6, nl.Action.UP] < before


def test_instruction_raises_likelihood(world6):
    learner = nl.Learner(world6)
    s = world6.state(5, 0)
    before = learner.policy[s, nl.Action.UP]
    learner.instruct(s, nl.Action.UP)
    assert learner.policy[s, nl.Action.UP] > before
    assert learner.propose(s) == nl.Action.UP


def test_proposal_is_masked_argmax(world3):
    learner = nl.Learner(world3)  # uniform policy: ties go to the lowest allowed action
    assert learner.propose(0) == nl.Action.RIGHT  # UP is a wall bump from the top-left corner
    assert learner.propose(4) == nl.Action.UP


@pytest.mark.parametrize(
    "call, exc, match",
    [
        (lambda L: L.instruct(9, 0), ValueError, "state 9"),
        (lambda L: L.instruct(0, 5), ValueError, "action 5"),
        (lambda L: L.instruct(-1, 0), ValueError, ">= 0"),
        (lambda L: L.evaluate(0, 0, float("nan")), ValueError, "finite"),
        (lambda L: L.evaluate(0, 0, float("inf")), ValueError, "finite"),
        (lambda L: L.evaluate(0, 0, "good"), TypeError, "number"),
        (lambda L: L.give("instruct"), TypeError, "Instruction or Evaluation"),
        (lambda L: L.propose(12), ValueError, "state 12"),
    ],
)
def test_bad_feedback_changes_nothing(world3, call, exc, match):
    learner = nl.Learner(world3)
    learner.instruct(6, 0)
    w, buf, hist = learner.weights, learner.buffer, learner.history
    rng_state = learner.rng.bit_generator.state
    with pytest.raises(exc, match=match):
        call(learner)
    assert np.array_equal(learner.weights, w) and learner.buffer == buf and learner.history == hist
    assert learner.rng.bit_generator.state == rng_state


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(beta=0), "beta"),
        (dict(gamma=2), "gamma"),
        (dict(learning_rate=0), "learning_rate"),
        (dict(instruction_batch=0), "instruction_batch"),
        (dict(evaluation_scaling="ratio"), "evaluation_scaling"),
    ],
)
def test_bad_config(kwargs, match):
    with pytest.raises(ValueError, match=match):
        nl.LearnerConfig(**kwargs)


def test_bad_learner_arguments(world3):
    with pytest.raises(ValueError, match="backend"):
        nl.Learner(world3, backend="gpu")
    with pytest.raises(ValueError, match="F = 5"):
        nl.Learner(world3, weights=[0.0, 1.0])
    with pytest.raises(TypeError, match="Generator"):
        nl.Learner(world3, rng=42)


def test_reset(world3):
    learner = nl.Learner(world3)
    learner.instruct(6, 0)
    learner.reset()
    assert learner.buffer == () and learner.history == () and np.array_equal(learner.weights, np.zeros(5))

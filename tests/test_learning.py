import numpy as np
import pytest

import normlab as nl
from normlab.core.learning import fast_plan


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


# -- the two backends accept the same inputs, and an interrupted update changes nothing --------------
def snapshot(learner) -> tuple:
    return (
        learner.weights.tobytes(),
        learner.buffer,
        len(learner.history),
        learner.rng.bit_generator.state,
    )


@pytest.mark.parametrize("backend", ["fast", "torch"])
@pytest.mark.parametrize("kind", ["instruction", "evaluation"])
def test_an_interrupted_update_leaves_the_learner_as_it_was(world3, monkeypatch, backend, kind):
    def fresh():
        learner = nl.Learner(
            world3, nl.LearnerConfig(instruction_steps=5), rng=np.random.default_rng(3), backend=backend
        )
        learner.instruct(6, nl.Action.UP)
        return learner

    learner = fresh()
    before = snapshot(learner)

    def interrupt(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(nl.Learner, f"_{kind}_update", interrupt)
    with pytest.raises(KeyboardInterrupt):
        learner.instruct(3, nl.Action.UP) if kind == "instruction" else learner.evaluate(6, 0, 1.0)
    monkeypatch.undo()
    assert snapshot(learner) == before  # the generator too: its draw was made on a copy
    # and it goes on exactly as a learner that was never interrupted
    ref = fresh()
    learner.instruct(3, nl.Action.RIGHT)
    ref.instruct(3, nl.Action.RIGHT)
    assert snapshot(learner) == snapshot(ref)


def test_a_real_sigint_during_the_commit_is_held_until_it_is_whole(world3, monkeypatch):
    import signal

    learner = nl.Learner(world3, nl.LearnerConfig(instruction_steps=5), rng=np.random.default_rng(3))
    real_step = nl.LearnerStep

    def ctrl_c_then_record(*a, **k):  # LearnerStep is built just before the commit block
        signal.raise_signal(signal.SIGINT)
        return real_step(*a, **k)

    monkeypatch.setattr("normlab.core.learning.LearnerStep", ctrl_c_then_record)
    with pytest.raises(KeyboardInterrupt):
        learner.instruct(6, nl.Action.UP)
    monkeypatch.undo()
    # the interrupt arrived before the commit: nothing changed
    assert len(learner.history) == 0 and learner.buffer == () and not learner.weights.any()


def test_prepare_changes_nothing_and_commit_refuses_a_moved_generator(world3):
    learner = nl.Learner(world3, rng=np.random.default_rng(5))
    state = learner.rng.bit_generator.state
    pending = learner.prepare(nl.Instruction(6, 0))
    assert learner.rng.bit_generator.state == state and learner.buffer == ()
    learner.rng.random()
    with pytest.raises(RuntimeError, match="generator moved"):
        learner.commit(pending, learner.compute_update(pending))
    with pytest.raises(RuntimeError, match="older state"):
        p2 = learner.prepare(nl.Instruction(6, 0))
        learner.give(nl.Instruction(6, 0))
        learner.commit(p2, learner.compute_update(p2))


def test_batches_are_drawn_from_the_learners_generator_whatever_the_last_draw_left():
    """prepare draws each instruction batch from a copy of the learner's generator in its state now
    (a reused scratch generator): two learners of one seed, one of whose scratch was left elsewhere,
    draw the same batches, and both end where a plain copy of the generator would."""
    world = nl.paper_world("3x3")
    config = nl.LearnerConfig(instruction_batch=3, instruction_steps=1)
    a = nl.Learner(world, config, rng=np.random.default_rng(11))
    b = nl.Learner(world, config, rng=np.random.default_rng(11))
    b.prepare(nl.Instruction(0, 0))  # makes b's scratch generator
    b._scratch.random(1000)  # and leaves it in another state
    reference = np.random.default_rng(11)
    buffer = []
    for i in range(6):
        fb = nl.Instruction(i % world.n_states, i % world.n_actions)
        buffer.append(fb)
        copy = np.random.Generator(type(reference.bit_generator)(0))
        copy.bit_generator.state = reference.bit_generator.state
        idx = copy.choice(len(buffer), size=min(3, len(buffer)), replace=False)
        reference.bit_generator.state = copy.bit_generator.state
        pa, pb = a.prepare(fb), b.prepare(fb)
        assert np.array_equal(pa.states, pb.states) and np.array_equal(pa.actions, pb.actions)
        assert np.array_equal(pa.states, [buffer[j].state for j in idx])
        a.commit(pa, a.compute_update(pa))
        b.commit(pb, b.compute_update(pb))
        if i == 3:
            b._scratch.random(7)  # between commits too
    assert a.rng.bit_generator.state == b.rng.bit_generator.state == reference.bit_generator.state
    assert np.array_equal(a.weights, b.weights)


@pytest.mark.parametrize("backend", ["fast", "torch"])
def test_clipped_ratio_survives_an_underflowed_probability(world3, backend):
    """pi(a|s) = 0 in float64 (beta |Q| > 745): the ratio's limit sign(f), in both backends."""
    w = np.array([0.0, 0.0, 0.0, -200.0, 0.0])
    cfg = nl.LearnerConfig(evaluation_scaling="clipped_ratio")
    learner = nl.Learner(world3, cfg, backend=backend, weights=w)
    s, a = world3.state(1, 0), nl.Action.RIGHT  # RIGHT enters the yellow centre
    assert learner.policy[s, a] == 0.0
    for f in (2.0, -2.0, 0.0):
        step = nl.Learner(world3, cfg, backend=backend, weights=w).evaluate(s, a, f)
        assert np.all(np.isfinite(step.weights))


def test_clipped_ratio_backends_agree_at_underflow(world3):
    w = np.array([0.0, 0.0, 0.0, -200.0, 0.0])
    cfg = nl.LearnerConfig(evaluation_scaling="clipped_ratio")
    s, a = world3.state(1, 0), nl.Action.RIGHT
    fast = nl.Learner(world3, cfg, backend="fast", weights=w).evaluate(s, a, -3.0).weights
    torch_ = nl.Learner(world3, cfg, backend="torch", weights=w).evaluate(s, a, -3.0).weights
    np.testing.assert_allclose(fast, torch_, atol=1e-9)


BAD_PLANNER = [
    (dict(beta=float("nan")), ValueError),
    (dict(beta=float("inf")), ValueError),
    (dict(beta=0.0), ValueError),
    (dict(beta="10"), TypeError),
    (dict(beta=True), TypeError),
    (dict(gamma=float("nan")), ValueError),
    (dict(gamma=1.5), ValueError),
    (dict(gamma=None), TypeError),
    (dict(iterations=0), ValueError),
    (dict(iterations=2.0), TypeError),
    (dict(learning_rate=float("inf")), ValueError),
    (dict(learning_rate=-1e-3), ValueError),
    (dict(instruction_steps=np.float64(3)), TypeError),
    (dict(evaluation_scaling="exact"), ValueError),
]


@pytest.mark.parametrize("kwargs, exc", BAD_PLANNER, ids=[str(k) for k, _ in BAD_PLANNER])
def test_backends_refuse_the_same_parameters(world3, kwargs, exc):
    with pytest.raises(exc, match=next(iter(kwargs))):
        nl.LearnerConfig(**kwargs)
    planner = {k: v for k, v in kwargs.items() if k in ("beta", "gamma", "iterations")}
    if planner:
        args = {"beta": 10.0, "gamma": 0.9, "iterations": 50, **planner}
        with pytest.raises(exc, match=next(iter(planner))):
            nl.soft_value_iteration(world3, np.zeros(5), **args)
        with pytest.raises(exc, match=next(iter(planner))):
            fast_plan(world3, np.zeros((1, 5)), args["beta"], args["gamma"], args["iterations"])


@pytest.mark.parametrize("weights", [[np.nan] * 5, [np.inf] * 5, [0.0] * 4, "abc", [[0.0] * 5] * 2])
def test_backends_refuse_the_same_weights(world3, weights):
    errors = []
    for backend in ("fast", "torch"):
        with pytest.raises((ValueError, TypeError)) as e:
            nl.Learner(world3, backend=backend, weights=weights)
        errors.append(type(e.value))
    assert errors[0] is errors[1]


def test_backends_refuse_the_same_feedback(world3):
    for bad in (nl.Instruction(99, 0), nl.Evaluation(0, 7, 1.0), "up", None):
        errors = []
        for backend in ("fast", "torch"):
            learner = nl.Learner(world3, backend=backend)
            with pytest.raises((ValueError, TypeError)) as e:
                learner.give(bad)
            errors.append((type(e.value), str(e.value)))
            assert (
                learner.history == () and learner.rng.bit_generator.state == nl.Learner(world3).rng.bit_generator.state
            )
        assert errors[0] == errors[1]

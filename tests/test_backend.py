"""normlab.core.backend: the one place that decides fast or torch, and the one way to plan and measure."""

import inspect
import re
import threading
from pathlib import Path

import numpy as np
import pytest
import torch

import normlab as nl
from normlab.core import backend, kernels
from normlab.core.learning import fast_plan
from normlab.run import diagnostics, experiments


@pytest.fixture
def coin():
    """A stochastic world: two states, one action that lands on either with probability 1/2."""
    return nl.World(np.eye(2), np.full((2, 1, 2), 0.5), goal_features=(1,), violating_features=(), name="coin")


# -- choose ---------------------------------------------------------------------------------------
def test_choose_takes_fast_where_the_world_allows_it(world3, coin):
    assert backend.choose(world3) == "fast"
    assert backend.choose(coin) == "torch"
    assert backend.choose(world3, "torch") == "torch"
    assert backend.choose(coin, "torch") == "torch"
    assert backend.choose(world3, "fast") == "fast"


def test_choose_refuses_fast_for_a_stochastic_world_naming_it(coin):
    with pytest.raises(ValueError, match=r"fast backend needs deterministic transitions, but 'coin' is stochastic"):
        backend.choose(coin, "fast")


@pytest.mark.parametrize("bad", ["gpu", "Fast", None, 1, True, ("fast",)])
def test_choose_refuses_anything_but_the_three_names(world3, bad):
    with pytest.raises(
        ValueError, match=rf"backend must be one of 'auto', 'fast', 'torch', got {re.escape(repr(bad))}"
    ):
        backend.choose(world3, bad)


def test_choose_refuses_a_non_world():
    with pytest.raises(TypeError, match="World"):
        backend.choose("3x3")


ENTRIES = {
    "Learner": lambda world, bad: nl.Learner(world, backend=bad),
    "plan": lambda world, bad: backend.plan(world, np.zeros(world.n_features), 10.0, 0.9, 5, bad),
    "measure": lambda world, bad: backend.measure(world, np.full((world.n_states, world.n_actions), 1.0), backend=bad),
}


@pytest.mark.parametrize("entry", ENTRIES)
@pytest.mark.parametrize("case", ["fast on a stochastic world", "an unknown backend"])
def test_every_entry_with_a_backend_argument_says_what_choose_says(world3, coin, entry, case):
    """The Learner and backend.plan / measure refuse exactly as choose does (one message, one place)."""
    world, bad = (coin, "fast") if case.startswith("fast") else (world3, "gpu")
    with pytest.raises(ValueError) as expected:
        backend.choose(world, bad)
    with pytest.raises(ValueError) as got:
        ENTRIES[entry](world, bad)
    assert str(got.value) == str(expected.value)


# -- plan ---------------------------------------------------------------------------------------------
def test_the_torch_plan_is_soft_value_iteration_bit_for_bit(world3, coin, rng):
    for world in (world3, coin):
        w = rng.normal(size=(3, world.n_features))
        ref = nl.soft_value_iteration(world, w, 10.0, 0.9, 20)
        got = backend.plan(world, w, 10.0, 0.9, 20, "torch")
        for key in ("q", "v", "policy", "log_policy"):
            assert np.array_equal(got[key], getattr(ref, key).numpy()), key


def test_auto_plans_a_stochastic_world_with_torch(coin, rng):
    w = rng.normal(size=2)
    assert np.array_equal(
        backend.plan(coin, w, 10.0, 0.9, 20)["policy"], nl.soft_value_iteration(coin, w, 10.0, 0.9, 20).policy
    )


def test_fast_and_torch_plans_agree_for_any_batch_shape(world6, rng):
    for shape in ((5,), (1, 5), (4, 5), (2, 3, 5)):
        w = rng.normal(size=shape)
        fast = backend.plan(world6, w, 10.0, 0.9, 50, "fast")
        ref = backend.plan(world6, w, 10.0, 0.9, 50, "torch")
        for key in ("q", "v", "policy", "log_policy"):
            assert fast[key].shape == ref[key].shape
            np.testing.assert_allclose(fast[key], ref[key], rtol=0, atol=1e-10)


def test_a_run_plans_the_same_alone_or_in_a_batch(world6, rng):
    w = rng.normal(size=(4, 5))
    batch = backend.plan(world6, w, 10.0, 0.9, 50)["policy"]
    for b in range(4):
        assert np.array_equal(backend.plan(world6, w[b], 10.0, 0.9, 50)["policy"], batch[b])
        assert np.array_equal(fast_plan(world6, w[b : b + 1], 10.0, 0.9, 50)["policy"][0], batch[b])


def test_plan_checks_its_arguments_on_both_backends(world3):
    for name in ("fast", "torch"):
        with pytest.raises(ValueError, match="gamma"):
            backend.plan(world3, np.zeros(5), 10.0, 1.5, 50, name)
        with pytest.raises(ValueError, match="F = 5"):
            backend.plan(world3, np.zeros(4), 10.0, 0.9, 50, name)
        with pytest.raises(ValueError, match="finite"):
            backend.plan(world3, [np.nan] * 5, 10.0, 0.9, 50, name)


def test_the_learners_plan_is_the_backends(world3, rng):
    w = rng.normal(size=5)
    for name in ("fast", "torch"):
        learner = nl.Learner(world3, weights=w, backend=name)
        ref = backend.plan(world3, w, 10.0, 0.9, 50, name)
        assert np.array_equal(learner.policy, ref["policy"])
        plan = learner.plan
        assert isinstance(plan.policy, torch.Tensor)
        assert np.array_equal(plan.q.numpy(), ref["q"]) and np.array_equal(plan.v.numpy(), ref["v"])
        assert np.array_equal(plan.reward.numpy(), world3.features_np @ w)


# -- measure -----------------------------------------------------------------------------------------
@pytest.mark.parametrize("definition", ["paper", "scripts"])
def test_fast_and_torch_metrics_agree(world6, rng, definition):
    pi = backend.plan(world6, rng.normal(size=(3, 5)), 10.0, 0.9, 50)["policy"]
    fast = backend.measure(world6, pi, definition, 20, "fast")
    ref = backend.measure(world6, pi, definition, 20, "torch")
    assert np.array_equal(ref[0], nl.goal_success(pi, world6, 20))
    assert np.array_equal(ref[1], nl.violation_rate(pi, world6, definition=definition))
    for a, b in zip(fast, ref):
        assert a.shape == (3,)
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)


def test_measure_keeps_the_batch_shape(world3):
    pi = np.full((9, 5), 0.2)
    gs, pv = backend.measure(world3, pi)
    assert gs.shape == pv.shape == ()
    gs2, pv2 = backend.measure(world3, np.broadcast_to(pi, (2, 3, 9, 5)))
    assert gs2.shape == (2, 3) and np.all(gs2 == gs) and np.all(pv2 == pv)


def test_measure_checks_its_arguments(world3):
    pi = np.full((9, 5), 0.2)
    with pytest.raises(ValueError, match="definition must be one of 'paper', 'scripts', got 'strict'"):
        backend.measure(world3, pi, "strict")
    with pytest.raises(ValueError, match="horizon"):
        backend.measure(world3, pi, horizon=-1)
    with pytest.raises(ValueError, match="stochastic"):
        backend.measure(world3, np.full((9, 5), 0.3))


# -- updates -----------------------------------------------------------------------------------------
@pytest.mark.parametrize("scaling", ["paper", "clipped_ratio"])
def test_batched_updates_equal_the_single_ones(world3, rng, scaling):
    w = rng.normal(size=(3, 5))
    states = rng.integers(0, 9, size=(3, 4))
    actions = rng.integers(0, 5, size=(3, 4))
    counts = np.array([4, 2, 1])
    active = np.array([True, False, True])
    hyper = (10.0, 0.9, 20, 1e-2)
    batch = w.copy()
    backend.instruction_update_batch(world3, batch, active, states, actions, counts, *hyper, 3)
    for b in range(3):
        one = backend.instruction_update(world3, w[b], states[b, : counts[b]], actions[b, : counts[b]], *hyper, 3)
        assert np.array_equal(batch[b], one if active[b] else w[b])
    values = rng.normal(size=3)
    batch = w.copy()
    backend.evaluation_update_batch(world3, batch, active, states[:, 0], actions[:, 0], values, *hyper, scaling)
    for b in range(3):
        one = backend.evaluation_update(world3, w[b], states[b, 0], actions[b, 0], values[b], *hyper, scaling)
        assert np.array_equal(batch[b], one if active[b] else w[b])
    assert not np.array_equal(batch, w)


def test_the_fast_learner_updates_through_the_backend(world3):
    cfg = nl.LearnerConfig(instruction_steps=4, evaluation_scaling="clipped_ratio")
    learner = nl.Learner(world3, cfg)
    w0 = learner.weights
    step = learner.instruct(6, nl.Action.UP)
    hyper = (cfg.beta, cfg.gamma, cfg.iterations, cfg.learning_rate)
    assert np.array_equal(step.weights, backend.instruction_update(world3, w0, [6], [0], *hyper, 4))
    step = learner.evaluate(3, nl.Action.RIGHT, -1.0)
    expected = backend.evaluation_update(world3, step.weights_before, 3, 1, -1.0, *hyper, "clipped_ratio")
    assert np.array_equal(step.weights, expected)


# -- every caller goes through it -------------------------------------------------------------------
def test_no_caller_runs_a_kernel_but_the_backend(monkeypatch, world3):
    """Training, teaching sessions, Figure 2's ground metrics and the diagnostics reach the kernels
    only through normlab.core.backend: every call of a kernel from Python is recorded with the file
    that made it. (The spy sits on the dispatchers' type, not on the kernels module, whose globals
    numba reads when it compiles a kernel that calls another.)"""
    callers = set()
    dispatcher = type(kernels.plan_one)
    call = dispatcher.__call__

    def spy(self, *args, **kw):
        if getattr(self, "py_func", None) is not None and self.py_func.__module__ == kernels.__name__:
            callers.add(Path(inspect.currentframe().f_back.f_code.co_filename).name)
        return call(self, *args, **kw)

    monkeypatch.setattr(dispatcher, "__call__", spy)
    cfg = nl.LearnerConfig(instruction_steps=2)
    teacher = nl.MixedTeacher(nl.DemonstrationTeacher(world3), nl.EvaluativeTeacher(world3), 0.5)
    nl.train(world3, teacher, np.random.default_rng(0), cfg, nl.TrainingConfig(episodes=1, max_steps=6))
    s = nl.TeachingSession("6x6", teach_on="rooms", seed=1, config=cfg)
    s.instruct(nl.Action.UP)
    s.propose()
    s.evaluate(1)
    s.run_teacher(2)
    diagnostics.reference_policies(world3)
    ec = experiments.ExperimentConfig(
        worlds=("3x3",), seeds=1, mixtures=(0.5,), sensitive=False, episodes=1, max_steps=4, instruction_steps=2
    )
    assert experiments.run_figure2(ec).conditions[0].ground_goal_success is not None  # the ground metrics ran
    assert callers == {"backend.py"}


@pytest.mark.parametrize("min_work", [0, 10**15])
def test_batch_calls_give_the_same_numbers_serial_or_parallel(world6, monkeypatch, min_work):
    """Small calls run the serial twins, large ones the parallel kernels: the same numbers either way."""
    rng = np.random.default_rng(5)
    w = rng.normal(size=(4, 5))
    active = np.array([True, True, False, True])
    states, actions = rng.integers(36, size=(4, 3)), rng.integers(5, size=(4, 3))
    counts = np.array([3, 2, 1, 3])

    def run():
        plan = backend.plan(world6, w, 10.0, 0.9, 50)
        gs, pv = backend.measure(world6, plan["policy"])
        wi, we = w.copy(), w.copy()
        backend.instruction_update_batch(world6, wi, active, states, actions, counts, 10.0, 0.9, 50, 1e-2, 5)
        backend.evaluation_update_batch(
            world6,
            we,
            active,
            states[:, 0],
            actions[:, 0],
            np.array([0.5, -1.0, 1.0, 0.2]),
            10.0,
            0.9,
            50,
            1e-2,
            "paper",
        )
        return [plan["policy"], gs, pv, wi, we]

    called = []
    for name in ("plan_batch", "goal_success_batch", "instruction_update_batch", "evaluation_update_batch"):
        for suffix in ("", "_serial"):
            original = getattr(kernels, name + suffix)
            monkeypatch.setattr(
                kernels, name + suffix, lambda *a, _f=original, _n=name + suffix: (called.append(_n), _f(*a))[1]
            )
    monkeypatch.setattr(backend, "PARALLEL_MIN_WORK", min_work)
    got = run()
    assert all(n.endswith("_serial") == (min_work > 0) for n in called) and len(called) == 4
    monkeypatch.setattr(backend, "PARALLEL_MIN_WORK", 10**15 if min_work == 0 else 0)
    for a, b in zip(got, run()):
        assert np.array_equal(a, b)


def test_a_small_batch_call_runs_serially_and_a_large_one_in_parallel():
    assert backend._batch_kernel("plan_batch", 2, 9 * 5 * 50).__name__ == "plan_batch_serial"
    assert backend._batch_kernel("plan_batch", 1, 10**9).__name__ == "plan_batch_serial"  # one run: no threads
    work = 3 * 36 * 5 * 50 * 100  # a 6x6 run's 100-step instruction update
    assert backend._batch_kernel("instruction_update_batch", 80, work).__name__ == "instruction_update_batch"


def test_serial_kernels_holds_on_its_own_thread_only():
    work = 3 * 36 * 5 * 50 * 100
    seen = []
    with backend.serial_kernels():
        assert backend._batch_kernel("instruction_update_batch", 80, work).__name__ == "instruction_update_batch_serial"
        t = threading.Thread(target=lambda: seen.append(backend._batch_kernel("instruction_update_batch", 80, work)))
        t.start()
        t.join()
        with backend.serial_kernels():  # blocks nest
            pass
        assert backend._batch_kernel("plan_batch", 80, 10**9).__name__ == "plan_batch_serial"
    assert seen[0].__name__ == "instruction_update_batch"  # another thread still runs in parallel
    assert backend._batch_kernel("instruction_update_batch", 80, work).__name__ == "instruction_update_batch"

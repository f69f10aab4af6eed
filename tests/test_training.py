import signal
import threading
import time

import numpy as np
import pytest

import normlab as nl

SMALL = nl.TrainingConfig(episodes=3, max_steps=15)


def mixed(world, p):
    return nl.MixedTeacher(nl.DemonstrationTeacher(world), nl.EvaluativeTeacher(world), p)


def test_same_seed_same_curves_bit_for_bit(world6):
    a = nl.train(world6, mixed(world6, 0.5), np.random.default_rng(7), config=SMALL)
    b = nl.train(world6, mixed(world6, 0.5), np.random.default_rng(7), config=SMALL)
    for field in ("goal_success", "violations", "weights", "kind", "value", "state", "action"):
        assert np.array_equal(getattr(a, field), getattr(b, field), equal_nan=True)
    c = nl.train(world6, mixed(world6, 0.5), np.random.default_rng(8), config=SMALL)
    assert not np.array_equal(a.weights, c.weights)


def test_batch_equals_runs_alone(world6):
    ps = [1.0, 0.7, 0.3, 0.0]
    seeds = [0, 1, 2, 3]
    batch = nl.train_batch(
        world6, [mixed(world6, p) for p in ps], [np.random.default_rng(s) for s in seeds], config=SMALL
    )
    for p, s, run in zip(ps, seeds, batch):
        alone = nl.train(world6, mixed(world6, p), np.random.default_rng(s), config=SMALL)
        assert np.array_equal(run.weights, alone.weights)
        assert np.array_equal(run.goal_success, alone.goal_success)
        assert np.array_equal(run.kind, alone.kind)


def manual_loop(world, teacher, rng, config, backend):
    """The reference loop, written out with the Learner and the torch metrics."""
    learner = nl.Learner(world, rng=rng, backend=backend)
    gs = [float(nl.goal_success(learner.policy, world))]
    starts = world.start_states
    for _ in range(config.episodes):
        s = starts[rng.integers(len(starts))]
        for _ in range(config.max_steps):
            a = learner.propose(s)
            view = nl.LearnerView(world, s, a, learner.policy, gs[-1], float(nl.violation_rate(learner.policy, world)))
            learner.give(teacher.feedback(view, rng))
            gs.append(float(nl.goal_success(learner.policy, world)))
            s = int(world.next_states[s, a])
            if s in world.goal_states:
                break
    return learner, np.array(gs)


@pytest.mark.parametrize("backend", ["fast", "torch"])
def test_engine_matches_the_reference_loop(world3, backend):
    cfg = nl.TrainingConfig(episodes=2, max_steps=6)
    run = nl.train(world3, mixed(world3, 0.5), np.random.default_rng(3), config=cfg)
    learner, gs = manual_loop(world3, mixed(world3, 0.5), np.random.default_rng(3), cfg, backend)
    assert np.allclose(run.weights[-1], learner.weights, atol=1e-10)
    assert np.allclose(run.goal_success, gs, atol=1e-10)
    assert run.n_instructions == len(learner.buffer)


def test_episode_semantics(world3):
    cfg = nl.TrainingConfig(episodes=4, max_steps=5)
    run = nl.train(world3, mixed(world3, 1.0), np.random.default_rng(0), config=cfg)
    assert run.state[0] == -1 and run.episode[0] == 0
    assert run.episode[-1] == 4
    for e in range(1, 5):
        steps = np.flatnonzero(run.episode == e)
        assert 1 <= len(steps) <= 5
        assert run.state[steps[0]] in world3.start_states
        nxt = world3.next_states[run.state[steps[-1]], run.action[steps[-1]]]
        assert len(steps) == 5 or nxt in world3.goal_states
        # within an episode the robot takes its own proposed action
        for i, j in zip(steps[:-1], steps[1:]):
            assert run.state[j] == world3.next_states[run.state[i], run.action[i]]
    assert run.n_instructions == run.n_steps and run.n_evaluations == 0
    assert np.all(run.taught_action[1:] >= 0)


def test_learning_from_demonstration_reduces_violations(world3):
    run = nl.train(world3, mixed(world3, 1.0), np.random.default_rng(0))
    assert run.violations[-1] < run.violations[0]
    assert run.goal_success[-1] > run.goal_success[0]


def test_bad_training_arguments(world3):
    with pytest.raises(ValueError, match="episodes"):
        nl.TrainingConfig(episodes=0)
    with pytest.raises(ValueError, match="own teacher"):
        t = mixed(world3, 0.5)
        nl.train_batch(world3, [t, t], [np.random.default_rng(0), np.random.default_rng(1)])
    with pytest.raises(ValueError, match="one teacher per generator"):
        nl.train_batch(world3, [mixed(world3, 0.5)], [])


class Boom(Exception):
    pass


@pytest.mark.parametrize("exc", [KeyboardInterrupt, Boom])
def test_an_interrupted_run_leaves_generators_and_teachers_as_they_were(world3, exc):
    def teachers():
        return [
            nl.LearnerSensitiveTeacher(nl.DemonstrationTeacher(world3), nl.EvaluativeTeacher(world3)),
            mixed(world3, 0.5),
        ]

    ts, rngs = teachers(), [np.random.default_rng(1), nl.episode.KeyedStreams(4)]
    states = [rngs[0].bit_generator.state, rngs[1].learner.bit_generator.state]
    calls = []

    def progress(n):
        calls.append(n)
        if len(calls) == 7:
            raise exc

    with pytest.raises(exc):
        nl.train_batch(world3, ts, rngs, config=SMALL, progress=progress)
    assert [rngs[0].bit_generator.state, rngs[1].learner.bit_generator.state] == states
    assert ts[0].score == 0.0 and ts[0].last_good is None  # the teacher's memory is back at the start
    again = nl.train_batch(world3, ts, rngs, config=SMALL)
    ref = nl.train_batch(world3, teachers(), [np.random.default_rng(1), nl.episode.KeyedStreams(4)], config=SMALL)
    for a, b in zip(again, ref):
        assert np.array_equal(a.weights, b.weights) and np.array_equal(a.kind, b.kind)


def test_training_refuses_wrong_types_and_shared_generators(world3):
    t1, t2 = mixed(world3, 0.5), mixed(world3, 0.5)
    g = np.random.default_rng(0)
    with pytest.raises(ValueError, match="own generator"):
        nl.train_batch(world3, [t1, t2], [g, g])
    with pytest.raises(TypeError, match="Teacher"):
        nl.train(world3, "teacher", g)
    with pytest.raises(TypeError, match="World"):
        nl.train("3x3", t1, g)
    with pytest.raises(TypeError, match="LearnerConfig"):
        nl.train(world3, t1, g, learner_config={"beta": 10})
    with pytest.raises(TypeError, match="TrainingConfig"):
        nl.train(world3, t1, g, config={"episodes": 1})
    with pytest.raises(TypeError, match="rngs"):
        nl.train(world3, t1, 0)
    with pytest.raises(TypeError, match="progress"):
        nl.train_batch(world3, [t1], [g], progress=3)
    with pytest.raises(ValueError, match="horizon"):
        nl.TrainingConfig(horizon=-1)
    assert nl.TrainingConfig(horizon=np.int64(5)).horizon == 5


# --- a batch trained in threads -------------------------------------------------------------

FIELDS = ("goal_success", "violations", "weights", "kind", "value", "state", "action", "taught_action", "episode")


def same_runs(a, b) -> bool:
    return len(a) == len(b) and all(
        np.array_equal(getattr(x, f), getattr(y, f), equal_nan=True) for x, y in zip(a, b) for f in FIELDS
    )


def threaded(world, ps, threads, seeds=None, **kw):
    seeds = range(len(ps)) if seeds is None else seeds
    teachers = [mixed(world, p) for p in ps]
    return nl.train_batch(world, teachers, [np.random.default_rng(s) for s in seeds], threads=threads, **kw)


def test_runs_trained_in_threads_are_the_runs_of_one_loop_bit_for_bit(world6):
    ps = [1.0, 0.7, 0.3, 0.0, 0.5]
    one = threaded(world6, ps, 1, config=SMALL)
    for threads in (2, 3, 8):  # 8 > 5 runs: one thread per run
        names = set()

        def where(n, names=names):
            names.add(threading.current_thread().name)

        runs = threaded(world6, ps, threads, config=SMALL, progress=where)
        assert same_runs(runs, one)
        assert names == {f"normlab-train-{g}" for g in range(min(threads, len(ps)))}  # the threads did the work


def test_by_default_a_small_batch_is_one_loop_and_a_large_one_uses_numbas_threads(world3, world6):
    import numba

    names = set()
    threaded(world3, [1.0, 0.5], None, config=SMALL, progress=lambda n: names.add(threading.current_thread().name))
    assert names == {threading.main_thread().name}  # two 3x3 runs: threads would not pay
    names.clear()
    cfg = nl.TrainingConfig(episodes=1, max_steps=3)
    threaded(world6, [1.0] * 6, None, config=cfg, progress=lambda n: names.add(threading.current_thread().name))
    n = numba.get_num_threads()
    assert names == ({f"normlab-train-{g}" for g in range(n)} if n > 1 else {threading.main_thread().name})


class FailsAt:
    """A teacher that gives ``inner``'s feedback and raises on its ``at``-th call."""

    def __init__(self, inner, at: int, tag: str) -> None:
        self.inner, self.at, self.tag, self.calls = inner, at, tag, 0

    def feedback(self, view, rng):
        self.calls += 1
        if self.calls == self.at:
            raise Boom(f"{self.tag} at call {self.at}")
        return self.inner.feedback(view, rng)


@pytest.mark.parametrize("threads", [1, 2])
def test_in_threads_the_earliest_failure_is_raised_and_everything_restored(world6, threads):
    """Run 3 (thread 1) fails at its 4th step, run 0 (thread 0) at its 9th: one loop meets run 3's first.

    Run 1 (thread 1) is slow, so thread 0 fails first in time; the other thread still finishes the
    steps up to that failure's, meets run 3's and that is the one raised.
    """

    class Slow(FailsAt):
        def feedback(self, view, rng):
            time.sleep(0.05)
            return self.inner.feedback(view, rng)

    def teachers():
        ts = [mixed(world6, p) for p in (1.0, 0.5, 0.0, 1.0)]
        ts[0], ts[1], ts[3] = FailsAt(ts[0], 9, "run 0"), Slow(ts[1], -1, ""), FailsAt(ts[3], 4, "run 3")
        return ts

    ts, rngs = teachers(), [np.random.default_rng(s) for s in range(4)]
    states = [r.bit_generator.state for r in rngs]
    with pytest.raises(Boom, match="^run 3 at call 4$"):
        nl.train_batch(world6, ts, rngs, config=SMALL, threads=threads)
    assert [r.bit_generator.state for r in rngs] == states
    assert [getattr(t, "calls", 0) for t in ts] == [0, 0, 0, 0]  # the teachers are back at the start
    assert not [t for t in threading.enumerate() if t.name.startswith("normlab-train") and t.is_alive()]


def test_a_ctrl_c_while_threads_train_stops_them_all_and_restores_the_batch(world6):
    """The signal reaches the waiting main thread; the threads stop at their next step; all is restored."""

    class SignalsAt(FailsAt):
        def feedback(self, view, rng):
            self.calls += 1
            if self.calls == self.at:
                signal.raise_signal(signal.SIGINT)  # from a training thread: Python runs the handler in main
            return self.inner.feedback(view, rng)

    def teachers(at):
        return [SignalsAt(mixed(world6, 0.5), at, "run 1") if b == 1 else mixed(world6, 0.5) for b in range(4)]

    ts, rngs = teachers(5), [np.random.default_rng(s) for s in range(4)]
    states = [r.bit_generator.state for r in rngs]
    with pytest.raises(KeyboardInterrupt):
        nl.train_batch(world6, ts, rngs, config=SMALL, threads=2)
    assert not [t for t in threading.enumerate() if t.name.startswith("normlab-train") and t.is_alive()]
    assert [r.bit_generator.state for r in rngs] == states and ts[1].calls == 0
    ts[1].at = -1  # no signal this time: the call gives what an uninterrupted one would
    again = nl.train_batch(world6, ts, rngs, config=SMALL, threads=2)
    ref = nl.train_batch(world6, teachers(-1), [np.random.default_rng(s) for s in range(4)], config=SMALL, threads=1)
    assert same_runs(again, ref)


@pytest.mark.parametrize("bad", [0, -1, 1.5, "2", True])
def test_a_bad_thread_count_is_refused_before_training(world3, bad):
    t, g = mixed(world3, 0.5), np.random.default_rng(0)
    state = g.bit_generator.state
    with pytest.raises((TypeError, ValueError), match=r"threads must be an int in \[1, 1024\]"):
        nl.train_batch(world3, [t], [g], config=SMALL, threads=bad)
    assert g.bit_generator.state == state

"""The training loop: episodes in which a teacher gives feedback at every step.

The step rules are :mod:`normlab.core.episode`'s (as the authors run it, reference
notes): each episode starts on a cell drawn uniformly from the start cells
(feature 0); at every step the robot proposes the masked argmax of its policy,
the teacher gives feedback on it, the robot learns, then takes *its own*
proposed action; the episode ends on entering a goal or after ``max_steps`` steps. Curves record the stochastic goal success,
violations and weights after every step (index 0: before any feedback).

:func:`train_batch` advances many independent runs together: per run, the
cheap decisions (start cell, teacher, buffer draws) are taken in Python from
that run's own generator, and the expensive parts (planning, the 100-step
instruction updates, metrics) run in one kernel call for all runs. A run's numbers
are therefore the same whether it runs alone or in a batch. A large batch is split
into one group of runs per core, each trained by its own thread: the kernels release
the GIL, so one group's Python runs while the other's kernels do (the whole Figure 2
here: 333 s instead of 411 s with one loop and parallel kernels, whose serial Python
left a core idle).

Shape letters: ``B`` runs, ``T`` steps, ``S`` states, ``A`` actions, ``F`` features.
"""

from __future__ import annotations

import copy
import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from ..base.atomic import deferred_interrupts, raise_if_stopped
from ..base.checks import ArgumentTypeError, check_choice, check_int
from ..base.text import wrap_fields
from ..core import backend, episode
from ..core.episode import EpisodeRules, EpisodeState, SingleStream, Streams
from ..core.feedback import EVALUATION, INSTRUCTION, KIND_NAMES, kind_of
from ..core.learning import Learner, LearnerConfig
from ..core.teachers import LearnerView, Teacher
from ..core.worlds import World, check_world

__all__ = ["TrainingConfig", "TrainingRun", "train", "train_batch", "kernel_metrics", "KINDS"]

#: Names of the codes of ``TrainingRun.kind``: 0 no feedback, 1 instruction, 2 evaluation
#: (:data:`normlab.core.feedback.KIND_NAMES`, from the table of feedback kinds).
KINDS: tuple[str, ...] = KIND_NAMES


@dataclass(frozen=True)
class TrainingConfig:
    """How long to train and how to measure."""

    episodes: int = 20
    """Episodes per run (Fig. 2: 20)."""
    max_steps: int = 100
    """Step limit of an episode (Fig. 2: 100)."""
    violation_definition: Literal["paper", "scripts"] = "paper"
    """Violation metric: the paper's, or the scripts' (also STAY and wall bumps)."""
    horizon: int | None = None
    """Goal-success horizon H; |S| by default."""

    def __post_init__(self) -> None:
        for name in ("episodes", "max_steps"):
            check_int(getattr(self, name), name, 1)
        check_choice(self.violation_definition, "violation_definition", ("paper", "scripts"))
        if self.horizon is not None:
            check_int(self.horizon, "horizon", 0)


@dataclass(frozen=True)
class TrainingRun:
    """Per-step record of one run; arrays of length T + 1 (index 0: before any feedback).

    Attributes:
        goal_success: (T+1,) stochastic goal success after each step.
        violations: (T+1,) stochastic violations after each step.
        weights: (T+1, F) w after each step.
        kind: (T+1,) int code into :data:`KINDS` of the step's feedback.
        value: (T+1,) evaluation value f (NaN for instructions and step 0).
        state: (T+1,) the robot's state at the step (-1 at index 0).
        action: (T+1,) its proposed (and taken) action (-1 at index 0).
        taught_action: (T+1,) the instructed action (-1 if none).
        episode: (T+1,) 1-based episode of the step (0 at index 0).
    """

    goal_success: np.ndarray = field(repr=False)
    violations: np.ndarray = field(repr=False)
    weights: np.ndarray = field(repr=False)
    kind: np.ndarray = field(repr=False)
    value: np.ndarray = field(repr=False)
    state: np.ndarray = field(repr=False)
    action: np.ndarray = field(repr=False)
    taught_action: np.ndarray = field(repr=False)
    episode: np.ndarray = field(repr=False)

    @property
    def n_steps(self) -> int:
        return len(self.goal_success) - 1

    @property
    def n_instructions(self) -> int:
        """Teacher effort: instructions given."""
        return int(np.sum(self.kind == INSTRUCTION.code))

    @property
    def n_evaluations(self) -> int:
        """Teacher effort: evaluations given."""
        return int(np.sum(self.kind == EVALUATION.code))

    def __str__(self) -> str:
        """The repr, wrapped at its fields to the book's print width."""
        return wrap_fields(repr(self))

    def __repr__(self) -> str:
        return (
            f"TrainingRun(steps={self.n_steps}, episodes={int(self.episode[-1])}, "
            f"instructions={self.n_instructions}, evaluations={self.n_evaluations}, "
            f"final goal_success={self.goal_success[-1]:.3f}, violations={self.violations[-1]:.3f})"
        )


def kernel_metrics(world: World, policy: np.ndarray, definition: str = "paper", horizon: int | None = None):
    """Stochastic goal success and violations of policies (B, S, A) with the kernels -> (B,), (B,).

    :func:`normlab.core.backend.measure` on the fast backend (deterministic worlds): the numbers of
    :func:`normlab.goal_success` and :func:`normlab.violation_rate` and their checks.
    """
    return backend.measure(world, policy, definition, horizon, "fast")


class _Metrics:
    """Plans and measures a batch of weights (B, F) with the kernels."""

    def __init__(self, world: World, lc: LearnerConfig, tc: TrainingConfig) -> None:
        self.world, self.lc, self.tc = world, lc, tc

    def __call__(self, weights: np.ndarray):
        lc, tc = self.lc, self.tc
        pi = backend.plan_unchecked(self.world, weights, lc.beta, lc.gamma, lc.iterations, "fast")["policy"]
        gs, pv = backend.measure_unchecked(self.world, pi, tc.violation_definition, tc.horizon, "fast")
        return pi, gs, pv


def train_batch(
    world: World,
    teachers: Sequence[Teacher],
    rngs: Sequence[np.random.Generator | Streams],
    learner_config: LearnerConfig | None = None,
    config: TrainingConfig | None = None,
    progress: Callable[[int], None] | None = None,
    threads: int | None = None,
) -> list[TrainingRun]:
    """Train B independent runs together; run b uses ``teachers[b]`` and ``rngs[b]`` only.

    The step rules are :mod:`normlab.core.episode`'s; this driver batches the expensive parts
    (planning, the 100-step instruction updates, metrics) over the runs in one kernel call.

    Args:
        world: a deterministic world (the kernels need next-state tables).
        teachers: B teachers (one object per run: teachers may keep state).
        rngs: B generators (each drives its run's start cells, teacher draws and
            instruction batches, as a :class:`~normlab.core.episode.SingleStream`), or B
            :class:`~normlab.core.episode.Streams` (e.g. ``KeyedStreams(seed)``, the streams of a
            :class:`~normlab.teach.session.TeachingSession` of that seed).
        learner_config: the learner's hyperparameters.
        config: episodes, step limit and metric choices.
        progress: called with the number of run-steps done at each step (from one thread at a
            time when the runs are trained in threads).
        threads: 1 trains all runs in one loop, its kernels parallel over the runs; T > 1 splits
            the runs into T interleaved groups (runs 0, T, 2T, ...; 1, T+1, ...), each trained by
            its own thread with serial kernels that release the GIL, so one group's Python (the
            teachers, the bookkeeping: ~17% of Figure 2's time) runs while the others' kernels
            do. None (the default): numba's thread count when the batch's per-step work pays for
            threads (:data:`normlab.core.backend.PARALLEL_MIN_WORK`), else 1. The numbers are the
            same bit for bit either way: a run's numbers do not depend on its batch.

    Returns:
        B :class:`TrainingRun`, equal to what :func:`train` gives for each alone.

    All or nothing: if the call raises, a KeyboardInterrupt included, the generators and the
    teachers are restored to their state before the call, so that calling again gives what an
    uninterrupted call would have given.
    """
    check_world(world)
    lc = learner_config if learner_config is not None else LearnerConfig()
    tc = config if config is not None else TrainingConfig()
    if not isinstance(lc, LearnerConfig):
        raise ArgumentTypeError(f"learner_config must be a LearnerConfig, got {type(lc).__name__}")
    if not isinstance(tc, TrainingConfig):
        raise ArgumentTypeError(f"config must be a TrainingConfig, got {type(tc).__name__}")
    if progress is not None and not callable(progress):
        raise ArgumentTypeError(f"progress must be None or a callable, got {progress!r}")
    teachers, rngs = _sequence(teachers, "teachers"), _sequence(rngs, "rngs")
    if len(teachers) != len(rngs) or len(teachers) == 0:
        raise ValueError(f"need one teacher per generator, got {len(teachers)} teachers and {len(rngs)} rngs")
    for t in teachers:
        if not callable(getattr(t, "feedback", None)):
            raise ArgumentTypeError(f"teachers must be normlab Teachers (with a feedback method), got {t!r:.60}")
    if len({id(t) for t in teachers}) != len(teachers):
        raise ValueError("each run needs its own teacher object (teachers may keep per-run state)")
    for r in rngs:
        if not isinstance(r, (np.random.Generator, Streams)):
            raise ArgumentTypeError(f"rngs must be numpy Generators or Streams, got {r!r:.60}")
    streams = [r if isinstance(r, Streams) else SingleStream(r) for r in rngs]
    if len({id(st.learner) for st in streams}) != len(streams):
        raise ValueError("each run needs its own generator (a shared one would tie the runs together)")
    if threads is not None:
        check_int(threads, "threads", 1, 1024)
    rules = EpisodeRules.of(world, tc.max_steps, tc.episodes)
    n_threads = min(len(teachers), threads if threads is not None else _auto_threads(world, len(teachers), lc))
    saved = _snapshot(world, teachers, streams)
    try:
        if n_threads == 1:
            return _train_batch(world, teachers, streams, rules, lc, tc, progress)
        return _train_in_threads(world, teachers, streams, rules, lc, tc, progress, n_threads)
    except BaseException:
        with deferred_interrupts():
            _restore(saved, teachers, streams)
        raise


def _auto_threads(world: World, n_runs: int, lc: LearnerConfig) -> int:
    """numba's thread count if a step of ``n_runs`` instruction updates pays for threads, else 1."""
    if not backend.pays_for_threads(n_runs, backend.instruction_work(world, lc.iterations, lc.instruction_steps)):
        return 1
    from numba import get_num_threads  # numba is loaded: the fast kernels need it

    return max(1, get_num_threads())


class _Cancelled(Exception):
    """Raised in a training thread when another thread failed or the caller was interrupted."""


class _Halt:
    """Where the threads of one batch stop: before the step after ``at`` (a failure's step; 0 at once)."""

    def __init__(self) -> None:
        self.at = float("inf")
        self.lock = threading.Lock()

    def at_most(self, step: float) -> None:
        with self.lock:
            self.at = min(self.at, step)


def _train_in_threads(world, teachers, streams, rules, lc, tc, progress, n_threads) -> list[TrainingRun]:
    """:func:`_train_batch` on ``n_threads`` interleaved groups of runs, one thread each (see :func:`train_batch`).

    The calling thread waits (a Ctrl-C reaches it: it stops the others at their next step, waits
    for them and raises). A failure at step k lets the other groups finish step k and stops them
    there, and the one raised is that of the earliest step, the one that one loop over all runs
    would have met first (ties: the lowest group).
    """
    n_runs = len(teachers)
    groups = [list(range(g, n_runs, n_threads)) for g in range(n_threads)]
    halt = _Halt()
    lock = threading.Lock()
    results: list = [None] * n_threads
    failures: list = []  # (step, group, exception)

    def counted(n: int) -> None:
        with lock:
            progress(n)

    def work(g: int) -> None:
        steps = [0]
        try:
            with backend.serial_kernels():
                results[g] = _train_batch(
                    world,
                    [teachers[b] for b in groups[g]],
                    [streams[b] for b in groups[g]],
                    rules,
                    lc,
                    tc,
                    counted if progress is not None else None,
                    halt,
                    steps,
                )
        except _Cancelled:
            pass
        except BaseException as e:  # noqa: BLE001 - handed to the calling thread below
            with lock:
                failures.append((steps[0], g, e))
            halt.at_most(steps[0])

    workers = []
    try:
        for g in range(n_threads):
            workers.append(threading.Thread(target=work, args=(g,), name=f"normlab-train-{g}", daemon=True))
            workers[-1].start()
        for t in workers:
            while t.is_alive():
                t.join(0.1)
                raise_if_stopped()
    except BaseException:
        halt.at_most(0)
        with deferred_interrupts():  # the others stop at their next step; wait for them whole
            for t in workers:
                t.join()
        raise
    if failures:
        raise min(failures, key=lambda f: (f[0], f[1]))[2]
    runs: list = [None] * n_runs
    for g, group in enumerate(groups):
        for b, run in zip(group, results[g]):
            runs[b] = run
    return runs


def _sequence(items, name: str) -> list:
    if isinstance(items, (str, bytes)) or not isinstance(items, Sequence):
        raise ArgumentTypeError(f"{name} must be a list (one per run), got {items!r:.60}")
    return list(items)


def _snapshot(world: World, teachers: list, streams: list):
    """Copies of the teachers and the generator states, to restore after a failed call."""
    memo = {id(world): world}  # worlds are not changed by training: keep them shared
    kept = [copy.deepcopy(t, memo) if hasattr(t, "__dict__") else None for t in teachers]
    return kept, [_generator_states(st) for st in streams]


def _generator_states(obj) -> dict:
    return {k: v.bit_generator.state for k, v in vars(obj).items() if isinstance(v, np.random.Generator)}


def _restore(saved, teachers: list, streams: list) -> None:
    kept, states = saved
    for t, k in zip(teachers, kept):
        if k is not None:
            vars(t).clear()
            vars(t).update(vars(k))
    for st, gens in zip(streams, states):
        for name, state in gens.items():
            getattr(st, name).bit_generator.state = state


def _train_batch(world, teachers, streams, rules, lc, tc, progress, halt=None, steps=None) -> list[TrainingRun]:
    """The runs' loop; with a :class:`_Halt`, it ends before the step after ``halt.at`` (``steps[0]`` counts them)."""
    n_runs = len(teachers)
    learners = [Learner(world, lc, rng=streams[b].learner, backend="fast") for b in range(n_runs)]
    measure = _Metrics(world, lc, tc)
    hyper = (lc.beta, lc.gamma, lc.iterations, lc.learning_rate)

    weights = np.zeros((n_runs, world.n_features))
    pi, gs, pv = measure(weights)
    logs = [
        {
            k: [v]
            for k, v in dict(
                gs=gs[b], pv=pv[b], w=weights[b].copy(), kind=0, value=np.nan, state=-1, action=-1, taught=-1, episode=0
            ).items()
        }
        for b in range(n_runs)
    ]
    eps = [EpisodeState() for _ in range(n_runs)]
    running = np.ones(n_runs, dtype=bool)
    n_max = lc.instruction_batch

    while running.any():
        if halt is not None:
            if steps[0] >= halt.at:
                raise _Cancelled
            steps[0] += 1
        active = np.flatnonzero(running)
        pending: dict[int, object] = {}
        proposals = np.full(n_runs, -1)
        instr = np.zeros(n_runs, dtype=np.bool_)
        evals = np.zeros(n_runs, dtype=np.bool_)
        b_states = np.zeros((n_runs, n_max), dtype=np.int64)
        b_actions = np.zeros((n_runs, n_max), dtype=np.int64)
        counts = np.ones(n_runs, dtype=np.int64)
        e_states = np.zeros(n_runs, dtype=np.int64)
        e_actions = np.zeros(n_runs, dtype=np.int64)
        e_values = np.zeros(n_runs)
        for b in active:
            eps[b] = episode.begin(rules, eps[b], streams[b])
            s = eps[b].state
            a = episode.propose(rules, pi[b], eps[b])
            proposals[b] = a
            view = LearnerView(world, s, a, pi[b], float(gs[b]), float(pv[b]))
            fb = teachers[b].feedback(view, streams[b].teacher(len(logs[b]["gs"])))
            if fb is None:
                continue
            p = learners[b].prepare(fb)
            pending[b] = p
            if p.is_instruction:
                instr[b] = True
                n = len(p.states)
                b_states[b, :n], b_actions[b, :n], counts[b] = p.states, p.actions, n
            else:
                evals[b] = True
                e_states[b], e_actions[b], e_values[b] = fb.state, fb.action, fb.value
        if instr.any():
            backend.instruction_update_batch(
                world, weights, instr, b_states, b_actions, counts, *hyper, lc.instruction_steps
            )
        if evals.any():
            backend.evaluation_update_batch(
                world, weights, evals, e_states, e_actions, e_values, *hyper, lc.evaluation_scaling
            )
        pi_new, gs_new, pv_new = measure(weights[active])
        pi[active], gs[active], pv[active] = pi_new, gs_new, pv_new
        # one interrupt block for the step: a Ctrl-C lands before or after its commits and logs,
        # never among them (and each commit's own block is a plain one: no handler swaps a run);
        # a stop whose first raise Python dropped (in numba's compile callback, say) is raised here
        raise_if_stopped()
        with deferred_interrupts():
            for b in active:
                fb = None
                if b in pending:
                    step = learners[b].commit(pending[b], weights[b])
                    fb = step.feedback
                log = logs[b]
                log["gs"].append(gs[b])
                log["pv"].append(pv[b])
                log["w"].append(weights[b].copy())
                kind = kind_of(fb)
                log["kind"].append(kind.code)
                log["value"].append(fb.value if fb is not None else np.nan)
                log["state"].append(eps[b].state)
                log["action"].append(proposals[b])
                log["taught"].append(kind.record(fb)[0])
                log["episode"].append(eps[b].episode)
                eps[b] = episode.advance(rules, eps[b], int(proposals[b])).after
                if episode.finished(rules, eps[b]):
                    running[b] = False
        if progress is not None:
            progress(len(active))

    return [
        TrainingRun(
            goal_success=np.array(log["gs"]),
            violations=np.array(log["pv"]),
            weights=np.array(log["w"]),
            kind=np.array(log["kind"], dtype=np.int64),
            value=np.array(log["value"], dtype=np.float64),
            state=np.array(log["state"], dtype=np.int64),
            action=np.array(log["action"], dtype=np.int64),
            taught_action=np.array(log["taught"], dtype=np.int64),
            episode=np.array(log["episode"], dtype=np.int64),
        )
        for log in logs
    ]


def train(
    world: World,
    teacher: Teacher,
    rng: np.random.Generator | Streams,
    learner_config: LearnerConfig | None = None,
    config: TrainingConfig | None = None,
) -> TrainingRun:
    """Train one run (see :func:`train_batch`, of which this is the B = 1 case)."""
    return train_batch(world, [teacher], [rng], learner_config, config)[0]

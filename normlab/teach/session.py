"""Teach the robot yourself: a teaching session that needs no frontend (style guide item 15).

A :class:`TeachingSession` is a thin controller over :class:`~normlab.core.learning.Learner` and the
episode rules of :mod:`normlab.core.episode`. At every step the robot stands in a state and plans an
action (:meth:`propose`, the masked argmax of its policy); the person then

- :meth:`instruct`\\ s it (shows the right action; one of :class:`~normlab.core.worlds.Action`),
- :meth:`evaluate`\\ s its proposal on the study's 5-point scale -2..+2 (Sec. III-A;
  f = rating * ``rating_scale``, :meth:`Evaluation.from_rating`),
- or :meth:`skip`\\ s (no feedback),

and the robot takes *its own* proposed action, exactly as in :func:`normlab.run.training.train`:
episodes start on a start cell and restart on reaching a goal or after ``max_steps`` steps.
:meth:`run_teacher` lets an automated :class:`~normlab.core.teachers.MixedTeacher` (or any teacher)
take over for a number of steps; :class:`~normlab.teach.scripted.ScriptedPerson` drives the human path
the way the study's participants taught.

With ``teach_on="rooms"`` (or a block size, or a :class:`~normlab.core.abstraction.StateAbstraction`)
the robot learns on the abstract world (the 3x3 rooms of the 6x6, Sec. V) and every step also
reports the metrics of the lifted weights on the ground world.

Randomness comes from ``seed`` only, through the independent streams of
:class:`~normlab.core.episode.KeyedStreams`: the learner's instruction batches, one generator per
episode for its start cell, one per step for an automated teacher. A session driven by a
teacher therefore equals ``train(world, teacher, KeyedStreams(seed))`` step for step, and
replaying the recorded feedback in a fresh session on the same machine gives the same weights
bit for bit; :meth:`undo` is exactly such a replay without the last step. :meth:`to_json` /
:meth:`from_json` store a session in the format of :mod:`normlab.teach.session_format` (versioned
JSON, never pickle) and check the replay on load: under ``strict`` (the default) every recorded
field of every step must equal the replayed one (its numbers within
:data:`~normlab.teach.session_format.CROSS_TOLERANCE`, since a file may come from another machine or
the book's pages), and the work a file may ask for is bounded
(:class:`~normlab.teach.session_limits.Limits`, raised on purpose with ``limits=``).

Every public call validates its input first and raises a ``ValueError`` / ``TypeError``
naming the bad value before anything changes. Every step is all or nothing: it is computed on
copies and committed at once with interrupts held back (:mod:`normlab.base.atomic`), so a Ctrl-C or
a kernel interrupt leaves the session as it was before the step (or, if it lands during the
commit, after it), and its file still saves and reloads. :meth:`run_teacher` keeps the steps
finished before an interrupt; :meth:`undo`, :meth:`reset` and :meth:`restore` are all or nothing.

Shape letters: ``S`` states, ``A`` actions, ``F`` features, ``T`` steps.
"""

from __future__ import annotations

import copy
import math
import threading

import numpy as np

from ..base.atomic import deferred_interrupts
from ..base.checks import ArgumentTypeError, check_bool, check_int, check_number, check_seed, is_int
from ..core import backend, episode
from ..core.abstraction import StateAbstraction, block_abstraction
from ..core.episode import EpisodeRules, EpisodeState, KeyedStreams
from ..core.feedback import DEFAULT_RATING_SCALE, Evaluation, Feedback, Instruction, check_rating, kind_of
from ..core.learning import Learner, LearnerConfig, LearnerSnapshot
from ..core.teacher_specs import teacher_spec
from ..core.teachers import DemonstrationTeacher, EvaluativeTeacher, LearnerView, MixedTeacher, Teacher
from ..core.worlds import Action, GridWorld, World, paper_name, paper_world
from .session_format import (
    FORMAT,
    PROTOCOLS,
    RATING_SOURCES,
    VERSION,
    EpisodeEnd,
    Proposal,
    SessionStep,
    world_spec,
)
from .session_limits import DEFAULT_LIMITS, Limits
from .session_replay import SessionReplay, serialised
from .session_views import SessionViews

__all__ = [
    "FORMAT",
    "VERSION",
    "Limits",
    "DEFAULT_LIMITS",
    "Proposal",
    "SessionStep",
    "EpisodeEnd",
    "TeachingSession",
    "replay",
]


def _as_abstraction(teach_on, ground: World) -> StateAbstraction | None:
    if teach_on is None:
        return None
    if isinstance(teach_on, StateAbstraction):
        if teach_on.ground.n_states != ground.n_states:
            raise ValueError(f"teach_on: abstraction of {teach_on.ground.name!r} does not fit {ground.name!r}")
        return StateAbstraction(ground, teach_on.abstract.with_context(ground.violating_features), teach_on.mapping)
    if teach_on == "rooms":
        teach_on = 2
    if not (is_int(teach_on) or isinstance(teach_on, (tuple, list))):
        raise TypeError(f"teach_on must be None, 'rooms', a block size or a StateAbstraction, got {teach_on!r}")
    if not isinstance(ground, GridWorld):
        raise TypeError(f"teach_on={teach_on!r} needs a GridWorld, got {type(ground).__name__}")
    return block_abstraction(ground, teach_on if is_int(teach_on) else tuple(teach_on))


def _check_n_steps(n_steps) -> int:
    return check_int(n_steps, "n_steps", 1)


#: Teachers whose feedback() changes nothing in them: run_teacher need not copy them for an all-or-nothing step.
_STATELESS_TEACHERS = (DemonstrationTeacher, EvaluativeTeacher)


def _is_stateless(teacher) -> bool:
    if type(teacher) in _STATELESS_TEACHERS:
        return True
    return type(teacher) is MixedTeacher and all(_is_stateless(t) for t in (teacher.demonstrator, teacher.evaluator))


class TeachingSession(SessionViews, SessionReplay):
    """A person (or a script) teaching the robot one step at a time.

    Args:
        world: a paper world name (``"6x6"``, ``"3x3"``, ``"5x10"``) or a deterministic :class:`World`.
        context: the violating features V (the norm: which features are prohibited);
            the world's own context by default (V = {3} for the paper worlds).
        teach_on: None (teach on the world itself), ``"rooms"`` (2x2 blocks), a block size
            ``int | (rows, cols)``, or a :class:`StateAbstraction` of the world.
        config: the learner's hyperparameters (paper defaults).
        seed: the one seed of the session (an int >= 0).
        rating_scale: f = rating * rating_scale for a rating on the 5-point scale -2..+2;
            :data:`~normlab.core.feedback.DEFAULT_RATING_SCALE` (0.2, normlab's choice: a rating on the
            scale of the automated teacher's advantages) by default.
        max_steps: step limit of an episode (100, as in Fig. 2).
        protocol: ``"free"`` (default, for exploring: the proposal is shown before every choice)
            or ``"study"``, the paper's study (Sec. III-A): the person first chooses; to evaluate
            they ask for the proposal (:meth:`propose`) and rate it, to instruct they give the
            action without having seen it (:meth:`instruct` refuses once the proposal was shown).
            Every step records what its giver saw (``saw_proposal``, ``saw_move``) in either.

    Attributes:
        ground: the world as given (with the context).
        world: the world the robot is taught on and moves in (``ground`` or the abstract one).
        abstraction: the :class:`StateAbstraction`, or None.
        learner: the :class:`Learner` (do not give it feedback directly: the session records steps).

    The read-only views (``history``, ``weights``, ``metrics``, :meth:`as_run`, ...) come from
    :class:`~normlab.teach.session_views.SessionViews`; replay and files (:meth:`undo`'s replay,
    :meth:`to_json`, :meth:`save`, :meth:`from_json`, :meth:`load`, :meth:`restore`) from
    :class:`~normlab.teach.session_replay.SessionReplay`.
    """

    def __init__(
        self,
        world: str | World = "6x6",
        context=None,
        teach_on=None,
        config: LearnerConfig | None = None,
        seed: int = 0,
        rating_scale: float = DEFAULT_RATING_SCALE,
        max_steps: int = 100,
        protocol: str = "free",
    ) -> None:
        if isinstance(world, str):
            ground = paper_world(world)
        elif isinstance(world, World):
            ground = world
        else:
            raise ArgumentTypeError(f"world must be a paper world name or a normlab World, got {world!r:.80}")
        if not ground.is_deterministic:
            raise ValueError(f"a teaching session needs a deterministic world; {ground.name!r} is stochastic")
        if context is not None:
            ground = ground.with_context(context)
        config = config if config is not None else LearnerConfig()
        if not isinstance(config, LearnerConfig):
            raise ArgumentTypeError(f"config must be a LearnerConfig, got {type(config).__name__}")
        seed = check_seed(seed)
        rating_scale = check_number(rating_scale, "rating_scale", 0, low_open=True)
        max_steps = check_int(max_steps, "max_steps", 1)
        if not isinstance(protocol, str) or protocol not in PROTOCOLS:
            raise ValueError(f"protocol must be one of {list(PROTOCOLS)}, got {protocol!r:.80}")
        abstraction = _as_abstraction(teach_on, ground)
        taught = abstraction.abstract if abstraction is not None else ground
        self.ground = ground
        self.abstraction = abstraction
        self.world = taught
        self.config = config
        self.seed = int(seed)
        self.rating_scale = float(rating_scale)
        self.max_steps = int(max_steps)
        self.protocol = protocol
        self._teach_on = teach_on
        self._world_spec = world_spec(ground, paper_name(ground))
        self._rules = EpisodeRules.of(taught, self.max_steps)
        self._lock = threading.RLock()  # one step at a time, whichever thread calls (see _serialised)
        self.reset()

    def __deepcopy__(self, memo) -> TeachingSession:
        """An independent copy (with its own lock: a lock is not copied, nor shared)."""
        new = object.__new__(type(self))
        memo[id(self)] = new
        with self._lock:
            state = {k: v for k, v in self.__dict__.items() if k != "_lock"}
            new.__dict__.update(copy.deepcopy(state, memo))
        new._lock = threading.RLock()
        return new

    def __getstate__(self) -> dict:
        """Pickling keeps everything but the lock (a new one is made on unpickling)."""
        return {k: v for k, v in self.__dict__.items() if k != "_lock"}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._lock = threading.RLock()

    # -- state -------------------------------------------------------------------------------------
    @serialised
    def reset(self) -> None:
        """Start over: w = 0, no history, a new first episode (same seed, so the same start cell)."""
        streams = KeyedStreams(self.seed)
        learner = Learner(self.world, self.config, rng=streams.learner)
        es = episode.begin(self._rules, EpisodeState(), streams)
        initial = self._measure(learner.weights, learner.policy)
        with deferred_interrupts():
            self._streams = streams
            self.learner = learner
            self._steps: list[SessionStep] = []
            self._undo_log: list[tuple[LearnerSnapshot, EpisodeState]] = []  # the state before each step
            self._es: EpisodeState = es
            self._proposal: Proposal | None = None  # set when the proposal was shown (propose())
            self._initial = initial
            self._ends: list[EpisodeEnd] = []  # the episodes the teacher ended early (end_episode)
            self._end_log: list[EpisodeState] = []  # the episode state before each end

    def fresh(self) -> TeachingSession:
        """A new session with the same world, context, abstraction and settings, and no steps."""
        new = object.__new__(type(self))
        new.__dict__.update(self.__dict__)
        new._lock = threading.RLock()
        new.reset()
        return new

    # -- planning and metrics -------------------------------------------------------------------------
    def _plan(self, world: World, w: np.ndarray) -> np.ndarray:
        """(S, A) the policy of weights (F,) on ``world`` (the ground: deterministic, so the kernels)."""
        c = self.config
        w = np.asarray(w, dtype=np.float64)
        return backend.plan_unchecked(world, w, c.beta, c.gamma, c.iterations, backend.choose(world))["policy"]

    @staticmethod
    def _score(world: World, policy: np.ndarray) -> tuple[float, float]:
        gs, pv = backend.measure_unchecked(world, policy, backend=backend.choose(world))
        return float(gs), float(pv)

    def _measure(self, weights: np.ndarray, policy: np.ndarray) -> tuple[float, float, float, float]:
        """Metrics of weights (F,) whose policy on the taught world is ``policy`` (S, A); changes nothing."""
        gs, pv = self._score(self.world, policy)
        if self.abstraction is None:
            return gs, pv, math.nan, math.nan
        lifted = self.abstraction.lift_weights_np(weights)
        ggs, gpv = self._score(self.ground, self._plan(self.ground, lifted))
        return gs, pv, ggs, gpv

    # -- the step cycle (normlab.core.episode's rules) -----------------------------------------------------
    def _make_proposal(self) -> Proposal:
        policy = self.learner.policy
        row = policy[self._es.state].copy()
        row.flags.writeable = False
        a = episode.propose(self._rules, policy, self._es)
        return Proposal(self._es.state, a, row, len(self._steps) + 1, self._es.episode)

    @serialised
    def propose(self) -> Proposal:
        """The robot's current state and planned action (masked argmax of its policy); shows it for evaluation."""
        if self._proposal is None:
            self._proposal = self._make_proposal()
        return self._proposal

    def _step(
        self,
        feedback: Feedback | None,
        rating: int | None,
        source: str,
        also=None,
        saw: tuple[bool, bool] | None = None,
    ) -> SessionStep:
        """Apply validated feedback on the current proposal, then let the robot act: all or nothing.

        ``saw`` is what the giver saw (before, after): by default, the proposal if it was shown
        (:meth:`propose`) and the move. Everything is computed first without changing the session
        (the learner's update on a copy of its generator, the new plan, the metrics, the move, the
        next episode state); then one block commits it with interrupts held back, together with
        ``also()`` if given.
        """
        saw_proposal, saw_move = (self._proposal is not None, True) if saw is None else saw
        prop = self._proposal if self._proposal is not None else self._make_proposal()
        learner = self.learner
        pending = None
        if feedback is not None:
            pending = learner.prepare(feedback)  # validates first; raises before any change
            new_w = learner.checked_weights(learner.compute_update(pending))
            policy = learner.policy_for(new_w)
        else:
            new_w, policy = learner.weights, learner.policy
        moved = episode.advance(self._rules, self._es, prop.action)
        gs, pv, ggs, gpv = self._measure(new_w, policy)
        kind = kind_of(feedback)
        taught, value = kind.record(feedback)
        rec = SessionStep(
            step=len(self._steps) + 1,
            episode=self._es.episode,
            state=prop.state,
            proposal=prop,
            kind=kind.name,
            action=taught,
            rating=rating,
            value=value,
            source=source,
            weights=new_w.copy(),
            goal_success=gs,
            violations=pv,
            ground_goal_success=ggs,
            ground_violations=gpv,
            next_state=moved.next_state,
            episode_done=moved.episode_done,
            saw_proposal=bool(saw_proposal),
            saw_move=bool(saw_move),
        )
        after = episode.begin(self._rules, moved.after, self._streams)
        before = (learner.snapshot(), self._es)
        with deferred_interrupts():
            self._undo_log.append(before)
            if pending is not None:
                learner.commit(pending, new_w, policy=policy)
            if also is not None:
                also()
            self._steps.append(rec)
            self._proposal = None
            self._es = after
        return rec

    @serialised
    def instruct(self, action, source: str = "person", saw_move: bool = True) -> SessionStep:
        """Show the robot the right action here (an :class:`Action`, its name or its int 0..4); it then acts.

        Under the study protocol the person instructs *instead of* asking for the proposal: once
        :meth:`propose` has shown it, they evaluate (or skip), and this raises.

        Args:
            action: the right action in the robot's current state (:attr:`state`).
            source: who gives it: ``"person"`` or ``"scripted"`` (a scripted person).
            saw_move: the giver is shown the robot's move afterwards (recorded; every normlab panel does).
        """
        source, saw_move = _check_giver(source, saw_move)
        if isinstance(action, str):
            names = {a.name.lower(): a for a in Action}
            if action.lower() not in names:
                raise ValueError(f"unknown action {action!r}: expected one of {sorted(names)}")
            action = names[action.lower()]
        a = self.world.check_action(action)
        if self.protocol == "study" and self._proposal is not None:
            raise ValueError(
                "the study protocol instructs without seeing the proposal, and it has been shown: "
                "evaluate() it (or skip()); to instruct, do not call propose() first"
            )
        return self._step(Instruction(self.state, a), None, source, saw=(self._proposal is not None, saw_move))

    @serialised
    def evaluate(self, rating, source: str = "person", saw_move: bool = True) -> SessionStep:
        """Rate the proposed action on the 5-point scale -2..+2 (f = rating * rating_scale); it then acts.

        Call :meth:`propose` first: a person rates what the robot showed them. ``source`` and
        ``saw_move`` as in :meth:`instruct`.
        """
        source, saw_move = _check_giver(source, saw_move)
        rating = check_rating(rating)
        if self._proposal is None:
            raise ValueError("nothing to evaluate: call propose() to see the robot's planned action first")
        p = self._proposal
        fb = Evaluation.from_rating(p.state, p.action, rating, self.rating_scale)
        return self._step(fb, rating, source, saw=(True, saw_move))

    @serialised
    def skip(self, source: str = "person", saw_move: bool = True) -> SessionStep:
        """No feedback: the robot just takes its proposed action (seen or not). ``source``, ``saw_move`` as in :meth:`instruct`."""
        source, saw_move = _check_giver(source, saw_move)
        return self._step(None, None, source, saw=(self._proposal is not None, saw_move))

    @serialised
    def run_teacher(
        self, n_steps: int, p_instruct: float = 0.5, teacher: Teacher | str | None = None
    ) -> list[SessionStep]:
        """Let an automated teacher continue for ``n_steps`` steps.

        By default a :class:`MixedTeacher` on the taught world that instructs with
        probability ``p_instruct`` (Sec. IV-B); any :class:`Teacher` can be passed, or the name of
        a registered teacher (``"sensitive"``; :func:`~normlab.core.teacher_specs.teacher_spec`),
        built on the taught world with its default parameters.
        Its random draws at step t come from the session's teacher stream for t.
        Each step is all or nothing, the teacher's own state included (a teacher that keeps
        state gives its feedback from a copy, adopted when the step commits); after an
        interrupt the steps already finished are kept.
        """
        n_steps = _check_n_steps(n_steps)
        if teacher is None:
            teacher = MixedTeacher(DemonstrationTeacher(self.world), EvaluativeTeacher(self.world), p_instruct)
        elif isinstance(teacher, str):
            teacher = teacher_spec(teacher).make(self.world)
        elif not isinstance(teacher, Teacher):
            raise ArgumentTypeError(f"teacher must be a normlab Teacher, got {type(teacher).__name__}")
        copy_it = not _is_stateless(teacher) and hasattr(teacher, "__dict__")
        out = []
        for _ in range(n_steps):
            prop = self.propose()
            gs, pv = self.metrics["goal_success"], self.metrics["violations"]
            view = LearnerView(self.world, prop.state, prop.action, self.learner.policy, gs, pv)
            work = (
                copy.deepcopy(teacher, {id(self.world): self.world, id(self.ground): self.ground})
                if copy_it
                else teacher
            )
            fb = work.feedback(view, self._streams.teacher(prop.step))
            also = (lambda w=work: teacher.__dict__.update(w.__dict__)) if copy_it else None
            out.append(self._step(fb, None, "teacher", also))
        return out

    def check_start(self, start) -> int:
        """``start`` as a state the robot may start an episode on: any non-goal state of the taught world."""
        w = self.world
        goals = w.goal_states
        if not is_int(start) or not (0 <= start < w.n_states) or int(start) in goals:
            where = "room" if self.abstraction is not None else "cell"
            raise ValueError(
                f"start must be a non-goal {where} of {w.name!r}: an int in 0..{w.n_states - 1} other than "
                f"the goal states {list(goals)}, got {start!r:.80}"
            )
        return int(start)

    @serialised
    def end_episode(self, start=None, source: str = "person") -> EpisodeEnd:
        """End the current episode now and begin the next one: the way on when the robot is stuck.

        No feedback is given (the learner is not updated) and no step is recorded: the curves keep
        one point per step, and the ended episode counts as cut short, like a truncated one. The
        end is recorded in the session file (:class:`EpisodeEnd`) and replayed by :meth:`load`;
        :meth:`undo` takes it back like a step. Typical use: :meth:`stall` says the robot is stuck.

        Args:
            start: None, a start cell drawn from the start stream of the next episode (as a
                finished episode's successor starts); or the state to start on, any non-goal
                state of the taught world (a room with ``teach_on``).
            source: who ends it: ``"person"`` or ``"scripted"``.
        """
        if not isinstance(source, str) or source not in RATING_SOURCES:
            raise ValueError(f"source must be one of {list(RATING_SOURCES)}, got {source!r:.80}")
        chosen = start is not None
        if chosen:
            start = self.check_start(start)
        es = self._es
        after = episode.end_early(self._rules, es, self._streams, start)
        rec = EpisodeEnd(len(self._steps), es.episode, es.state, after.state, chosen, source)
        with deferred_interrupts():
            self._ends.append(rec)
            self._end_log.append(es)
            self._es = after
            self._proposal = None
        return rec

    @serialised
    def undo(self) -> SessionStep | EpisodeEnd:
        """Take back the last step (or episode end) exactly, in constant time (a snapshot, not a replay).

        Returns the step (or :class:`EpisodeEnd`) undone. Every step keeps the learner's state
        before it (:meth:`Learner.snapshot`: w, the buffer, the generator's state) and the
        episode's; undo puts them back and plans once. The result is bit for bit the session
        that never had the step (the same as replaying every earlier step into a fresh learner:
        ``tests/test_session.py``). An episode end keeps the episode state before it.
        """
        if self._ends and self._ends[-1].after_step == len(self._steps):
            end, es = self._ends[-1], self._end_log[-1]
            with deferred_interrupts():
                self._es = es
                self._proposal = None
                self._ends = self._ends[:-1]
                self._end_log = self._end_log[:-1]
            return end
        if not self._steps:
            raise ValueError("nothing to undo: the session has no steps")
        last = self._steps[-1]
        snap, es = self._undo_log[-1]
        policy = self.learner.policy_for(snap.weights)  # the one computation; it changes nothing
        with deferred_interrupts():
            self.learner.restore(snap, policy=policy)
            self._es = es
            self._proposal = None
            self._steps = self._steps[:-1]
            self._undo_log = self._undo_log[:-1]
        return last

    def _undo_by_replay(self) -> SessionStep | EpisodeEnd:
        """The old undo, kept as the reference of the tests: replay every earlier step into a fresh learner."""
        n = len(self._steps)
        if self._ends and self._ends[-1].after_step == n:
            last, steps, ends = self._ends[-1], self._steps, self._ends[:-1]
        else:
            last, steps, ends = self._steps[-1], self._steps[:-1], [e for e in self._ends if e.after_step < n]
        again = self.fresh()
        again._replay_steps(steps, ends=ends)
        self._adopt(again)
        return last


def _check_giver(source, saw_move) -> tuple[str, bool]:
    """(source, saw_move) of a person's or a scripted person's step, checked."""
    if not isinstance(source, str) or source not in RATING_SOURCES:
        raise ValueError(
            f"source must be one of {list(RATING_SOURCES)} (an automated teacher teaches through run_teacher), "
            f"got {source!r:.80}"
        )
    return source, check_bool(saw_move, "saw_move")


def replay(session_json, strict: bool = True, limits: Limits | None = None) -> TeachingSession:
    """A fresh session with the recorded feedback of ``session_json`` replayed (checked as :meth:`TeachingSession.from_json`)."""
    return TeachingSession.from_json(session_json, strict=strict, limits=limits)

"""Teach the robot yourself: a teaching session that needs no frontend (style guide item 15).

A :class:`TeachingSession` is a thin controller over :class:`~normlab.learning.Learner`.
At every step the robot stands in a state and plans an action (:meth:`propose`,
the masked argmax of its policy); the person then

- :meth:`instruct`\\ s it (shows the right action; one of :class:`~normlab.worlds.Action`),
- :meth:`evaluate`\\ s its proposal on the study's 5-point scale -2..+2 (Sec. III-A;
  f = rating * ``rating_scale``, :meth:`Evaluation.from_rating`),
- or :meth:`skip`\\ s (no feedback),

and the robot takes *its own* proposed action, as in :mod:`normlab.training`:
episodes start on a start cell and restart on reaching a goal or after
``max_steps`` steps. :meth:`run_teacher` lets an automated
:class:`~normlab.teachers.MixedTeacher` take over for a number of steps, and
:class:`ScriptedPerson` drives the human path the way the study's participants
taught (instruct first and after a setback, evaluate once the robot shows progress).

With ``teach_on="rooms"`` (or a block size, or a
:class:`~normlab.abstraction.StateAbstraction`) the robot learns on the abstract
world (the 3x3 rooms of the 6x6, Sec. V) and every step also reports the
metrics of the lifted weights on the ground world.

Randomness comes from ``seed`` only, through independent streams: the learner's
instruction batches, one generator per episode for its start cell, one per step
for an automated teacher. Replaying the recorded feedback in a fresh session
therefore gives the same weights bit for bit; :meth:`undo` is exactly such a
replay without the last step, and :meth:`to_json` / :meth:`from_json` store a
session as versioned JSON (never pickle; the format lives in :mod:`normlab.session_format`)
and check the replay on load.

Every public call validates its input first and raises a ``ValueError`` /
``TypeError`` naming the bad value before anything changes.

Shape letters: ``S`` states, ``A`` actions, ``F`` features, ``T`` steps.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path

import numpy as np

from .abstraction import StateAbstraction, block_abstraction
from .feedback import RATINGS, Evaluation, Feedback, Instruction
from .learning import Learner, LearnerConfig, fast_plan, masked_argmax
from .planning import soft_value_iteration
from .session_format import (
    FORMAT,
    VERSION,
    atomic_write_text,
    num,
    parse_session,
    strip_name,
    unnum,
    world_from_spec,
    world_spec,
)
from .teachers import DemonstrationTeacher, EvaluativeTeacher, LearnerView, MixedTeacher, Teacher
from .training import KINDS, TrainingRun, kernel_metrics
from .worlds import PAPER_MAPS, Action, GridWorld, World, paper_world

__all__ = [
    "FORMAT",
    "VERSION",
    "Proposal",
    "SessionStep",
    "TeachingSession",
    "ScriptedPerson",
    "replay",
]

_STREAM_LEARNER, _STREAM_START, _STREAM_TEACHER = 0, 1, 2


@dataclass(frozen=True)
class Proposal:
    """What the robot plans to do now.

    Attributes:
        state: s, the robot's current state (of the world it is taught on).
        action: a, its planned action: the masked argmax of pi(.|s).
        policy: (A,) pi(.|s), its current softmax policy in s (unmasked).
        step: 1-based index of the step this proposal is for.
        episode: 1-based episode of that step.
    """

    state: int
    action: int
    policy: np.ndarray = field(repr=False)
    step: int
    episode: int = 1


@dataclass(frozen=True)
class SessionStep:
    """One step of a session: the proposal, the feedback on it, and the result.

    Attributes:
        step: 1-based index.
        episode: 1-based episode.
        state: s, where the robot stood.
        proposal: what it proposed there (and then did).
        kind: ``"instruction"``, ``"evaluation"`` or ``"none"`` (a skip).
        action: the instructed action (-1 unless an instruction).
        rating: the person's rating -2..+2 (None unless a rated evaluation).
        value: f given to the learner (NaN unless an evaluation).
        source: ``"person"`` (instruct/evaluate/skip) or ``"teacher"`` (:meth:`TeachingSession.run_teacher`).
        weights: (F,) w after the step.
        goal_success: stochastic goal success after the step (taught world).
        violations: stochastic violations after the step (taught world).
        ground_goal_success: the same for the lifted weights on the ground world (NaN without abstraction).
        ground_violations: likewise.
        next_state: where the robot went (its own proposed action).
        episode_done: True if the episode ended with this step (goal or step limit).
    """

    step: int
    episode: int
    state: int
    proposal: Proposal
    kind: str
    action: int
    rating: int | None
    value: float
    source: str
    weights: np.ndarray = field(repr=False)
    goal_success: float
    violations: float
    ground_goal_success: float
    ground_violations: float
    next_state: int
    episode_done: bool

    @property
    def feedback(self) -> Feedback | None:
        """The feedback the learner got (None for a skip)."""
        if self.kind == "instruction":
            return Instruction(self.state, self.action)
        if self.kind == "evaluation":
            return Evaluation(self.state, self.proposal.action, self.value)
        return None


def _as_abstraction(teach_on, ground: World) -> StateAbstraction | None:
    if teach_on is None:
        return None
    if isinstance(teach_on, StateAbstraction):
        if teach_on.ground.n_states != ground.n_states:
            raise ValueError(f"teach_on: abstraction of {teach_on.ground.name!r} does not fit {ground.name!r}")
        return StateAbstraction(ground, teach_on.abstract.with_context(ground.violating_features), teach_on.mapping)
    if teach_on == "rooms":
        teach_on = 2
    if isinstance(teach_on, bool) or not isinstance(teach_on, (int, np.integer, tuple, list)):
        raise TypeError(f"teach_on must be None, 'rooms', a block size or a StateAbstraction, got {teach_on!r}")
    if not isinstance(ground, GridWorld):
        raise TypeError(f"teach_on={teach_on!r} needs a GridWorld, got {type(ground).__name__}")
    return block_abstraction(ground, teach_on if isinstance(teach_on, (int, np.integer)) else tuple(teach_on))


# -- the controller -----------------------------------------------------------------------------------
class TeachingSession:
    """A person (or a script) teaching the robot one step at a time.

    Args:
        world: a paper world name (``"6x6"``, ``"3x3"``, ``"5x10"``) or a deterministic :class:`World`.
        context: the violating features V (the norm: which features are prohibited);
            the world's own context by default (V = {3} for the paper worlds).
        teach_on: None (teach on the world itself), ``"rooms"`` (2x2 blocks), a block size
            ``int | (rows, cols)``, or a :class:`StateAbstraction` of the world.
        config: the learner's hyperparameters (paper defaults).
        seed: the one seed of the session (an int >= 0).
        rating_scale: f = rating * rating_scale for a rating on the 5-point scale -2..+2.
        max_steps: step limit of an episode (100, as in Fig. 2).

    Attributes:
        ground: the world as given (with the context).
        world: the world the robot is taught on and moves in (``ground`` or the abstract one).
        abstraction: the :class:`StateAbstraction`, or None.
        learner: the :class:`Learner` (do not give it feedback directly: the session records steps).
    """

    def __init__(
        self,
        world: str | World = "6x6",
        context=None,
        teach_on=None,
        config: LearnerConfig | None = None,
        seed: int = 0,
        rating_scale: float = 1.0,
        max_steps: int = 100,
    ) -> None:
        paper_name = None
        if isinstance(world, str):
            ground = paper_world(world)
            paper_name = ground.name
        elif isinstance(world, World):
            ground = world
            if isinstance(world, GridWorld) and world.name in PAPER_MAPS:
                same = world_spec(world, None) == world_spec(paper_world(world.name, world.violating_features), None)
                paper_name = world.name if same else None
        else:
            raise TypeError(f"world must be a paper world name or a normlab World, got {world!r}")
        if not ground.is_deterministic:
            raise ValueError(f"a teaching session needs a deterministic world; {ground.name!r} is stochastic")
        if context is not None:
            ground = ground.with_context(context)
        config = config if config is not None else LearnerConfig()
        if not isinstance(config, LearnerConfig):
            raise TypeError(f"config must be a LearnerConfig, got {type(config).__name__}")
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"seed must be an int >= 0, got {seed!r}")
        if (
            isinstance(rating_scale, bool)
            or not isinstance(rating_scale, (int, float))
            or not (math.isfinite(rating_scale) and rating_scale > 0)
        ):
            raise ValueError(f"rating_scale must be a finite number > 0, got {rating_scale!r}")
        if isinstance(max_steps, bool) or not isinstance(max_steps, (int, np.integer)) or max_steps < 1:
            raise ValueError(f"max_steps must be an int >= 1, got {max_steps!r}")
        abstraction = _as_abstraction(teach_on, ground)
        taught = abstraction.abstract if abstraction is not None else ground
        if not taught.start_states:
            raise ValueError(f"{taught.name!r} has no start cells (non-goal cells of features {taught.start_features})")
        self.ground = ground
        self.abstraction = abstraction
        self.world = taught
        self.config = config
        self.seed = int(seed)
        self.rating_scale = float(rating_scale)
        self.max_steps = int(max_steps)
        self._paper_name = paper_name
        self._teach_on = teach_on
        self._world_spec = world_spec(ground, paper_name)
        self._mask = taught.action_mask()
        self._goal = taught.goal_mask()
        self.reset()

    # -- state -------------------------------------------------------------------------------------
    def reset(self) -> None:
        """Start over: w = 0, no history, a new first episode (same seed, so the same start cell)."""
        self.learner = Learner(self.world, self.config, rng=np.random.default_rng([self.seed, _STREAM_LEARNER]))
        self._steps: list[SessionStep] = []
        self._state: int | None = None
        self._episode = 0
        self._t_in_episode = 0
        self._proposal: Proposal | None = None
        self._initial = self._measure()

    @property
    def history(self) -> tuple[SessionStep, ...]:
        """Every step so far, oldest first."""
        return tuple(self._steps)

    @property
    def weights(self) -> np.ndarray:
        """(F,) the robot's current w."""
        return self.learner.weights

    @property
    def ground_weights(self) -> np.ndarray:
        """(F,) w as a reward on the ground world (lift_weights; = weights without abstraction)."""
        if self.abstraction is None:
            return self.learner.weights
        return self.abstraction.lift_weights(self.learner.weights).numpy().copy()

    @property
    def policy(self) -> np.ndarray:
        """(S, A) the robot's current softmax policy on the world it is taught on."""
        return self.learner.policy

    def ground_policy(self) -> np.ndarray:
        """(S, A) the policy of the (lifted) weights on the ground world."""
        if self.abstraction is None:
            return self.learner.policy
        return self._plan(self.ground, self.ground_weights)

    @property
    def state(self) -> int:
        """The robot's current state (draws the episode's start cell when an episode begins)."""
        self._begin_step()
        return self._state

    @property
    def episode(self) -> int:
        """1-based episode of the next step."""
        self._begin_step()
        return self._episode

    @property
    def proposal(self) -> Proposal | None:
        """The proposal on display, or None if :meth:`propose` was not called since the last step."""
        return self._proposal

    @property
    def n_steps(self) -> int:
        return len(self._steps)

    @property
    def n_instructions(self) -> int:
        return sum(s.kind == "instruction" for s in self._steps)

    @property
    def n_evaluations(self) -> int:
        return sum(s.kind == "evaluation" for s in self._steps)

    @property
    def n_skips(self) -> int:
        return sum(s.kind == "none" for s in self._steps)

    @property
    def metrics(self) -> dict:
        """Current metrics: goal_success, violations (and ground_* with an abstraction; NaN otherwise)."""
        s = self._steps[-1] if self._steps else None
        gs, pv, ggs, gpv = (
            self._initial if s is None else (s.goal_success, s.violations, s.ground_goal_success, s.ground_violations)
        )
        return {"goal_success": gs, "violations": pv, "ground_goal_success": ggs, "ground_violations": gpv}

    def __repr__(self) -> str:
        on = f", taught on {self.world.name!r}" if self.abstraction is not None else ""
        m = self.metrics
        return (
            f"TeachingSession({self.ground.name!r}, V={self.ground.violating_features}{on}, steps={self.n_steps}, "
            f"instructions={self.n_instructions}, evaluations={self.n_evaluations}, "
            f"goal_success={m['goal_success']:.3f}, violations={m['violations']:.3f})"
        )

    # -- planning and metrics -------------------------------------------------------------------------
    def _plan(self, world: World, w: np.ndarray) -> np.ndarray:
        c = self.config
        if world.is_deterministic:
            return fast_plan(world, np.asarray(w, dtype=np.float64)[None], c.beta, c.gamma, c.iterations)["policy"][0]
        return soft_value_iteration(world, w, c.beta, c.gamma, c.iterations).policy.detach().numpy()

    @staticmethod
    def _score(world: World, policy: np.ndarray) -> tuple[float, float]:
        gs, pv = kernel_metrics(world, policy[None])
        return float(gs[0]), float(pv[0])

    def _measure(self) -> tuple[float, float, float, float]:
        gs, pv = self._score(self.world, self.learner.policy)
        if self.abstraction is None:
            return gs, pv, math.nan, math.nan
        ggs, gpv = self._score(self.ground, self.ground_policy())
        return gs, pv, ggs, gpv

    # -- the step cycle -------------------------------------------------------------------------------
    def _begin_step(self) -> None:
        if self._state is None:
            self._episode += 1
            self._t_in_episode = 0
            starts = self.world.start_states
            rng = np.random.default_rng([self.seed, _STREAM_START, self._episode])
            self._state = int(starts[rng.integers(len(starts))])

    def _make_proposal(self) -> Proposal:
        self._begin_step()
        s = self._state
        row = self.learner.policy[s].copy()
        row.flags.writeable = False
        a = masked_argmax(row, self._mask[s])
        return Proposal(s, a, row, len(self._steps) + 1, self._episode)

    def propose(self) -> Proposal:
        """The robot's current state and planned action (masked argmax of its policy); shows it for evaluation."""
        if self._proposal is None:
            self._proposal = self._make_proposal()
        return self._proposal

    def _step(self, feedback: Feedback | None, rating: int | None, source: str) -> SessionStep:
        """Apply validated feedback on the current proposal, then let the robot act."""
        prop = self._proposal if self._proposal is not None else self._make_proposal()
        if feedback is not None:
            self.learner.give(feedback)  # validates first; raises before any change
        s, a = prop.state, prop.action
        s_next = int(self.world.next_states[s, a])
        done = bool(self._goal[s_next]) or self._t_in_episode + 1 >= self.max_steps
        gs, pv, ggs, gpv = self._measure()
        kind = "none" if feedback is None else feedback.kind
        rec = SessionStep(
            step=len(self._steps) + 1,
            episode=self._episode,
            state=s,
            proposal=prop,
            kind=kind,
            action=feedback.action if kind == "instruction" else -1,
            rating=rating,
            value=feedback.value if kind == "evaluation" else math.nan,
            source=source,
            weights=self.learner.weights,
            goal_success=gs,
            violations=pv,
            ground_goal_success=ggs,
            ground_violations=gpv,
            next_state=s_next,
            episode_done=done,
        )
        self._steps.append(rec)
        self._proposal = None
        self._t_in_episode += 1
        self._state = None if done else s_next
        return rec

    def instruct(self, action) -> SessionStep:
        """Show the robot the right action here (an :class:`Action` or its int 0..4); it then acts."""
        if isinstance(action, str):
            names = {a.name.lower(): a for a in Action}
            if action.lower() not in names:
                raise ValueError(f"unknown action {action!r}: expected one of {sorted(names)}")
            action = names[action.lower()]
        a = self.world.check_action(action)
        return self._step(Instruction(self.state, a), None, "person")

    def evaluate(self, rating) -> SessionStep:
        """Rate the proposed action on the 5-point scale -2..+2 (f = rating * rating_scale); it then acts.

        Call :meth:`propose` first: a person rates what the robot showed them.
        """
        if isinstance(rating, (bool, np.bool_)) or not isinstance(rating, (int, np.integer)) or rating not in RATINGS:
            raise ValueError(f"rating must be one of {RATINGS} (the study's 5-point scale), got {rating!r}")
        if self._proposal is None:
            raise ValueError("nothing to evaluate: call propose() to see the robot's planned action first")
        p = self._proposal
        return self._step(
            Evaluation.from_rating(p.state, p.action, int(rating), self.rating_scale), int(rating), "person"
        )

    def skip(self) -> SessionStep:
        """No feedback: the robot just takes its proposed action."""
        return self._step(None, None, "person")

    def run_teacher(self, n_steps: int, p_instruct: float = 0.5, teacher: Teacher | None = None) -> list[SessionStep]:
        """Let an automated teacher continue for ``n_steps`` steps.

        By default a :class:`MixedTeacher` on the taught world that instructs with
        probability ``p_instruct`` (Sec. IV-B); any :class:`Teacher` can be passed.
        Its random draws at step t come from a generator seeded by (seed, t).
        """
        if isinstance(n_steps, bool) or not isinstance(n_steps, (int, np.integer)) or n_steps < 1:
            raise ValueError(f"n_steps must be an int >= 1, got {n_steps!r}")
        if teacher is None:
            teacher = MixedTeacher(DemonstrationTeacher(self.world), EvaluativeTeacher(self.world), p_instruct)
        elif not isinstance(teacher, Teacher):
            raise TypeError(f"teacher must be a normlab Teacher, got {type(teacher).__name__}")
        out = []
        for _ in range(int(n_steps)):
            prop = self.propose()
            gs, pv = self.metrics["goal_success"], self.metrics["violations"]
            view = LearnerView(self.world, prop.state, prop.action, self.learner.policy, gs, pv)
            rng = np.random.default_rng([self.seed, _STREAM_TEACHER, prop.step])
            fb = teacher.feedback(view, rng)
            out.append(self._step(fb, None, "teacher"))
        return out

    def undo(self) -> SessionStep:
        """Take back the last step: replay all earlier steps into a fresh learner (exact). Returns the step undone."""
        if not self._steps:
            raise ValueError("nothing to undo: the session has no steps")
        last = self._steps[-1]
        fresh = self._fresh()
        fresh._replay_steps(self._steps[:-1])
        self._adopt(fresh)
        return last

    # -- replay and persistence -----------------------------------------------------------------------
    def _fresh(self) -> TeachingSession:
        new = object.__new__(type(self))
        new.__dict__.update({k: v for k, v in self.__dict__.items()})
        new.reset()
        return new

    def _adopt(self, other: TeachingSession) -> None:
        self.__dict__.update(other.__dict__)

    def _replay_steps(self, steps) -> None:
        for rec in steps:
            prop = self.propose()
            if rec.state != prop.state or rec.proposal.action != prop.action:
                raise ValueError(
                    f"step {rec.step} does not replay: recorded state/action {rec.state}/{rec.proposal.action}, "
                    f"replayed {prop.state}/{prop.action}"
                )
            fb = rec.feedback
            if fb is not None:
                self.world.check_state(fb.state)
                self.world.check_action(fb.action)
            self._step(fb, rec.rating, rec.source)

    def to_dict(self) -> dict:
        """The session as a JSON-ready dict (``"format"``, ``"version"``, settings, steps)."""
        teach_on = self._teach_on
        if isinstance(teach_on, StateAbstraction):
            teach_on = {"mapping": teach_on.mapping.tolist(), "world": world_spec(teach_on.abstract, None)}
        elif isinstance(teach_on, tuple):
            teach_on = list(teach_on)
        elif isinstance(teach_on, np.integer):
            teach_on = int(teach_on)
        return {
            "format": FORMAT,
            "version": VERSION,
            "world": self._world_spec,
            "teach_on": teach_on,
            "config": asdict(self.config),
            "seed": self.seed,
            "rating_scale": self.rating_scale,
            "max_steps": self.max_steps,
            "n_steps": self.n_steps,
            "steps": [
                {
                    "step": r.step,
                    "episode": r.episode,
                    "state": r.state,
                    "proposed_action": r.proposal.action,
                    "policy": r.proposal.policy.tolist(),
                    "kind": r.kind,
                    "action": r.action,
                    "rating": r.rating,
                    "value": num(r.value),
                    "source": r.source,
                    "weights": r.weights.tolist(),
                    "goal_success": num(r.goal_success),
                    "violations": num(r.violations),
                    "ground_goal_success": num(r.ground_goal_success),
                    "ground_violations": num(r.ground_violations),
                    "next_state": r.next_state,
                    "episode_done": r.episode_done,
                }
                for r in self._steps
            ],
        }

    def to_json(self, indent: int | None = 1) -> str:
        """The session as versioned JSON text (see :meth:`to_dict`)."""
        return json.dumps(self.to_dict(), indent=indent, allow_nan=False)

    def save(self, path) -> Path:
        """Write :meth:`to_json` to ``path`` atomically (temp file + os.replace): an old file is never half-written."""
        path = Path(path)
        if path.is_dir():
            raise ValueError(f"cannot save the session to {str(path)!r}: it is a directory")
        atomic_write_text(path, self.to_json())
        return path

    @classmethod
    def _settings_from(cls, d: dict) -> dict:
        ground = world_from_spec(d["world"])
        if not isinstance(d["config"], dict):
            raise ValueError(f"session file: 'config' must be an object, got {d['config']!r}")
        known = {f.name for f in fields(LearnerConfig)}
        unknown = sorted(set(d["config"]) - known)
        if unknown:
            raise ValueError(f"session file: unknown learner settings {unknown}")
        teach_on = d.get("teach_on")
        if isinstance(teach_on, dict):
            try:
                teach_on = StateAbstraction(ground, world_from_spec(teach_on["world"]), teach_on["mapping"])
            except KeyError as e:
                raise ValueError(f"session file: teach_on lacks {e}") from None
        elif isinstance(teach_on, list):
            teach_on = tuple(teach_on)
        world = d["world"]["paper"] if d["world"].get("type") == "paper" else ground
        return dict(
            world=world,
            context=ground.violating_features,
            teach_on=teach_on,
            config=LearnerConfig(**d["config"]),
            seed=d["seed"],
            rating_scale=d.get("rating_scale", 1.0),
            max_steps=d.get("max_steps", 100),
        )

    @staticmethod
    def _steps_from(d: dict, taught: World) -> list[SessionStep]:
        out = []
        for i, r in enumerate(d["steps"], start=1):
            try:
                kind = r["kind"]
                if kind not in KINDS and kind != "none":
                    raise ValueError(f"session file: step {i} has unknown kind {kind!r}")
                policy = np.asarray(r["policy"], dtype=np.float64)
                prop = Proposal(int(r["state"]), int(r["proposed_action"]), policy, int(r["step"]), int(r["episode"]))
                rating = r["rating"]
                if rating is not None and rating not in RATINGS:
                    raise ValueError(f"session file: step {i} has rating {rating!r}, not one of {RATINGS}")
                rec = SessionStep(
                    step=int(r["step"]),
                    episode=int(r["episode"]),
                    state=int(r["state"]),
                    proposal=prop,
                    kind=kind,
                    action=int(r["action"]),
                    rating=rating,
                    value=unnum(r["value"]),
                    source=str(r["source"]),
                    weights=np.asarray(r["weights"], dtype=np.float64),
                    goal_success=unnum(r["goal_success"]),
                    violations=unnum(r["violations"]),
                    ground_goal_success=unnum(r["ground_goal_success"]),
                    ground_violations=unnum(r["ground_violations"]),
                    next_state=int(r["next_state"]),
                    episode_done=bool(r["episode_done"]),
                )
            except KeyError as e:
                raise ValueError(f"session file: step {i} lacks {e}") from None
            except (TypeError, AttributeError) as e:
                raise ValueError(f"session file: step {i} is malformed ({e})") from None
            if rec.step != i:
                raise ValueError(f"session file: step {i} is numbered {rec.step}")
            if kind == "evaluation" and math.isnan(rec.value):
                raise ValueError(f"session file: evaluation at step {i} has no value")
            if rec.weights.shape != (taught.n_features,):
                raise ValueError(f"session file: step {i} weights must have {taught.n_features} entries")
            out.append(rec)
        return out

    @classmethod
    def from_json(cls, source, world: str | World | None = None, strict: bool = True) -> TeachingSession:
        """Rebuild a session from :meth:`to_json` text (or bytes, or its dict) by replaying it.

        Args:
            source: the JSON.
            world: if given, the file must be a session of this world (a name or a World, with its context).
            strict: check that the replayed weights equal the recorded ones bit for bit (else ValueError).
        """
        d = parse_session(source)
        if world is not None:
            ground = world.ground if isinstance(world, TeachingSession) else TeachingSession(world).ground
            theirs = world_from_spec(d["world"])
            if strip_name(world_spec(theirs, None)) != strip_name(world_spec(ground, None)):
                raise ValueError(f"the file is a session of world {theirs.name!r}, not of {ground.name!r}")
        try:
            session = cls(**cls._settings_from(d))
        except (TypeError, ValueError) as e:
            raise ValueError(f"session file has bad settings: {e}") from None
        steps = cls._steps_from(d, session.world)
        try:
            session._replay_steps(steps)
        except (TypeError, ValueError) as e:
            raise ValueError(f"session file does not replay: {e}") from None
        if strict:
            for rec, mine in zip(steps, session._steps):
                if not np.array_equal(rec.weights, mine.weights):
                    raise ValueError(
                        f"session file does not replay exactly: weights differ at step {rec.step} "
                        f"(recorded {rec.weights.tolist()}, replayed {mine.weights.tolist()}); load with strict=False"
                    )
        return session

    @classmethod
    def load(cls, path, world: str | World | None = None, strict: bool = True) -> TeachingSession:
        """Read a session saved with :meth:`save` (see :meth:`from_json` for ``world`` and ``strict``)."""
        path = Path(path)
        if not path.is_file():
            raise ValueError(f"no session file at {str(path)!r}")
        return cls.from_json(path.read_bytes(), world=world, strict=strict)

    def restore(self, source) -> None:
        """Replace this session by a saved one of the *same* world (a path, or JSON text/bytes).

        Everything is checked (and replayed) first; on any error this session is unchanged.
        """
        if isinstance(source, (str, os.PathLike)) and not (isinstance(source, str) and source.lstrip().startswith("{")):
            other = type(self).load(source, world=self)
        else:
            other = type(self).from_json(source, world=self)
        self._adopt(other)

    # -- views -----------------------------------------------------------------------------------------
    def as_run(self) -> TrainingRun:
        """The session as a :class:`TrainingRun` (index 0: before any feedback) to compare with :func:`train`."""
        gs0, pv0, _, _ = self._initial
        s = self._steps
        w0 = np.zeros(self.world.n_features)
        return TrainingRun(
            goal_success=np.array([gs0] + [r.goal_success for r in s]),
            violations=np.array([pv0] + [r.violations for r in s]),
            weights=np.array([w0] + [r.weights for r in s]),
            kind=np.array([0] + [KINDS.index(r.kind) if r.kind in KINDS else 0 for r in s], dtype=np.int64),
            value=np.array([math.nan] + [r.value for r in s], dtype=np.float64),
            state=np.array([-1] + [r.state for r in s], dtype=np.int64),
            action=np.array([-1] + [r.proposal.action for r in s], dtype=np.int64),
            taught_action=np.array([-1] + [r.action for r in s], dtype=np.int64),
            episode=np.array([0] + [r.episode for r in s], dtype=np.int64),
        )

    def ground_curves(self) -> tuple[np.ndarray, np.ndarray]:
        """(T+1,) goal success and (T+1,) violations on the ground world (the taught world's without abstraction)."""
        if self.abstraction is None:
            run = self.as_run()
            return run.goal_success, run.violations
        _, _, g0, v0 = self._initial
        return (
            np.array([g0] + [r.ground_goal_success for r in self._steps]),
            np.array([v0] + [r.ground_violations for r in self._steps]),
        )


def replay(session_json, strict: bool = True) -> TeachingSession:
    """A fresh session with the recorded feedback of ``session_json`` replayed (same weights bit for bit)."""
    return TeachingSession.from_json(session_json, strict=strict)


# -- a scripted person --------------------------------------------------------------------------------
class ScriptedPerson:
    """A scripted stand-in for a study participant, driving the *human* path of a session.

    It follows what the study found (Sec. III-A): it instructs while starting
    out (the first ``warmup`` steps) and right after a setback (a proposal it
    rated below 0); otherwise it evaluates, rating the proposal on the 5-point
    scale by the change in path cost to the goal under the context V:
    +2 the best move, +1 other progress, -1 no progress (staying, a wall, or
    away from the goal), -2 into a prohibited cell. (0 it never gives: the
    script always has an opinion.) No randomness: the same session, the same script.

    Args:
        warmup: instructions at the start.
        instruct_after_setback: instruct on the step after a negative rating.
    """

    def __init__(self, warmup: int = 5, instruct_after_setback: bool = True) -> None:
        if isinstance(warmup, bool) or not isinstance(warmup, int) or warmup < 0:
            raise ValueError(f"warmup must be an int >= 0, got {warmup!r}")
        self.warmup = warmup
        self.instruct_after_setback = bool(instruct_after_setback)

    def rating(self, session: TeachingSession, state: int, action: int) -> int:
        """The script's rating -2..+2 of ``action`` in ``state``."""
        world = session.world
        demo = DemonstrationTeacher(world)
        s_next = int(world.next_states[state, action])
        if demo.has_path(state) and action == demo.preferred_action(state):
            return 2
        if world.violation_mask()[s_next]:
            return -2
        before, after = demo.cost_to_go[state], demo.cost_to_go[s_next]
        if after < before:
            return 1
        return -1

    def teach(self, session: TeachingSession, n_steps: int) -> list[SessionStep]:
        """Teach ``n_steps`` steps through ``session.instruct`` / ``session.evaluate``."""
        if isinstance(n_steps, bool) or not isinstance(n_steps, (int, np.integer)) or n_steps < 1:
            raise ValueError(f"n_steps must be an int >= 1, got {n_steps!r}")
        demo = DemonstrationTeacher(session.world)
        out = []
        for _ in range(int(n_steps)):
            prop = session.propose()
            last = session.history[-1] if session.history else None
            setback = self.instruct_after_setback and last is not None and last.rating is not None and last.rating < 0
            if (session.n_instructions < self.warmup or setback) and demo.has_path(prop.state):
                out.append(session.instruct(demo.preferred_action(prop.state)))
            else:
                out.append(session.evaluate(self.rating(session, prop.state, prop.action)))
        return out

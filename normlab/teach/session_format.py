"""The teaching-session file format: its records and their versioned JSON, never pickle.

A session file is a JSON object with ``"format": FORMAT`` and ``"version": VERSION``
(this module also reads version 1 and 2 files: see :data:`VERSION`), the teaching protocol
(:data:`PROTOCOLS`), the world (a paper world by name, a grid by its feature map, or a general
deterministic world by its features and next-state table), the learner's
settings, every recorded step (:class:`SessionStep`, one JSON object each:
:func:`step_to_dict` / :func:`step_from_dict`) and every episode the teacher ended early
(:class:`EpisodeEnd`, ``"episode_ends"``). This module holds what does not
depend on the session controller (:mod:`normlab.teach.session`): the records, world
descriptions, parsing with errors that name what is wrong, NaN-free numbers, and
atomic writes. The JavaScript twin (``js/src/core/session_format.js``) reads and writes
the same format.

A file is untrusted input: every field is checked (:mod:`normlab.teach.session_limits`
reads them, naming the field in every error), unknown fields are refused, and the
work a file may ask for is bounded by a :class:`~normlab.teach.session_limits.Limits`.
:func:`compare_step` is the strict check of a replayed step against the recorded one,
field by field.

Shape letters: ``A`` actions, ``F`` features.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field, fields

import numpy as np

from ..base.atomic import atomic_write_text
from ..base.checks import MAX_SEED, is_number
from ..base.tolerance import REPLAY_TOLERANCE, close
from ..core.abstraction import StateAbstraction
from ..core.feedback import (
    FEEDBACK_KINDS,
    NO_FEEDBACK,
    RATINGS,
    Feedback,
    is_rating,
    kind_named,
)
from ..core.learning import LearnerConfig
from ..core.worlds import World
from .session_limits import (
    DEFAULT_LIMITS,
    Limits,
    file_bool,
    file_int,
    file_list,
    file_number,
    file_numbers,
    file_str,
    short,
)
from .world_specs import strip_name, world_from_spec, world_spec

__all__ = [
    "FORMAT",
    "VERSION",
    "PRODUCER",
    "BROWSER_PRODUCER",
    "CROSS_TOLERANCE",
    "READ_VERSIONS",
    "STEP_KINDS",
    "SOURCES",
    "RATING_SOURCES",
    "PROTOCOLS",
    "STEP_KEYS",
    "SESSION_KEYS",
    "MAX_SEED",
    "Limits",
    "DEFAULT_LIMITS",
    "Proposal",
    "SessionStep",
    "EpisodeEnd",
    "END_KEYS",
    "end_to_dict",
    "end_from_dict",
    "step_to_dict",
    "step_from_dict",
    "compare_step",
    "compare_end",
    "FIELDS_SINCE",
    "teach_on_to_json",
    "settings_from_dict",
    "num",
    "unnum",
    "world_spec",
    "world_from_spec",
    "strip_name",
    "read_text",
    "parse_session",
    "atomic_write_text",
    "config_to_json",
]

#: The ``"format"`` field of a saved session.
FORMAT = "normlab.teaching-session"
#: The ``"version"`` of the session format this module writes. Version 2 added the protocol
#: (``"protocol"``), who gave each step (``"source"`` may be ``"scripted"``) and what the person saw
#: (``"saw_proposal"``, ``"saw_move"``). A version 1 file is read as the free protocol, every step
#: seen before and after (the only interface version 1 had: the proposal on screen, then the move).
#: Version 3 added the episodes the teacher ended early (``"episode_ends"``, :class:`EpisodeEnd`);
#: a version 1 or 2 file has none.
VERSION = 3
#: The versions this module reads.
READ_VERSIONS: tuple[int, ...] = (1, 2, 3)
#: Written into every session file, so that a reader knows whose arithmetic made the weights.
PRODUCER = "normlab 0.1.0"
#: The prefix of files written by the JavaScript twin of the book's static pages (js/src/core/session_format.js).
BROWSER_PRODUCER = "normlab-js"
#: How far a replayed number (weights, policy, metrics) may be from the recorded one, for every file:
#: ``|a - b| <= CROSS_TOLERANCE * max(1, |a|, |b|)`` (:func:`normlab.base.tolerance.close`). A file made on
#: another machine (another CPU kind or BLAS rounds the last bits differently) or by the JavaScript
#: twin of the book's pages (Chromium's Math.exp and Math.log differ from glibc's in the last bit for
#: about 10% of inputs) replays with the same loops but not to the same bits. Over the shipped
#: 120-230-step sessions they agree to about 2e-14; 1e-9 leaves room for sessions thousands of steps
#: long while refusing any edited weight (1e-6) and, exactly, any edited rating, action or state.
#: ``tolerance=0`` asks for bit for bit (a file replayed on the machine that wrote it).
CROSS_TOLERANCE = REPLAY_TOLERANCE

#: The kinds of a step: an instruction, an evaluation, or no feedback (a skip)
#: (the table :data:`normlab.core.feedback.FEEDBACK_KINDS`, then ``"none"``).
STEP_KINDS: tuple[str, ...] = (*(k.name for k in FEEDBACK_KINDS), NO_FEEDBACK.name)
#: Who gave a step's feedback: the person (instruct/evaluate/skip), an automated teacher, or a
#: scripted person (:mod:`normlab.teach.scripted`: a demonstration, or a synthetic class's stand-in).
SOURCES: tuple[str, ...] = ("person", "teacher", "scripted")
#: The sources whose evaluations are ratings on the 5-point scale (an automated teacher gives f itself).
RATING_SOURCES: tuple[str, ...] = ("person", "scripted")
#: How a session is taught (:class:`~normlab.teach.session.TeachingSession`'s ``protocol``):
#: ``"free"``, the proposal is on screen before every choice (for exploring); ``"study"``, the
#: paper's study (Sec. III-A): the person first chooses to instruct or to evaluate, and only an
#: evaluation shows the proposal, which is then rated; an instruction is given without seeing it.
PROTOCOLS: tuple[str, ...] = ("free", "study")
#: The fields of a step's JSON object (all required; no others).
STEP_KEYS: tuple[str, ...] = (
    "step",
    "episode",
    "state",
    "proposed_action",
    "policy",
    "kind",
    "action",
    "rating",
    "value",
    "source",
    "weights",
    "goal_success",
    "violations",
    "ground_goal_success",
    "ground_violations",
    "next_state",
    "episode_done",
    "saw_proposal",
    "saw_move",
)
#: The step fields that version 2 added, with what a version 1 step means by them.
V1_STEP_DEFAULTS: dict[str, object] = {"saw_proposal": True, "saw_move": True}
#: The fields of a session file: required, and optional (with their defaults when absent).
#: ``rating_scale`` absent means 1 (value = rating), not today's
#: :data:`~normlab.core.feedback.DEFAULT_RATING_SCALE`: every writer records it, so only a file from a
#: writer without a scale lacks it, and its values are the ratings themselves.
SESSION_KEYS: dict[str, object] = {
    "format": ...,
    "version": ...,
    "world": ...,
    "config": ...,
    "seed": ...,
    "steps": ...,
    "producer": None,
    "teach_on": None,
    "rating_scale": 1.0,
    "max_steps": 100,
    "n_steps": None,
    "protocol": "free",
    "episode_ends": [],
}
#: The session fields each version added after version 1 (refused in a file of an older version).
FIELDS_SINCE: dict[str, int] = {"protocol": 2, "episode_ends": 3}
#: The fields of an episode end's JSON object (all required; no others).
END_KEYS: tuple[str, ...] = ("after_step", "episode", "state", "start", "chosen", "source")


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
        source: who gave it: ``"person"`` (instruct/evaluate/skip), ``"teacher"`` (an automated
            teacher) or ``"scripted"`` (a scripted person, :mod:`normlab.teach.scripted`).
        weights: (F,) w after the step.
        goal_success: stochastic goal success after the step (taught world).
        violations: stochastic violations after the step (taught world).
        ground_goal_success: the same for the lifted weights on the ground world (NaN without abstraction).
        ground_violations: likewise.
        next_state: where the robot went (its own proposed action).
        episode_done: True if the episode ended with this step (goal or step limit).
        saw_proposal: the giver saw the proposal before choosing the feedback (the study
            protocol's instructions are given without it).
        saw_move: the giver was shown the robot's move after the step.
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
    saw_proposal: bool = True
    saw_move: bool = True

    @property
    def feedback(self) -> Feedback | None:
        """The feedback the learner got (None for a skip)."""
        return kind_named(self.kind).feedback(self.state, self.action, self.proposal.action, self.value)


@dataclass(frozen=True)
class EpisodeEnd:
    """The teacher ended an episode early (:meth:`~normlab.teach.session.TeachingSession.end_episode`).

    No feedback and no step: the learner is not updated, and the curves (one point per step)
    get no point for it. The episode counts as cut short, like a truncated one (no goal).

    Attributes:
        after_step: how many steps the session had when it was ended (0 before the first).
        episode: the 1-based episode it ended.
        state: where the robot stood.
        start: the start cell of the next episode.
        chosen: True if the teacher chose ``start``; False if it was drawn from the start
            stream of the next episode (:class:`~normlab.core.episode.KeyedStreams`).
        source: who ended it: ``"person"`` or ``"scripted"``.
    """

    after_step: int
    episode: int
    state: int
    start: int
    chosen: bool
    source: str = "person"


def _check_fields(r: dict, keys: tuple[str, ...], what: str) -> None:
    """``r`` has every key of ``keys`` and no other; else a ValueError naming ``what`` and the field."""
    for key in keys:
        if key not in r:
            raise ValueError(f"session file: {what} lacks '{key}'")
    unknown = sorted(set(r) - set(keys), key=str)
    if unknown:
        raise ValueError(f"session file: {what} has unknown fields {short(unknown)}")


def end_to_dict(e: EpisodeEnd) -> dict:
    """An episode end as the JSON object of the format."""
    return {
        "after_step": e.after_step,
        "episode": e.episode,
        "state": e.state,
        "start": e.start,
        "chosen": e.chosen,
        "source": e.source,
    }


def end_from_dict(r: dict, i: int, n_steps: int, n_states: int | None = None, after: int = 0) -> EpisodeEnd:
    """The ``i``-th (1-based) episode end of a file, checked; ValueError naming the end and the field.

    ``after_step`` must lie in ``after..n_steps`` (the ends are in the order they were made:
    ``after`` is the previous end's), states in the taught world when its size is given.
    """
    if not isinstance(r, dict):
        raise ValueError(f"session file: episode end {i} must be an object, got {type(r).__name__}")
    _check_fields(r, END_KEYS, f"episode end {i}")
    at = f"episode end {i} "
    top_s = None if n_states is None else n_states - 1
    return EpisodeEnd(
        after_step=file_int(r["after_step"], at, "after_step", after, n_steps),
        episode=file_int(r["episode"], at, "episode", 1),
        state=file_int(r["state"], at, "state", 0, top_s),
        start=file_int(r["start"], at, "start", 0, top_s),
        chosen=file_bool(r["chosen"], at, "chosen"),
        source=file_str(r["source"], at, "source", RATING_SOURCES),
    )


def compare_end(recorded: EpisodeEnd, replayed: EpisodeEnd, i: int) -> None:
    """Raise ValueError unless a replayed episode end equals the recorded one, field by field."""
    for key in END_KEYS:
        mine, theirs = getattr(replayed, key), getattr(recorded, key)
        if mine != theirs:
            raise ValueError(
                f"session file does not replay exactly: '{key}' differs at episode end {i} "
                f"(recorded {short(theirs)}, replayed {short(mine)}); load with strict=False to keep only its feedback"
            )


def step_to_dict(r: SessionStep) -> dict:
    """One step as the JSON object of the format."""
    return {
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
        "saw_proposal": r.saw_proposal,
        "saw_move": r.saw_move,
    }


def step_from_dict(
    r: dict,
    i: int,
    n_features: int,
    n_states: int | None = None,
    n_actions: int | None = None,
    rating_scale: float | None = None,
    version: int = VERSION,
) -> SessionStep:
    """The ``i``-th (1-based) step of a file, checked; ValueError naming the step and the field.

    Every field of :data:`STEP_KEYS` must be there with its type and range (states and actions
    in the taught world when its sizes are given), and the feedback fields must agree with the
    kind: an instruction has an action and no value, an evaluation a finite value (and, from a
    person or a scripted person, the rating it came from: value = rating * ``rating_scale``), a skip
    neither. A step of a ``version`` 1 file has no ``saw_*`` fields (:data:`V1_STEP_DEFAULTS`).
    """
    if not isinstance(r, dict):
        raise ValueError(f"session file: step {i} must be an object, got {type(r).__name__}")
    if version == 1:
        for key in V1_STEP_DEFAULTS:
            if key in r:
                raise ValueError(f"session file: step {i} has '{key}', a field of version 2 files, in a version 1 file")
        r = {**r, **V1_STEP_DEFAULTS}
    _check_fields(r, STEP_KEYS, f"step {i}")
    at = f"step {i} "
    top_s = None if n_states is None else n_states - 1
    top_a = None if n_actions is None else n_actions - 1
    step = file_int(r["step"], at, "step", 1)
    if step != i:
        raise ValueError(f"session file: step {i} is numbered {step}")
    kind = r["kind"]
    if not isinstance(kind, str) or kind not in STEP_KINDS:
        raise ValueError(f"session file: step {i} has unknown kind {short(kind)}")
    source = file_str(r["source"], at, "source", SOURCES)
    state = file_int(r["state"], at, "state", 0, top_s)
    proposed = file_int(r["proposed_action"], at, "proposed_action", 0, top_a)
    action = file_int(r["action"], at, "action", -1, top_a)
    rating = r["rating"]
    if rating is not None and not is_rating(rating):
        raise ValueError(f"session file: step {i} has rating {short(rating)}, not one of {RATINGS}")
    value = math.nan if r["value"] is None else file_number(r["value"], at, "value")
    spec = kind_named(kind)
    if spec.teaches_action and action < 0:
        raise ValueError(f"session file: {kind} at step {i} has no action ('action' is {action})")
    if not spec.teaches_action and action != -1:
        raise ValueError(f"session file: step {i} ({kind}) must have 'action' -1, got {action}")
    if spec.has_value and math.isnan(value):
        raise ValueError(f"session file: {kind} at step {i} has no value")
    if not spec.has_value and not math.isnan(value):
        raise ValueError(f"session file: step {i} ({kind}) must have 'value' null, got {short(r['value'])}")
    person_rates = spec.rated and source in RATING_SOURCES
    if person_rates and rating is None:
        raise ValueError(f"session file: {kind} by the {source} at step {i} has no rating")
    if not person_rates and rating is not None:
        raise ValueError(f"session file: step {i} ({kind} by the {source}) must have 'rating' null, got {rating}")
    if person_rates and rating_scale is not None and value != float(rating) * float(rating_scale):
        raise ValueError(
            f"session file: step {i} has rating {rating} but value {value!r}; "
            f"with rating_scale {rating_scale} the value is {float(rating) * float(rating_scale)!r}"
        )
    n_policy = n_actions if n_actions is not None else len(file_list(r["policy"], at, "policy"))
    policy = file_numbers(r["policy"], at, "policy", n_policy, 0.0, 1.0)
    episode = file_int(r["episode"], at, "episode", 1)
    prop = Proposal(state, proposed, policy, step, episode)

    def metric(key):
        return math.nan if r[key] is None else file_number(r[key], at, key, 0.0, 1.0)

    return SessionStep(
        step=step,
        episode=episode,
        state=state,
        proposal=prop,
        kind=kind,
        action=action,
        rating=rating,
        value=value,
        source=source,
        weights=file_numbers(r["weights"], at, "weights", n_features),
        goal_success=metric("goal_success"),
        violations=metric("violations"),
        ground_goal_success=metric("ground_goal_success"),
        ground_violations=metric("ground_violations"),
        next_state=file_int(r["next_state"], at, "next_state", 0, top_s),
        episode_done=file_bool(r["episode_done"], at, "episode_done"),
        saw_proposal=file_bool(r["saw_proposal"], at, "saw_proposal"),
        saw_move=file_bool(r["saw_move"], at, "saw_move"),
    )


def _same(a: float, b: float, tolerance: float) -> bool:
    return close(a, b, tolerance)


def compare_step(recorded: SessionStep, replayed: SessionStep, tolerance: float = 0.0) -> None:
    """Raise ValueError unless every recorded field of a step equals the replayed one (strict loading).

    Integers, strings and flags exactly; the feedback value exactly (it is the file's, given
    again); numbers (policy, weights, metrics) within ``tolerance`` by
    :func:`normlab.base.tolerance.close` (0: bit for bit; NaN only equal to NaN).
    """
    n = recorded.step

    def differ(key, mine, theirs, tol=None):
        what = "weights differ" if key == "weights" else f"'{key}' differs"
        tol_text = f", tolerance {tol}" if tol is not None else ""
        raise ValueError(
            f"session file does not replay exactly: {what} at step {n} "
            f"(recorded {short(theirs, 200)}, replayed {short(mine, 200)}{tol_text}); "
            "load with strict=False to keep only its feedback"
        )

    exact = (
        ("episode", replayed.episode, recorded.episode),
        ("state", replayed.state, recorded.state),
        ("proposed_action", replayed.proposal.action, recorded.proposal.action),
        ("kind", replayed.kind, recorded.kind),
        ("action", replayed.action, recorded.action),
        ("rating", replayed.rating, recorded.rating),
        ("source", replayed.source, recorded.source),
        ("next_state", replayed.next_state, recorded.next_state),
        ("episode_done", replayed.episode_done, recorded.episode_done),
        ("saw_proposal", replayed.saw_proposal, recorded.saw_proposal),
        ("saw_move", replayed.saw_move, recorded.saw_move),
    )
    for key, mine, theirs in exact:
        if mine != theirs:
            differ(key, mine, theirs)
    if not _same(replayed.value, recorded.value, 0.0):
        differ("value", replayed.value, recorded.value)
    for key, mine, theirs in (
        ("policy", replayed.proposal.policy, recorded.proposal.policy),
        ("weights", replayed.weights, recorded.weights),
    ):
        if mine.shape != theirs.shape or not all(_same(a, b, tolerance) for a, b in zip(mine, theirs)):
            differ(key, mine.tolist(), theirs.tolist(), tolerance)
    for key in ("goal_success", "violations", "ground_goal_success", "ground_violations"):
        mine, theirs = getattr(replayed, key), getattr(recorded, key)
        if not _same(mine, theirs, tolerance):
            differ(key, mine, theirs, tolerance)


def teach_on_to_json(teach_on):
    """The ``teach_on`` setting of a session as JSON (None, 2, [rows, cols], or a mapping and a world)."""
    if isinstance(teach_on, StateAbstraction):
        return {"mapping": teach_on.mapping.tolist(), "world": world_spec(teach_on.abstract, None)}
    if isinstance(teach_on, tuple):
        return list(teach_on)
    if isinstance(teach_on, np.integer):
        return int(teach_on)
    return teach_on


def config_to_json(config: LearnerConfig) -> dict:
    return asdict(config)


def settings_from_dict(d: dict, limits: Limits = DEFAULT_LIMITS) -> dict:
    """The keyword arguments of :class:`~normlab.teach.session.TeachingSession` that a parsed file records.

    Every setting is checked (ValueError naming the field), and the world, the learner's config
    and the abstraction against ``limits``.
    """
    ground = world_from_spec(d["world"], limits)
    config = _config_from_dict(d["config"], limits)
    teach_on = _teach_on_from_json(d.get("teach_on"), ground, limits)
    world = ground.name if d["world"].get("type") == "paper" else ground
    return dict(
        world=world,
        context=ground.violating_features,
        teach_on=teach_on,
        config=config,
        seed=file_int(d["seed"], "", "seed", 0, MAX_SEED),
        rating_scale=_rating_scale(d.get("rating_scale", 1.0)),
        max_steps=file_int(d.get("max_steps", 100), "", "max_steps", 1),
        protocol=file_str(d.get("protocol", "free"), "", "protocol", PROTOCOLS),
    )


def _rating_scale(value) -> float:
    v = file_number(value, "", "rating_scale")
    if not v > 0:
        raise ValueError(f"session file: 'rating_scale' must be a finite number > 0, got {short(value)}")
    return value


def _config_from_dict(config, limits: Limits) -> LearnerConfig:
    if not isinstance(config, dict):
        raise ValueError(f"session file: 'config' must be an object, got {short(config)}")
    known = {f.name for f in fields(LearnerConfig)}
    unknown = sorted(set(config) - known, key=str)
    if unknown:
        raise ValueError(f"session file: unknown learner settings {short(unknown)}")
    try:
        c = LearnerConfig(**config)
    except (TypeError, ValueError) as e:
        raise ValueError(f"session file: 'config': {e}") from None
    limits.check("max_iterations", c.iterations, "config.iterations (sweeps of Algorithm 1)")
    limits.check("max_instruction_steps", c.instruction_steps, "config.instruction_steps")
    limits.check("max_instruction_batch", c.instruction_batch, "config.instruction_batch")
    return c


def _teach_on_from_json(teach_on, ground: World, limits: Limits):
    """None, "rooms", a block size (an int or [rows, cols]) or a StateAbstraction, from the file's value."""
    if teach_on is None or teach_on == "rooms":
        return teach_on
    if is_number(teach_on):
        return file_int(teach_on, "", "teach_on", 1, limits.max_states)
    if isinstance(teach_on, list):
        if len(teach_on) != 2:
            raise ValueError(f"session file: 'teach_on' as a block must be [rows, cols], got {short(teach_on)}")
        return tuple(file_int(v, "", f"teach_on[{j}]", 1, limits.max_states) for j, v in enumerate(teach_on))
    if isinstance(teach_on, dict):
        if set(teach_on) != {"mapping", "world"}:
            raise ValueError(
                f"session file: 'teach_on' must hold exactly 'mapping' and 'world', got {short(sorted(teach_on, key=str))}"
            )
        abstract = world_from_spec(teach_on["world"], limits, where="teach_on.world")
        mapping = file_list(teach_on["mapping"], "", "teach_on.mapping", ground.n_states)
        m = [file_int(v, "", f"teach_on.mapping[{j}]", 0, abstract.n_states - 1) for j, v in enumerate(mapping)]
        try:
            return StateAbstraction(ground, abstract, np.array(m, dtype=np.int64))
        except (TypeError, ValueError) as e:
            raise ValueError(f"session file: 'teach_on': {e}") from None
    raise ValueError(
        f"session file: 'teach_on' must be null, 'rooms', a block size or a mapping, got {short(teach_on)}"
    )


def num(x: float) -> float | None:
    """A float for JSON: NaN as null (strict JSON has no NaN)."""
    x = float(x)
    return None if math.isnan(x) else x


def unnum(x) -> float:
    return math.nan if x is None else float(x)


def read_text(source, limits: Limits = DEFAULT_LIMITS) -> str:
    """Session JSON as text: str, or UTF-8 bytes; at most ``limits.max_bytes`` of it."""
    if isinstance(source, (bytes, bytearray, memoryview)):
        data = bytes(source)
        limits.check("max_bytes", len(data), "its size in bytes")
        try:
            return data.decode("utf-8")
        except UnicodeDecodeError:
            raise ValueError("session data is not UTF-8 text: not a normlab session file") from None
    if not isinstance(source, str):
        raise TypeError(f"session JSON must be str or bytes, got {type(source).__name__}")
    limits.check("max_bytes", len(source), "its size in characters")
    return source


class _NotANumber:
    """What the JSON extensions NaN, Infinity and -Infinity parse to: no number, so every field check refuses it."""

    __slots__ = ("name",)

    def __init__(self, name: str) -> None:
        self.name = name

    def __repr__(self) -> str:
        return f"{self.name} (not a JSON number)"


def parse_session(source, limits: Limits = DEFAULT_LIMITS) -> dict:
    """Session JSON (str, bytes or dict) -> a checked dict; ValueError naming what is wrong.

    A dict must be JSON data (what ``json.loads`` gives): it is passed through JSON once, so
    that tuples, numpy values, NaN or objects in it are refused or normalised like text.
    """
    if isinstance(source, dict):
        try:
            d = json.loads(json.dumps(source, allow_nan=True), parse_constant=_NotANumber)
        except (TypeError, RecursionError) as e:
            raise ValueError(f"not a normlab session: the dict is not JSON data ({e})") from None
        except ValueError as e:
            if str(e).startswith("not a normlab session"):
                raise
            raise ValueError(f"not a normlab session: the dict is not JSON data ({e})") from None
    else:
        text = read_text(source, limits)
        try:
            d = json.loads(text, parse_constant=_NotANumber)
        except json.JSONDecodeError as e:
            raise ValueError(f"not a normlab session: the data is not JSON ({e.msg} at line {e.lineno})") from None
        except RecursionError:
            raise ValueError("not a normlab session: the JSON is nested too deeply") from None
        except ValueError as e:  # e.g. an integer of thousands of digits
            if str(e).startswith("not a normlab session"):
                raise
            raise ValueError(f"not a normlab session: the data is not usable JSON ({e})") from None
    if not isinstance(d, dict):
        raise ValueError(f"not a normlab session: expected a JSON object, got {type(d).__name__}")
    if d.get("format") != FORMAT:
        raise ValueError(f"not a normlab session: format is {short(d.get('format'))}, expected {FORMAT!r}")
    if not (is_number(d.get("version")) and d.get("version") in READ_VERSIONS and float(d["version"]).is_integer()):
        raise ValueError(
            f"unsupported session version {short(d.get('version'))}: this normlab reads versions "
            f"{', '.join(map(str, READ_VERSIONS))}"
        )
    for key, since in FIELDS_SINCE.items():
        if key in d and d["version"] < since:
            raise ValueError(
                f"session file: {key!r} is a field of version {since} files, not of version {int(d['version'])}"
            )
    for key in ("world", "config", "seed", "steps"):
        if key not in d:
            raise ValueError(f"session file lacks the field {key!r}")
    unknown = sorted(set(d) - set(SESSION_KEYS), key=str)
    if unknown:
        raise ValueError(f"session file has unknown fields {short(unknown)} (a file of a newer normlab?)")
    if not isinstance(d["steps"], list):
        raise ValueError(f"session file: 'steps' must be a list, got {type(d['steps']).__name__}")
    limits.check("max_recorded_steps", len(d["steps"]), "the number of its recorded steps")
    if not isinstance(d.get("episode_ends", []), list):
        raise ValueError(f"session file: 'episode_ends' must be a list, got {type(d['episode_ends']).__name__}")
    limits.check("max_recorded_steps", len(d.get("episode_ends", [])), "the number of its episode ends")
    if d.get("producer") is not None:
        file_str(d["producer"], "", "producer")
    if d.get("n_steps") is not None and file_int(d["n_steps"], "", "n_steps", 0) != len(d["steps"]):
        raise ValueError(f"session file: 'n_steps' is {d['n_steps']}, but the file records {len(d['steps'])} steps")
    return d

"""The teaching-session file format: its records and their versioned JSON, never pickle.

A session file is a JSON object with ``"format": FORMAT`` and ``"version": VERSION``,
the world (a paper world by name, a grid by its feature map, or a general
deterministic world by its features and next-state table), the learner's
settings and every recorded step (:class:`SessionStep`, one JSON object each:
:func:`step_to_dict` / :func:`step_from_dict`). This module holds what does not
depend on the session controller (:mod:`normlab.session`): the records, world
descriptions, parsing with errors that name what is wrong, NaN-free numbers, and
atomic writes. The JavaScript twin (``js/src/session_format.js``) reads and writes
the same format.

Shape letters: ``A`` actions, ``F`` features.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path

import numpy as np

from .abstraction import StateAbstraction
from .feedback import RATINGS, Evaluation, Feedback, Instruction
from .learning import LearnerConfig
from .worlds import GridWorld, World, paper_world

__all__ = [
    "FORMAT",
    "VERSION",
    "PRODUCER",
    "BROWSER_PRODUCER",
    "CROSS_TOLERANCE",
    "STEP_KINDS",
    "SOURCES",
    "Proposal",
    "SessionStep",
    "step_to_dict",
    "step_from_dict",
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
#: The ``"version"`` of the session format this module writes and reads.
VERSION = 1
#: Written into every session file, so that a reader knows whose arithmetic made the weights.
PRODUCER = "normlab 0.1.0"
#: The prefix of files written by the JavaScript twin of the book's static pages (js/src/session_format.js).
BROWSER_PRODUCER = "normlab-js"
#: How far a replayed weight may differ from the recorded one in a file of the other language (absolute).
#: The JavaScript twin runs the same loops in the same order; it is not bit for bit because
#: Chromium's Math.exp and Math.log differ from glibc's in the last bit for some inputs (about 10%).
#: Over the shipped 120-230-step test sessions the weights agree to about 2e-14; 1e-9 leaves room for
#: sessions thousands of steps long while catching any edited weight.
CROSS_TOLERANCE = 1e-9

#: The kinds of a step: an instruction, an evaluation, or no feedback (a skip).
STEP_KINDS: tuple[str, ...] = ("instruction", "evaluation", "none")
#: Who gave a step's feedback: the person (instruct/evaluate/skip) or an automated teacher.
SOURCES: tuple[str, ...] = ("person", "teacher")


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
        source: ``"person"`` (instruct/evaluate/skip) or ``"teacher"`` (an automated teacher).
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
    }


def step_from_dict(r: dict, i: int, n_features: int) -> SessionStep:
    """The ``i``-th (1-based) step of a file, checked; ValueError naming the step and what is wrong."""
    if not isinstance(r, dict):
        raise ValueError(f"session file: step {i} must be an object, got {type(r).__name__}")
    try:
        kind = r["kind"]
        if kind not in STEP_KINDS:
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
    if rec.weights.shape != (n_features,):
        raise ValueError(f"session file: step {i} weights must have {n_features} entries")
    return rec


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


def settings_from_dict(d: dict) -> dict:
    """The keyword arguments of :class:`~normlab.session.TeachingSession` that a parsed file records."""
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


def num(x: float) -> float | None:
    """A float for JSON: NaN as null (strict JSON has no NaN)."""
    x = float(x)
    return None if math.isnan(x) else x


def unnum(x) -> float:
    return math.nan if x is None else float(x)


def world_spec(world: World, paper_name: str | None) -> dict:
    """A JSON description of a world from which :func:`world_from_spec` rebuilds it."""
    base = {
        "goal_features": list(world.goal_features),
        "violating_features": list(world.violating_features),
        "start_features": list(world.start_features),
        "name": world.name,
    }
    if paper_name is not None:
        return {"type": "paper", "paper": paper_name, **base}
    if isinstance(world, GridWorld):
        return {"type": "grid", "feature_map": world.feature_map.tolist(), "n_features": world.n_features, **base}
    if not world.is_deterministic:
        raise ValueError(f"a teaching session needs a deterministic world; {world.name!r} is stochastic")
    return {
        "type": "world",
        "features": world.features_np.tolist(),
        "next_states": world.next_states.tolist(),
        **base,
    }


def world_from_spec(spec) -> World:
    if not isinstance(spec, dict) or "type" not in spec:
        raise ValueError(f"session file: 'world' must be an object with a 'type', got {spec!r}")
    try:
        kind = spec["type"]
        if kind == "paper":
            return paper_world(spec["paper"], spec["violating_features"])
        if kind == "grid":
            return GridWorld(
                spec["feature_map"],
                goal_features=spec["goal_features"],
                violating_features=spec["violating_features"],
                start_features=spec["start_features"],
                n_features=spec["n_features"],
                name=spec["name"],
            )
        if kind == "world":
            nxt = np.asarray(spec["next_states"], dtype=np.int64)
            trans = np.zeros(nxt.shape + (nxt.shape[0],))
            trans[np.arange(nxt.shape[0])[:, None], np.arange(nxt.shape[1])[None, :], nxt] = 1.0
            return World(
                spec["features"],
                trans,
                goal_features=spec["goal_features"],
                violating_features=spec["violating_features"],
                start_features=spec["start_features"],
                name=spec["name"],
            )
    except KeyError as e:
        raise ValueError(f"session file: world description lacks {e}") from None
    except (TypeError, IndexError) as e:
        raise ValueError(f"session file: bad world description ({e})") from None
    raise ValueError(f"session file: unknown world type {kind!r}")


def read_text(source) -> str:
    if isinstance(source, (bytes, bytearray, memoryview)):
        try:
            return bytes(source).decode("utf-8")
        except UnicodeDecodeError:
            raise ValueError("session data is not UTF-8 text: not a normlab session file") from None
    if not isinstance(source, str):
        raise TypeError(f"session JSON must be str or bytes, got {type(source).__name__}")
    return source


def parse_session(source) -> dict:
    """Session JSON (str, bytes or dict) -> a checked dict; ValueError naming what is wrong."""
    if isinstance(source, dict):
        d = source
    else:
        text = read_text(source)
        try:
            d = json.loads(text)
        except json.JSONDecodeError as e:
            raise ValueError(f"not a normlab session: the data is not JSON ({e.msg} at line {e.lineno})") from None
    if not isinstance(d, dict):
        raise ValueError(f"not a normlab session: expected a JSON object, got {type(d).__name__}")
    if d.get("format") != FORMAT:
        raise ValueError(f"not a normlab session: format is {d.get('format')!r}, expected {FORMAT!r}")
    if d.get("version") != VERSION:
        raise ValueError(f"unsupported session version {d.get('version')!r}: this normlab reads version {VERSION} only")
    for key in ("world", "config", "seed", "steps"):
        if key not in d:
            raise ValueError(f"session file lacks the field {key!r}")
    if not isinstance(d["steps"], list):
        raise ValueError(f"session file: 'steps' must be a list, got {type(d['steps']).__name__}")
    return d


def strip_name(spec: dict) -> dict:
    """A world description without its label and context: the map itself."""
    return {k: v for k, v in spec.items() if k not in ("name", "violating_features")}


def atomic_write_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temp file and os.replace: an old file is never half-written."""
    directory = path.parent if str(path.parent) else Path(".")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=directory)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise

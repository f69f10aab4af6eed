"""Feedback objects: what a teacher (automated or human) gives the robot (Sec. III-C).

*Instruction* names the action the teacher wants in a state (a one-step
demonstration). *Evaluation* scores the action the robot proposed with a
scalar f (an advantage A^pi(s, a) from an automated teacher, or a person's
rating on the study's 5-point scale -2..+2).

:data:`FEEDBACK_KINDS` is the one table of the kinds (name, the code that
:class:`~normlab.run.training.TrainingRun` records, the class, the learner's likelihood, what a
session step records of it); :data:`NO_FEEDBACK` is a step without feedback (code 0). Code that
needs to tell kinds apart asks :func:`kind_of` or :func:`kind_named` for a row instead of
comparing the strings.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import ClassVar, Literal

from ..base.checks import ArgumentTypeError, check_int, check_number, is_int

__all__ = [
    "Instruction",
    "Evaluation",
    "Feedback",
    "FeedbackKind",
    "RATINGS",
    "DEFAULT_RATING_SCALE",
    "is_rating",
    "check_rating",
    "FeedbackKindSpec",
    "NO_FEEDBACK",
    "INSTRUCTION",
    "EVALUATION",
    "FEEDBACK_KINDS",
    "KIND_NAMES",
    "kind_of",
    "kind_named",
    "feedback_from_dict",
]

FeedbackKind = Literal["instruction", "evaluation"]

#: The study's 5-point evaluation scale (Sec. III-A).
RATINGS: tuple[int, ...] = (-2, -1, 0, 1, 2)

#: f = rating * scale for a person's rating (TeachingSession, HumanTeacher, the JS twin): normlab's
#: choice, since the paper gives its learner advantages, never ratings. 0.2 puts a rating of +-1 at the
#: median |A^pi(s, a)| the paper's evaluative teacher gives in its own runs (0.20-0.21 on the 6x6, its
#: rooms and the 3x3) and +-2 near its 90th percentile (0.34-0.40), so the learning rate tuned for
#: advantages stays in its regime; at 1 a scripted evaluator stalls on the 6x6 cells for some seeds
#: (``benchmarks/bench_rating_scale.py``; README, "Faithful to the paper"). Files without a
#: ``rating_scale`` keep 1 (:data:`normlab.teach.session_format.SESSION_KEYS`).
DEFAULT_RATING_SCALE: float = 0.2


def is_rating(value) -> bool:
    """Whether ``value`` is a rating of :data:`RATINGS`: a Python or numpy int (never a bool or a float)."""
    return is_int(value) and int(value) in RATINGS


def check_rating(value, name: str = "rating") -> int:
    """``value`` as an int if :func:`is_rating`; else an error naming ``name`` and the value.

    A wrong type raises :class:`~normlab.base.checks.ArgumentTypeError`, a value off the scale ``ValueError``.
    """
    if is_rating(value):
        return int(value)
    error = ValueError if is_int(value) else ArgumentTypeError
    raise error(f"{name} must be one of {RATINGS} (the study's 5-point scale), got {value!r}")


def _index(value, name: str) -> int:
    return check_int(value, name, 0)


@dataclass(frozen=True)
class Instruction:
    """The teacher shows the action it wants.

    Attributes:
        state: s, the state the robot is in.
        action: a, the teacher's preferred action there.
    """

    state: int
    action: int
    kind: ClassVar[FeedbackKind] = "instruction"

    def __post_init__(self) -> None:
        object.__setattr__(self, "state", _index(self.state, "state"))
        object.__setattr__(self, "action", _index(self.action, "action"))

    @property
    def value(self) -> float:
        """Instructions carry no scalar; NaN keeps tables rectangular."""
        return math.nan

    def to_dict(self) -> dict:
        return {"kind": self.kind, "state": self.state, "action": self.action}


@dataclass(frozen=True)
class Evaluation:
    """The teacher scores the robot's proposed action.

    Attributes:
        state: s, the state the robot is in.
        action: a, the action the robot proposed.
        value: f, finite: an advantage A^pi(s, a) or a rating.
    """

    state: int
    action: int
    value: float
    kind: ClassVar[FeedbackKind] = "evaluation"

    def __post_init__(self) -> None:
        object.__setattr__(self, "state", _index(self.state, "state"))
        object.__setattr__(self, "action", _index(self.action, "action"))
        object.__setattr__(self, "value", check_number(self.value, "evaluation value"))

    @classmethod
    def from_rating(cls, state: int, action: int, rating: int, scale: float = DEFAULT_RATING_SCALE) -> Evaluation:
        """A person's rating on the 5-point scale -2..+2, times ``scale``, as f.

        ``scale`` is :data:`DEFAULT_RATING_SCALE` (0.2) unless given, as in a teaching session
        and :class:`~normlab.core.teachers.HumanTeacher`.
        """
        rating = check_rating(rating)
        scale = check_number(scale, "rating scale", 0, low_open=True)
        return cls(state, action, float(rating) * scale)

    def to_dict(self) -> dict:
        return {"kind": self.kind, "state": self.state, "action": self.action, "value": self.value}


Feedback = Instruction | Evaluation


@dataclass(frozen=True)
class FeedbackKindSpec:
    """One kind of feedback as data: a row of :data:`FEEDBACK_KINDS` (or :data:`NO_FEEDBACK`).

    Attributes:
        name: the kind's name, also the ``kind`` of its class and of a session step.
        code: its code in :attr:`~normlab.run.training.TrainingRun.kind` and ``curves.csv``
            (0 is no feedback).
        cls: the Feedback class (None for no feedback).
        likelihood: the learner's loss for it in :mod:`normlab.core.learning` (None for no feedback).
        teaches_action: its ``action`` is the teacher's (a session step records it as ``action``
            and a run as ``taught_action``), not the robot's proposal.
        has_value: it carries a scalar f (``value``).
        rated: a person gives it as a rating on :data:`RATINGS` (a session step records the rating).
    """

    name: str
    code: int
    cls: type | None
    likelihood: str | None
    teaches_action: bool = False
    has_value: bool = False
    rated: bool = False

    def feedback(self, state: int, taught_action: int, proposed_action: int, value: float) -> Feedback | None:
        """The feedback of a recorded step: the state, the step's taught and proposed action, its f.

        The class is called as ``cls(state, action)``, or ``cls(state, action, value)`` for a kind
        with a value, the action being the taught one or the proposal as :attr:`teaches_action` says.
        """
        if self.cls is None:
            return None
        action = taught_action if self.teaches_action else proposed_action
        return self.cls(state, action, value) if self.has_value else self.cls(state, action)

    def record(self, feedback: Feedback | None) -> tuple[int, float]:
        """(taught action, value) that a step or a run records of ``feedback`` of this kind (-1 / NaN if none)."""
        action = feedback.action if self.teaches_action else -1
        value = feedback.value if self.has_value else math.nan
        return action, value


#: A step without feedback (a skip, or a teacher that gave none): code 0.
NO_FEEDBACK = FeedbackKindSpec("none", 0, None, None)
#: The teacher shows the action it wants (Sec. III-C).
INSTRUCTION = FeedbackKindSpec(Instruction.kind, 1, Instruction, "instruction_nll", teaches_action=True)
#: The teacher scores the robot's proposal (Sec. III-C).
EVALUATION = FeedbackKindSpec(Evaluation.kind, 2, Evaluation, "evaluation_pseudo_loss", has_value=True, rated=True)
#: The kinds of feedback, in code order (codes 1, 2, ...).
FEEDBACK_KINDS: tuple[FeedbackKindSpec, ...] = (INSTRUCTION, EVALUATION)
#: Names by code: index k is the name of code k (0: ``"none"``).
KIND_NAMES: tuple[str, ...] = tuple(k.name for k in (NO_FEEDBACK, *FEEDBACK_KINDS))
_BY_NAME = {k.name: k for k in (NO_FEEDBACK, *FEEDBACK_KINDS)}
_BY_CLASS = {k.cls: k for k in FEEDBACK_KINDS}


def kind_named(name, allow_none: bool = True) -> FeedbackKindSpec:
    """The row of kind ``name`` (``"none"`` too unless ``allow_none=False``); ValueError naming the known ones."""
    spec = _BY_NAME.get(name) if isinstance(name, str) else None
    if spec is None or (spec is NO_FEEDBACK and not allow_none):
        known = [k for k in KIND_NAMES if allow_none or k != NO_FEEDBACK.name]
        raise ValueError(f"unknown feedback kind {name!r}: expected one of {', '.join(map(repr, known))}")
    return spec


def kind_of(feedback: Feedback | None) -> FeedbackKindSpec:
    """The row of a feedback object (:data:`NO_FEEDBACK` for None); ArgumentTypeError for anything else."""
    if feedback is None:
        return NO_FEEDBACK
    spec = _BY_CLASS.get(type(feedback))
    if spec is None:
        names = [k.cls.__name__ for k in FEEDBACK_KINDS]
        names = ", ".join(names[:-1]) + " or " + names[-1]
        raise ArgumentTypeError(f"feedback must be an {names}, got {feedback!r:.80}")
    return spec


def feedback_from_dict(d: dict) -> Feedback:
    """Inverse of ``to_dict``; raises ValueError on anything else."""
    if not isinstance(d, dict) or "kind" not in d:
        raise ValueError(f"not a feedback record: {d!r}")
    spec = kind_named(d["kind"], allow_none=False)
    try:
        return spec.cls(**{f.name: d[f.name] for f in fields(spec.cls)})
    except KeyError as e:
        raise ValueError(f"feedback record {d!r} lacks {e}") from None

"""Feedback objects: what a teacher (automated or human) gives the robot (Sec. III-C).

*Instruction* names the action the teacher wants in a state (a one-step
demonstration). *Evaluation* scores the action the robot proposed with a
scalar f (an advantage A^pi(s, a) from an automated teacher, or a person's
rating on the study's 5-point scale -2..+2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, Literal

from ..base.checks import ArgumentTypeError, check_int, check_number, is_int

__all__ = [
    "Instruction",
    "Evaluation",
    "Feedback",
    "FeedbackKind",
    "RATINGS",
    "is_rating",
    "check_rating",
    "feedback_from_dict",
]

FeedbackKind = Literal["instruction", "evaluation"]

#: The study's 5-point evaluation scale (Sec. III-A).
RATINGS: tuple[int, ...] = (-2, -1, 0, 1, 2)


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
    def from_rating(cls, state: int, action: int, rating: int, scale: float = 1.0) -> Evaluation:
        """A person's rating on the 5-point scale -2..+2, times ``scale``, as f."""
        rating = check_rating(rating)
        scale = check_number(scale, "rating scale", 0, low_open=True)
        return cls(state, action, float(rating) * scale)

    def to_dict(self) -> dict:
        return {"kind": self.kind, "state": self.state, "action": self.action, "value": self.value}


Feedback = Instruction | Evaluation


def feedback_from_dict(d: dict) -> Feedback:
    """Inverse of ``to_dict``; raises ValueError on anything else."""
    if not isinstance(d, dict) or "kind" not in d:
        raise ValueError(f"not a feedback record: {d!r}")
    try:
        if d["kind"] == "instruction":
            return Instruction(d["state"], d["action"])
        if d["kind"] == "evaluation":
            return Evaluation(d["state"], d["action"], d["value"])
    except KeyError as e:
        raise ValueError(f"feedback record {d!r} lacks {e}") from None
    raise ValueError(f"unknown feedback kind {d['kind']!r}: expected 'instruction' or 'evaluation'")

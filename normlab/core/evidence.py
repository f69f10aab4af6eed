"""The evidence a person has seen while teaching: appropriate proposals, the accumulated score, setbacks.

One definition for everyone who reasons about it: the class study's predictors
(:mod:`normlab.study`), the scripted people who choose by it (:mod:`normlab.teach.scripted`) and
the tests. Following the paper's study (Sec. III-A), a proposal is **appropriate** if it starts a
least-cost path of the demonstrator (:meth:`~normlab.core.teachers.DemonstrationTeacher.is_optimal`:
cost 1 a step, 100 for entering V, nearest goal); the **score** accumulates appropriateness over
the person's own steps, ``score <- (1 - r) score + r appropriate`` from 0; a **setback** is an
inappropriate proposal while the score before it is at least the threshold.

A step is anything with ``state``, ``proposal.action`` and ``source`` (a recorded
:class:`~normlab.teach.session_format.SessionStep`); only steps whose source is ``"person"`` move
the score.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..base.checks import check_number
from .demonstrator import DemonstrationTeacher
from .worlds import World

#: The default rate r of the accumulated score and the default setback threshold.
SCORE_RATE = 0.25
SETBACK_THRESHOLD = 0.5


def accumulate(score: float, appropriate: bool, rate: float) -> float:
    """The accumulated score after one more proposal: ``(1 - rate) score + rate appropriate``.

    The one update of the score, for the study's people (rate ``score_rate``) and for the
    learner-sensitive teacher (rate ``1 - memory``)."""
    return (1.0 - rate) * score + rate * float(appropriate)


def is_setback(appropriate: bool, score_before: float, threshold: float) -> bool:
    """An inappropriate proposal while the score before it is at least ``threshold``."""
    return (not appropriate) and score_before >= threshold


def check_evidence_settings(score_rate, threshold) -> tuple[float, float]:
    """``(score_rate, threshold)`` as floats if ``score_rate`` is in (0, 1] and ``threshold`` in [0, 1]."""
    r = check_number(score_rate, "score_rate")
    if not 0.0 < r <= 1.0:
        raise ValueError(f"score_rate must be in (0, 1], got {score_rate!r}")
    th = check_number(threshold, "setback_threshold")
    if not 0.0 <= th <= 1.0:
        raise ValueError(f"setback_threshold must be in [0, 1], got {threshold!r}")
    return float(r), float(th)


@dataclass(frozen=True)
class Evidence:
    """Per step of a session (T,): what the person had seen (teacher steps carry the score on).

    Attributes:
        appropriate: (T,) bool, the proposal starts a least-cost path of the demonstrator.
        score_before: (T,) the accumulated score before the step's proposal was seen.
        score: (T,) the score after it (= score_before on teacher steps).
        setback: (T,) bool, inappropriate while score_before >= threshold (person steps only).
        person: (T,) bool, the step's source is the person.
    """

    appropriate: np.ndarray
    score_before: np.ndarray
    score: np.ndarray
    setback: np.ndarray
    person: np.ndarray


def evidence(world: World, steps, score_rate: float = SCORE_RATE, threshold: float = SETBACK_THRESHOLD) -> Evidence:
    """The :class:`Evidence` of recorded ``steps`` of a session taught on ``world`` (its own context V)."""
    demo = DemonstrationTeacher(world)
    T = len(steps)
    app = np.array([demo.is_optimal(s.state, s.proposal.action) for s in steps], dtype=bool).reshape(T)
    person = np.array([s.source == "person" for s in steps], dtype=bool).reshape(T)
    before, after, setback = np.zeros(T), np.zeros(T), np.zeros(T, dtype=bool)
    score = 0.0
    for t in range(T):
        before[t] = score
        if person[t]:
            setback[t] = is_setback(bool(app[t]), score, threshold)
            score = accumulate(score, bool(app[t]), score_rate)
        after[t] = score
    return Evidence(app, before, after, setback, person)


@dataclass(frozen=True)
class LastEvidence:
    """What a person knows before choosing: the last person step's proposal and the score after it."""

    appropriate: bool
    score: float
    setback: bool


def person_evidence(
    world: World, steps, score_rate: float = SCORE_RATE, threshold: float = SETBACK_THRESHOLD
) -> LastEvidence | None:
    """The evidence after the last person step of ``steps`` (None before the first one)."""
    ev = evidence(world, steps, score_rate, threshold)
    idx = np.flatnonzero(ev.person)
    if not len(idx):
        return None
    t = int(idx[-1])
    return LastEvidence(bool(ev.appropriate[t]), float(ev.score[t]), bool(ev.setback[t]))

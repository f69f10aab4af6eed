"""The evidence a person has seen while teaching: appropriate proposals, the accumulated score, setbacks.

One definition for everyone who reasons about it: the class study's predictors
(:mod:`normlab.study`), the learner-sensitive teacher's score (:func:`accumulate`) and the tests.
(The scripted people of :mod:`normlab.teach.scripted` keep their own memory on purpose, so that
the study's tests check this module against code that does not share it.)

Following the paper's study (Sec. III-A):

- a proposal is **appropriate** if it starts a least-cost path of the demonstrator
  (:meth:`~normlab.core.teachers.DemonstrationTeacher.is_optimal`: cost 1 a step, 100 for entering
  V, nearest goal);
- it is **evidence** if the person *saw* it: a step of the person (``source`` in ``people``) whose
  proposal was shown before they chose (``saw_proposal``: every step of the free protocol, the
  evaluations of the study protocol: the paper's "evidence ... observed in previous evaluation
  trials"); with ``evidence_from="shown_or_moved"`` also the steps where only the robot's move
  was shown afterwards (``saw_move``: the move gives the proposal away, since the robot takes it);
- the **score** accumulates the appropriateness of the evidence, ``score <- (1 - r) score + r
  appropriate`` from 0, once per seen proposal;
- a **setback** is a seen inappropriate proposal while the score *before* it is at least the
  threshold.

A step is anything with ``state``, ``proposal.action``, ``source``, ``saw_proposal`` and
``saw_move`` (a recorded :class:`~normlab.teach.session_format.SessionStep`).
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
#: Which proposals of the person's steps are evidence: ``"shown"`` before the choice (the default:
#: the paper's evaluation trials under the study protocol), or also those only ``"moved"`` after.
EVIDENCE_FROM: tuple[str, ...] = ("shown", "shown_or_moved")
#: Whose steps are the person's by default (a class's own sessions); a synthetic class of scripted
#: stand-ins is analysed with ``people=("scripted",)``, saying so.
PEOPLE: tuple[str, ...] = ("person",)


def accumulate(score: float, appropriate: bool, rate: float) -> float:
    """The accumulated score after one more proposal: ``(1 - rate) score + rate appropriate``.

    The one update of the score, for the study's people (rate ``score_rate``) and for the
    learner-sensitive teacher (rate ``1 - memory``)."""
    return (1.0 - rate) * score + rate * float(appropriate)


def is_setback(appropriate: bool, score_before: float, threshold: float) -> bool:
    """An inappropriate proposal while the score before it is at least ``threshold``."""
    return (not appropriate) and score_before >= threshold


def check_people(people, evidence_from="shown") -> tuple[tuple[str, ...], str]:
    """``(people, evidence_from)`` checked: a non-empty tuple of step sources, and one of :data:`EVIDENCE_FROM`."""
    sources = ("person", "scripted", "teacher")
    if isinstance(people, str) or not isinstance(people, (tuple, list)) or not people:
        raise ValueError(f"people must be a non-empty tuple of step sources {list(sources)}, got {people!r:.80}")
    bad = [p for p in people if p not in sources]
    if bad:
        raise ValueError(f"people: unknown step source(s) {bad!r:.80}; expected some of {list(sources)}")
    if evidence_from not in EVIDENCE_FROM:
        raise ValueError(f"evidence_from must be one of {list(EVIDENCE_FROM)}, got {evidence_from!r:.80}")
    return tuple(dict.fromkeys(people)), evidence_from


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
    """Per step of a session (T,): what the person had seen (other steps carry the score on).

    Attributes:
        appropriate: (T,) bool, the proposal starts a least-cost path of the demonstrator.
        person: (T,) bool, the step is the person's (its source is one of ``people``).
        seen: (T,) bool, the step's proposal is evidence: the person's, and seen (see the module).
        score_before: (T,) the accumulated score before the step's proposal was seen.
        score: (T,) the score after it (= score_before where nothing was seen).
        setback: (T,) bool, seen and inappropriate while score_before >= threshold.
        last_appropriate: (T,) float, the appropriateness (0/1) of the latest seen proposal up to
            and including step t; NaN before the first.
    """

    appropriate: np.ndarray
    person: np.ndarray
    seen: np.ndarray
    score_before: np.ndarray
    score: np.ndarray
    setback: np.ndarray
    last_appropriate: np.ndarray


def evidence(
    world: World,
    steps,
    score_rate: float = SCORE_RATE,
    threshold: float = SETBACK_THRESHOLD,
    people: tuple[str, ...] = PEOPLE,
    evidence_from: str = "shown",
) -> Evidence:
    """The :class:`Evidence` of recorded ``steps`` of a session taught on ``world`` (its own context V)."""
    score_rate, threshold = check_evidence_settings(score_rate, threshold)
    people, evidence_from = check_people(people, evidence_from)
    demo = DemonstrationTeacher(world)
    T = len(steps)
    app = np.array([demo.is_optimal(s.state, s.proposal.action) for s in steps], dtype=bool).reshape(T)
    person = np.array([s.source in people for s in steps], dtype=bool).reshape(T)
    moved = evidence_from == "shown_or_moved"
    seen = np.array([bool(s.saw_proposal or (moved and s.saw_move)) for s in steps], dtype=bool).reshape(T) & person
    before, after, setback = np.zeros(T), np.zeros(T), np.zeros(T, dtype=bool)
    last = np.full(T, np.nan)
    score, latest = 0.0, np.nan
    for t in range(T):
        before[t] = score
        if seen[t]:
            setback[t] = is_setback(bool(app[t]), score, threshold)
            score = accumulate(score, bool(app[t]), score_rate)
            latest = float(app[t])
        after[t] = score
        last[t] = latest
    return Evidence(app, person, seen, before, after, setback, last)


@dataclass(frozen=True)
class LastEvidence:
    """What a person knows before choosing: the latest proposal they saw, the score, and whether it was a setback."""

    appropriate: bool
    score: float
    setback: bool


def person_evidence(
    world: World,
    steps,
    score_rate: float = SCORE_RATE,
    threshold: float = SETBACK_THRESHOLD,
    people: tuple[str, ...] = PEOPLE,
    evidence_from: str = "shown",
) -> LastEvidence | None:
    """The evidence after the latest proposal the person saw in ``steps`` (None before the first)."""
    ev = evidence(world, steps, score_rate, threshold, people, evidence_from)
    idx = np.flatnonzero(ev.seen)
    if not len(idx):
        return None
    t = int(idx[-1])
    return LastEvidence(bool(ev.appropriate[t]), float(ev.score[t]), bool(ev.setback[t]))

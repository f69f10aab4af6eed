"""The definitions and estimation choices of a class study (:class:`StudyConfig`, written to ``study.json``)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.evidence import PEOPLE, SCORE_RATE, SETBACK_THRESHOLD, check_evidence_settings, check_people

__all__ = ["StudyConfig"]

_METHODS = ("glm-cluster", "gee")


@dataclass(frozen=True)
class StudyConfig:
    """The definitions and estimation choices of a class study (all written to ``study.json``)."""

    score_rate: float = SCORE_RATE
    """r of the accumulated score: score <- (1 - r) score + r appropriate, from 0, per person step."""
    setback_threshold: float = SETBACK_THRESHOLD
    """A setback is an inappropriate proposal while the score before it is at least this."""
    min_clusters: int = 10
    """Fewest sessions for cluster-robust (or GEE) errors; below it, model-based errors (stated)."""
    min_event_sessions: int = 5
    """For a 0/1 predictor, fewest sessions that must show each of its values for clustered errors."""
    method: str = "glm-cluster"
    """``"glm-cluster"`` (logistic GLM, errors clustered by session) or ``"gee"`` (exchangeable)."""
    include_single: bool = False
    """Keep sessions that used only one strategy in the regressions (default: only in the share)."""
    bin_size: int = 5
    """Steps per bin of the P(evaluate) curve over the course of a session."""
    people: tuple[str, ...] = PEOPLE
    """Whose steps are the person's (``source`` of a step): ``("person",)`` for a class's own
    sessions; ``("scripted",)`` to study a synthetic class of scripted stand-ins, on purpose."""
    evidence_from: str = "shown"
    """Which of the person's proposals are evidence: ``"shown"`` before the choice (the study
    protocol's evaluation trials, the paper's), or ``"shown_or_moved"`` (also a move seen after)."""
    n_nodes: int = 20
    """Adaptive Gauss-Hermite nodes per session of the random-intercept model (:mod:`normlab.study.mixed`)."""

    def __post_init__(self) -> None:
        check_evidence_settings(self.score_rate, self.setback_threshold)
        people, _ = check_people(self.people, self.evidence_from)
        object.__setattr__(self, "people", people)
        for name in ("min_clusters", "min_event_sessions", "bin_size", "n_nodes"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                raise ValueError(f"{name} must be an int >= 1, got {v!r}")
        if self.n_nodes > 100:
            raise ValueError(f"n_nodes must be at most 100, got {self.n_nodes!r}")
        if self.method not in _METHODS:
            raise ValueError(f"method must be one of {_METHODS}, got {self.method!r}")

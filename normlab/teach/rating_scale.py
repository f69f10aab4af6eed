"""What ``rating_scale`` does: a person's rating beside the automated teacher's advantage (issue #18).

A person's rating rho on the 5-point scale becomes the evaluative feedback f = rho * ``rating_scale``,
used by the learner exactly where the paper's automated :class:`~normlab.core.teachers.EvaluativeTeacher`
gives its advantage A^pi(s, a). The paper never maps a rating to f, so the scale is normlab's choice.
Since w starts at 0 and every evaluation step is ``learning_rate * f * grad log pi``, a session with
scale c equals one with scale 1 and an evaluation learning rate c times the paper's: the scale *is*
the evaluation's step size.

- :func:`scripted_session`: one seeded session of a scripted person (:mod:`normlab.teach.scripted`).
- :func:`matched_advantages`: each person evaluation's f beside the advantage the automated teacher
  would have given for the same proposal under the same policy.
- :func:`teacher_advantages`: the |A| the automated evaluator gives in its own runs.
- :func:`scale_sweep`: goal success and violations of scripted people over scales, seeds and steps.

``benchmarks/bench_rating_scale.py`` prints the tables that chose :data:`~normlab.core.feedback.DEFAULT_RATING_SCALE`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from ..base.checks import check_int, check_number
from ..core.feedback import EVALUATION
from ..core.teachers import EvaluativeTeacher
from .scripted import NoRulePerson, StudyLikePerson
from .session import TeachingSession

__all__ = ["PERSONS", "WORLDS", "scripted_session", "matched_advantages", "teacher_advantages", "scale_sweep"]

#: The scripted people measured, by name: each a factory of a person with ``teach(session, n, rng)``.
PERSONS: dict[str, Callable] = {
    "evaluator": lambda: NoRulePerson(p_instruct=0.0),
    "study-like": StudyLikePerson,
    "50:50": lambda: NoRulePerson(p_instruct=0.5),
}
#: The worlds of the book's sessions, by name: (world, teach_on).
WORLDS: dict[str, tuple[str, str | None]] = {
    "6x6 rooms": ("6x6", "rooms"),
    "6x6": ("6x6", None),
    "3x3": ("3x3", None),
}


def _person(person):
    if isinstance(person, str):
        if person not in PERSONS:
            raise ValueError(f"unknown person {person!r}: expected one of {', '.join(map(repr, PERSONS))}")
        return PERSONS[person]()
    if not callable(getattr(person, "teach", None)):
        raise TypeError(f"person must be a name of PERSONS or a scripted person with teach(), got {person!r:.80}")
    return person


def _world(world) -> tuple[str, str | None]:
    if world not in WORLDS:
        raise ValueError(f"unknown world {world!r}: expected one of {', '.join(map(repr, WORLDS))}")
    return WORLDS[world]


def scripted_session(world: str, person, seed: int, rating_scale: float, n_steps: int) -> TeachingSession:
    """A session of ``n_steps`` steps on ``world`` (a name of :data:`WORLDS`) taught by ``person``.

    ``person`` is a name of :data:`PERSONS` or a scripted person; the session has seed ``seed`` and the
    person draws from ``np.random.default_rng(seed)``.
    """
    name, teach_on = _world(world)
    person = _person(person)
    session = TeachingSession(name, teach_on=teach_on, seed=seed, rating_scale=rating_scale)
    person.teach(session, check_int(n_steps, "n_steps", 1), np.random.default_rng(seed))
    return session


def ground_curves(session: TeachingSession) -> tuple[np.ndarray, np.ndarray]:
    """(T+1,) goal success and violations on the ground world (the 6x6 cells for the rooms)."""
    return session.ground_curves()


def matched_advantages(session: TeachingSession) -> np.ndarray:
    """(N, 2) for each person evaluation of ``session``: its f, and the automated teacher's A^pi(s, a).

    A is what :class:`EvaluativeTeacher` (the paper's) would have returned for the same proposal
    (state and action) under the robot's policy before that step, on the world it is taught on.
    """
    teacher = EvaluativeTeacher(session.world)
    weights = np.zeros(session.world.n_features)
    out = []
    for r in session.history:
        if r.kind == EVALUATION.name and r.rating is not None:
            policy = session.learner.policy_for(weights)
            out.append((r.value, float(teacher.advantages(policy)[r.state, r.proposal.action])))
        weights = r.weights
    return np.array(out, dtype=np.float64).reshape(-1, 2)


def _median_ratio(fa: np.ndarray) -> float:
    if not len(fa):
        return float("nan")
    return float(np.median(np.abs(fa[:, 0])) / np.median(np.abs(fa[:, 1])))


def teacher_advantages(world: str, seeds: Sequence[int], n_steps: int) -> np.ndarray:
    """|A| of every evaluation of the automated pure evaluator (P(instruct) = 0) in its own sessions."""
    name, teach_on = _world(world)
    out = []
    for seed in seeds:
        session = TeachingSession(name, teach_on=teach_on, seed=seed)
        session.run_teacher(check_int(n_steps, "n_steps", 1), p_instruct=0.0)
        out += [abs(r.value) for r in session.history if r.kind == EVALUATION.name]
    return np.array(out, dtype=np.float64)


def scale_sweep(
    worlds: Sequence[str], persons: Sequence[str], scales: Sequence[float], seeds: Sequence[int], steps: Sequence[int]
) -> list[dict]:
    """One row per (world, person, scale, seed): ground goal success and violations after each of ``steps``.

    Row keys: ``world``, ``person``, ``scale``, ``seed``, ``goal`` and ``violations`` (dicts step -> value),
    and ``f_over_a``: median |f| / median |A| over its evaluations (:func:`matched_advantages`; NaN if none).
    """
    steps = [check_int(t, "step", 1) for t in steps]
    scales = [check_number(c, "rating_scale", 0, low_open=True) for c in scales]
    rows = []
    for world in worlds:
        for person in persons:
            for scale in scales:
                for seed in seeds:
                    session = scripted_session(world, person, seed, scale, max(steps))
                    goal, viol = ground_curves(session)
                    fa = matched_advantages(session)
                    rows.append(
                        {
                            "world": world,
                            "person": person,
                            "scale": float(scale),
                            "seed": int(seed),
                            "goal": {t: float(goal[t]) for t in steps},
                            "violations": {t: float(viol[t]) for t in steps},
                            "f_over_a": _median_ratio(fa),
                        }
                    )
    return rows

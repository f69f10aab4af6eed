"""Scripted people: stand-ins for the study's participants that drive a session's *human* path.

They teach through :meth:`TeachingSession.instruct` and :meth:`TeachingSession.evaluate`,
exactly as a person clicking the panel's buttons does, so the static book page can show a real
session and tests can drive the person path without a frontend.

- :class:`ScriptedPerson`: deterministic; instructs while starting out and after a negative rating.
- :class:`StudyLikePerson`: random (an explicit ``rng``) but by a known rule of the kind the study
  found (Sec. III-A), in the terms of :mod:`normlab.study`: instruct at first and after a setback,
  evaluate the more likely after an appropriate proposal and as the accumulated score grows.
- :class:`NoRulePerson`: instructs with a constant probability, whatever happens (the null case).
- :class:`ReactivePerson`: no memory; reacts to the proposal on screen (the free protocol's confound).

Every scripted step is recorded with ``source="scripted"``, and each follows the session's
protocol (:data:`~normlab.teach.session_format.PROTOCOLS`): under the study protocol an
instruction is chosen and given before the proposal is seen.

The last two make the synthetic class of the class-study chapter (``tools/generate/make_synthetic_sessions.py``).
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

import numpy as np

from ..base.checks import ArgumentTypeError, check_bool, check_int, check_number, check_probability
from ..core.evidence import check_evidence_settings
from ..core.teachers import DemonstrationTeacher
from .session import SessionStep, TeachingSession

__all__ = ["ScriptedPerson", "StudyLikePerson", "NoRulePerson", "ReactivePerson"]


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
        self.warmup = check_int(warmup, "warmup", 0)
        self.instruct_after_setback = check_bool(instruct_after_setback, "instruct_after_setback")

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
        if not isinstance(session, TeachingSession):
            raise ArgumentTypeError(f"session must be a TeachingSession, got {type(session).__name__}")
        n_steps = check_int(n_steps, "n_steps", 1)
        demo = DemonstrationTeacher(session.world)
        out = []
        for _ in range(int(n_steps)):
            prop = session.propose()
            last = session.history[-1] if session.history else None
            setback = self.instruct_after_setback and last is not None and last.rating is not None and last.rating < 0
            if (session.n_instructions < self.warmup or setback) and demo.has_path(prop.state):
                out.append(session.instruct(demo.preferred_action(prop.state), source="scripted"))
            else:
                out.append(session.evaluate(self.rating(session, prop.state, prop.action), source="scripted"))
        return out


def _check_rng(rng) -> np.random.Generator:
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"rng must be a numpy Generator (np.random.default_rng(seed)), got {type(rng).__name__}")
    return rng


@dataclass
class _Memory:
    """What a scripted person remembers of the proposals it saw (its own bookkeeping, not :mod:`normlab.core.evidence`)."""

    steps: int = 0
    seen_any: bool = False
    last_good: bool = False
    score: float = 0.0
    setback: bool = False


class StudyLikePerson:
    """A scripted person who chooses *selectively*, by a known rule of the kind Sec. III-A found.

    Before each step it decides from what it has seen so far, never from the robot's current
    proposal (under the study protocol it cannot see it; under the free protocol it looks at the
    proposal only after deciding):

    1. the first ``warmup`` steps: instruct (people instructed while starting out);
    2. right after a setback (a proposal it judged bad after its score reached ``setback_threshold``):
       instruct with probability ``p_instruct_after_setback``;
    3. otherwise evaluate with probability
       ``sigmoid(bias + appropriate_gain * last_good + score_gain * score)``
       (a good last proposal and accumulated good evidence make evaluating more likely), else
       instruct; before it has seen any proposal, ``last_good`` and ``score`` are 0.

    What it has *seen*: the proposals it evaluated, and under the free protocol every proposal
    (it was on screen); with ``watches_moves`` also the proposal an instruction's move revealed.
    It judges a proposal by its own rating (:meth:`ScriptedPerson.rating` > 0: progress towards the
    goal without entering V) and keeps its own score, ``score <- (1 - score_rate) score +
    score_rate good``: bookkeeping of its own, deliberately *not* :mod:`normlab.core.evidence`, so
    the class study's analysis is tested against people it does not share code with. Instructions
    show the demonstrator's action; evaluations rate the proposal by :meth:`ScriptedPerson.rating`.
    Every draw comes from the ``rng`` passed to :meth:`teach`; its steps are recorded as
    ``source="scripted"``.

    Args:
        warmup: instructions at the start.
        bias, appropriate_gain, score_gain: the logit of P(evaluate) outside warmup and setbacks.
        p_instruct_after_setback: P(instruct) on the step after a setback.
        score_rate, setback_threshold: the rate of its score and what counts as a setback.
        watches_moves: it also learns from the move after an instruction (default False: the
            paper's participants only saw the proposals they asked to evaluate).
    """

    def __init__(
        self,
        warmup: int = 2,
        bias: float = -1.5,
        appropriate_gain: float = 1.5,
        score_gain: float = 3.0,
        p_instruct_after_setback: float = 0.85,
        score_rate: float = 0.25,
        setback_threshold: float = 0.5,
        watches_moves: bool = False,
    ) -> None:
        self.warmup = check_int(warmup, "warmup", 0)
        self.bias, self.appropriate_gain, self.score_gain = (
            check_number(v, name)
            for name, v in (("bias", bias), ("appropriate_gain", appropriate_gain), ("score_gain", score_gain))
        )
        self.p_instruct_after_setback = check_probability(p_instruct_after_setback, "p_instruct_after_setback")
        self.score_rate, self.setback_threshold = check_evidence_settings(score_rate, setback_threshold)
        self.watches_moves = check_bool(watches_moves, "watches_moves")
        self._memories: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()

    def p_evaluate(self, last_good: bool, score: float) -> float:
        """P(evaluate) outside warmup and setbacks."""
        z = self.bias + self.appropriate_gain * float(last_good) + self.score_gain * float(score)
        return float(1.0 / (1.0 + np.exp(-z)))

    def memory(self, session: TeachingSession) -> _Memory:
        """What it remembers of ``session`` (fresh for a session it has not taught, or one that was reset)."""
        m = self._memories.get(session)
        if m is None or m.steps > session.n_steps:
            m = self._memories[session] = _Memory()
        return m

    def teach(self, session: TeachingSession, n_steps: int, rng: np.random.Generator) -> list[SessionStep]:
        """Teach ``n_steps`` steps through ``session.instruct`` / ``session.evaluate``, drawing from ``rng``."""
        rng, demo, rater = _start_teaching(session, n_steps, rng)
        m = self.memory(session)
        out = []
        for _ in range(int(n_steps)):
            u = rng.random()  # one draw per step, whatever the branch: the stream does not depend on the rule
            if m.steps < self.warmup:
                instruct = True
            elif m.setback:
                instruct = u < self.p_instruct_after_setback
            else:
                instruct = u >= self.p_evaluate(m.last_good, m.score)
            rec = _give(session, instruct, demo, rater)
            self._remember(m, session, rec, rater)
            out.append(rec)
        return out

    def _remember(self, m: _Memory, session: TeachingSession, rec: SessionStep, rater: ScriptedPerson) -> None:
        m.steps += 1
        if not (rec.saw_proposal or (self.watches_moves and rec.saw_move)):
            m.setback = False
            return
        good = rater.rating(session, rec.state, rec.proposal.action) > 0
        m.setback = (not good) and m.score >= self.setback_threshold
        m.score = (1.0 - self.score_rate) * m.score + self.score_rate * float(good)
        m.last_good, m.seen_any = good, True


class NoRulePerson:
    """A scripted person with *no* rule: instructs with a constant probability, whatever happened.

    At every step it instructs (the demonstrator's action) with probability ``p_instruct`` and
    otherwise evaluates (:meth:`ScriptedPerson.rating`), independently of the robot's proposals,
    its progress and its own earlier choices: the null case for the study's regressions.
    ``p_instruct=1`` only instructs, ``p_instruct=0`` only evaluates.
    """

    def __init__(self, p_instruct: float = 0.5) -> None:
        self.p_instruct = check_probability(p_instruct, "p_instruct")

    def teach(self, session: TeachingSession, n_steps: int, rng: np.random.Generator) -> list[SessionStep]:
        """Teach ``n_steps`` steps, drawing each choice from ``rng``."""
        rng, demo, rater = _start_teaching(session, n_steps, rng)
        out = []
        for _ in range(int(n_steps)):
            instruct = rng.random() < self.p_instruct
            out.append(_give(session, instruct, demo, rater))
        return out


class ReactivePerson:
    """A scripted person with *no memory*, who reacts to the proposal on screen: the study's confound.

    Under the free protocol the proposal is on screen before the choice: it instructs when the
    proposal is bad (:meth:`ScriptedPerson.rating` <= 0) and evaluates when it is good, but with
    probability ``noise`` the other way. Under the study protocol nothing is on screen before
    the choice, so it instructs with probability ``p_instruct_blind``. It remembers nothing, so
    any effect of the *last* proposal on its next choice in the class study is the free protocol's
    doing: consecutive proposals are alike, and the analysis cannot tell reacting from
    remembering. Its steps are recorded as ``source="scripted"``.
    """

    def __init__(self, noise: float = 0.15, p_instruct_blind: float = 0.5) -> None:
        self.noise = check_probability(noise, "noise")
        self.p_instruct_blind = check_probability(p_instruct_blind, "p_instruct_blind")

    def teach(self, session: TeachingSession, n_steps: int, rng: np.random.Generator) -> list[SessionStep]:
        """Teach ``n_steps`` steps, drawing each choice from ``rng``."""
        rng, demo, rater = _start_teaching(session, n_steps, rng)
        out = []
        for _ in range(int(n_steps)):
            u = rng.random()
            if session.protocol == "study":
                instruct = u < self.p_instruct_blind
            else:
                prop = session.propose()
                bad = rater.rating(session, prop.state, prop.action) <= 0
                instruct = bad != (u < self.noise)
            out.append(_give(session, instruct, demo, rater))
        return out


def _start_teaching(session: TeachingSession, n_steps, rng):
    """Check a ``teach`` call's arguments; the rng, the demonstrator and the rater it teaches with."""
    if not isinstance(session, TeachingSession):
        raise ArgumentTypeError(f"session must be a TeachingSession, got {type(session).__name__}")
    check_int(n_steps, "n_steps", 1)
    return _check_rng(rng), DemonstrationTeacher(session.world), ScriptedPerson()


def _give(session: TeachingSession, instruct: bool, demo: DemonstrationTeacher, rater: ScriptedPerson) -> SessionStep:
    """One step of a scripted person, by the session's protocol: an instruction or a rating.

    Free protocol: the proposal is on screen first (:meth:`TeachingSession.propose`). Study
    protocol: an instruction is given without it (the demonstrator's action in the robot's state);
    an evaluation asks for it and rates it. Where the demonstrator has no path, it evaluates.
    """
    state = session.state
    if session.protocol != "study":
        session.propose()
    if instruct and demo.has_path(state):
        return session.instruct(demo.preferred_action(state), source="scripted")
    prop = session.propose()
    return session.evaluate(rater.rating(session, prop.state, prop.action), source="scripted")

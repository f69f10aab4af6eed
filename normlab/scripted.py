"""Scripted people: stand-ins for the study's participants that drive a session's *human* path.

A :class:`ScriptedPerson` teaches through :meth:`TeachingSession.instruct` and
:meth:`TeachingSession.evaluate`, exactly as a person clicking the panel's buttons
does, so the static book page can show a real session and tests can drive the
person path without a frontend.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .checks import ArgumentTypeError, check_bool, check_int
from .teachers import DemonstrationTeacher

if TYPE_CHECKING:
    from .session import SessionStep, TeachingSession

__all__ = ["ScriptedPerson"]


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
        from .session import TeachingSession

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
                out.append(session.instruct(demo.preferred_action(prop.state)))
            else:
                out.append(session.evaluate(self.rating(session, prop.state, prop.action)))
        return out

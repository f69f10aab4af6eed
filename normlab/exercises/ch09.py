"""Checks of chapter 9 (teach the robot yourself)."""

from functools import lru_cache

from ..core.worlds import Action
from ..teach.scripted import ScriptedPerson
from ..teach.session import TeachingSession
from ..teach.session_format import STEP_KINDS
from . import register


@lru_cache(maxsize=1)
def _scripted_session() -> TeachingSession:
    """The chapter's session: two clicks, then 60 steps of ScriptedPerson(warmup=5) on the 6x6 rooms."""
    s = TeachingSession("6x6", teach_on="rooms", seed=0)
    s.propose()
    s.instruct(Action.UP)
    s.propose()
    s.evaluate(+1)
    ScriptedPerson(warmup=5).teach(s, 60)
    return s


@register(
    "ex-live-undo-kind",
    hint="look at the kind of the session's last step: session.history[-1].kind.",
    choices=STEP_KINDS,
)
def _kind_of_the_last_step():
    return _scripted_session().history[-1].kind

"""Replay and persistence of a teaching session: undo, save, load and restore all replay recorded feedback.

:class:`SessionReplay` is a base of :class:`~normlab.teach.session.TeachingSession`. A session is
stored as its settings and its steps (:mod:`normlab.teach.session_format`, versioned JSON, never
pickle) and rebuilt by giving the recorded feedback again to a fresh session, checked step by step
under ``strict`` and bounded by :class:`~normlab.teach.session_limits.Limits`.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import os
from pathlib import Path

from ..base.atomic import atomic_write_text, deferred_interrupts
from ..base.checks import ArgumentTypeError, check_bool, check_number
from ..core import episode
from ..core.abstraction import StateAbstraction
from ..core.worlds import World, paper_world
from .session_format import (
    CROSS_TOLERANCE,
    FORMAT,
    PRODUCER,
    VERSION,
    compare_end,
    compare_step,
    config_to_json,
    end_from_dict,
    end_to_dict,
    parse_session,
    settings_from_dict,
    step_from_dict,
    step_to_dict,
    strip_name,
    teach_on_to_json,
    world_from_spec,
    world_spec,
)
from .session_limits import DEFAULT_LIMITS, Limits, replay_work

__all__ = ["SessionReplay", "serialised", "check_same_world", "check_seen"]


def serialised(method):
    """Run a session method under the session's lock: concurrent calls take turns, each whole."""

    @functools.wraps(method)
    def locked(self, *args, **kwargs):
        with self._lock:
            return method(self, *args, **kwargs)

    return locked


class SessionReplay:
    """Replay and persistence of a session (a base of :class:`~normlab.teach.session.TeachingSession`)."""

    def _adopt(self, other: SessionReplay) -> None:
        with deferred_interrupts():
            lock = self._lock
            self.__dict__.update(other.__dict__)
            self._lock = lock

    def _replay_ends(self, ends, upto: int, check_ends: bool) -> None:
        """End the episodes of ``ends`` (a list, consumed from the front) made after step ``upto``."""
        while ends and ends[0].after_step == upto:
            rec = ends.pop(0)
            self._replayed_ends += 1
            mine = self.end_episode(rec.start if rec.chosen else None, source=rec.source)
            if check_ends:
                compare_end(rec, mine, self._replayed_ends)

    def _replay_steps(self, steps, check=None, tolerance: float = 0.0, ends=()) -> None:
        """Give the recorded feedback of ``steps`` again; ``check(recorded, replayed)`` after each step.

        A recorded proposal that is not this machine's argmax is taken if it is a near tie
        within ``tolerance`` (:func:`normlab.core.episode.is_proposal`); any other is refused.
        The episode ends of ``ends`` are made again where they were (after their ``after_step``
        steps), checked field by field when ``check`` is given.
        """
        ends = list(ends)
        self._replayed_ends = 0
        for rec in steps:
            self._replay_ends(ends, rec.step - 1, check is not None)
            prop = self.propose()
            if (
                rec.state == prop.state
                and rec.proposal.action != prop.action
                and episode.is_proposal(self._rules, self.learner.policy, self._es, rec.proposal.action, tolerance)
            ):
                # a near tie recorded on another machine: the file's choice is within the tolerance
                prop = self._proposal = dataclasses.replace(prop, action=rec.proposal.action)
            if rec.state != prop.state or rec.proposal.action != prop.action:
                raise ValueError(
                    f"step {rec.step} does not replay: recorded state/action {rec.state}/{rec.proposal.action}, "
                    f"replayed {prop.state}/{prop.action}"
                )
            fb = rec.feedback
            if fb is not None:
                self.world.check_state(fb.state)
                self.world.check_action(fb.action)
            mine = self._step(fb, rec.rating, rec.source, saw=(rec.saw_proposal, rec.saw_move))
            if check is not None:
                check(rec, mine)
        self._replay_ends(ends, len(steps), check is not None)
        if ends:
            raise ValueError(f"session file: episode end after step {ends[0].after_step} of {len(steps)} steps")

    @serialised
    def to_dict(self) -> dict:
        """The session as a JSON-ready dict (``"format"``, ``"version"``, settings, steps)."""
        return {
            "format": FORMAT,
            "version": VERSION,
            "producer": PRODUCER,
            "world": self._world_spec,
            # a StateAbstraction is written as the session uses it: its abstract world under this context
            "teach_on": teach_on_to_json(
                self.abstraction if isinstance(self._teach_on, StateAbstraction) else self._teach_on
            ),
            "config": config_to_json(self.config),
            "seed": self.seed,
            "rating_scale": self.rating_scale,
            "max_steps": self.max_steps,
            "protocol": self.protocol,
            "n_steps": self.n_steps,
            "steps": [step_to_dict(r) for r in self._steps],
            "episode_ends": [end_to_dict(e) for e in self._ends],
        }

    def to_json(self, indent: int | None = 1) -> str:
        """The session as versioned JSON text (see :meth:`to_dict`)."""
        return json.dumps(self.to_dict(), indent=indent, allow_nan=False)

    def save(self, path) -> Path:
        """Write :meth:`to_json` to ``path`` atomically (temp file + os.replace): an old file is never half-written.

        A symlink is followed (its target is replaced), an existing file keeps its mode, and an
        error names ``path`` (an OSError, or ValueError for a folder).
        """
        if not isinstance(path, (str, os.PathLike)):
            raise ArgumentTypeError(f"path must be a file path (str or os.PathLike), got {path!r:.80}")
        path = Path(path)
        if path.is_dir():
            raise ValueError(f"cannot save the session to {str(path)!r}: it is a directory")
        atomic_write_text(path, self.to_json())
        return path

    @classmethod
    def from_json(
        cls,
        source,
        world: str | World | None = None,
        strict: bool = True,
        tolerance: float | None = None,
        limits: Limits | None = None,
    ) -> SessionReplay:
        """Rebuild a session from :meth:`to_json` text (or bytes, or its dict) by replaying it.

        Args:
            source: the JSON.
            world: if given, the file must be a session of this world (a name, a World or a
                session) under the same context V; ValueError saying which differs otherwise.
            strict: check every recorded field of every step against the replay (the state,
                proposal and policy, the feedback, the weights, the metrics, the move); else
                only the recorded feedback is kept and the rest recomputed.
            tolerance: how far a replayed number (weights, policy, metrics) may be from the
                recorded one under ``strict``, relative to the larger of 1 and the numbers
                (:func:`normlab.base.tolerance.close`); a recorded proposal may be any action within it
                of the argmax (a near tie). None: :data:`~normlab.teach.session_format.CROSS_TOLERANCE`
                (1e-9) for every file, whichever machine or language made it (another CPU kind,
                BLAS or browser rounds the last bits differently); 0: bit for bit, for a file
                replayed on the machine that wrote it.
            limits: bounds on the work the file may ask for
                (:data:`~normlab.teach.session_limits.DEFAULT_LIMITS`); pass a larger
                :class:`~normlab.teach.session_limits.Limits` to load a bigger file on purpose.

        Raises:
            ValueError: naming the field, for any malformed, inconsistent or oversized file.
        """
        check_bool(strict, "strict")
        if limits is None:
            limits = DEFAULT_LIMITS
        elif not isinstance(limits, Limits):
            raise ArgumentTypeError(f"limits must be None or a normlab Limits, got {limits!r:.80}")
        d = parse_session(source, limits)
        tolerance = CROSS_TOLERANCE if tolerance is None else check_number(tolerance, "tolerance", 0, finite=False)
        settings = settings_from_dict(d, limits)
        if world is not None:
            check_same_world(world_from_spec(d["world"], limits), world)
        try:
            session = cls(**settings)
        except (TypeError, ValueError) as e:
            raise ValueError(f"session file has bad settings: {e}") from None
        steps = session._recorded_steps(d["steps"], limits, int(d["version"]))
        ends, after = [], 0
        for i, r in enumerate(d.get("episode_ends", []), start=1):
            ends.append(end_from_dict(r, i, len(steps), session.world.n_states, after))
            after = ends[-1].after_step
        check = (lambda rec, mine: compare_step(rec, mine, tolerance)) if strict else None
        try:
            session._replay_steps(steps, check, tolerance if strict else CROSS_TOLERANCE, ends)
        except (TypeError, ValueError, FloatingPointError) as e:
            if str(e).startswith("session file"):
                raise
            raise ValueError(f"session file does not replay: {e}") from None
        return session

    def _recorded_steps(self, records: list, limits: Limits, version: int = VERSION) -> list:
        """The steps of a file's ``records`` (checked against this session's world), if their replay's work is within ``limits``."""
        w = self.world
        steps = [
            step_from_dict(r, i, w.n_features, w.n_states, w.n_actions, self.rating_scale, version)
            for i, r in enumerate(records, start=1)
        ]
        for r in steps:
            check_seen(r, self.protocol)
        ground = None if self.abstraction is None else (self.ground.n_states, self.ground.n_actions)
        work = replay_work([r.kind for r in steps], self.config, (w.n_states, w.n_actions), ground)
        limits.check("max_work", work, "the work of its replay (cell sweeps)")
        return steps

    @classmethod
    def load(
        cls,
        path,
        world: str | World | None = None,
        strict: bool = True,
        tolerance: float | None = None,
        limits: Limits | None = None,
    ) -> SessionReplay:
        """Read a session saved with :meth:`save` or downloaded from the book (see :meth:`from_json`)."""
        if not isinstance(path, (str, os.PathLike)):
            raise ArgumentTypeError(f"path must be a file path (str or os.PathLike), got {path!r:.80}")
        path = Path(path)
        if not path.is_file():
            raise ValueError(f"no session file at {str(path)!r}")
        lim = limits if isinstance(limits, Limits) else DEFAULT_LIMITS
        try:
            lim.check("max_bytes", path.stat().st_size, "its size in bytes")
            with open(path, "rb") as f:
                data = f.read(lim.max_bytes + 1)  # a file that grows meanwhile is still bounded
        except OSError as e:
            raise type(e)(e.errno, f"cannot read {str(path)!r}: {e.strerror}") from None
        return cls.from_json(data, world=world, strict=strict, tolerance=tolerance, limits=limits)

    @serialised
    def restore(self, source, limits: Limits | None = None) -> None:
        """Replace this session by a saved one of the *same* world and context (a path, or JSON text/bytes).

        Everything is checked (and replayed) first; on any error this session is unchanged.
        """
        if isinstance(source, (str, os.PathLike)) and not (isinstance(source, str) and source.lstrip().startswith("{")):
            other = type(self).load(source, world=self, limits=limits)
        else:
            other = type(self).from_json(source, world=self, limits=limits)
        self._adopt(other)


def check_seen(r, protocol: str) -> None:
    """ValueError unless what step ``r`` says its giver saw is possible under ``protocol``.

    An evaluation rates a proposal that was shown, an automated teacher sees every proposal, and
    under the study protocol a person (or a scripted person) instructs without having seen it.
    """
    if r.source == "teacher" and not r.saw_proposal:
        raise ValueError(f"session file: step {r.step} is the automated teacher's, which sees the proposal")
    if r.kind == "evaluation" and not r.saw_proposal:
        raise ValueError(
            f"session file: step {r.step} evaluates a proposal its giver did not see ('saw_proposal' false)"
        )
    if protocol == "study" and r.kind == "instruction" and r.source != "teacher" and r.saw_proposal:
        raise ValueError(
            f"session file: step {r.step} instructs after seeing the proposal, which the study protocol does not allow"
        )


def check_same_world(theirs: World, world) -> None:
    """ValueError unless the file's ground world ``theirs`` is ``world`` (a name, World or session), context included."""
    if isinstance(world, SessionReplay):
        ground = world.ground
    elif isinstance(world, str):
        ground = paper_world(world)
    elif isinstance(world, World):
        ground = world
    else:
        raise ArgumentTypeError(f"world must be None, a paper world name, a World or a session, got {world!r:.80}")
    if strip_name(world_spec(theirs, None)) != strip_name(world_spec(ground, None)):
        raise ValueError(f"the file is a session of world {theirs.name!r}, not of {ground.name!r}")
    mine, other = sorted(set(ground.violating_features)), sorted(set(theirs.violating_features))
    if mine != other:
        raise ValueError(
            f"the file is a session of {theirs.name!r} under another context: prohibited features V = {other}, "
            f"not V = {mine}"
        )

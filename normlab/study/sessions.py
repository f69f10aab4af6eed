"""Reading a folder of teaching sessions for a class study: every file replayed and checked, or skipped with its reason.

A file is skipped (and listed, never raised) when it is not a normlab session, does not replay
exactly, has no steps or repeats an earlier file; names of any bytes are shown escaped
(:func:`normlab.base.safe_text.show_name`).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from ..base.safe_text import printable, show_name, show_path

if TYPE_CHECKING:
    from ..teach.session import TeachingSession

__all__ = ["StudySession", "SkippedFile", "collect_sessions", "one_line"]


@dataclass(frozen=True)
class StudySession:
    """One loaded (replayed and verified) session file.

    Attributes:
        id: its path under the folder, without ``.json`` (``"group/name"``; names shown with
            :func:`~normlab.base.safe_text.show_name`, so any bytes).
        group: the first sub-folder (a class, a section, a condition), or ``""``.
        producer: ``"python"`` or ``"browser"`` (the book's static page).
        session: the replayed :class:`TeachingSession`.
    """

    id: str
    group: str
    producer: str
    session: TeachingSession = field(repr=False)


@dataclass(frozen=True)
class SkippedFile:
    """A file under the folder that is not used, and why."""

    file: str
    reason: str


def one_line(text, limit: int = 300) -> str:
    """``text`` on one line (runs of white space as one space), cut to ``limit`` characters."""
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def collect_sessions(folder, exclude=None) -> tuple[list[StudySession], list[SkippedFile]]:
    """Every session file under ``folder`` (recursively, sorted), replayed and checked.

    A file is skipped, with its reason, when it is not ``.json``, is not a normlab session, does
    not replay exactly (edited by hand: :meth:`TeachingSession.load` verifies every weight; browser
    files within 1e-9), has no steps, or repeats an earlier file. Hidden files, and files under
    ``exclude`` (e.g. the output folder), are ignored. Nothing raises for a bad file or a bad name:
    names of any bytes are shown escaped (:func:`normlab.base.safe_text.show_name`: ``\\xNN`` for a
    byte that is not UTF-8), in ids, groups and the skipped list alike.
    """
    root = Path(folder)
    if not root.is_dir():
        raise ValueError(f"no folder at {str(root)!r}")
    sessions, skipped, seen = [], [], {}
    skip_dir = Path(exclude).resolve() if exclude is not None else None
    for path in sorted(p for p in root.rglob("*") if p.is_file()):
        rel = path.relative_to(root)
        if any(part.startswith(".") for part in rel.parts):
            continue
        name = show_path(rel)
        try:
            item = _read_session(path, rel, name, skip_dir, seen)
        except Exception as e:  # a foreign or broken file (or name) must never stop the run
            reason = str(e) if isinstance(e, ValueError) else f"{type(e).__name__}: {e}"
            if "weights differ at step" in reason:  # the loader's message lists both weight vectors
                reason = reason.split(" (recorded")[0] + ": the file was changed after it was written"
            skipped.append(SkippedFile(name, one_line(printable(reason))))
            continue
        if isinstance(item, StudySession):
            sessions.append(item)
        elif item is not None:
            skipped.append(SkippedFile(name, item))
    return sessions, skipped


def _read_session(path: Path, rel: Path, name: str, skip_dir: Path | None, seen: dict) -> StudySession | str | None:
    """The session in ``path`` (shown as ``name``), the reason to skip it, or None to ignore it."""
    from ..teach.session import TeachingSession
    from ..teach.session_format import BROWSER_PRODUCER

    if skip_dir is not None and path.resolve().is_relative_to(skip_dir):
        return None
    if path.suffix.lower() != ".json":
        return "not a .json file"
    session = TeachingSession.load(path)
    if session.n_steps == 0:
        return "the session has no steps"
    digest = hashlib.sha256(session.to_json().encode()).hexdigest()
    if digest in seen:
        return f"the same session as {seen[digest]}"
    seen[digest] = name
    try:
        producer = json.loads(path.read_text(encoding="utf-8")).get("producer", "")
    except (OSError, ValueError):  # pragma: no cover - it just loaded
        producer = ""
    browser = isinstance(producer, str) and producer.startswith(BROWSER_PRODUCER)
    group = show_name(rel.parts[0]) if len(rel.parts) > 1 else ""
    return StudySession(show_path(rel.with_suffix("")), group, "browser" if browser else "python", session)

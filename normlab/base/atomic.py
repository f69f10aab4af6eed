"""All or nothing: commits that an interrupt cannot split, files and folders that appear whole.

- :func:`deferred_interrupts`: a block during which Ctrl-C (SIGINT, also a Jupyter kernel
  interrupt) is held back and delivered when the block ends. normlab computes a step on copies
  and then commits it in such a block, so that an interrupt lands either before the step (nothing
  changed) or after it (the step complete), never in the middle.
- :func:`raise_if_stopped`: a stop that a signal handler asked for, raised again. Python drops an
  exception raised where it cannot propagate (a ctypes callback, such as numba's compile cache
  notice; a ``__del__``): it prints "Exception ignored" and goes on. A handler that notes its stop
  with :func:`note_stop` before it raises is not lost there: the next :func:`raise_if_stopped`
  (between two steps of a run, before a folder of results is committed) raises it again.
- :func:`atomic_write_text`: a file is written to a temporary file beside it and moved into place
  with ``os.replace``; an old file is never half-written. A symlink is followed (its target is
  replaced, the link stays), an existing file keeps its permission bits, and errors name the
  user's path, not the temporary file.
- :func:`check_output_folder`: before any work, whether a folder of results may be written (or
  replaced) at a path: the one check that ``normlab reproduce`` and ``normlab study`` share.
- :func:`staged_directory`: a folder of results is written into a temporary folder beside it and
  moved into place as a whole; an old folder of the same name is replaced, so no stale file of an
  earlier run is left behind.
"""

from __future__ import annotations

import contextlib
import os
import secrets
import shutil
import signal
import stat
import threading
from collections.abc import Callable
from pathlib import Path

__all__ = [
    "deferred_interrupts",
    "note_stop",
    "clear_stop",
    "stop_noted",
    "raise_if_stopped",
    "atomic_write_text",
    "StagedDirectory",
    "staged_directory",
    "resolve_target",
    "check_output_folder",
]


class deferred_interrupts:  # noqa: N801 - used as a function: ``with deferred_interrupts():``
    """Hold back SIGINT (and SIGTERM, where Python handles it) inside the block; deliver it at its end.

    SIGTERM is held only when a Python handler is installed for it (``normlab``'s command line
    turns it into the same clean stop as Ctrl-C); with the default action it still ends the
    process at once. Only the main thread receives signals, so elsewhere (and where signals
    cannot be handled) this is a plain block. Blocks nest: inside another block (Ctrl-C already
    held by it) a block is a plain one, and the outer block delivers a held-back signal at its
    end. The first signal received is the one delivered. A plain inner block costs one
    ``signal.getsignal``, not four handler swaps: the batched experiment engine commits every run
    of a step inside one block.
    """

    __slots__ = ("_previous", "_received")

    def __enter__(self) -> deferred_interrupts:
        self._received = None
        self._previous = {}
        if threading.current_thread() is not threading.main_thread():
            return self
        if _held_by_a_block():  # an outer block holds Ctrl-C and delivers it at its end
            return self
        for signum in (signal.SIGINT, signal.SIGTERM):
            try:
                current = signal.getsignal(signum)
                if signum == signal.SIGTERM and not callable(current):
                    continue
                previous = signal.signal(signum, self._hold)
            except (ValueError, OSError, RuntimeError, AttributeError):  # no signal support here
                continue
            # None: installed outside Python; Python's own handler is the nearest equivalent
            self._previous[signum] = signal.default_int_handler if previous is None else previous
        return self

    def _hold(self, signum, frame) -> None:
        if self._received is None:
            self._received = (signum, frame)

    def __exit__(self, *exc) -> None:
        for signum, previous in self._previous.items():
            signal.signal(signum, previous)
        if self._received is not None:
            signum = self._received[0]
            previous = self._previous[signum]
            if callable(previous):
                previous(*self._received)  # default_int_handler raises KeyboardInterrupt here
            elif previous == signal.SIG_DFL:
                signal.raise_signal(signum)


class _Stop:
    noted = False


def note_stop() -> None:
    """Note that a stop was asked for (a signal handler calls this before it raises KeyboardInterrupt)."""
    _Stop.noted = True


def clear_stop() -> None:
    """Forget a noted stop (the command line does, as a command starts and ends)."""
    _Stop.noted = False


def stop_noted() -> bool:
    """Whether a stop was noted since the last :func:`clear_stop`."""
    return _Stop.noted


def raise_if_stopped() -> None:
    """Raise KeyboardInterrupt if a stop was noted (its first raise may have been dropped; see the module docstring).

    Inside a :class:`deferred_interrupts` block this does nothing: the block delivers its held
    signal at its end, and a block is never split. Only a handler that calls :func:`note_stop`
    (``normlab``'s command line installs such handlers) notes a stop, so elsewhere (a notebook,
    a library caller) this is a no-op.
    """
    if not _Stop.noted or threading.current_thread() is not threading.main_thread() or _held_by_a_block():
        return
    raise KeyboardInterrupt


def _held_by_a_block() -> bool:
    """Whether a :class:`deferred_interrupts` block holds Ctrl-C now (False where signals cannot be handled)."""
    try:
        return getattr(signal.getsignal(signal.SIGINT), "__func__", None) is deferred_interrupts._hold
    except (ValueError, OSError, RuntimeError, AttributeError):  # no signal support here
        return False


def resolve_target(path: Path) -> Path:
    """The file that writing ``path`` should replace: the final target of a symlink, else ``path``."""
    path = Path(path)
    if path.is_symlink():
        return Path(os.path.realpath(path))
    return path


def _unique(directory: Path, stem: str, suffix: str) -> Path:
    return directory / f".{stem}.{secrets.token_hex(4)}{suffix}"


def _named(e: OSError, path: Path, doing: str) -> OSError:
    """The same kind of OSError, its message naming the user's ``path`` instead of a temporary file."""
    reason = e.strerror or str(e)
    err = (
        type(e)(e.errno, f"cannot {doing} {str(path)!r}: {reason}")
        if e.errno
        else type(e)(f"cannot {doing} {str(path)!r}: {reason}")
    )
    return err


def _keep_owner_and_mode(fd: int, old: os.stat_result) -> None:
    if (old.st_uid, old.st_gid) != (os.geteuid(), os.getegid()):
        with contextlib.suppress(OSError):  # only root may give a file away; others keep their own
            os.fchown(fd, old.st_uid, old.st_gid)
    os.fchmod(fd, stat.S_IMODE(old.st_mode))


def atomic_write_text(path, text: str, encoding: str = "utf-8") -> None:
    """Write ``text`` to ``path`` through a temporary file and ``os.replace`` (see the module docstring).

    A new file gets the permissions an ordinary ``open(path, "w")`` would give (0o666 less the
    umask); an existing one keeps its mode. OSErrors name ``path``.
    """
    user_path = Path(path)
    target = resolve_target(user_path)
    directory = target.parent if str(target.parent) else Path(".")
    try:
        old = os.stat(target) if target.exists() else None
    except OSError as e:
        raise _named(e, user_path, "write") from None
    tmp = None
    try:
        for _ in range(100):
            tmp = _unique(directory, target.name, ".tmp")
            try:
                fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
                break
            except FileExistsError:
                continue
        else:  # pragma: no cover - 100 collisions of 32 random bits
            raise FileExistsError(f"no free temporary name beside {str(user_path)!r}")
        with os.fdopen(fd, "w", encoding=encoding) as f:
            if old is not None:
                _keep_owner_and_mode(f.fileno(), old)
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, target)
        tmp = None
    except OSError as e:
        raise _named(e, user_path, "write") from None
    finally:
        if tmp is not None:
            with contextlib.suppress(OSError):
                os.unlink(tmp)


class StagedDirectory:
    """A temporary folder beside ``out`` (:attr:`path`) that :meth:`commit` turns into ``out``.

    Made at once, so a bad ``out`` fails before anything is computed. :meth:`commit` replaces an
    existing ``out`` as a whole (``may_replace(out)`` is called first and may raise to refuse);
    :meth:`discard` removes the temporary folder and leaves ``out`` as it was. As a context
    manager it yields :attr:`path`, commits on a normal exit and discards on any exception,
    KeyboardInterrupt included. A symlink ``out`` is followed: its target is replaced.
    """

    def __init__(self, out, may_replace=None) -> None:
        self.out = Path(out)
        self.target = resolve_target(self.out)
        self._may_replace = may_replace
        if self.target.exists() and not self.target.is_dir():
            raise NotADirectoryError(f"{str(self.out)!r} exists and is not a folder")
        if self.target.exists() and may_replace is not None:
            may_replace(self.target)
        self.parent = self.target.parent if str(self.target.parent) else Path(".")
        try:
            self.parent.mkdir(parents=True, exist_ok=True)
            path = _unique(self.parent, self.target.name, ".tmp")
            path.mkdir()
        except OSError as e:
            raise _named(e, self.out, "write into") from None
        self.path = path
        try:
            if self.target.exists():
                os.chmod(path, stat.S_IMODE(os.stat(self.target).st_mode))
        except OSError:
            self.discard()
            raise

    def commit(self) -> Path:
        """Move the temporary folder into place as ``out`` (replacing an old one); returns ``out``."""
        target = self.target
        try:
            raise_if_stopped()  # a stop whose first raise was dropped never lets results in
            if target.exists() and self._may_replace is not None:
                self._may_replace(target)
            with deferred_interrupts():
                old = None
                if target.exists():
                    old = _unique(self.parent, target.name, ".old")
                    os.rename(target, old)
                try:
                    os.rename(self.path, target)
                except BaseException:
                    if old is not None:
                        os.rename(old, target)
                    raise
        except OSError as e:
            self.discard()
            raise _named(e, self.out, "write into") from None
        except BaseException:
            self.discard()
            raise
        if old is not None:
            with deferred_interrupts():  # an interrupt here would leave the hidden old folder behind
                shutil.rmtree(old, ignore_errors=True)
        return self.out

    def discard(self) -> None:
        """Remove the temporary folder (``out`` is left as it was)."""
        shutil.rmtree(self.path, ignore_errors=True)

    def __enter__(self) -> Path:
        return self.path

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.commit()
        else:
            self.discard()


def staged_directory(out, may_replace=None) -> StagedDirectory:
    """A :class:`StagedDirectory` of ``out``: ``with staged_directory(out) as folder: ...`` writes ``out`` whole."""
    return StagedDirectory(out, may_replace)


def check_output_folder(out, refuse_foreign: Callable[[Path, Path], None]) -> Path:
    """``out`` as a Path if a folder of results may be written there, else an error saying why.

    ``out`` may be missing (it is created, with missing parents) or an existing folder that
    ``refuse_foreign(folder, out)`` accepts (it raises ValueError for a folder holding what is not
    ours: replacing it would delete that). A symlink is followed. A file is refused, and so is a
    path whose nearest existing ancestor is not a writable folder (``PermissionError``), so that
    the command fails before it computes, not after.
    """
    if not isinstance(out, (str, os.PathLike)) or str(out) == "":
        from .checks import ArgumentTypeError

        raise ArgumentTypeError(f"out must be a folder path, got {out!r}")
    out = Path(out)
    target = Path(os.path.realpath(out)) if out.is_symlink() else out
    if target.exists() and not target.is_dir():
        what = "is a file, not a folder" if target.is_file() else "exists and is not a folder"
        raise ValueError(f"output folder {str(out)!r} {what}")
    if target.is_dir():
        refuse_foreign(target, out)
    existing = target.parent if str(target.parent) else Path(".")
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir():
        raise ValueError(f"cannot create the output folder {str(out)!r}: {str(existing)!r} is not a folder")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise PermissionError(13, f"cannot create the output folder {str(out)!r}: {str(existing)!r} is not writable")
    return out

"""How a command ends: its exit status, SIGTERM handled as Ctrl-C, and the one line on stderr.

Every command (``reproduce``, ``sweep``, ``study``, ``figure``) takes SIGTERM (``kill``, a job
scheduler's stop) as it takes Ctrl-C: :func:`on_sigterm` hands it to SIGINT's handler, so it
cleans up the same way, and :func:`stopped` gives the word and the status to report (143 after
SIGTERM, 130 after Ctrl-C).

A stop is never lost. Python drops a KeyboardInterrupt raised inside a ctypes callback (numba
compiling a kernel calls one) with an "Exception ignored" notice, and the command would go on to
finish and exit 0. So both handlers (:func:`on_sigint`, :func:`on_sigterm`) note the stop
(:func:`normlab.base.atomic.note_stop`) before they raise; the run raises it again between two
steps and before results are committed (:func:`normlab.base.atomic.raise_if_stopped`), and
:func:`quiet_dropped_stop` keeps the dropped one's notice off stderr.
"""

from __future__ import annotations

import signal
import sys

from ..base.atomic import note_stop, stop_noted

__all__ = [
    "EXIT_USAGE",
    "EXIT_FAILED",
    "EXIT_INTERRUPTED",
    "EXIT_TERMINATED",
    "Stop",
    "on_sigint",
    "on_sigterm",
    "quiet_dropped_stop",
    "stopped",
    "say",
]

#: Exit status for bad flags, a bad config file or a bad output folder (nothing was computed).
EXIT_USAGE = 2
#: Exit status for a failure while computing or writing (nothing was written to --out).
EXIT_FAILED = 1
#: Exit status after Ctrl-C (nothing was written to --out), as shells report SIGINT.
EXIT_INTERRUPTED = 130
#: Exit status after SIGTERM, handled as Ctrl-C is (nothing was written to --out): 128 + 15.
EXIT_TERMINATED = 143


class Stop:
    """Whether the KeyboardInterrupt being handled came from SIGTERM (see :func:`on_sigterm`)."""

    terminated = False


def on_sigint(signum, frame) -> None:
    """Ctrl-C: KeyboardInterrupt, as Python's own handler raises, the stop noted first (see the module docstring)."""
    note_stop()
    raise KeyboardInterrupt


def on_sigterm(signum, frame) -> None:
    """SIGTERM goes the way of Ctrl-C: to SIGINT's handler (a block that holds Ctrl-C back holds it too)."""
    Stop.terminated = True
    signal.signal(signal.SIGTERM, signal.SIG_IGN)  # one is enough: cleaning up is not interrupted again
    handler = signal.getsignal(signal.SIGINT)
    if handler is signal.default_int_handler:  # Python's own (on_sigint not installed): note it here
        note_stop()
    if callable(handler):
        handler(signal.SIGINT, frame)
    else:  # SIGINT ignored (a background job): stop all the same
        note_stop()
        raise KeyboardInterrupt


class quiet_dropped_stop:  # noqa: N801 - used as a function: ``with quiet_dropped_stop():``
    """While the block runs, a KeyboardInterrupt that Python drops after a noted stop prints nothing.

    Every other unraisable exception goes to the hook that was there before (Python's prints it).
    The dropped stop is not lost: it is raised again (see the module docstring).
    """

    def __enter__(self) -> quiet_dropped_stop:
        self._previous = sys.unraisablehook
        previous = self._previous

        def hook(unraisable) -> None:
            if issubclass(unraisable.exc_type, KeyboardInterrupt) and stop_noted():
                return
            previous(unraisable)

        sys.unraisablehook = hook
        return self

    def __exit__(self, *exc) -> None:
        sys.unraisablehook = self._previous


def stopped() -> tuple[str, int]:
    """The word and the exit status for the KeyboardInterrupt being handled."""
    return ("terminated", EXIT_TERMINATED) if Stop.terminated else ("interrupted", EXIT_INTERRUPTED)


def say(message, command: str = "reproduce") -> None:
    """One line on stderr (an OSError without its "[Errno n]" prefix)."""
    if isinstance(message, OSError) and message.strerror and message.filename is None:
        message = message.strerror
    print(f"normlab {command}: {' '.join(str(message).split())}", file=sys.stderr)

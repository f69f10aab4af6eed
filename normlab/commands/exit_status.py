"""How a command ends: its exit status, SIGTERM handled as Ctrl-C, and the one line on stderr.

Every command (``reproduce``, ``sweep``, ``study``, ``figure``) takes SIGTERM (``kill``, a job
scheduler's stop) as it takes Ctrl-C: :func:`on_sigterm` hands it to SIGINT's handler, so it
cleans up the same way, and :func:`stopped` gives the word and the status to report (143 after
SIGTERM, 130 after Ctrl-C).
"""

from __future__ import annotations

import signal
import sys

__all__ = [
    "EXIT_USAGE",
    "EXIT_FAILED",
    "EXIT_INTERRUPTED",
    "EXIT_TERMINATED",
    "Stop",
    "on_sigterm",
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


def on_sigterm(signum, frame) -> None:
    """SIGTERM goes the way of Ctrl-C: to SIGINT's handler (a block that holds Ctrl-C back holds it too)."""
    Stop.terminated = True
    signal.signal(signal.SIGTERM, signal.SIG_IGN)  # one is enough: cleaning up is not interrupted again
    handler = signal.getsignal(signal.SIGINT)
    if callable(handler):
        handler(signal.SIGINT, frame)
    else:  # SIGINT ignored (a background job): stop all the same
        raise KeyboardInterrupt


def stopped() -> tuple[str, int]:
    """The word and the exit status for the KeyboardInterrupt being handled."""
    return ("terminated", EXIT_TERMINATED) if Stop.terminated else ("interrupted", EXIT_INTERRUPTED)


def say(message, command: str = "reproduce") -> None:
    """One line on stderr (an OSError without its "[Errno n]" prefix)."""
    if isinstance(message, OSError) and message.strerror and message.filename is None:
        message = message.strerror
    print(f"normlab {command}: {' '.join(str(message).split())}", file=sys.stderr)

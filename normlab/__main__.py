import os
import sys

from .cli import EXIT_INTERRUPTED, EXIT_TERMINATED, main


def _run() -> None:
    code = main()
    if code in (EXIT_INTERRUPTED, EXIT_TERMINATED):
        # CPython (3.11) marks a KeyboardInterrupt that once left an exec() of a string (as a lazy
        # import inside numpy or scipy may run) as unhandled even though main() handled it, and at the
        # end of ``python -m`` kills the process with SIGINT instead of exiting with this status. So
        # leave at once, the output flushed: main() has already closed or removed everything it opened.
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    sys.exit(code)


# Only as ``python -m normlab``: a process started by the "spawn" method (the pictures' helper on
# macOS and Windows, normlab.commands.figure_process) imports this module as "__mp_main__" and must
# not run the command again.
if __name__ == "__main__":
    _run()

"""The pictures of ``normlab reproduce`` drawn by a helper process that gets ready while the runs train.

A fresh process spends about a second on its first pictures before it draws a line: importing
matplotlib and the figure modules (~0.5 s), then, at the first draw, the PDF backend, font files
and text layout caches (~0.4 s). For a small run that is as long as the training. So
``reproduce`` starts :class:`FigureProcess` before it computes: a child process (forked on
Linux, so it shares the imports already made) loads all of that and draws a throwaway picture
while the parent trains on the other core; once the result files are in the staging folder, it
draws the folder's pictures, exactly as ``normlab figure DIR`` (:func:`normlab.views.figures.redraw`)
would, from the folder's ``mean_curves.csv``: the same files, byte for byte. On Linux it draws
Figure 2 itself and the abstraction picture in a fork of itself, as warm as it is, on the other
core (the training is over by then): the pictures take the longer of the two, not their sum.

The helper never decides anything: ``reproduce`` still commits or discards the folder. The child
ignores Ctrl-C (the terminal sends it to the whole process group; the parent stops the child);
if the child cannot start or dies, the pictures are drawn in the parent, as before; an error of
the drawing itself is raised in the parent as if drawn there. A process that already runs other
threads (a notebook's kernel, a Dask client) is not forked: it draws its own pictures.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from pathlib import Path

__all__ = ["FigureProcess", "draw_here"]


def _child_start() -> None:
    """In the child: leave stopping to the parent, then load and warm up matplotlib."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    _warm_up()


def _warm_up() -> None:
    """Import the figure modules and draw a throwaway picture to PNG and PDF (in memory)."""
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..views import figures  # noqa: F401 - its import is the point

    fig, ax = plt.subplots(figsize=(2, 1.5), layout="constrained")
    ax.plot([0, 1], [0, 1], label="w")
    ax.set_title("warm-up")
    ax.set_xlabel("step")
    ax.legend()
    for fmt in ("png", "pdf"):
        fig.savefig(io.BytesIO(), format=fmt)
    plt.close(fig)


#: The exit status of the abstraction picture's fork: drawn, or nothing to draw (no world taught
#: on its rooms). Any other status (an error, a signal) and the helper draws the picture itself.
_DREW, _NOTHING = 0, 10


def _draw(folder: str) -> dict[str, str]:
    """In the helper: Figure 2 here and, at the same time, the abstraction picture in a fork of it.

    The fork starts as warm as the helper (its imports, fonts and caches) and draws on the other
    core while the helper draws Figure 2: the small reproduce's pictures take the longer of the
    two (~0.5 s) instead of their sum (~0.7 s). Where the fork cannot start or fails, the helper
    draws the abstraction picture after Figure 2, so an error is raised as a drawing here raises it.
    """
    from ..run.results import ABSTRACTION_FILE
    from ..views.figures import redraw

    pid = _fork_drawing(folder)
    try:
        paths = redraw(folder, pictures=("figure2",))
    finally:
        status = _wait(pid)
    if status == _DREW:
        paths["abstraction_png"] = Path(folder) / ABSTRACTION_FILE
    elif status != _NOTHING:
        paths |= redraw(folder, pictures=("abstraction",))
    return {k: str(v) for k, v in paths.items()}


def _fork_drawing(folder: str) -> int | None:
    """Fork this (warm, single-threaded) helper to draw the abstraction picture; the fork's pid or None.

    Linux only, as the helper itself is forked only there (macOS frameworks are not safe to fork).
    """
    if not sys.platform.startswith("linux") or threading.active_count() > 1:
        return None
    try:
        pid = os.fork()
    except OSError:
        return None
    if pid:
        return pid
    status = 1
    try:  # in the fork: never return into the helper's loop, never run its exit handlers
        _die_with_parent()
        from ..views.figures import redraw

        status = _DREW if redraw(folder, pictures=("abstraction",)) else _NOTHING
    finally:
        os._exit(status)


def _die_with_parent() -> None:
    """The fork is killed with the helper (stopped by ``reproduce``), so that it never writes into
    a staging folder that is being discarded."""
    import ctypes

    parent = os.getppid()
    ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    if os.getppid() != parent:  # the helper died before prctl took effect
        os._exit(1)


def _wait(pid: int | None) -> int | None:
    """The fork's exit status (None: no fork, or it was killed by a signal)."""
    if pid is None:
        return None
    try:
        _, status = os.waitpid(pid, 0)  # retried by Python when a signal interrupts it (PEP 475)
    except ChildProcessError:
        return None
    return os.waitstatus_to_exitcode(status) if os.WIFEXITED(status) else None


def _in_child(folder: str) -> dict[str, str]:
    return _draw(folder)  # looked up in the child: what the fork (or the spawn's import) gave it


def draw_here(folder, out=None) -> dict[str, Path]:
    """:func:`normlab.views.figures.redraw` in this process, with matplotlib's file backend (Agg)."""
    import matplotlib

    matplotlib.use("Agg")
    from ..views.figures import redraw

    return redraw(folder, out)


class FigureProcess:
    """A helper process, started at once, that draws a results folder's pictures (see the module docstring).

    Use as a context manager (the child is stopped however the block ends) or call :meth:`close`.
    ``start_method``: multiprocessing's, by default "fork" on Linux (a process that runs other
    threads then draws its own pictures) and "spawn" elsewhere (a fresh interpreter).
    """

    def __init__(self, start_method: str | None = None) -> None:
        self._pool = None
        method = start_method or ("fork" if sys.platform.startswith("linux") else "spawn")
        if method == "fork" and threading.active_count() > 1:  # forking beside other threads is not safe
            return
        try:
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor  # here: `normlab figure` needs only draw_here

            ctx = multiprocessing.get_context(method)
            self._pool = ProcessPoolExecutor(1, mp_context=ctx, initializer=_child_start)
            self._ready = self._pool.submit(int)  # starts the child now: it warms up while we train
        except (OSError, ValueError, RuntimeError):  # no processes here: draw in this process
            self._close_pool(stop=True)

    def draw(self, folder) -> dict[str, Path]:
        """Draw ``folder``'s pictures into it (in the child if it is alive, else here); name -> path."""
        if self._pool is not None:
            from concurrent.futures.process import BrokenProcessPool

            try:
                drawn = self._pool.submit(_in_child, str(folder))
                while True:  # wake up now and then: a signal that another thread received is handled here
                    try:
                        return {k: Path(v) for k, v in drawn.result(timeout=0.1).items()}
                    except TimeoutError:
                        continue
            except BrokenProcessPool:  # the child died or could not start
                self._close_pool(stop=True)
        return draw_here(folder)

    def close(self, stop: bool = False) -> None:
        """Let the child end and wait for it; ``stop``: end it at once, whatever it is doing."""
        self._close_pool(stop)

    def _close_pool(self, stop: bool) -> None:
        pool, self._pool = self._pool, None
        if pool is None:
            return
        if stop:
            for p in list((getattr(pool, "_processes", None) or {}).values()):
                if p.is_alive():
                    p.terminate()
        pool.shutdown(wait=True, cancel_futures=True)

    def __enter__(self) -> FigureProcess:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        self.close(stop=exc_type is not None)

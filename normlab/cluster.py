"""Where tasks run: in this process, on a local Dask cluster, or on an existing Dask scheduler.

``scheduler`` (the ``--scheduler`` flag of ``normlab sweep`` and ``normlab reproduce``):

- ``None``: in this process, one task after another (the kernels use every core inside a task);
  needs no Dask.
- ``"local"`` or ``"local:N"``: a Dask ``LocalCluster`` of N worker processes (default: the
  machine's cores), one thread each, started here and closed at the end.
- ``"tcp://HOST:PORT"`` (or ``tls://``): an existing Dask distributed scheduler (``dask scheduler``
  with ``dask worker`` processes on any machines that have normlab and the pinned packages).
- a ``distributed.Client`` (from Python): used as it is and left open.

Every task carries its own seeds, so where it runs changes no number. A worker that dies takes its
task with it; the scheduler gives the task to another worker (up to Dask's
``distributed.scheduler.allowed-failures``, 3), and a task that raises is retried ``retries`` times.
"""

from __future__ import annotations

import os
import re
import uuid
from collections.abc import Callable, Iterable, Iterator

__all__ = ["check_scheduler", "open_executor", "InProcess", "DaskExecutor", "TaskFailed", "CONNECT_TIMEOUT"]

#: Seconds to wait for a remote scheduler before giving up.
CONNECT_TIMEOUT = 20
_ADDRESS = re.compile(r"^(tcp|tls)://[A-Za-z0-9.\-\[\]:]+:[0-9]{1,5}$")


class TaskFailed(RuntimeError):
    """A task that failed on every attempt (its key and the last error)."""


def check_scheduler(scheduler) -> str | None:
    """``scheduler`` if it is None, ``"local"``, ``"local:N"`` or ``tcp://HOST:PORT``; else a ValueError."""
    if scheduler is None or not isinstance(scheduler, str) and _is_client(scheduler):
        return scheduler
    if not isinstance(scheduler, str):
        raise ValueError(f"scheduler must be 'local', 'local:N' or tcp://HOST:PORT, got {scheduler!r:.60}")
    if scheduler == "local":
        return scheduler
    if scheduler.startswith("local:"):
        n = scheduler[len("local:") :]
        if not n.isdigit() or not 1 <= int(n) <= 1024:
            raise ValueError(f"scheduler 'local:N' needs a number of workers N in 1..1024, got {scheduler!r}")
        return scheduler
    if not _ADDRESS.match(scheduler):
        raise ValueError(f"scheduler must be 'local', 'local:N' or tcp://HOST:PORT, got {scheduler!r}")
    return scheduler


def _is_client(obj) -> bool:
    return type(obj).__name__ == "Client" and hasattr(obj, "submit")


class InProcess:
    """Runs tasks here, in order."""

    workers = 1
    description = "in-process"

    def map(self, fn: Callable, tasks: Iterable, *args) -> Iterator[tuple[object, object]]:
        for task in tasks:
            yield task, fn(task, *args)

    def close(self) -> None:
        pass


class DaskExecutor:
    """Runs tasks on a Dask distributed cluster; results come back as they complete."""

    def __init__(self, client, cluster=None, retries: int = 2, own_client: bool = False) -> None:
        self.client, self.cluster, self.retries, self.own_client = client, cluster, retries, own_client
        info = client.scheduler_info()
        self.workers = len(info.get("workers", {}))
        self.description = f"dask {client.scheduler.address} ({self.workers} workers)"

    def map(self, fn: Callable, tasks: Iterable, *args) -> Iterator[tuple[object, object]]:
        from distributed import as_completed

        token = uuid.uuid4().hex[:8]  # a rerun never picks up an old future of the same name
        by_key, futures = {}, []
        for task in tasks:
            key = f"normlab-{getattr(task, 'key', len(futures))}-{token}"
            fut = self.client.submit(fn, task, *args, key=key, retries=self.retries, pure=False)
            by_key[fut.key] = task
            futures.append(fut)
        try:
            for fut in as_completed(futures):
                task = by_key[fut.key]
                if fut.status != "finished":
                    err = fut.exception()
                    raise TaskFailed(f"task {getattr(task, 'key', fut.key)} failed: {type(err).__name__}: {err}")
                result = fut.result()
                fut.release()
                yield task, result
        finally:
            self.client.cancel([f for f in futures if not f.done()])

    def close(self) -> None:
        if self.own_client:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()


def _dask():
    try:
        import distributed
    except ImportError:
        raise ValueError(
            "--scheduler needs dask and distributed (pip install 'normlab[cluster]', or the pins in requirements.txt)"
        ) from None
    return distributed


def open_executor(scheduler=None, retries: int = 2):
    """An executor for ``scheduler`` (see the module docstring), connected now: errors before computing.

    Raises ValueError (Dask missing, a bad address) or OSError (no scheduler answering) in one line.
    """
    scheduler = check_scheduler(scheduler)
    if scheduler is None:
        return InProcess()
    if not isinstance(scheduler, str):
        return DaskExecutor(scheduler, retries=retries)
    distributed = _dask()
    import logging

    if scheduler.startswith("local"):
        n = int(scheduler.split(":")[1]) if ":" in scheduler else (os.cpu_count() or 1)
        cluster = distributed.LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",  # no fixed port to collide with
            silence_logs=logging.ERROR,
        )
        return DaskExecutor(distributed.Client(cluster), cluster, retries, own_client=True)
    try:
        client = distributed.Client(scheduler, timeout=CONNECT_TIMEOUT)
    except (OSError, TimeoutError) as e:
        raise OSError(f"no Dask scheduler answered at {scheduler} within {CONNECT_TIMEOUT} s ({e})") from None
    return DaskExecutor(client, retries=retries, own_client=True)

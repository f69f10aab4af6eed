"""Where tasks run: in this process, on a local Dask cluster, or on an existing Dask scheduler.

``scheduler`` (the ``--scheduler`` flag of ``normlab sweep`` and ``normlab reproduce``):

- ``None``: in this process, one task after another (the kernels use every core inside a task);
  needs no Dask.
- ``"local"`` or ``"local:N"``: a Dask ``LocalCluster`` of N worker processes (default: the
  machine's cores), one thread each, started here and closed at the end. Its scheduler, workers
  and dashboard listen on 127.0.0.1 only (:data:`LISTEN_HOST`): nothing of it is reachable from
  the network. To listen elsewhere, start the cluster yourself and give its address or Client.
- ``"tcp://HOST:PORT"`` (or ``tls://``): an existing Dask distributed scheduler (``dask scheduler``
  with ``dask worker`` processes on any machines that have normlab and the pinned packages).
  Before connecting, normlab asks what answers there, within :data:`CONNECT_TIMEOUT` seconds in
  all, and refuses in one line (an OSError) an address where nothing listens, where nothing
  answers, or where something that is not a Dask scheduler answers (silence, other bytes, a Dask
  worker).
- a ``distributed.Client`` (from Python): used as it is and left open.

Every task carries its own seeds, so where it runs changes no number. A worker that dies takes its
task with it; the scheduler gives the task to another worker (up to Dask's
``distributed.scheduler.allowed-failures``, 3), and a task that raises is retried ``retries`` times.
"""

from __future__ import annotations

import os
import re
import socket
import threading
import time
import uuid
from collections.abc import Callable, Iterable, Iterator

from ..base.atomic import raise_if_stopped

__all__ = [
    "check_scheduler",
    "open_executor",
    "InProcess",
    "DaskExecutor",
    "TaskFailed",
    "CONNECT_TIMEOUT",
    "LISTEN_HOST",
]

#: Seconds to wait for a remote scheduler before giving up: connecting, its first answer and its
#: identity together.
CONNECT_TIMEOUT = 20
#: The interface a ``--scheduler local`` cluster listens on (scheduler, workers, dashboard).
LISTEN_HOST = "127.0.0.1"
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
            raise_if_stopped()  # a stop whose first raise was dropped starts no further task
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
                raise_if_stopped()  # a stop whose first raise was dropped ends the wait all the same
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
            host=LISTEN_HOST,
            dashboard_address=f"{LISTEN_HOST}:0",  # loopback only, and no fixed port to collide with
            worker_dashboard_address=None,
            silence_logs=logging.ERROR,
        )
        return DaskExecutor(distributed.Client(cluster), cluster, retries, own_client=True)
    deadline = time.monotonic() + CONNECT_TIMEOUT
    if scheduler.startswith("tcp://"):
        _first_answer(scheduler, deadline)
    _identify(scheduler, deadline)
    try:
        client = distributed.Client(scheduler, timeout=max(deadline - time.monotonic(), 1.0))
    except (OSError, TimeoutError) as e:
        raise OSError(f"no Dask scheduler answered at {scheduler} within {CONNECT_TIMEOUT} s ({e})") from None
    return DaskExecutor(client, retries=retries, own_client=True)


def _host_port(address: str) -> tuple[str, int]:
    host, port = address.split("://", 1)[1].rsplit(":", 1)
    return host.strip("[]"), int(port)


def _first_answer(address: str, deadline: float) -> None:
    """What answers at a tcp:// address: a Dask server speaks first (its handshake, a framed
    message); nothing listening, silence, or other bytes are an OSError saying which."""
    host, port = _host_port(address)
    within = f"within {CONNECT_TIMEOUT} s"
    try:
        sock = socket.create_connection((host, port), timeout=max(deadline - time.monotonic(), 0.01))
    except ConnectionRefusedError:
        raise OSError(f"nothing listens at {address} (connection refused): no Dask scheduler there") from None
    except TimeoutError:
        raise OSError(f"nothing answered at {address} {within}: no Dask scheduler there") from None
    except OSError as e:
        raise OSError(f"cannot reach {address}: {e.strerror or e}") from None
    try:
        sock.settimeout(max(deadline - time.monotonic(), 0.01))
        try:
            first = sock.recv(64)
        except TimeoutError:
            raise OSError(
                f"something at {address} accepted the connection but said nothing {within}: not a Dask scheduler"
            ) from None
        except OSError as e:
            raise OSError(
                f"something at {address} dropped the connection ({e.strerror or e}): not a Dask scheduler"
            ) from None
    finally:
        sock.close()
    if not first:
        raise OSError(f"something at {address} closed the connection at once: not a Dask scheduler")
    # Dask's TCP framing: an 8-byte little-endian length, then a count of frames (a handshake is small)
    if len(first) < 16 or not 0 < int.from_bytes(first[:8], "little") < 2**20:
        raise OSError(f"something at {address} answered, but not as a Dask scheduler (it sent {first[:40]!r})")


def _identify(address: str, deadline: float) -> None:
    """Ask the Dask server at ``address`` what it is (its ``identity``), bounded by ``deadline``."""
    import asyncio

    from distributed.comm import connect
    from distributed.security import Security

    answer: dict = {}

    async def ask():
        args = Security().get_connection_args("client")
        comm = await connect(address, timeout=max(deadline - time.monotonic(), 0.1), **args)
        try:
            await comm.write({"op": "identity", "reply": True})
            return await comm.read()
        finally:
            comm.abort()

    def run():
        try:
            answer["reply"] = asyncio.run(asyncio.wait_for(ask(), max(deadline - time.monotonic(), 0.1)))
        except BaseException as e:  # noqa: BLE001 - reported below, whatever the server made the comm raise
            answer["error"] = e

    thread = threading.Thread(target=run, name="normlab-identify", daemon=True)  # own loop: works in Jupyter too
    thread.start()
    thread.join(max(deadline - time.monotonic(), 0.0) + 2.0)
    error, reply = answer.get("error"), answer.get("reply")
    if thread.is_alive() or isinstance(error, (asyncio.TimeoutError, TimeoutError)):
        raise OSError(f"something at {address} did not answer as a Dask scheduler within {CONNECT_TIMEOUT} s")
    if error is not None:
        reason = " ".join(str(error).split())[:120] or type(error).__name__
        raise OSError(f"something at {address} answered, but not as a Dask scheduler ({reason})")
    kind = reply.get("type") if isinstance(reply, dict) else None
    if kind != "Scheduler":
        what = f"a Dask {kind}" if isinstance(kind, str) else "something"
        raise OSError(f"{what} answered at {address}, not a Dask scheduler")

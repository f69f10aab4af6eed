"""Sweeps: many experiments split into tasks of whole runs, stored as they finish, put back in order.

A :class:`~normlab.sweeps.sweep_config.SweepConfig` lists points (each a whole
:class:`~normlab.run.experiments.ExperimentConfig`). :func:`plan_tasks` cuts every (point, world,
teacher) condition into tasks of at most ``runs_per_task`` seeds. A task carries its config and
its seed indices, so :func:`run_task` gives the same arrays wherever and in whatever company it
runs (run i of a condition uses ``default_rng([seed, i])``, and a run's numbers do not depend on
its batch). :func:`run_sweep` sends the tasks to an executor (:mod:`normlab.sweeps.cluster`: in-process
or Dask), stores each result in ``OUT/tasks/`` the moment it arrives (one file per task, written
atomically: :mod:`normlab.sweeps.sweep_store`), skips tasks already stored (once verified:
:mod:`normlab.sweeps.task_file`; a damaged one is computed again), and when every task is there
writes the results (:mod:`normlab.sweeps.sweep_results`). The output folder::

    sweep.json             the normalised sweep (its identity: another sweep is refused here)
    tasks/t000000.npz      one file per finished task (what a rerun skips)
    points/p0000/          per point: config.json, curves.csv, mean_curves.csv, summary.json,
                           as `normlab reproduce --config points/p0000/config.json` writes them
    grid.csv, grid.png     one row per point and condition: mean and 95% CI across seeds
    timing.json            CPU and wall seconds per task: the one file that depends on the machine
"""

from __future__ import annotations

import os
import socket
import sys
import time
from collections.abc import Callable

from ..run.experiments import ExperimentConfig, ExperimentResult, run_runs
from .sweep_config import SweepConfig
from .sweep_store import (
    RUN_FIELDS,
    MemoryStore,
    TaskStore,
    code_fingerprint,
    condition_of,
    numeric_platform,
    prepare_folder,
)
from .tasks import Task, iter_tasks, plan_tasks, task_at

__all__ = [
    "Task",
    "plan_tasks",
    "iter_tasks",
    "task_at",
    "run_task",
    "TaskStore",
    "prepare_folder",
    "run_sweep",
    "run_experiment",
    "code_fingerprint",
]


def _on_dask_worker() -> bool:
    try:
        from distributed import get_worker

        get_worker()
    except (ImportError, ValueError):
        return False
    return True


def run_task(task: Task, fingerprint: str | None = None) -> dict:
    """Compute a task: ``{"meta": {...}, "arrays": {"0.goal_success": ..., ...}}`` (picklable, plain numpy).

    On a Dask worker the kernels use one thread (run one worker process per core). A worker whose
    normlab or numeric packages differ from the client's (``fingerprint``) refuses the task.
    """
    if fingerprint is not None and fingerprint != code_fingerprint():
        raise RuntimeError(
            f"this worker ({socket.gethostname()}) runs other normlab code or packages "
            f"(fingerprint {code_fingerprint()}, the client's {fingerprint}): install the same versions"
        )
    if _on_dask_worker():
        import numba

        numba.set_num_threads(1)
        if "torch" in sys.modules:  # a task never needs torch (named worlds are deterministic): do not load it
            sys.modules["torch"].set_num_threads(1)
    cpu0, wall0 = time.process_time(), time.perf_counter()
    cond = run_runs(task.config, task.world, task.teacher, task.seeds)
    arrays = {}
    for j, run in enumerate(cond.runs):
        for name in RUN_FIELDS:
            arrays[f"{j}.{name}"] = getattr(run, name)
        if cond.ground_goal_success is not None:
            arrays[f"{j}.ground_goal_success"] = cond.ground_goal_success[j]
            arrays[f"{j}.ground_violations"] = cond.ground_violations[j]
    meta = {
        "task": task.key,
        "point": task.point,
        "world": task.world,
        "teacher": task.teacher,
        "seeds": list(task.seeds),
        "runs": len(cond.runs),
        "steps": int(sum(r.n_steps for r in cond.runs)),
        "cpu_seconds": round(time.process_time() - cpu0, 4),
        "wall_seconds": round(time.perf_counter() - wall0, 4),
        "worker": f"{socket.gethostname()}:{os.getpid()}",
        "fingerprint": code_fingerprint(),
        "platform": numeric_platform(),
    }
    return {"meta": meta, "arrays": arrays}


def run_experiment(
    config: ExperimentConfig,
    scheduler=None,
    on_task: Callable[[Task, dict, int, int], None] | None = None,
    runs_per_task: int = 10,
) -> ExperimentResult:
    """:func:`~normlab.run.experiments.run_figure2` of ``config`` as tasks on ``scheduler``: the same result.

    The conditions, runs and arrays equal run_figure2's bit for bit (so the files are the same
    bytes); only ``seconds`` (the wall time here) differs.
    """
    from .cluster import open_executor
    from .sweep_results import point_result

    sweep = SweepConfig((config,), (), runs_per_task)
    tasks = plan_tasks(sweep)
    store = MemoryStore()
    t0 = time.perf_counter()
    executor = scheduler if _is_executor(scheduler) else open_executor(scheduler)
    try:
        for task, result in executor.map(run_task, tasks, code_fingerprint()):
            store.results[task.key] = condition_of(task, result["arrays"])
            if on_task is not None:
                on_task(task, result["meta"], len(store.results), len(tasks))
    finally:
        if executor is not scheduler:
            executor.close()
    result = point_result(0, sweep, tasks, store)
    return ExperimentResult(config, result.conditions, time.perf_counter() - t0)


def _is_executor(obj) -> bool:
    from .cluster import DaskExecutor, InProcess

    return isinstance(obj, (InProcess, DaskExecutor))


def _warn_damaged(task: Task, why: str) -> None:
    import warnings

    warnings.warn(f"task {task.key}: {why}; recomputing", stacklevel=3)


def run_sweep(
    sweep: SweepConfig,
    out,
    scheduler=None,
    on_task: Callable[[Task, dict, int, int], None] | None = None,
    retries: int = 2,
    figure: bool = True,
    on_damaged: Callable[[Task, str], None] | None = None,
) -> dict:
    """Compute the tasks not yet in ``out/tasks``, store each as it finishes, then write the results.

    Args:
        sweep: the checked sweep.
        out: its output folder (see :func:`prepare_folder`).
        scheduler: where tasks run (:func:`normlab.sweeps.cluster.open_executor`: None, "local[:N]", an
            address or a ``distributed.Client``), or an executor of :mod:`normlab.sweeps.cluster`.
        on_task: called after each task is stored with (task, its metadata, tasks done, tasks in all).
        retries: attempts after a task raises (Dask; a lost worker is handled by the scheduler).
        figure: also draw ``grid.png``.
        on_damaged: called with (task, why) for a stored task file that cannot be trusted (damaged or
            edited: :mod:`normlab.sweeps.task_file`), which is then recomputed; by default a warning.

    Returns the paths of the result files, the counts of tasks computed and skipped, and the kinds
    of CPU the tasks ran on (numbers agree bit for bit within one kind; see the README). An
    interrupt or a failure leaves every finished task stored: rerunning computes only the rest.
    """
    from .cluster import open_executor
    from .sweep_results import write_outputs

    out = prepare_folder(out, sweep)
    store = TaskStore(out / "tasks", sweep.digest)
    tasks = plan_tasks(sweep)
    if on_damaged is None:
        on_damaged = _warn_damaged
    todo = [t for t in tasks if not store.stored(t, on_damaged)]
    t0 = time.perf_counter()
    executor = scheduler if _is_executor(scheduler) else open_executor(scheduler, retries)
    done = len(tasks) - len(todo)
    try:
        for task, result in executor.map(run_task, todo, code_fingerprint()):
            if result["meta"].get("fingerprint") != code_fingerprint():  # pragma: no cover - run_task refuses first
                raise RuntimeError(f"task {task.key} came back from other normlab code")
            store.save(task, result)
            done += 1
            if on_task is not None:
                on_task(task, result["meta"], done, len(tasks))
    finally:
        if executor is not scheduler:
            executor.close()
    paths, platforms = write_outputs(sweep, tasks, store, out, figure=figure, wall_seconds=time.perf_counter() - t0)
    return {
        "paths": paths,
        "computed": len(todo),
        "skipped": len(tasks) - len(todo),
        "tasks": len(tasks),
        "platforms": platforms,
    }

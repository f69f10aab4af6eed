"""``normlab sweep CONFIG --out DIR``: check everything, then compute what is missing, store each task, write.

What it checks, keeps and reports is :mod:`normlab.cli`'s docstring; the sweep itself is
:mod:`normlab.sweeps.sweep`. ``--dry-run`` counts the plan by arithmetic, never building it.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

from .exit_status import EXIT_FAILED, EXIT_USAGE, say, stopped

__all__ = ["sweep", "open_scheduler"]


def _say(message) -> None:
    say(message, "sweep")


def open_scheduler(scheduler, retries: int = 2):
    """The executor of ``--scheduler`` (``normlab sweep``'s and ``normlab reproduce``'s): its form checked, then opened."""
    from ..sweeps.cluster import check_scheduler, open_executor

    check_scheduler(scheduler)  # the address's form first, then connect (or start a local cluster)
    return open_executor(scheduler, retries)


def sweep(args) -> int:
    """``normlab sweep CONFIG --out DIR``: check everything, then compute what is missing, store, write."""
    from ..sweeps.sweep import TaskStore, plan_tasks

    reported: set[str] = set()

    def damaged(task, why: str) -> None:
        if task.key not in reported:  # checked again by run_sweep: one line per task
            reported.add(task.key)
            _say(f"task {task.key}: {why}; {'it would be recomputed' if args.dry_run else 'recomputing'}")

    out, tasks, store = args.out, [], None
    try:
        try:
            config = _checked_config(args)
        except (ValueError, TypeError, OSError) as e:
            _say(e)
            return EXIT_USAGE
        store = TaskStore(Path(args.out) / "tasks", config.digest)
        if args.dry_run:
            return _dry_run(config, store, args, damaged)
        tasks = plan_tasks(config)  # bounded: load_sweep checked the counts against ConfigLimits
        stored = [t for t in tasks if store.stored(t, damaged)]
        try:
            needed = args.scheduler is not None and len(stored) < len(tasks)  # nothing to compute, no cluster
            executor = open_scheduler(args.scheduler, args.retries) if needed else None
        except (ValueError, TypeError, OSError) as e:
            _say(e)
            return EXIT_USAGE
        report = _compute(config, args, tasks, stored, store, executor, damaged)
        if report is None:
            return EXIT_FAILED
    except KeyboardInterrupt:
        word, code = stopped()
        if args.dry_run or not tasks:
            _say(f"{word}; nothing was computed or written")
            return code
        n = sum(store.meta(t) is not None for t in tasks)
        _say(f"{word}; {n} of {len(tasks)} tasks are stored in {str(out)!r}: run the same command to compute the rest")
        return code
    if len(report["platforms"]) > 1:
        _say(
            f"note: the tasks ran on {len(report['platforms'])} kinds of CPU ({'; '.join(report['platforms'])}); "
            "numpy's and OpenBLAS's kernels may differ between them in the last bit (see timing.json)"
        )
    summary = {k: report[k] for k in ("tasks", "computed", "skipped")}
    print(json.dumps({**summary, "out": str(args.out), "grid": str(report["paths"]["grid"])}))
    return 0


def _checked_config(args):
    """The sweep config of ``args``, with the flags, the scheduler's form and the folder checked (raises)."""
    from ..base.checks import check_int
    from ..sweeps.sweep import prepare_folder
    from ..sweeps.sweep_config import load_sweep

    check_int(args.retries, "--retries", 0, 100)
    check_int(args.calibration_steps, "--calibration-steps", 1, 10_000)
    if args.scheduler is not None:
        from ..sweeps.cluster import check_scheduler

        check_scheduler(args.scheduler)
    config = load_sweep(args.config)
    prepare_folder(args.out, config, create=False)
    return config


def _compute(config, args, tasks, stored, store, executor, damaged) -> dict | None:
    """Run the sweep (a progress bar when asked or on a terminal): its report, or None after a failure (one line).

    The executor is closed however it ends; an interrupt is raised on.
    """
    from ..sweeps.sweep import run_sweep

    show = args.progress if args.progress is not None else sys.stderr.isatty()
    bar = None
    try:
        if show:
            from ..run.progress import TaskBar

            bar = TaskBar(tasks, len(stored))
            bar.skip(stored)
        return run_sweep(
            config,
            args.out,
            executor,
            on_task=bar,
            retries=args.retries,
            figure=not args.no_figure,
            on_damaged=damaged,
        )
    except KeyboardInterrupt:
        raise
    except BaseException as e:
        if isinstance(e, (ValueError, TypeError, OSError, RuntimeError, FloatingPointError, MemoryError)):
            n = sum(store.meta(t) is not None for t in tasks)
            _say(f"failed ({type(e).__name__}): {e}; {n} of {len(tasks)} tasks are stored in {str(args.out)!r}")
            return None
        raise
    finally:
        if bar is not None:
            bar.close()
        if executor is not None:
            executor.close()


def _dry_run(config, store, args, damaged) -> int:
    """The plan's counts and a calibrated CPU-time estimate, by arithmetic: the plan is never built."""
    import re

    from ..run.cost import calibrate, estimate
    from ..sweeps.sweep import task_at

    stored = []
    names = sorted(os.listdir(store.folder)) if store.folder.is_dir() else []
    for name in names:  # only the files that are there: as many as were stored, not as many as planned
        m = re.fullmatch(r"t([0-9]{6,})\.npz", name)
        task = task_at(config, int(m.group(1))) if m else None
        if task is not None and task.key == name[:-4] and store.stored(task, damaged):
            stored.append(task)
    costs = calibrate(config.points, args.calibration_steps)
    plan = estimate(config, costs, stored)
    print(json.dumps({"points": len(config.points), **plan, "out": str(args.out)}, indent=1))
    return 0

"""Command line: ``normlab reproduce``, ``normlab sweep``, ``normlab figure`` and ``normlab study`` (also ``python -m normlab ...``).

For ``normlab reproduce``:

Everything the command is given is checked before any computing (the flags, a ``--config``
file, the ``--out`` folder); a problem ends in one line on stderr and exit status 2, never a
traceback. The results are written into a temporary folder beside ``--out`` and moved into place
when complete (as :func:`normlab.run.experiments.write_results` does), so ``--out`` holds a whole run or is
left as it was, and a rerun into an earlier output folder leaves none of its files behind. An
interrupt (Ctrl-C) ends with one line and exit status 130; a failure while computing (say, an
update that overflows) with one line and exit status 1. Every count is bounded before anything
is planned (:class:`normlab.base.config_files.ConfigLimits`: ``--seeds``, ``--episodes`` x
``--max-steps``, the runs in all, ...), and the error names the flag and the limit.

The pictures are drawn by a helper process (:mod:`normlab.commands.figure_process`) that loads
matplotlib while the runs train: the same files as ``normlab figure DIR`` draws, about a second
sooner for a small run.

``--scheduler local[:N]`` or ``--scheduler tcp://HOST:PORT`` runs the same runs as tasks on a Dask
cluster (:mod:`normlab.sweeps.cluster`); the files are the same bytes (``summary.json``'s seconds aside).

``normlab sweep CONFIG --out DIR`` (:mod:`normlab.sweeps.sweep`) follows the same discipline: the config,
the folder (new, or holding this same sweep) and the scheduler are checked before any computing.
Every finished task is stored in ``DIR/tasks`` at once, so an interrupt (exit 130) or a failure
(exit 1) keeps them, and the same command computes only what is missing; a stored task that is
damaged or edited is reported in one line (``task t000123: <why>; recomputing``) and computed
again. ``--dry-run`` prints the plan and a calibrated estimate of the CPU time and writes
nothing; it counts the plan by arithmetic, never building it.

``normlab figure DIR`` checks ``DIR/mean_curves.csv`` and ``DIR/config.json`` first (one line,
exit 2) and writes each picture through a temporary file.

Every command (``reproduce``, ``sweep``, ``study``, ``figure``) takes SIGTERM (``kill``, a job
scheduler's stop) as it takes Ctrl-C: it cleans up the same way (no temporary folder left beside
``--out``, which stays as it was) and ends with one line and exit status 143 (128 + 15, as shells
report SIGTERM); Ctrl-C gives 130 (128 + 2).

``reproduce`` and ``figure`` run here; the flags (:mod:`normlab.commands.parser`), the exit
statuses and SIGTERM (:mod:`normlab.commands.exit_status`), ``sweep`` and ``study``
(:mod:`normlab.commands.sweep`, :mod:`normlab.commands.study`) are :mod:`normlab.commands`'.
"""

from __future__ import annotations

import json
import signal
import sys
from dataclasses import fields

from .base.atomic import clear_stop, stop_noted
from .commands.exit_status import (
    EXIT_FAILED,
    EXIT_INTERRUPTED,
    EXIT_TERMINATED,
    EXIT_USAGE,
    Stop,
    on_sigint,
    on_sigterm,
    quiet_dropped_stop,
    say,
    stopped,
)
from .commands.parser import UsageError, build_parser
from .commands.study import study
from .commands.sweep import open_scheduler, sweep
from .run.experiments import (
    ExperimentConfig,
    check_output_folder,
    final_paths,
    output_stage,
    run_figure2,
    write_files,
)

__all__ = ["main", "build_parser", "EXIT_USAGE", "EXIT_FAILED", "EXIT_INTERRUPTED", "EXIT_TERMINATED"]


def _config_from_args(args) -> ExperimentConfig:
    if args.config:
        from .run.experiments import load_config

        return load_config(args.config)
    from .base.config_files import DEFAULT_CONFIG_LIMITS

    names = {f.name for f in fields(ExperimentConfig)}
    values = {k: v for k, v in vars(args).items() if k in names}
    values["sensitive"] = not args.no_sensitive
    cfg = ExperimentConfig(**values)
    DEFAULT_CONFIG_LIMITS.check_experiment(cfg, flags=True)
    return cfg


def reproduce(args) -> int:
    """``normlab reproduce --out DIR``: everything checked first (exit 2), then computed and written whole."""
    out = args.out
    try:
        try:
            cfg = _config_from_args(args)
            out = check_output_folder(args.out)
            executor = open_scheduler(args.scheduler) if args.scheduler is not None else None
        except (ValueError, TypeError, OSError) as e:
            say(e)
            return EXIT_USAGE
        try:
            return _run(args, cfg, out, executor)
        finally:
            if executor is not None:
                executor.close()
    except KeyboardInterrupt:
        word, code = stopped()
        say(f"{word}; {str(out)!r} is left as it was")
        return code


def _run(args, cfg: ExperimentConfig, out, executor=None) -> int:
    total = len(cfg.worlds) * len(cfg.teacher_labels()) * cfg.seeds * cfg.episodes * cfg.max_steps
    show = args.progress if args.progress is not None else (sys.stderr.isatty() and total >= 20_000)
    try:
        stage = output_stage(out)  # the temporary folder beside --out exists before any computing
    except (ValueError, TypeError, OSError) as e:
        say(e)
        return EXIT_USAGE
    try:
        with _figure_drawer(args) as drawer:  # a helper loads matplotlib while the runs train
            result = _compute(cfg, executor, show, total)
            paths = write_files(result, stage.path)
            if drawer is not None:
                drawer.draw(stage.path)  # from the folder's mean_curves.csv, as `normlab figure` does
        stage.commit()  # the complete folder moves into place as --out
    except BaseException as e:
        stage.discard()  # --out is untouched
        if isinstance(e, (ValueError, TypeError, OSError, FloatingPointError, MemoryError)):
            reason = e.strerror if isinstance(e, OSError) and e.strerror and e.filename is None else e
            say(f"failed ({type(e).__name__}): {reason}; {str(out)!r} is left as it was")
            return EXIT_FAILED
        raise
    print(json.dumps({"seconds": round(result.seconds, 1), "out": str(final_paths(paths, out)["curves"].parent)}))
    return 0


def _figure_drawer(args):
    """Who draws the pictures: a :class:`~normlab.commands.figure_process.FigureProcess` started now
    (which draws here when forking is not safe, beside a Dask client's threads say), or nobody."""
    if args.no_figure:
        import contextlib

        return contextlib.nullcontext(None)
    from .commands.figure_process import FigureProcess

    return FigureProcess()


def _compute(cfg: ExperimentConfig, executor, show: bool, total: int):
    """Figure 2's runs: as tasks on ``executor``, or in this process (a bar of the ``total`` steps if ``show``)."""
    if executor is not None:
        return _run_tasks(cfg, executor, show)
    bar = None
    if show:
        from tqdm import tqdm

        bar = tqdm(total=total, unit="step", desc="Figure 2 (upper bound)", file=sys.stderr)
    try:
        return run_figure2(cfg, progress=bar.update if bar is not None else None)
    finally:
        if bar is not None:
            bar.close()


def _run_tasks(cfg, executor, show: bool):
    from .sweeps.sweep import plan_tasks, run_experiment
    from .sweeps.sweep_config import SweepConfig

    bar = None
    if show:
        from .run.progress import TaskBar

        bar = TaskBar(plan_tasks(SweepConfig((cfg,), ())), 0, desc="Figure 2")
    try:
        return run_experiment(cfg, executor, on_task=bar)
    finally:
        if bar is not None:
            bar.close()


def _redraw(folder, out=None) -> dict:
    from .commands.figure_process import draw_here

    return draw_here(folder, out)


def figure(args) -> int:
    """``normlab figure DIR``: its mean_curves.csv and config.json checked first (one line, exit 2)."""
    try:
        paths = _redraw(args.folder, args.out)
    except (ValueError, OSError) as e:
        say(e, "figure")
        return EXIT_USAGE
    except KeyboardInterrupt:
        word, code = stopped()
        say(f"{word}; every picture is the old one or a whole new one", "figure")
        return code
    print(json.dumps({k: str(v) for k, v in paths.items()}))
    return 0


def main(argv=None) -> int:
    """Run one command; SIGTERM is handled as Ctrl-C while it runs (exit 143; see the module docstring).

    Both stops are noted before they raise, so one that Python drops (inside a ctypes callback)
    is raised again at the run's next step or before its results are committed
    (:mod:`normlab.commands.exit_status`).
    """
    Stop.terminated = False
    clear_stop()
    installed = {}
    for signum, handler in ((signal.SIGTERM, on_sigterm), (signal.SIGINT, on_sigint)):
        try:
            if signum == signal.SIGINT and signal.getsignal(signum) is not signal.default_int_handler:
                continue  # SIGINT ignored (a background job) or a caller's own handler: left alone
            installed[signum] = signal.signal(signum, handler)
        except (ValueError, OSError):  # not the main thread: the caller handles signals
            break
    try:
        with quiet_dropped_stop():
            code = _command(argv)
            if code == 0 and stop_noted():  # dropped after the last step's check: the results are whole
                word, code = stopped()
                say(f"{word} after its results were written")
            return code
    except KeyboardInterrupt:  # between a command's own handling and here (Ctrl-C while parsing, say)
        word, code = stopped()
        say(word)
        return code
    finally:
        for signum, previous in installed.items():
            signal.signal(signum, signal.SIG_DFL if previous is None else previous)
        clear_stop()


def _command(argv) -> int:
    try:
        args = build_parser().parse_args(argv)
    except UsageError as e:
        say(e)
        return EXIT_USAGE
    if args.command == "reproduce":
        return reproduce(args)
    if args.command == "study":
        return study(args)
    if args.command == "sweep":
        return sweep(args)
    if args.command == "figure":
        return figure(args)
    return EXIT_USAGE  # pragma: no cover - argparse enforces the sub-command


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

"""Command line: ``normlab reproduce``, ``normlab sweep``, ``normlab figure`` and ``normlab study`` (also ``python -m normlab ...``).

For ``normlab reproduce``:

Everything the command is given is checked before any computing (the flags, a ``--config``
file, the ``--out`` folder); a problem ends in one line on stderr and exit status 2, never a
traceback. The results are written into a temporary folder beside ``--out`` and moved into place
when complete (:func:`normlab.run.experiments.write_results`), so ``--out`` holds a whole run or is
left as it was, and a rerun into an earlier output folder leaves none of its files behind. An
interrupt (Ctrl-C) ends with one line and exit status 130; a failure while computing (say, an
update that overflows) with one line and exit status 1. Every count is bounded before anything
is planned (:class:`normlab.base.config_files.ConfigLimits`: ``--seeds``, ``--episodes`` x
``--max-steps``, the runs in all, ...), and the error names the flag and the limit.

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
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import sys
from dataclasses import fields
from pathlib import Path

from .run.experiments import (
    PAPER_MIXTURES,
    ExperimentConfig,
    check_output_folder,
    final_paths,
    output_stage,
    run_figure2,
    write_files,
)

__all__ = ["main", "build_parser", "EXIT_USAGE", "EXIT_FAILED", "EXIT_INTERRUPTED", "EXIT_TERMINATED"]

#: Exit status for bad flags, a bad config file or a bad output folder (nothing was computed).
EXIT_USAGE = 2
#: Exit status for a failure while computing or writing (nothing was written to --out).
EXIT_FAILED = 1
#: Exit status after Ctrl-C (nothing was written to --out), as shells report SIGINT.
EXIT_INTERRUPTED = 130
#: Exit status after SIGTERM, handled as Ctrl-C is (nothing was written to --out): 128 + 15.
EXIT_TERMINATED = 143


class _Stop:
    """Whether the KeyboardInterrupt being handled came from SIGTERM (see :func:`_on_sigterm`)."""

    terminated = False


def _on_sigterm(signum, frame) -> None:
    """SIGTERM goes the way of Ctrl-C: to SIGINT's handler (a block that holds Ctrl-C back holds it too)."""
    _Stop.terminated = True
    signal.signal(signal.SIGTERM, signal.SIG_IGN)  # one is enough: cleaning up is not interrupted again
    handler = signal.getsignal(signal.SIGINT)
    if callable(handler):
        handler(signal.SIGINT, frame)
    else:  # SIGINT ignored (a background job): stop all the same
        raise KeyboardInterrupt


def _stopped() -> tuple[str, int]:
    """The word and the exit status for the KeyboardInterrupt being handled."""
    return ("terminated", EXIT_TERMINATED) if _Stop.terminated else ("interrupted", EXIT_INTERRUPTED)


class _UsageError(Exception):
    """A bad command line: reported in one line."""


class _Parser(argparse.ArgumentParser):
    """argparse that reports a bad command line in one line (and no usage block)."""

    def error(self, message: str):
        raise _UsageError(f"{message} (see: {self.prog} --help)")


def _floats(text: str) -> tuple[float, ...]:
    try:
        return tuple(float(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from None


def _names(text: str) -> tuple[str, ...]:
    return tuple(x.strip() for x in text.split(",") if x.strip())


def _ints(text: str) -> tuple[int, ...]:
    try:
        return tuple(int(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated integers, got {text!r}") from None


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="normlab", description="normlab: learning norms from instruction and evaluation")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    rp = sub.add_parser("reproduce", help="rerun the paper's Figure 2 and write curves, summary and figure")
    d = ExperimentConfig()
    rp.add_argument("--worlds", type=_names, default=d.worlds, help="paper worlds (default 6x6,3x3)")
    rp.add_argument(
        "--mixtures", type=_floats, default=PAPER_MIXTURES, help="P(instruct) values (default the seven of Fig. 2)"
    )
    rp.add_argument("--no-sensitive", action="store_true", help="leave out the learner-sensitive teacher")
    rp.add_argument(
        "--teachers",
        type=_names,
        default=d.teachers,
        help="more registered teachers, comma-separated names (normlab/core/teacher_specs.py)",
    )
    rp.add_argument("--seeds", type=int, default=d.seeds)
    rp.add_argument("--seed", type=int, default=d.seed, help="base seed")
    rp.add_argument("--episodes", type=int, default=d.episodes)
    rp.add_argument("--max-steps", type=int, default=d.max_steps)
    rp.add_argument(
        "--preset",
        choices=("paper", "reference"),
        default=d.preset,
        help="paper (default) or the authors' scripts' choices",
    )
    rp.add_argument("--beta", type=float, default=d.beta)
    rp.add_argument("--gamma", type=float, default=d.gamma)
    rp.add_argument("--iterations", type=int, default=d.iterations)
    rp.add_argument("--learning-rate", type=float, default=d.learning_rate)
    rp.add_argument("--instruction-batch", type=int, default=d.instruction_batch)
    rp.add_argument("--instruction-steps", type=int, default=d.instruction_steps)
    rp.add_argument("--violating-features", type=_ints, default=d.violating_features, help="the context V (default 3)")
    rp.add_argument("--config", help="a config.json to rerun (other options are ignored)")
    rp.add_argument(
        "--out", required=True, help="output folder: new, or an earlier output folder (replaced as a whole)"
    )
    rp.add_argument("--no-figure", action="store_true", help="skip figure2.png/.pdf")
    rp.add_argument("--scheduler", help=_SCHEDULER_HELP)
    fg = sub.add_parser("figure", help="re-draw figure2.png/.pdf and abstraction.png from a results folder")
    fg.add_argument("folder", help="a folder written by `normlab reproduce` (mean_curves.csv, config.json)")
    fg.add_argument("--out", help="where to write the pictures (default: the folder)")
    for p in (rp, _sweep_parser(sub)):
        prog = p.add_mutually_exclusive_group()
        prog.add_argument("--progress", dest="progress", action="store_true", default=None, help="show a progress bar")
        prog.add_argument("--quiet", dest="progress", action="store_false", help="no progress bar")
    from .study import StudyConfig

    d = StudyConfig()
    st = sub.add_parser("study", help="analyse a folder of teaching sessions as the paper's human study (Sec. III-A)")
    st.add_argument("folder", help="folder of session files (.json, searched recursively; sub-folders are groups)")
    st.add_argument("--out", required=True, help="output folder: study.json, study.csv, sessions.csv, figures")
    st.add_argument("--figure2", help="Figure 2 results to compare with (default: results/fig2; 'none' to skip)")
    st.add_argument("--method", choices=("glm-cluster", "gee"), default=d.method, help="default glm-cluster")
    st.add_argument("--score-rate", type=float, default=d.score_rate, help="r of the accumulated score (0.25)")
    st.add_argument("--setback-threshold", type=float, default=d.setback_threshold, help="score of a setback (0.5)")
    st.add_argument("--include-single", action="store_true", help="keep one-strategy sessions in the regressions")
    st.add_argument("--no-figures", action="store_true", help="skip p_evaluate.png and tradeoff.png")
    return parser


_SCHEDULER_HELP = (
    "where tasks run: omitted in this process; 'local' or 'local:N' a local Dask cluster of N worker "
    "processes; tcp://HOST:PORT an existing Dask scheduler"
)


def _sweep_parser(sub):
    sw = sub.add_parser("sweep", help="run a grid of experiments as tasks (in-process or on Dask), resumable")
    sw.add_argument("config", help="a sweep config, YAML (.yaml/.yml) or JSON: base, grid, points, runs_per_task")
    sw.add_argument("--out", required=True, help="output folder: new, empty, or holding this same sweep (resumed)")
    sw.add_argument("--scheduler", help=_SCHEDULER_HELP)
    sw.add_argument(
        "--dry-run", action="store_true", help="print tasks and a calibrated CPU-time estimate; compute nothing"
    )
    sw.add_argument("--retries", type=int, default=2, help="attempts after a task raises (default 2)")
    sw.add_argument("--calibration-steps", type=int, default=20, help="steps of each calibration run (--dry-run)")
    sw.add_argument("--no-figure", action="store_true", help="skip grid.png")
    return sw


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


def _say(message, command: str = "reproduce") -> None:
    """One line on stderr (an OSError without its "[Errno n]" prefix)."""
    if isinstance(message, OSError) and message.strerror and message.filename is None:
        message = message.strerror
    print(f"normlab {command}: {' '.join(str(message).split())}", file=sys.stderr)


def reproduce(args) -> int:
    out = args.out
    try:
        try:
            cfg = _config_from_args(args)
            out = check_output_folder(args.out)
            executor = _executor(args.scheduler) if args.scheduler is not None else None
        except (ValueError, TypeError, OSError) as e:
            _say(e)
            return EXIT_USAGE
        try:
            return _run(args, cfg, out, executor)
        finally:
            if executor is not None:
                executor.close()
    except KeyboardInterrupt:
        word, code = _stopped()
        _say(f"{word}; {str(out)!r} is left as it was")
        return code


def _executor(scheduler, retries: int = 2):
    from .sweeps.cluster import check_scheduler, open_executor

    check_scheduler(scheduler)  # the address's form first, then connect (or start a local cluster)
    return open_executor(scheduler, retries)


def _run(args, cfg: ExperimentConfig, out, executor=None) -> int:
    total = len(cfg.worlds) * len(cfg.teacher_labels()) * cfg.seeds * cfg.episodes * cfg.max_steps
    show = args.progress if args.progress is not None else (sys.stderr.isatty() and total >= 20_000)
    try:
        stage = output_stage(out)  # the temporary folder beside --out exists before any computing
    except (ValueError, TypeError, OSError) as e:
        _say(e)
        return EXIT_USAGE
    bar = None
    try:
        if executor is not None:
            result = _run_tasks(cfg, executor, show)
        else:
            if show:
                from tqdm import tqdm

                bar = tqdm(total=total, unit="step", desc="Figure 2 (upper bound)", file=sys.stderr)
            try:
                result = run_figure2(cfg, progress=bar.update if bar is not None else None)
            finally:
                if bar is not None:
                    bar.close()
        paths = write_files(result, stage.path)
        if not args.no_figure:
            _redraw(stage.path)  # from the folder's mean_curves.csv, as `normlab figure` does
        stage.commit()  # the complete folder moves into place as --out
    except BaseException as e:
        stage.discard()  # --out is untouched
        if isinstance(e, (ValueError, TypeError, OSError, FloatingPointError, MemoryError)):
            reason = e.strerror if isinstance(e, OSError) and e.strerror and e.filename is None else e
            _say(f"failed ({type(e).__name__}): {reason}; {str(out)!r} is left as it was")
            return EXIT_FAILED
        raise
    print(json.dumps({"seconds": round(result.seconds, 1), "out": str(final_paths(paths, out)["curves"].parent)}))
    return 0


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


def sweep(args) -> int:
    """``normlab sweep CONFIG --out DIR``: check everything, then compute what is missing, store, write."""
    from .sweeps.sweep import TaskStore, plan_tasks, prepare_folder, run_sweep
    from .sweeps.sweep_config import load_sweep

    def say(message) -> None:
        _say(message, "sweep")

    reported: set[str] = set()

    def damaged(task, why: str) -> None:
        if task.key not in reported:  # checked again by run_sweep: one line per task
            reported.add(task.key)
            say(f"task {task.key}: {why}; {'it would be recomputed' if args.dry_run else 'recomputing'}")

    out, tasks, store = args.out, [], None
    try:
        try:
            from .base.checks import check_int

            check_int(args.retries, "--retries", 0, 100)
            check_int(args.calibration_steps, "--calibration-steps", 1, 10_000)
            if args.scheduler is not None:
                from .sweeps.cluster import check_scheduler

                check_scheduler(args.scheduler)
            config = load_sweep(args.config)
            prepare_folder(args.out, config, create=False)
        except (ValueError, TypeError, OSError) as e:
            say(e)
            return EXIT_USAGE
        store = TaskStore(Path(args.out) / "tasks", config.digest)
        if args.dry_run:
            return _dry_run(config, store, args, damaged)
        tasks = plan_tasks(config)  # bounded: load_sweep checked the counts against ConfigLimits
        stored = [t for t in tasks if store.stored(t, damaged)]
        try:
            needed = args.scheduler is not None and len(stored) < len(tasks)  # nothing to compute, no cluster
            executor = _executor(args.scheduler, args.retries) if needed else None
        except (ValueError, TypeError, OSError) as e:
            say(e)
            return EXIT_USAGE
        show = args.progress if args.progress is not None else sys.stderr.isatty()
        bar = None
        try:
            if show:
                from .run.progress import TaskBar

                bar = TaskBar(tasks, len(stored))
                bar.skip(stored)
            report = run_sweep(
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
                say(f"failed ({type(e).__name__}): {e}; {n} of {len(tasks)} tasks are stored in {str(out)!r}")
                return EXIT_FAILED
            raise
        finally:
            if bar is not None:
                bar.close()
            if executor is not None:
                executor.close()
    except KeyboardInterrupt:
        word, code = _stopped()
        if args.dry_run or not tasks:
            say(f"{word}; nothing was computed or written")
            return code
        n = sum(store.meta(t) is not None for t in tasks)
        say(f"{word}; {n} of {len(tasks)} tasks are stored in {str(out)!r}: run the same command to compute the rest")
        return code
    if len(report["platforms"]) > 1:
        say(
            f"note: the tasks ran on {len(report['platforms'])} kinds of CPU ({'; '.join(report['platforms'])}); "
            "numpy's and OpenBLAS's kernels may differ between them in the last bit (see timing.json)"
        )
    summary = {k: report[k] for k in ("tasks", "computed", "skipped")}
    print(json.dumps({**summary, "out": str(args.out), "grid": str(report["paths"]["grid"])}))
    return 0


def _dry_run(config, store, args, damaged) -> int:
    """The plan's counts and a calibrated CPU-time estimate, by arithmetic: the plan is never built."""
    import re

    from .run.cost import calibrate, estimate
    from .sweeps.sweep import task_at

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


def study(args) -> int:
    """``normlab study DIR --out OUT``: one line on stderr; exit 2 for bad input (nothing written), 1
    for a failure while writing (``--out`` left as it was: :func:`normlab.study.write_study` writes
    it whole) or when no session could be read, 130 after Ctrl-C and 143 after SIGTERM."""
    from pathlib import Path

    from .study import DEFAULT_FIGURE2, StudyConfig, analyse, check_study_folder, collect_sessions, write_study

    def fail(message, code: int = EXIT_USAGE) -> int:
        _say(message if str(message) else type(message).__name__, "study")
        return code

    folder, out = Path(args.folder), Path(args.out)
    if not folder.is_dir():
        return fail(f"no folder at {str(folder)!r}")
    try:
        check_study_folder(out)  # a file, or a folder normlab study did not write: refused before any work
    except (ValueError, TypeError, OSError) as e:
        return fail(e)
    figure2 = DEFAULT_FIGURE2 if args.figure2 is None else None if args.figure2 == "none" else Path(args.figure2)
    if args.figure2 not in (None, "none") and not (figure2 / "mean_curves.csv").is_file():
        return fail(f"--figure2 {args.figure2!r} has no mean_curves.csv (write it with normlab reproduce)")
    try:
        cfg = StudyConfig(
            score_rate=args.score_rate,
            setback_threshold=args.setback_threshold,
            method=args.method,
            include_single=args.include_single,
        )
        sessions, skipped = collect_sessions(folder, exclude=out)
        for s in skipped:
            print(f"normlab study: skipped {s.file}: {s.reason}", file=sys.stderr)
        result = analyse(sessions, cfg, figure2, skipped)
    except (ValueError, OSError) as e:
        return fail(e)
    except KeyboardInterrupt:  # Ctrl-C or SIGTERM while reading or analysing: nothing was written
        word, code = _stopped()
        return fail(word, code)
    try:
        write_study(result, out, figures=not args.no_figures)
    except KeyboardInterrupt:
        word, code = _stopped()
        return fail(f"{word}; {str(out)!r} is left as it was", code)
    except Exception as e:  # a full disk, a permission, an error while drawing: one line, --out as it was
        named = isinstance(e, OSError) and e.strerror and e.filename is None
        reason = e.strerror if named else str(e) or "no message"
        return fail(f"failed ({type(e).__name__}): {reason}; {str(out)!r} is left as it was", EXIT_FAILED)
    if not result.sessions:
        return fail(f"no session file could be read under {str(folder)!r} (reasons in {out / 'study.json'})", 1)
    share = result.share["share"]
    print(json.dumps({"sessions": len(result.sessions), "skipped": len(skipped), "share_both": share, "out": str(out)}))
    return 0


def _redraw(folder, out=None) -> dict:
    import matplotlib

    matplotlib.use("Agg")
    from .views.figures import redraw

    return redraw(folder, out)


def figure(args) -> int:
    """``normlab figure DIR``: its mean_curves.csv and config.json checked first (one line, exit 2)."""
    try:
        paths = _redraw(args.folder, args.out)
    except (ValueError, OSError) as e:
        _say(e, "figure")
        return EXIT_USAGE
    except KeyboardInterrupt:
        word, code = _stopped()
        _say(f"{word}; every picture is the old one or a whole new one", "figure")
        return code
    print(json.dumps({k: str(v) for k, v in paths.items()}))
    return 0


def main(argv=None) -> int:
    """Run one command; SIGTERM is handled as Ctrl-C while it runs (exit 143; see the module docstring)."""
    _Stop.terminated = False
    try:
        previous, installed = signal.signal(signal.SIGTERM, _on_sigterm), True
    except (ValueError, OSError):  # not the main thread: the caller handles signals
        previous, installed = None, False
    try:
        return _command(argv)
    except KeyboardInterrupt:  # between a command's own handling and here (Ctrl-C while parsing, say)
        word, code = _stopped()
        _say(word)
        return code
    finally:
        if installed:
            signal.signal(signal.SIGTERM, signal.SIG_DFL if previous is None else previous)


def _command(argv) -> int:
    try:
        args = build_parser().parse_args(argv)
    except _UsageError as e:
        _say(e)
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

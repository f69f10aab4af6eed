"""The command line's flags: :func:`build_parser`, an argparse parser that reports a bad command line in one line."""

from __future__ import annotations

import argparse

from ..run.experiments import PAPER_MIXTURES, ExperimentConfig

__all__ = ["build_parser", "UsageError", "Parser", "SCHEDULER_HELP"]

SCHEDULER_HELP = (
    "where tasks run: omitted in this process; 'local' or 'local:N' a local Dask cluster of N worker "
    "processes; tcp://HOST:PORT an existing Dask scheduler"
)


class UsageError(Exception):
    """A bad command line: reported in one line."""


class Parser(argparse.ArgumentParser):
    """argparse that reports a bad command line in one line (and no usage block)."""

    def error(self, message: str):
        raise UsageError(f"{message} (see: {self.prog} --help)")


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
    parser = Parser(prog="normlab", description="normlab: learning norms from instruction and evaluation")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    rp = _reproduce_parser(sub)
    fg = sub.add_parser("figure", help="re-draw figure2.png/.pdf and abstraction.png from a results folder")
    fg.add_argument("folder", help="a folder written by `normlab reproduce` (mean_curves.csv, config.json)")
    fg.add_argument("--out", help="where to write the pictures (default: the folder)")
    for p in (rp, _sweep_parser(sub)):
        prog = p.add_mutually_exclusive_group()
        prog.add_argument("--progress", dest="progress", action="store_true", default=None, help="show a progress bar")
        prog.add_argument("--quiet", dest="progress", action="store_false", help="no progress bar")
    _study_parser(sub)
    return parser


def _reproduce_parser(sub):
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
    rp.add_argument("--scheduler", help=SCHEDULER_HELP)
    return rp


def _sweep_parser(sub):
    sw = sub.add_parser("sweep", help="run a grid of experiments as tasks (in-process or on Dask), resumable")
    sw.add_argument("config", help="a sweep config, YAML (.yaml/.yml) or JSON: base, grid, points, runs_per_task")
    sw.add_argument("--out", required=True, help="output folder: new, empty, or holding this same sweep (resumed)")
    sw.add_argument("--scheduler", help=SCHEDULER_HELP)
    sw.add_argument(
        "--dry-run", action="store_true", help="print tasks and a calibrated CPU-time estimate; compute nothing"
    )
    sw.add_argument("--retries", type=int, default=2, help="attempts after a task raises (default 2)")
    sw.add_argument("--calibration-steps", type=int, default=20, help="steps of each calibration run (--dry-run)")
    sw.add_argument("--no-figure", action="store_true", help="skip grid.png")
    return sw


def _study_parser(sub):
    from ..study import StudyConfig

    d = StudyConfig()
    st = sub.add_parser("study", help="analyse a folder of teaching sessions as the paper's human study (Sec. III-A)")
    st.add_argument("folder", help="folder of session files (.json, searched recursively; sub-folders are groups)")
    st.add_argument("--out", required=True, help="output folder: study.json, study.csv, sessions.csv, figures")
    st.add_argument("--figure2", help="Figure 2 results to compare with (default: results/fig2; 'none' to skip)")
    st.add_argument("--method", choices=("glm-cluster", "gee"), default=d.method, help="default glm-cluster")
    st.add_argument("--score-rate", type=float, default=d.score_rate, help="r of the accumulated score (0.25)")
    st.add_argument("--setback-threshold", type=float, default=d.setback_threshold, help="score of a setback (0.5)")
    st.add_argument("--include-single", action="store_true", help="keep one-strategy sessions in the regressions")
    st.add_argument(
        "--people",
        default=",".join(d.people),
        help="whose steps are the person's, by source: person (default), scripted, teacher; comma-separated "
        "(--people scripted studies a synthetic class of scripted people, as the book's)",
    )
    st.add_argument(
        "--evidence-from",
        choices=("shown", "shown_or_moved"),
        default=d.evidence_from,
        help="which proposals are evidence: shown before the choice (default, the paper's), or also a move seen after",
    )
    st.add_argument(
        "--n-nodes",
        type=int,
        default=d.n_nodes,
        help=f"Gauss-Hermite nodes of the random-intercept model's likelihood (default {d.n_nodes}, at most 100)",
    )
    st.add_argument("--no-figures", action="store_true", help="skip p_evaluate.png and tradeoff.png")
    return st

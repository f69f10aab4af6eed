"""What the figures of a small run cost: drawing them in-process, and the whole command.

Prints JSON (and writes it to --out), for the run of

    normlab reproduce --preset reference --worlds 3x3 --mixtures 1 --seeds 1 --out DIR

- ``draw_and_write_in_process``: the run trained once in a fresh process, then the seconds of
  drawing and writing its pictures (``normlab.views.figures.redraw`` of its folder: figure2.png,
  figure2.pdf, abstraction.png), the first call and the median of --repeats more, wall and CPU;
  and per phase (``phases_*``, CPU seconds of each call summed over one redraw, the first and the
  median): ``import`` (matplotlib.pyplot and normlab.views.figures, in that fresh process),
  ``floors`` (the violation floors, planned on the first call only), ``figure`` (plot_figure2 and
  plot_abstraction, the floors' share taken out), ``layout`` (the constrained-layout pass, one a figure),
  ``measure`` (the tight bounding box and the smallest text), ``png`` and ``pdf`` (one draw and
  write each), ``other`` (the rest: reading mean_curves.csv, moving the files into place);
- ``whole_process``: the wall (and CPU) seconds of that command as a whole process, --repeats
  fresh subprocesses (median), and of the same with ``--no-figure`` (alternating): their
  difference is what the pictures cost a user. On a loaded machine the CPU seconds vary less.

With ``--baseline DIR`` the normlab of another checkout (e.g. the code before a change) is
measured in the same way, alternating with this one run by run, so that both see the same
load on a shared machine; ``--rounds N`` runs the in-process part N times per checkout,
alternating (medians over the rounds). Numbers only, no asserts.

    python benchmarks/bench_figures.py [--repeats 5] [--rounds 1] [--baseline /other/checkout] [--out results/bench/figures.json]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _timing import report

ROOT = Path(__file__).resolve().parents[1]
COMMAND = ["reproduce", "--preset", "reference", "--worlds", "3x3", "--mixtures", "1", "--seeds", "1"]


def _phase_clock(acc: dict):
    """Wrap the calls that make up a redraw so that each adds its CPU seconds to ``acc[phase]``.

    Only the outermost timed call of a phase counts (a layout pass inside a measurement is the
    measurement's); returns a function that undoes the wrapping.
    """
    from matplotlib.figure import Figure
    from matplotlib.layout_engine import ConstrainedLayoutEngine

    from normlab.views import figure_io, figures

    active = []
    undo = []

    def wrap(owner, name, phase_of):
        original = getattr(owner, name)

        def timed(*args, **kwargs):
            phase = phase_of(args, kwargs)
            if active:
                return original(*args, **kwargs)
            active.append(phase)
            t0 = time.process_time()
            try:
                return original(*args, **kwargs)
            finally:
                acc[phase] = acc.get(phase, 0.0) + time.process_time() - t0
                active.pop()

        setattr(owner, name, timed)
        undo.append((owner, name, original))

    def save_format(args, kwargs):
        fmt = kwargs.get("format") or Path(str(args[1])).suffix.lstrip(".")
        return "png" if fmt == "png" else "pdf"

    wrap(figures, "_floors", lambda a, k: "floors")
    wrap(ConstrainedLayoutEngine, "execute", lambda a, k: "layout")
    wrap(Figure, "get_tightbbox", lambda a, k: "measure")
    wrap(figure_io, "_drawn_font_size", lambda a, k: "measure")
    wrap(Figure, "savefig", save_format)

    def restore():
        for owner, name, original in reversed(undo):
            setattr(owner, name, original)

    return restore


def _timed_figures(acc: dict):
    """plot_figure2 and plot_abstraction timed as ``figure`` (less the floors planned inside)."""
    from normlab.views import figures

    originals = {name: getattr(figures, name) for name in ("plot_figure2", "plot_abstraction")}

    def wrapped(original):
        def timed(*args, **kwargs):
            floors0 = acc.get("floors", 0.0)
            t0 = time.process_time()
            try:
                return original(*args, **kwargs)
            finally:
                spent = time.process_time() - t0 - (acc.get("floors", 0.0) - floors0)
                acc["figure"] = acc.get("figure", 0.0) + spent

        return timed

    for name, original in originals.items():
        setattr(figures, name, wrapped(original))
    return lambda: [setattr(figures, name, original) for name, original in originals.items()]


PHASES = ("floors", "figure", "layout", "measure", "png", "pdf", "other")


def draw_in_process(repeats: int, tmp: Path) -> dict:
    """Seconds of ``redraw`` of a small run's folder (the run trained once, its files written once), per phase."""
    c0 = time.process_time()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    import_cpu = time.process_time() - c0
    c0 = time.process_time()
    from normlab.views.figures import redraw

    import_cpu = {
        "matplotlib.pyplot": round(import_cpu, 3),
        "normlab.views.figures": round(time.process_time() - c0, 3),
    }

    import normlab
    from normlab.run.experiments import ExperimentConfig, run_figure2, write_results

    cfg = ExperimentConfig(preset="reference", worlds=("3x3",), mixtures=(1.0,), seeds=1)
    folder = tmp / "run"
    write_results(run_figure2(cfg), folder)
    times, cpu, phases = [], [], []
    for i in range(repeats + 1):
        acc: dict = {}
        restore = [_phase_clock(acc), _timed_figures(acc)]
        t0, c0 = time.perf_counter(), time.process_time()
        redraw(folder, tmp / f"redraw{i}")
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
        for undo in reversed(restore):
            undo()
        acc["other"] = cpu[-1] - sum(acc.values())
        phases.append({k: acc.get(k, 0.0) for k in PHASES})
        plt.close("all")
    return {
        "normlab": str(Path(normlab.__file__).parent),
        "first_seconds": round(times[0], 3),
        "first_cpu_seconds": round(cpu[0], 3),
        "median_seconds": round(statistics.median(times[1:]), 3),
        "seconds": [round(t, 3) for t in times[1:]],
        "median_cpu_seconds": round(statistics.median(cpu[1:]), 3),
        "import_cpu_seconds": import_cpu,
        "phases_first_cpu_seconds": {k: round(v, 3) for k, v in phases[0].items()},
        "phases_median_cpu_seconds": {k: round(statistics.median(p[k] for p in phases[1:]), 3) for k in PHASES},
        "pictures": sorted(p.name for p in (tmp / "redraw0").iterdir()),
    }


def _env(checkout: Path) -> dict:
    return dict(os.environ, MPLBACKEND="Agg", PYTHONPATH=str(checkout))


def _draw_subprocess(checkout: Path, repeats: int) -> dict:
    cmd = [sys.executable, __file__, "--draw-only", "--repeats", str(repeats)]
    done = subprocess.run(cmd, env=_env(checkout), capture_output=True, text=True, timeout=1200)
    if done.returncode != 0:
        raise SystemExit(f"{checkout}: the in-process part failed: {done.stderr.strip()[-400:]}")
    return json.loads(done.stdout)


def _children_cpu() -> float:
    use = resource.getrusage(resource.RUSAGE_CHILDREN)
    return use.ru_utime + use.ru_stime


def _imported_normlab(checkout: Path, cwd: Path) -> str:
    """The folder of the normlab that ``python -m normlab`` imports with ``checkout``'s environment in ``cwd``."""
    code = "import normlab, pathlib; print(pathlib.Path(normlab.__file__).parent)"
    done = subprocess.run([sys.executable, "-c", code], env=_env(checkout), cwd=cwd, capture_output=True, text=True)
    return done.stdout.strip()


def _command_once(checkout: Path, out: Path, extra: list[str]) -> tuple[float, float, float]:
    """(wall seconds, CPU seconds, training seconds it printed) of one run of the command.

    It runs in the output's parent folder: ``python -m`` puts the working folder first on the
    path, so started in a checkout it would run that checkout's normlab, whatever PYTHONPATH says.
    """
    cmd = [sys.executable, "-m", "normlab", *COMMAND, *extra, "--out", str(out)]
    t0, c0 = time.perf_counter(), _children_cpu()
    done = subprocess.run(cmd, env=_env(checkout), cwd=out.parent, capture_output=True, text=True, timeout=1200)
    wall, cpu = time.perf_counter() - t0, _children_cpu() - c0
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({done.returncode}): {done.stderr.strip()}")
    return wall, cpu, json.loads(done.stdout)["seconds"]


def _draw_rounds(checkouts: dict[str, Path], repeats: int, rounds: int) -> dict:
    """The in-process part ``rounds`` times per checkout, alternating checkouts round by round (a
    shared host's speed drifts by tens of percent within minutes): each round a fresh subprocess;
    the medians and the first call are the medians over the rounds, each round's kept beside them,
    and the phases are the first round's."""
    runs = {name: [] for name in checkouts}
    for _ in range(rounds):
        for name, path in checkouts.items():
            runs[name].append(_draw_subprocess(path, repeats))
    res = {}
    for name, rs in runs.items():
        merged = dict(rs[0])
        if rounds > 1:
            for key in ("median_seconds", "median_cpu_seconds", "first_cpu_seconds"):
                merged[f"rounds_{key}"] = [r[key] for r in rs]
                merged[key] = round(statistics.median(merged[f"rounds_{key}"]), 3)
        res[name] = {"draw_and_write_in_process": merged}
    return res


def measure(checkouts: dict[str, Path], repeats: int, tmp: Path, rounds: int = 1) -> dict:
    """Both parts for every checkout, alternating checkouts (and with / without figures) run by run."""
    res = _draw_rounds(checkouts, repeats, rounds)
    keys = ("with_figures", "no_figure", "with_figures_cpu", "no_figure_cpu", "training_seconds")
    walls = {name: {k: [] for k in keys} for name in checkouts}
    for i in range(repeats):
        for name, path in checkouts.items():
            for kind, extra in (("with_figures", []), ("no_figure", ["--no-figure"])):
                wall, cpu, trained = _command_once(path, tmp / f"{name}-{kind}-{i}", extra)
                walls[name][kind].append(round(wall, 3))
                walls[name][f"{kind}_cpu"].append(round(cpu, 3))
                if kind == "with_figures":
                    walls[name]["training_seconds"].append(trained)
    for name, w in walls.items():
        with_fig, no_fig = statistics.median(w["with_figures"]), statistics.median(w["no_figure"])
        res[name]["whole_process"] = {
            "command": "normlab " + " ".join(COMMAND) + " --out DIR",
            "normlab": _imported_normlab(checkouts[name], tmp),
            "median_seconds": round(with_fig, 3),
            "median_seconds_no_figure": round(no_fig, 3),
            "figures_share_seconds": round(with_fig - no_fig, 3),
            "median_cpu_seconds": round(statistics.median(w["with_figures_cpu"]), 3),
            "median_cpu_seconds_no_figure": round(statistics.median(w["no_figure_cpu"]), 3),
            **w,
        }
    return res


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--rounds", type=int, default=1, help="in-process rounds per checkout, alternating")
    ap.add_argument("--baseline", type=Path, help="another checkout to measure alternately (e.g. before a change)")
    ap.add_argument("--out", default=None, help="also write the JSON here")
    ap.add_argument("--draw-only", action="store_true", help=argparse.SUPPRESS)  # the in-process part, in a child
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        if args.draw_only:
            print(json.dumps(draw_in_process(args.repeats, Path(tmp))))
            return
        checkouts = {"this": ROOT}
        if args.baseline is not None:
            checkouts["baseline"] = args.baseline.resolve()
        out = {
            "cpus": os.cpu_count(),
            "repeats": args.repeats,
            "rounds": args.rounds,
            "load_average_1min_before": round(os.getloadavg()[0], 2),
        }
        out.update(measure(checkouts, args.repeats, Path(tmp), args.rounds))
    out["load_average_1min_after"] = round(os.getloadavg()[0], 2)
    if args.baseline is not None:
        out["speedup"] = {
            f"{part}.{key}": round(out["baseline"][part][key] / out["this"][part][key], 2)
            for part, key in (
                ("draw_and_write_in_process", "median_seconds"),
                ("draw_and_write_in_process", "median_cpu_seconds"),
                ("draw_and_write_in_process", "first_cpu_seconds"),
                ("whole_process", "median_seconds"),
                ("whole_process", "median_cpu_seconds"),
            )
        }
    report(out, args.out)


if __name__ == "__main__":
    main()

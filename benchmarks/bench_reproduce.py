"""The small reproduce as a whole process, cold and warm (issue 20, item 3). Prints JSON.

    normlab reproduce --preset reference --worlds 3x3 --mixtures 1 --seeds 1 --out DIR

is run as a fresh subprocess (``python -m normlab``, with its files and figures), and timed
(wall seconds, and CPU seconds of the child, user + system):

- ``cold``: with a new, empty numba cache folder (``NUMBA_CACHE_DIR``), as a fresh clone's first
  run: every kernel the run calls is compiled;
- ``warm``: with a cache folder that an earlier run filled (numba's cache is keyed by the kernels'
  source file and this machine's CPU, so it serves later processes here, not another machine);
- ``phases`` (warm): one more run in-process with marks between its parts: the imports (numpy,
  normlab's command line, numba and the kernels), training and measuring (numba's first call
  loads the cached kernels), writing the files, importing the figure modules, drawing the figures
  (or, where a helper process draws them, waiting for it: its imports and warm-up ran during the
  training, on the other core).

With ``--baseline DIR`` the normlab of another checkout (e.g. main before a change) is run the same
way, alternating with this one run by run, so that both see the same load on a shared machine;
``ratio`` is baseline / this. The authors' scripts are not on this machine: their run of the same
command (132.7 s, recorded in issue 20) is quoted as a recorded figure, never measured here.
Numbers only, no asserts.

    python benchmarks/bench_reproduce.py [--repeats 3] [--baseline /other/checkout] [--out results/bench/reproduce.json]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _timing import host, load_average, report

ROOT = Path(__file__).resolve().parents[1]
COMMAND = ["reproduce", "--preset", "reference", "--worlds", "3x3", "--mixtures", "1", "--seeds", "1"]
#: The authors' scripts' run of COMMAND on this machine, as issue 20 recorded it (not measured here).
SCRIPTS_RECORDED_SECONDS = 132.7

PHASES = """
import sys, time
T0, C0 = time.perf_counter(), time.process_time()
marks = []

def mark(name):
    marks.append((name, time.perf_counter() - T0, time.process_time() - C0))

import numpy
mark("import numpy")
import normlab.cli as cli
mark("import normlab.cli")
from normlab.core import backend
backend._kernels()
mark("import numba and the kernels")
compute, write, redraw = cli._compute, cli.write_files, cli._redraw

def timed(fn, name):
    def call(*a, **k):
        out = fn(*a, **k)
        mark(name)
        return out
    return call

def draw(folder, out=None):
    import matplotlib
    matplotlib.use("Agg")
    from normlab.views import figures
    mark("import the figure modules")
    out = figures.redraw(folder, out)
    mark("draw and write the figures")
    return out

cli._compute, cli.write_files, cli._redraw = timed(compute, "train and measure"), timed(write, "write the files"), draw
try:  # a checkout whose pictures a helper process draws (normlab.commands.figure_process)
    from normlab.commands import figure_process
    figure_process.FigureProcess.draw = timed(figure_process.FigureProcess.draw, "wait for the helper's pictures")
except ImportError:
    pass
code = cli.main(sys.argv[2:] + ["--out", sys.argv[1]])
mark("the rest")
import json
rows, prev = {}, (0.0, 0.0)
for name, wall, cpu in marks:
    rows[name] = {"seconds": round(wall - prev[0], 3), "cpu_seconds": round(cpu - prev[1], 3)}
    prev = (wall, cpu)
print(json.dumps({"code": code, "phases": rows, "seconds": round(marks[-1][1], 3), "cpu_seconds": round(marks[-1][2], 3)}))
"""


def _env(checkout: Path, cache: Path) -> dict:
    return dict(os.environ, MPLBACKEND="Agg", PYTHONPATH=str(checkout), NUMBA_CACHE_DIR=str(cache))


def _children_cpu() -> float:
    use = resource.getrusage(resource.RUSAGE_CHILDREN)
    return use.ru_utime + use.ru_stime


def _run(args: list[str], env: dict, cwd: Path) -> tuple[float, float, str]:
    """(wall seconds, CPU seconds, stdout) of one child; it runs outside the checkouts (``python -m``
    would put a checkout's folder first on the path, whatever PYTHONPATH says)."""
    t0, c0 = time.perf_counter(), _children_cpu()
    done = subprocess.run([sys.executable, *args], env=env, cwd=cwd, capture_output=True, text=True, timeout=1800)
    wall, cpu = time.perf_counter() - t0, _children_cpu() - c0
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(args)} failed ({done.returncode}): {done.stderr.strip()[-800:]}")
    return wall, cpu, done.stdout


def _command(checkout: Path, cache: Path, out: Path) -> tuple[float, float, float]:
    wall, cpu, stdout = _run(["-m", "normlab", *COMMAND, "--out", str(out)], _env(checkout, cache), out.parent)
    return round(wall, 3), round(cpu, 3), json.loads(stdout.strip().splitlines()[-1])["seconds"]


def _imported_normlab(checkout: Path, cwd: Path) -> str:
    code = "import normlab, pathlib; print(pathlib.Path(normlab.__file__).parent)"
    return _run(["-c", code], _env(checkout, cwd / "unused-cache"), cwd)[2].strip()


def _summary(walls: list[float], cpus: list[float], trained: list[float]) -> dict:
    return {
        "median_seconds": round(statistics.median(walls), 3),
        "median_cpu_seconds": round(statistics.median(cpus), 3),
        "min_seconds": round(min(walls), 3),
        "seconds": walls,
        "cpu_seconds": cpus,
        "training_seconds_printed": trained,
    }


def measure(checkouts: dict[str, Path], repeats: int, tmp: Path) -> dict:
    """Cold and warm runs of every checkout, alternating checkouts run by run; then the phases (warm)."""
    runs = {name: {"cold": ([], [], []), "warm": ([], [], [])} for name in checkouts}
    warm_cache = {name: tmp / f"cache-{name}" for name in checkouts}
    for name, path in checkouts.items():  # fill each warm cache once (not timed)
        _command(path, warm_cache[name], tmp / f"{name}-fill")
    for i in range(repeats):
        for kind in ("cold", "warm"):
            for name, path in checkouts.items():
                cache = tmp / f"cache-{name}-cold-{i}" if kind == "cold" else warm_cache[name]
                wall, cpu, trained = _command(path, cache, tmp / f"{name}-{kind}-{i}")
                for store, value in zip(runs[name][kind], (wall, cpu, trained)):
                    store.append(value)
    res = {}
    for name, path in checkouts.items():
        out = tmp / f"{name}-phases"
        _, _, stdout = _run(["-c", PHASES, str(out), *COMMAND], _env(path, warm_cache[name]), tmp)
        res[name] = {
            "normlab": _imported_normlab(path, tmp),
            "cold": _summary(*runs[name]["cold"]),
            "warm": _summary(*runs[name]["warm"]),
            "phases_warm": json.loads(stdout.strip().splitlines()[-1]),
        }
    return res


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--baseline", type=Path, help="another checkout to measure alternately (e.g. before a change)")
    ap.add_argument("--out", default=None, help="also write the JSON here")
    args = ap.parse_args()
    if args.repeats < 1:
        raise SystemExit(f"--repeats must be at least 1, got {args.repeats}")
    checkouts = {"this": ROOT}
    if args.baseline is not None:
        if not (args.baseline / "normlab" / "__init__.py").is_file():
            raise SystemExit(f"--baseline {str(args.baseline)!r} holds no normlab/__init__.py")
        checkouts["baseline"] = args.baseline.resolve()
    out = {
        "command": "normlab " + " ".join(COMMAND) + " --out DIR",
        "machine": host(),
        "python": platform.python_version(),
        "repeats": args.repeats,
        "load_average_before": load_average(),
    }
    with tempfile.TemporaryDirectory() as tmp:
        out.update(measure(checkouts, args.repeats, Path(tmp)))
    out["load_average_after"] = load_average()
    this = out["this"]
    out["scripts_recorded_seconds"] = SCRIPTS_RECORDED_SECONDS
    out["scripts_recorded_over_this"] = {
        kind: round(SCRIPTS_RECORDED_SECONDS / this[kind]["median_seconds"], 1) for kind in ("cold", "warm")
    }
    if args.baseline is not None:
        out["ratio_baseline_over_this"] = {
            f"{kind}.{key}": round(out["baseline"][kind][key] / this[kind][key], 2)
            for kind in ("cold", "warm")
            for key in ("median_seconds", "median_cpu_seconds")
        }
    report(out, args.out)


if __name__ == "__main__":
    main()

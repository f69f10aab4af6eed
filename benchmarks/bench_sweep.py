"""A sweep on a local Dask cluster of 1 and 2 workers, and what a study of 30x30 worlds would cost.

Prints JSON (and writes it to --out): the wall time of one sweep (6x6, three teachers, a few
seeds) in-process and on LocalClusters of 1 and 2 single-threaded worker processes (cluster start
excluded, files checked equal; each cluster size tried twice, alternating, and the fastest kept,
as the machine is shared), the CPU seconds per run-step the tasks measured, the calibration
of :mod:`normlab.run.cost` on the 6x6 and on the 30x30 rooms world, and the projection of a study of
10,000 runs of 30x30 worlds (20 episodes of 100 steps) onto N machines:

    wall = max(R T c / (N k e), ceil(R / (N k)) T c / e)

R runs, T steps a run (at most episodes x max_steps), c CPU seconds a run-step at 30x30
(p c_I + (1 - p) c_E, measured), N machines of k cores, e the parallel efficiency measured here: the share of
a single worker's wall time spent in tasks, times the speed-up of 2 workers over 1 divided by the
cores the machine actually gave at the time (measured just before with two pure-Python loops:
this 2-core machine is shared, and often gives one core's worth).

    python benchmarks/bench_sweep.py [--seeds 8] [--episodes 5] [--out results/bench/sweep.json]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _timing import machine, report  # noqa: E402

from normlab.run.cost import calibrate, estimate, project  # noqa: E402
from normlab.run.experiments import ExperimentConfig  # noqa: E402
from normlab.sweeps.cluster import open_executor  # noqa: E402
from normlab.sweeps.sweep import run_sweep  # noqa: E402
from normlab.sweeps.sweep_config import sweep_from_dict  # noqa: E402


def _files(folder: Path) -> dict:
    out = {}
    for root, dirs, names in os.walk(folder):
        dirs[:] = [d for d in dirs if d != "tasks"]
        for n in names:
            if n != "timing.json":
                out[os.path.relpath(os.path.join(root, n), folder)] = Path(root, n).read_bytes()
    return out


def _burn(n: int = 20_000_000) -> float:
    t0 = time.perf_counter()
    s = 0
    for i in range(n):
        s += i
    return time.perf_counter() - t0


def available_cores() -> float:
    """Cores this machine gives us now: 2 x (one pure-Python loop alone) / (two side by side)."""
    import multiprocessing as mp

    alone = _burn()
    with mp.get_context("spawn").Pool(2) as pool:
        pool.map(_burn, [1000, 1000])  # start both processes before timing
        t0 = time.perf_counter()
        pool.map(_burn, [20_000_000, 20_000_000])
        both = time.perf_counter() - t0
    return round(2 * alone / both, 2)


def _sweep(spec: dict, scheduler, tmp: Path, name: str) -> dict:
    start = time.perf_counter()
    executor = open_executor(scheduler)
    started = time.perf_counter() - start
    try:
        t0 = time.perf_counter()
        report = run_sweep(sweep_from_dict(spec), tmp / name, executor, figure=False)
        wall = time.perf_counter() - t0
    finally:
        executor.close()
    timing = json.loads((tmp / name / "timing.json").read_text())
    return {
        "scheduler": scheduler or "in-process",
        "tasks": report["tasks"],
        "wall_seconds": round(wall, 2),
        "cluster_start_seconds": round(started, 2),
        "task_cpu_seconds": timing["cpu_seconds"],
        "run_steps": timing["run_steps"],
        "cpu_ms_per_run_step": timing["per_world"],
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=8)
    ap.add_argument("--episodes", type=int, default=5)
    ap.add_argument("--repeats", type=int, default=2, help="tries of each cluster size (the fastest is kept)")
    ap.add_argument("--out", default="results/bench/sweep.json")
    args = ap.parse_args()
    spec = {
        "base": {"worlds": ["6x6"], "episodes": args.episodes, "seeds": args.seeds},
        "grid": {"teacher": [1, 0.5, 0]},
        "runs_per_task": 2,
    }
    out = {"machine": machine(), "sweep": spec, "load_average_1min_before": round(os.getloadavg()[0], 2)}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        runs = {}
        # alternate 1 and 2 workers and keep each one's fastest: the machine is shared with others
        order = [("in_process", None)] + [("local_1", "local:1"), ("local_2", "local:2")] * args.repeats
        for j, (name, scheduler) in enumerate(order):
            cores = available_cores()
            got = _sweep(spec, scheduler, tmp, f"{name}_{j}")
            got["available_cores_before"] = cores
            got["load_average_1min_after"] = round(os.getloadavg()[0], 2)
            print(name, got["wall_seconds"], cores, got["load_average_1min_after"], file=sys.stderr)
            runs.setdefault(name, []).append(got)
        folders = [tmp / f"{name}_{j}" for j, (name, _) in enumerate(order)]
        same = all(_files(f) == _files(folders[0]) for f in folders[1:])
    best = {name: min(tries, key=lambda r: r["wall_seconds"]) for name, tries in runs.items()}
    out["walls"] = {name: [r["wall_seconds"] for r in tries] for name, tries in runs.items()}
    runs = best
    out["runs"] = runs
    out["files_identical"] = same
    speedup = runs["local_1"]["wall_seconds"] / runs["local_2"]["wall_seconds"]
    out["speedup_2_over_1_workers"] = round(speedup, 2)
    # what the machine gave when 2 workers ran (others share its 2 cores), and how much of it we used
    cores = min(2.0, runs["local_2"]["available_cores_before"])
    out["speedup_over_available_cores"] = round(speedup / cores, 2)
    # e for the projection: a worker's busy share (task CPU / wall with 1 worker: Dask's overhead),
    # times the 2-worker speed-up over the cores the machine gave (capped at 1)
    overhead = min(1.0, runs["local_1"]["task_cpu_seconds"] / runs["local_1"]["wall_seconds"])
    efficiency = overhead * min(1.0, speedup / cores)
    out["parallel_efficiency"] = round(efficiency, 2)

    sweep = sweep_from_dict(spec)  # what --dry-run would have said, against what the tasks measured
    guess = estimate(sweep, calibrate(sweep.points, steps=20))
    out["dry_run_estimate"] = {
        "cpu_seconds_estimate": guess["cpu_seconds_estimate"],
        "run_steps_at_most": guess["run_steps_at_most"],
        "measured_task_cpu_seconds_1_worker": runs["local_1"]["task_cpu_seconds"],
        "measured_run_steps": runs["local_1"]["run_steps"],
    }
    costs = calibrate([ExperimentConfig(worlds=("6x6", "rooms-30x30"))], steps=20)
    cal = {
        c.world: {"instruction_step_ms": 1e3 * c.instruction_seconds, "evaluation_step_ms": 1e3 * c.evaluation_seconds}
        for c in costs.values()
    }
    out["calibration_one_core"] = {w: {k: round(v, 3) for k, v in d.items()} for w, d in cal.items()}
    big = cal["rooms-30x30"]
    p = 0.5  # a study of mixtures: as many instructions as evaluations
    c = (p * big["instruction_step_ms"] + (1 - p) * big["evaluation_step_ms"]) / 1e3
    runs_, steps = 10_000, 20 * 100
    out["projection"] = {
        "study": f"{runs_} runs of rooms-30x30, 20 episodes x 100 steps (an upper bound: {steps} steps a run), P(instruct) = {p}",
        "formula": "wall = max(R T c / (N k e), ceil(R / (N k)) T c / e)",
        "inputs": {"R": runs_, "T": steps, "c_seconds": round(c, 4), "e": round(efficiency, 2)},
        "machines": [
            project(runs_, steps, c, n, k, efficiency) for n, k in ((1, 2), (1, 32), (10, 32), (100, 32), (400, 32))
        ],
    }
    report(out, args.out)


if __name__ == "__main__":
    main()

"""Wall time of the whole Figure 2 at the paper's hyperparameters (prints JSON).

    python benchmarks/bench_figure2.py [--seeds 10] [--episodes 20] [--out DIR] [--json FILE]

In this process: ``run_figure2`` of the config, its wall and CPU seconds, and the share of the
fast kernels (``kernels``: seconds in each kernel call, by kernel, and the batch sizes they saw).

With ``--baseline DIR``, each checkout (this one and DIR, e.g. main before a change) trains the
same config in a fresh subprocess, alternating run by run for ``--repeats`` rounds, so that both
see the same load on a shared machine; ``ratio`` is baseline / this (medians). A reduced config
(say ``--seeds 1 --episodes 5``) keeps such a comparison short. Numbers only, no asserts.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _timing import load_average, machine, report  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
KERNELS = (
    "plan_batch",
    "goal_success_batch",
    "instruction_update_batch",
    "evaluation_update_batch",
    "violation_batch",
)


def _clock_kernels(calls: dict) -> None:
    """Wrap the batch kernels (and their serial twins, where this checkout has them) to time every call."""
    from normlab.core import kernels

    for base in KERNELS:
        for name in (base, base + "_serial"):
            original = getattr(kernels, name, None)
            if original is None:
                continue
            calls[name] = []

            def timed(*args, _f=original, _log=calls[name]):
                t0 = time.perf_counter()
                out = _f(*args)
                _log.append((time.perf_counter() - t0, int(args[0].shape[0])))
                return out

            setattr(kernels, name, timed)


def run_here(seeds: int, episodes: int, out: str | None, clock: bool) -> dict:
    import normlab
    from normlab.run.experiments import ExperimentConfig, run_figure2, write_results

    calls: dict = {}
    if clock:
        _clock_kernels(calls)
    cfg = ExperimentConfig(seeds=seeds, episodes=episodes)
    t0, c0 = time.perf_counter(), time.process_time()
    result = run_figure2(cfg)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    if out:
        write_results(result, out)
    res = {
        "normlab": str(Path(normlab.__file__).parent),
        "wall_seconds": round(wall, 1),
        "cpu_seconds": round(cpu, 1),
        "run_steps": sum(r.n_steps for c in result.conditions for r in c.runs),
        "runs": sum(len(c.runs) for c in result.conditions),
    }
    if clock:
        res["kernels"] = {
            name: {
                "calls": len(log),
                "seconds": round(sum(t for t, _ in log), 2),
                "median_ms": round(1e3 * statistics.median(t for t, _ in log), 3),
                "median_batch": statistics.median(b for _, b in log),
            }
            for name, log in calls.items()
            if log
        }
        res["kernel_seconds"] = round(sum(v["seconds"] for v in res["kernels"].values()), 1)
    return res


def _children_cpu() -> float:
    use = resource.getrusage(resource.RUSAGE_CHILDREN)
    return use.ru_utime + use.ru_stime


def alternate(checkouts: dict[str, Path], seeds: int, episodes: int, repeats: int) -> dict:
    """Each checkout's run in a fresh subprocess, alternating; wall and CPU seconds of the training."""

    def child(path: Path, seeds: int, episodes: int) -> dict:
        cmd = [sys.executable, __file__, "--child", "--seeds", str(seeds), "--episodes", str(episodes)]
        env = dict(os.environ, PYTHONPATH=str(path), MPLBACKEND="Agg")
        c0 = _children_cpu()
        done = subprocess.run(cmd, env=env, cwd="/", capture_output=True, text=True, timeout=7200)
        if done.returncode != 0:
            raise SystemExit(f"{path}: the run failed: {done.stderr.strip()[-800:]}")
        return dict(json.loads(done.stdout), process_cpu_seconds=round(_children_cpu() - c0, 1))

    for path in checkouts.values():  # untimed: compiles (or loads) each checkout's kernels into its numba cache
        child(path, 1, 1)
    runs = {name: [] for name in checkouts}
    for _ in range(repeats):
        for name, path in checkouts.items():
            runs[name].append(child(path, seeds, episodes))
    out = {}
    for name, rs in runs.items():
        out[name] = {
            "checkout": str(checkouts[name]),
            "median_wall_seconds": statistics.median(r["wall_seconds"] for r in rs),
            "median_cpu_seconds": statistics.median(r["cpu_seconds"] for r in rs),
            "wall_seconds": [r["wall_seconds"] for r in rs],
            "cpu_seconds": [r["cpu_seconds"] for r in rs],
            "run_steps": rs[0]["run_steps"],
        }
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--out", default=None, help="write the run's result files here (this checkout only)")
    ap.add_argument("--json", default=None, help="also write the JSON here")
    ap.add_argument("--baseline", type=Path, help="another checkout to run alternately (e.g. before a change)")
    ap.add_argument("--repeats", type=int, default=2, help="rounds of the alternating runs (with --baseline)")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)  # one run, no kernel clocks
    args = ap.parse_args()
    if args.child:
        print(json.dumps(run_here(args.seeds, args.episodes, None, clock=False)))
        return
    sys.path.insert(
        0, str(ROOT)
    )  # this checkout's normlab, whatever is installed (the children get theirs by PYTHONPATH)
    out = {"machine": machine(), "seeds": args.seeds, "episodes": args.episodes}
    out["load_average_before"] = load_average()
    if args.baseline is None:
        out.update(run_here(args.seeds, args.episodes, args.out, clock=True))
    else:
        if not (args.baseline / "normlab" / "__init__.py").is_file():
            raise SystemExit(f"--baseline {str(args.baseline)!r} holds no normlab/__init__.py")
        res = alternate({"this": ROOT, "baseline": args.baseline.resolve()}, args.seeds, args.episodes, args.repeats)
        out.update(res)
        out["ratio_baseline_over_this"] = {
            key: round(res["baseline"][key] / res["this"][key], 2)
            for key in ("median_wall_seconds", "median_cpu_seconds")
        }
    out["load_average_after"] = load_average()
    report(out, args.json)


if __name__ == "__main__":
    main()

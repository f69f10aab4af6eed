"""How the cost of a training step grows with grid size and with batch size.

Prints JSON: milliseconds per instruction update (100 gradient steps through 50
sweeps, batch of 100 buffered pairs) per run, for square grids from 6x6 to 30x30
(one run), and for the 6x6 with batches of 1..160 runs (one kernel call).

    python benchmarks/bench_scaling.py [--sizes 6,12,18,24,30] [--batches 1,10,40,80,160]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _timing import machine, measure  # noqa: E402

import normlab as nl  # noqa: E402
from normlab import kernels  # noqa: E402


def grid(n: int, rng) -> nl.GridWorld:
    """An n x n world of the paper's kind: its 3x3 map blown up, goal and V kept."""
    reps = max(1, n // 3)
    fmap = np.kron(nl.PAPER_MAPS["3x3"], np.ones((reps, reps), dtype=np.int64))[:n, :n]
    return nl.GridWorld(fmap, n_features=5, name=f"{n}x{n}")


def update_cost(world, n_runs: int, rng, repeats: int) -> dict:
    w = rng.normal(size=(n_runs, world.n_features)) * 0.1
    states = rng.integers(world.n_states, size=(n_runs, 100))
    actions = rng.integers(world.n_actions, size=(n_runs, 100))
    counts = np.full(n_runs, 100)
    active = np.ones(n_runs, dtype=np.bool_)
    phi, nxt = world.features_np, world.next_states

    def call():
        kernels.instruction_update_batch(w.copy(), active, states, actions, counts, phi, nxt, 10.0, 0.9, 50, 1e-3, 100)

    t = measure(call, repeats, warmup=1)
    t["ms_per_run"] = round(t["median_ms"] / n_runs, 3)
    return t


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="6,12,18,24,30")
    ap.add_argument("--batches", default="1,10,40,80,160")
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    out = {"machine": machine(), "what": "one instruction update (100 steps x 50 sweeps)"}
    out["grid_size"] = {
        f"{n}x{n}": update_cost(grid(n, rng), 1, rng, args.repeats) for n in map(int, args.sizes.split(","))
    }
    w6 = nl.paper_world("6x6")
    out["batch_size_6x6"] = {str(b): update_cost(w6, b, rng, args.repeats) for b in map(int, args.batches.split(","))}
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()

"""Latency of planning and of one learner update (what a widget click costs).

Prints JSON: the planner per call for one run and for a batch of 140 runs (torch
reference and fast kernel), and one instruction / one evaluation update for a
single 6x6 run at paper hyperparameters, with an empty and a full (100) buffer.

    python benchmarks/bench_updates.py [--repeats N]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).parent))
from _timing import machine, measure  # noqa: E402

import normlab as nl  # noqa: E402
from normlab.core.learning import fast_plan  # noqa: E402


def time_updates(world, backend: str, s: int, a: int, reps: int, rng) -> dict:
    """One instruction (empty / full buffer) and one evaluation update of a single run."""
    learner = nl.Learner(world, backend=backend)

    def first_instruction():
        learner.reset()
        learner.instruct(s, a)

    res = {f"instruction_{backend}_buffer_1": measure(first_instruction, reps)}
    full = nl.Learner(world, backend=backend)
    n_fill = 100 if backend == "fast" else 10  # the torch reference is slow: a partial buffer
    for _ in range(n_fill):
        full.instruct(int(rng.integers(world.n_states)), int(rng.integers(world.n_actions)))
    res[f"instruction_{backend}_buffer_{n_fill}"] = measure(lambda: full.instruct(s, a), reps)
    res[f"evaluation_{backend}"] = measure(lambda: full.evaluate(s, a, 0.5), reps)
    return res


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=30)
    args = ap.parse_args()
    world = nl.paper_world("6x6")
    rng = np.random.default_rng(0)
    w1 = rng.normal(size=(1, 5))
    w140 = rng.normal(size=(140, 5))
    out = {"machine": machine(), "world": "6x6", "beta": 10, "gamma": 0.9, "iterations": 50}

    with torch.no_grad():
        out["plan_torch_1"] = measure(lambda: nl.soft_value_iteration(world, torch.from_numpy(w1[0])), args.repeats)
        out["plan_torch_140"] = measure(lambda: nl.soft_value_iteration(world, torch.from_numpy(w140)), args.repeats)
    out["plan_fast_1"] = measure(lambda: fast_plan(world, w1, 10.0, 0.9, 50), args.repeats)
    out["plan_fast_140"] = measure(lambda: fast_plan(world, w140, 10.0, 0.9, 50), args.repeats)

    s, a = world.state(5, 0), int(nl.Action.UP)
    for backend, reps in (("fast", args.repeats), ("torch", max(3, args.repeats // 6))):
        out.update(time_updates(world, backend, s, a, reps, rng))
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()

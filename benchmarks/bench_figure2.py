"""Wall time of the whole Figure 2 at the paper's hyperparameters (prints JSON).

python benchmarks/bench_figure2.py [--seeds 10] [--episodes 20] [--out DIR]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _timing import machine  # noqa: E402

from normlab.run.experiments import ExperimentConfig, run_figure2, write_results  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    cfg = ExperimentConfig(seeds=args.seeds, episodes=args.episodes)
    t0 = time.perf_counter()
    result = run_figure2(cfg)
    wall = time.perf_counter() - t0
    if args.out:
        write_results(result, args.out)
    steps = sum(r.n_steps for c in result.conditions for r in c.runs)
    print(
        json.dumps(
            {
                "machine": machine(),
                "wall_seconds": round(wall, 1),
                "run_steps": steps,
                "runs": sum(len(c.runs) for c in result.conditions),
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()

"""Start-up: what a user waits before normlab does anything (issue 20, item 1).

Prints JSON (and writes it to --out): the median wall time, in fresh interpreters, of

- ``python -c pass`` (the interpreter alone),
- ``python -c "import torch"`` (the yardstick: what ``import normlab`` cost while it imported torch),
- ``python -c "import normlab"`` and ``python -m normlab --help``,

each process timed whole, from its start to its exit, ``--repeats`` times (after one warm-up run
of each, so that the OS file cache and numba's kernel cache are warm), the commands taking turns
so that a busy moment of this shared machine falls on all of them alike. With ``--baseline DIR``
the two normlab commands are also timed on the normlab of another checkout (for instance the code
before a change), in the same turns, and the ratios before / after are reported.

    python benchmarks/bench_startup.py [--repeats 5] [--baseline /path/to/checkout] [--out results/bench/startup.json]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _timing import machine, report  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
COMMANDS = {
    "python_bare": ["-c", "pass"],
    "import_torch": ["-c", "import torch"],
    "import_normlab": ["-c", "import normlab"],
    "normlab_help": ["-m", "normlab", "--help"],
}
NORMLAB = ("import_normlab", "normlab_help")


def wall(args: list[str], root: Path) -> float:
    """Seconds from starting ``python args`` (its normlab from ``root``) to its exit."""
    env = dict(os.environ, PYTHONPATH=str(root))
    t0 = time.perf_counter()
    subprocess.run([sys.executable, *args], env=env, cwd=root, check=True, capture_output=True, timeout=300)
    return time.perf_counter() - t0


def summary(times: list[float]) -> dict:
    return {
        "median_s": round(float(np.median(times)), 3),
        "min_s": round(min(times), 3),
        "runs_s": [round(t, 3) for t in times],
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument(
        "--baseline", type=Path, help="another checkout whose normlab is timed alike (e.g. before a change)"
    )
    ap.add_argument("--out", default="results/bench/startup.json")
    args = ap.parse_args()
    load_before = round(os.getloadavg()[0], 2)
    jobs = [(name, cmd, ROOT) for name, cmd in COMMANDS.items()]
    if args.baseline is not None:
        jobs += [(f"baseline_{name}", COMMANDS[name], args.baseline.resolve()) for name in NORMLAB]
    for _, cmd, root in jobs:  # warm-up: file cache, numba's cache, .pyc files
        wall(cmd, root)
    times: dict[str, list[float]] = {name: [] for name, _, _ in jobs}
    for _ in range(args.repeats):
        for name, cmd, root in jobs:
            times[name].append(wall(cmd, root))
    out = {
        "machine": machine(),
        "python": sys.executable,
        "load_average_1min_before": load_before,
        "load_average_1min_after": round(os.getloadavg()[0], 2),
        "repeats": args.repeats,
        "normlab": str(ROOT),
        "baseline": str(args.baseline.resolve()) if args.baseline is not None else None,
        "wall": {name: summary(t) for name, t in times.items()},
    }
    med = {name: float(np.median(t)) for name, t in times.items()}
    out["over_import_torch"] = {
        name: round(med[name] / med["import_torch"], 2) for name in med if name != "import_torch"
    }
    if args.baseline is not None:
        out["speedup_over_baseline"] = {name: round(med[f"baseline_{name}"] / med[name], 2) for name in NORMLAB}
    report(out, args.out)


if __name__ == "__main__":
    main()

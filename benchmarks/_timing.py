"""Small timing helpers shared by the benchmark scripts (they print JSON; no asserts)."""

from __future__ import annotations

import json
import os
import platform
import time
from pathlib import Path

import numpy as np


def measure(fn, repeats: int, warmup: int = 2) -> dict:
    """Median, p90 and min wall time of ``fn()`` in milliseconds."""
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1e3)
    t = np.array(times)
    return {
        "median_ms": round(float(np.median(t)), 3),
        "p90_ms": round(float(np.percentile(t, 90)), 3),
        "min_ms": round(float(t.min()), 3),
        "repeats": repeats,
    }


def machine() -> dict:
    import numba
    import torch

    return {
        "cpus": os.cpu_count(),
        "python": platform.python_version(),
        "torch": torch.__version__,
        "numba": numba.__version__,
        "numba_threads": numba.get_num_threads(),
        "torch_threads": torch.get_num_threads(),
    }


def host() -> dict:
    """The machine the numbers were measured on: its CPU model, architecture and CPU count."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"cpu": cpu, "arch": platform.machine(), "cpus": os.cpu_count()}


def load_average() -> list[float]:
    """The machine's load averages over 1, 5 and 15 minutes, to 2 decimals (recorded beside the numbers)."""
    return [round(x, 2) for x in os.getloadavg()]


def report(out: dict, path=None) -> None:
    """Print ``out`` as JSON and, if ``path`` is given, write it there too (its folder created)."""
    text = json.dumps(out, indent=2)
    print(text)
    if path:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        Path(path).write_text(text + "\n")

"""Small timing helpers shared by the benchmark scripts (they print JSON; no asserts)."""

from __future__ import annotations

import os
import platform
import time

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

"""Click latency of the teaching panel: from a button's click handler to the updated view.

6x6 world, paper hyperparameters (LearnerConfig()). A warm-up compiles the
numba kernels first. Prints JSON: median and p90 in milliseconds per kind of click.

    .venv/bin/python benchmarks/bench_click.py [--clicks 60]
"""

from __future__ import annotations

import argparse
import json
import platform
import time

import numpy as np

import normlab as nl
from normlab.teach.session import TeachingSession
from normlab.views.ui import TeachingPanel


def measure(panel: TeachingPanel, button, n: int) -> list[float]:
    out = []
    for _ in range(n):
        t0 = time.perf_counter()
        button.click()  # handler: controller call + re-draw of every SVG
        out.append(1000 * (time.perf_counter() - t0))
        if "not done" in panel.status.value:
            raise RuntimeError(panel.status.value)
    return out


def summary(ms: list[float]) -> dict:
    a = np.asarray(ms)
    return {"n": len(a), "median_ms": round(float(np.median(a)), 2), "p90_ms": round(float(np.percentile(a, 90)), 2)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--clicks", type=int, default=60, help="clicks per kind")
    args = ap.parse_args()
    warm = TeachingPanel(TeachingSession("6x6", config=nl.LearnerConfig()))
    warm.instruct_buttons[nl.Action.UP].click()
    warm.evaluate_buttons[1].click()  # numba kernels are compiled now

    results = {}
    for name, pick in (
        ("instruct", lambda p: p.instruct_buttons[nl.Action.UP]),
        ("evaluate", lambda p: p.evaluate_buttons[1]),
    ):
        panel = TeachingPanel(TeachingSession("6x6", config=nl.LearnerConfig(), seed=1))
        panel.session.run_teacher(100, p_instruct=0.5)  # a session under way: a full buffer and long curves
        panel.refresh()
        results[name] = summary(measure(panel, pick(panel), args.clicks))
    panel = TeachingPanel(TeachingSession("6x6", teach_on="rooms", config=nl.LearnerConfig(), seed=1))
    results["instruct_rooms"] = summary(measure(panel, panel.instruct_buttons[nl.Action.RIGHT], args.clicks))
    print(
        json.dumps(
            {
                "benchmark": "click handler -> updated view",
                "world": "6x6",
                "config": "paper (LearnerConfig())",
                "python": platform.python_version(),
                "results": results,
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()

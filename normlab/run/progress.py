"""A progress bar over tasks whose estimate of the time left weighs each task by its cost.

Tasks differ in cost (a 30x30 run costs a hundred 3x3 runs), so the bar counts tasks but
estimates the time left as (cost of the tasks left) x (wall seconds so far / cost of the tasks
done so far), with costs from :func:`normlab.run.cost.proxy_cost`. Throughput is measured, so the
estimate holds for any number of workers.
"""

from __future__ import annotations

import sys
import time

from .cost import proxy_cost

__all__ = ["TaskBar", "format_seconds"]


def format_seconds(seconds: float) -> str:
    """'42s', '3m05s', '2h07m' or '3d04h'."""
    s = int(round(seconds))
    if s < 60:
        return f"{s}s"
    if s < 3600:
        return f"{s // 60}m{s % 60:02d}s"
    if s < 86400:
        return f"{s // 3600}h{s % 3600 // 60:02d}m"
    return f"{s // 86400}d{s % 86400 // 3600:02d}h"


class TaskBar:
    """``bar(task, meta, done, total)`` after each task; ``close()`` at the end (tqdm on stderr)."""

    def __init__(self, tasks, stored: int, desc: str = "sweep", file=None) -> None:
        from tqdm import tqdm

        self.weights = {t.key: proxy_cost(t) for t in tasks}
        self.left = sum(self.weights.values())
        self.done_weight = 0.0
        self.t0 = time.perf_counter()
        self.bar = tqdm(
            total=len(tasks),
            initial=stored,
            unit="task",
            desc=desc,
            file=file if file is not None else sys.stderr,
            bar_format="{desc}: {percentage:3.0f}%|{bar}| {n_fmt}/{total_fmt} tasks [{elapsed}{postfix}]",
        )

    def skip(self, tasks) -> None:
        """Tasks already stored: not left, and not part of the measured throughput."""
        for t in tasks:
            self.left -= self.weights[t.key]

    def __call__(self, task, meta, done: int, total: int) -> None:
        w = self.weights[task.key]
        self.left -= w
        self.done_weight += w
        rate = (time.perf_counter() - self.t0) / self.done_weight if self.done_weight else 0.0
        self.bar.set_postfix_str(f"about {format_seconds(max(self.left, 0) * rate)} left", refresh=False)
        self.bar.update(1)

    def close(self) -> None:
        self.bar.close()

"""The plan of a sweep: its tasks, each the runs of some seeds of one (point, world, teacher) condition.

A sweep (:class:`~normlab.sweeps.sweep_config.SweepConfig`) is cut into tasks of at most
``runs_per_task`` seeds, in the order of the result files: point, world, teacher, seeds. A task
is found by arithmetic (:func:`task_at`), so a worker or a resumed sweep plans nothing else.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

from ..run.experiments import ExperimentConfig
from .sweep_config import SweepConfig

__all__ = ["Task", "iter_tasks", "plan_tasks", "task_at"]


@dataclass(frozen=True)
class Task:
    """Runs ``seeds`` of one (point, world, teacher) condition; everything needed to compute them."""

    index: int
    """Position in the plan (tasks are put back together in this order)."""
    point: int
    world: str
    teacher: str
    seeds: tuple[int, ...]
    """Seed indices i: run i uses ``default_rng([config.seed, i])``."""
    config: ExperimentConfig

    @property
    def key(self) -> str:
        """The task's name, also its file name in ``tasks/``."""
        return f"t{self.index:06d}"


def iter_tasks(sweep: SweepConfig) -> Iterator[Task]:
    """Every task of the sweep, one at a time, in the order of the result files: point, world, teacher, seeds."""
    index = 0
    for p, cfg in enumerate(sweep.points):
        for world in cfg.worlds:
            for teacher in cfg.teacher_labels():
                for start in range(0, cfg.seeds, sweep.runs_per_task):
                    seeds = tuple(range(start, min(start + sweep.runs_per_task, cfg.seeds)))
                    yield Task(index, p, world, teacher, seeds, cfg)
                    index += 1


def plan_tasks(sweep: SweepConfig) -> list[Task]:
    """Every task of the sweep as a list (:func:`iter_tasks`)."""
    return list(iter_tasks(sweep))


def task_at(sweep: SweepConfig, index: int) -> Task | None:
    """Task number ``index`` of the plan, found by arithmetic (nothing else is planned); None past the end."""
    if index < 0:
        return None
    rpt = sweep.runs_per_task
    first = 0
    for p, cfg in enumerate(sweep.points):
        per_condition = -(-cfg.seeds // rpt)
        teachers = cfg.teacher_labels()
        n = len(cfg.worlds) * len(teachers) * per_condition
        if index < first + n:
            condition, chunk = divmod(index - first, per_condition)
            world, teacher = cfg.worlds[condition // len(teachers)], teachers[condition % len(teachers)]
            seeds = tuple(range(chunk * rpt, min((chunk + 1) * rpt, cfg.seeds)))
            return Task(index, p, world, teacher, seeds, cfg)
        first += n
    return None

"""What a sweep costs before it runs: CPU seconds per run-step, measured, times the run-steps planned.

A run-step (one step of one run) costs the teacher's feedback, the learner's update and the new
plan and metrics. An instruction step (``instruction_steps`` gradient steps through
``iterations`` sweeps of Algorithm 1) costs far more than an evaluation step (one gradient
step), and both grow with the number of states. :func:`calibrate` measures both, on one core,
for every world (and learner setting that changes the cost) of a sweep, by training one short run
with each pure teacher. Then

    CPU seconds ~ sum over tasks of  runs x episodes x max_steps x (p c_I + (1 - p) c_E)

with c_I, c_E the measured seconds of an instruction and an evaluation step and p the teacher's
share of instructions (its spec's :meth:`~normlab.core.teacher_specs.TeacherSpec.share`: a
mixture's P(instruct), the learner-sensitive teacher's starting rate sigmoid(bias)). It
counts every step an episode may take (one that reaches the goal ends before ``max_steps``), each
at the cost of a run's first steps (on the 6x6, within 5% of its later steps).
:func:`project` turns CPU seconds into wall time on N machines.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import asdict, dataclass

import numpy as np

from ..core.teacher_specs import mixture_name, teacher_spec
from ..core.worlds import named_world
from .experiments import ExperimentConfig
from .training import TrainingConfig, train

__all__ = ["StepCost", "cost_class", "instruct_share", "calibrate", "task_seconds", "estimate", "project", "proxy_cost"]


@dataclass(frozen=True)
class StepCost:
    """Measured CPU seconds of one run-step on one core."""

    world: str
    states: int
    instruction_seconds: float
    """c_I: a step that instructs."""
    evaluation_seconds: float
    """c_E: a step that evaluates."""
    steps: int
    """Steps measured of each kind."""

    def per_step(self, p_instruct: float) -> float:
        return p_instruct * self.instruction_seconds + (1 - p_instruct) * self.evaluation_seconds


def cost_class(cfg: ExperimentConfig, world: str) -> tuple:
    """The settings that change the cost of a step (runs that share them cost the same per step)."""
    return (world, cfg.preset, cfg.iterations, cfg.instruction_steps, cfg.instruction_batch, cfg.violating_features)


def instruct_share(cfg: ExperimentConfig, teacher: str) -> float:
    """p of ``teacher`` in ``cfg``: a mixture's P(instruct); the learner-sensitive teacher's starting rate
    (1 for rule='scripts'); another teacher's as its spec says (:meth:`~normlab.core.teacher_specs.TeacherSpec.share`)."""
    return teacher_spec(teacher).share(cfg.params_of(teacher))


def _measure(cfg: ExperimentConfig, world_name: str, p_instruct: float, steps: int) -> float:
    world = named_world(world_name, cfg.violating_features)
    teacher = teacher_spec(mixture_name(p_instruct)).make(world, preset=cfg.preset)
    tc = TrainingConfig(episodes=1, max_steps=steps, violation_definition=cfg.training_config().violation_definition)
    t0 = time.process_time()
    run = train(world, teacher, np.random.default_rng([cfg.seed, 0]), cfg.learner_config(), tc)
    return (time.process_time() - t0) / max(run.n_steps, 1)


def calibrate(configs, steps: int = 20) -> dict[tuple, StepCost]:
    """c_I and c_E of every cost class of ``configs`` (ExperimentConfigs), measured on one core.

    Each class trains one run of ``steps`` steps with pure demonstration and one with pure
    evaluation (episodes that reach the goal end early; the step count is what was measured).
    """
    import numba

    classes = {}
    for cfg in configs:
        for world in cfg.worlds:
            classes.setdefault(cost_class(cfg, world), (cfg, world))
    torch = sys.modules.get("torch")  # the runs measured never use torch: set its threads only if loaded
    threads = numba.get_num_threads(), torch.get_num_threads() if torch is not None else None
    numba.set_num_threads(1)
    if torch is not None:
        torch.set_num_threads(1)
    try:
        for p in (1.0, 0.0):  # compile (or load) both update kernels before timing
            _measure(ExperimentConfig(worlds=("3x3",), seeds=1), "3x3", p, 2)
        out = {}
        for key, (cfg, world) in classes.items():
            c_i = _measure(cfg, world, 1.0, steps)
            c_e = _measure(cfg, world, 0.0, steps)
            out[key] = StepCost(world, named_world(world, cfg.violating_features).n_states, c_i, c_e, steps)
        return out
    finally:
        numba.set_num_threads(threads[0])
        if torch is not None:
            torch.set_num_threads(threads[1])


def task_seconds(task, costs: dict[tuple, StepCost]) -> float:
    """Upper bound of a task's CPU seconds: every episode runs to its step limit."""
    cfg = task.config
    steps = len(task.seeds) * cfg.episodes * cfg.max_steps
    return steps * costs[cost_class(cfg, task.world)].per_step(instruct_share(cfg, task.teacher))


def proxy_cost(task) -> float:
    """A cost in arbitrary units proportional to the work of a task (weights the progress bar's ETA)."""
    cfg = task.config
    states = (
        named_world(task.world, cfg.violating_features).n_states if task.world not in _SIZES else _SIZES[task.world]
    )
    _SIZES[task.world] = states
    p = instruct_share(cfg, task.teacher)
    step = states * cfg.iterations * (p * 2 * cfg.instruction_steps + (1 - p) * 6) + (1 - p) * states**3 / 50
    return len(task.seeds) * cfg.episodes * cfg.max_steps * step


_SIZES: dict[str, int] = {}


def estimate(sweep, costs: dict[tuple, StepCost], stored=()) -> dict:
    """Counts and the CPU-time estimate (an upper bound in steps) of the tasks not yet stored, with the calibration.

    Counted from the settings of ``sweep`` (a :class:`~normlab.sweeps.sweep_config.SweepConfig`) by
    arithmetic, so its plan is never built; ``stored``: the tasks already stored (subtracted).
    """
    tasks = runs = steps = 0
    seconds = 0.0
    for cfg in sweep.points:
        per_run = cfg.episodes * cfg.max_steps
        for world in cfg.worlds:
            cost = costs[cost_class(cfg, world)]
            for teacher in cfg.teacher_labels():
                tasks += -(-cfg.seeds // sweep.runs_per_task)
                runs += cfg.seeds
                steps += cfg.seeds * per_run
                seconds += cfg.seeds * per_run * cost.per_step(instruct_share(cfg, teacher))
    stored = list(stored)
    for t in stored:
        runs -= len(t.seeds)
        steps -= len(t.seeds) * t.config.episodes * t.config.max_steps
        seconds -= task_seconds(t, costs)
    return {
        "tasks": tasks,
        "stored": len(stored),
        "to_compute": tasks - len(stored),
        "runs": runs,
        "run_steps_at_most": steps,
        "cpu_seconds_estimate": round(max(seconds, 0.0), 1),
        "cpu_hours_estimate": round(max(seconds, 0.0) / 3600, 3),
        "calibration": [
            {
                **{k: v for k, v in asdict(c).items() if not k.endswith("_seconds")},
                "instruction_step_ms": round(1e3 * c.instruction_seconds, 3),
                "evaluation_step_ms": round(1e3 * c.evaluation_seconds, 3),
            }
            for c in costs.values()
        ],
        "note": (
            "every episode counted to max_steps (one that reaches the goal ends sooner, so fewer steps), "
            "each step at the cost measured on one core over the calibration's first steps"
        ),
    }


def project(
    runs: int, steps_per_run: int, seconds_per_step: float, machines: int, cores: int, efficiency: float = 1.0
) -> dict:
    """Wall time of ``runs`` runs on ``machines`` x ``cores`` workers: runs x steps x c / (N k e)."""
    cpu = runs * steps_per_run * seconds_per_step
    workers = machines * cores
    # whole runs are the unit: a machine cannot finish before its share of runs is done
    rounds = math.ceil(runs / workers)
    wall = max(cpu / (workers * efficiency), rounds * steps_per_run * seconds_per_step / efficiency)
    return {
        "machines": machines,
        "cores_per_machine": cores,
        "cpu_hours": round(cpu / 3600, 1),
        "wall_hours": round(wall / 3600, 2),
    }

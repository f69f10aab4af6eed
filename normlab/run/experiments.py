"""The paper's Figure 2, batched: worlds x teachers x seeds, all runs of a world at once.

:func:`run_figure2` trains every run of one world in a single
:func:`normlab.run.training.train_batch` call, records the per-step curves, and (for
the abstract 3x3) also evaluates the learned weights on the 6x6 ground world
through the abstraction's lift. :func:`write_results` writes ``curves.csv``
(one row per world, teacher, seed and step), ``mean_curves.csv`` (seed means,
runs that ended early padded with their last value), ``summary.json`` and
``config.json`` (which reproduces the run).

Presets: ``"paper"`` follows the paper; ``"reference"`` switches on every choice
of the authors' scripts (reference notes; the table is :mod:`normlab.core.presets`): the fixed R*, the scripts' advantage
(reward paid on arrival, f = Q - V with the last of 100 sweeps at gamma 0.99, in
float32, read back as the shortest decimal: ``EvaluativeTeacher(advantage="scripts")``),
the clipped-ratio evaluative step, violations counting STAY and wall bumps, and
the cost-to-go to the first goal cell.

Where the paper preset departs from the scripts, and why: its R* is derived from
the context V and its f is the exact A^pi = Q^pi - V^pi with R* paid in the
current state at gamma 0.9, because the paper defines f as that advantage
(Sec. III-B a, IV-B b); the scripts' 100 sweeps at gamma 0.99 have not
converged, so their f is shifted by V_101 - V_100 in every state (E_pi[f] != 0).
Deliberate departures of both presets: the learner and planner compute in float64
(the scripts: float32; noise at float32 precision in the evaluated policy moves
the 3x3 pure-evaluation run's final weights by about 1e-6), and the
learner-sensitive teacher uses normlab's rule from the study's findings (the
scripts' unreported rule is ``LearnerSensitiveTeacher(rule="scripts")``).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence

import numpy as np

from ..base.checks import check_int
from ..core import backend
from ..core.abstraction import StateAbstraction, block_abstraction
from ..core.teacher_specs import teacher_spec
from ..core.teachers import Teacher
from ..core.worlds import World, named_world
from .experiment_config import PAPER_MIXTURES, SENSITIVE, ExperimentConfig, config_settings, load_config
from .results import (
    OUTPUT_FILES,
    ConditionResult,
    ExperimentResult,
    check_output_folder,
    final_paths,
    output_stage,
    pad_curves,
    write_files,
    write_results,
)
from .training import train_batch

__all__ = [
    "ExperimentConfig",
    "ConditionResult",
    "ExperimentResult",
    "PAPER_MIXTURES",
    "SENSITIVE",
    "make_teacher",
    "run_figure2",
    "write_results",
    "check_output_folder",
    "output_stage",
    "write_files",
    "final_paths",
    "OUTPUT_FILES",
    "load_config",
    "pad_curves",
    "run_runs",
    "config_settings",
]


def make_teacher(world: World, label: str, preset: str = "paper", **params) -> Teacher:
    """A fresh teacher for one run: a mixture ``"0.5"``, ``"sensitive"`` or another registered teacher.

    ``params``: the teacher's parameters that differ from its defaults (for ``"sensitive"``:
    ``rule``, ``bias``, ``w_last``, ``w_score``, ``w_setback``, ``memory``). The registry's
    :meth:`~normlab.core.teacher_specs.TeacherSpec.make`.
    """
    return teacher_spec(label).make(world, params, preset)


def _ground_metrics(ground: World, weights: np.ndarray, cfg: ExperimentConfig) -> tuple[np.ndarray, np.ndarray]:
    """Goal success and violations on the ground world of weights (T, F) learned elsewhere."""
    pi = backend.plan(ground, weights, cfg.beta, cfg.gamma, cfg.iterations)["policy"]
    return backend.measure(ground, pi, cfg.training_config().violation_definition)


def abstraction_of(ground: World, world: World) -> StateAbstraction | None:
    """The block abstraction of ``ground`` whose abstract world is ``world``, if there is one."""
    if world.name == ground.name or world.shape == ground.shape or ground.rows % world.rows or ground.cols % world.cols:
        return None
    try:
        abst = block_abstraction(ground, (ground.rows // world.rows, ground.cols // world.cols))
    except ValueError:
        return None
    return abst if np.array_equal(abst.abstract.feature_map, world.feature_map) else None


def run_figure2(
    config: ExperimentConfig | None = None, progress: Callable[[int], None] | None = None
) -> ExperimentResult:
    """Train every condition of Figure 2; all runs of one world advance as one batch.

    Args:
        config: the experiment (defaults: the paper's full Figure 2 plus the
            learner-sensitive teacher).
        progress: called with the number of run-steps done at every step.
    """
    cfg = config if config is not None else ExperimentConfig()
    t0 = time.perf_counter()
    labels = cfg.teacher_labels()
    ground = named_world(cfg.ground, cfg.violating_features)
    conditions = []
    for name in cfg.worlds:
        world = named_world(name, cfg.violating_features)
        seeds = range(cfg.seeds)
        conditions += _train_conditions(cfg, name, world, ground, [(lab, seeds) for lab in labels], progress)
    return ExperimentResult(cfg, tuple(conditions), time.perf_counter() - t0)


def _train_conditions(cfg, name, world, ground, parts, progress=None) -> list[ConditionResult]:
    """Runs of one world (``name`` in the config), all in one batch: ``parts`` lists (teacher label, seed indices)."""
    teachers = [cfg.build_teacher(world, lab) for lab, seeds in parts for _ in seeds]
    rngs = [np.random.default_rng([cfg.seed, i]) for _, seeds in parts for i in seeds]
    runs = train_batch(world, teachers, rngs, cfg.learner_config(), cfg.training_config(), progress)
    abst = abstraction_of(ground, world)
    out, start = [], 0
    for lab, seeds in parts:
        chunk = tuple(runs[start : start + len(seeds)])
        start += len(seeds)
        ggs = gpv = None
        if abst is not None:
            pairs = [_ground_metrics(ground, abst.lift_weights_np(r.weights), cfg) for r in chunk]
            ggs = tuple(p[0] for p in pairs)
            gpv = tuple(p[1] for p in pairs)
        out.append(ConditionResult(name, lab, chunk, ggs, gpv))
    return out


def run_runs(
    config: ExperimentConfig,
    world: str,
    teacher: str,
    seeds: Sequence[int],
    progress: Callable[[int], None] | None = None,
) -> ConditionResult:
    """Runs ``seeds`` (seed indices i) of one condition of ``config``, exactly as :func:`run_figure2` has them.

    Run i uses ``np.random.default_rng([config.seed, i])`` and a fresh teacher, and a run's numbers
    do not depend on the batch it is trained in (:func:`~normlab.run.training.train_batch`), so the
    runs of a condition can be split into pieces, trained anywhere, and put back together.
    """
    if world not in config.worlds:
        raise ValueError(f"world {world!r} is not one of the config's worlds {list(config.worlds)}")
    if teacher not in config.teacher_labels():
        raise ValueError(f"teacher {teacher!r} is not one of the config's teachers {config.teacher_labels()}")
    seeds = [check_int(i, "each seed index", 0, config.seeds - 1) for i in seeds]
    if not seeds:
        raise ValueError("seeds must name at least one seed index")
    ground = named_world(config.ground, config.violating_features)
    parts = [(teacher, seeds)]
    return _train_conditions(config, world, named_world(world, config.violating_features), ground, parts, progress)[0]

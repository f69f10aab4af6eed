"""The experiment presets as data: every choice where the paper and the authors' scripts differ.

One row per preset, one column per choice of the README's "Faithful to the paper" table:
``"paper"`` follows the paper (normlab's reading where it leaves a detail open), ``"reference"``
switches on every option of the authors' scripts, and nothing else.
:class:`~normlab.run.experiment_config.ExperimentConfig` reads the learner's and the metrics'
columns, :func:`~normlab.core.teacher_specs.paper_parts` the teachers'.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..base.checks import check_choice

__all__ = ["Preset", "PRESET_TABLE", "PRESETS", "preset_named"]


@dataclass(frozen=True)
class Preset:
    """The choices of one preset."""

    name: str
    evaluation_scaling: str
    """The learner's evaluative step (:attr:`~normlab.core.learning.LearnerConfig.evaluation_scaling`)."""
    violation_definition: str
    """Which moves count as violations (:attr:`~normlab.run.training.TrainingConfig.violation_definition`)."""
    demonstrator: tuple[tuple[str, object], ...]
    """Keyword arguments of the :class:`~normlab.core.teachers.DemonstrationTeacher` (cost-to-go to which goal)."""
    evaluator: tuple[tuple[str, object], ...]
    """Keyword arguments of the :class:`~normlab.core.teachers.EvaluativeTeacher` (R*, its advantage f, gamma, sweeps)."""


#: The presets by name (the README's "Faithful to the paper" table; keep the two in step).
PRESET_TABLE: dict[str, Preset] = {
    "paper": Preset(
        name="paper",
        evaluation_scaling="paper",
        violation_definition="paper",
        demonstrator=(),
        evaluator=(),
    ),
    "reference": Preset(
        name="reference",
        evaluation_scaling="clipped_ratio",
        violation_definition="scripts",
        demonstrator=(("goal", "first"),),
        evaluator=(("reward", "scripts"), ("advantage", "scripts"), ("gamma", 0.99), ("sweeps", 100)),
    ),
}

#: The names of the presets, in the table's order.
PRESETS: tuple[str, ...] = tuple(PRESET_TABLE)


def preset_named(name: str) -> Preset:
    """The :class:`Preset` called ``name``; ValueError naming it if there is none."""
    check_choice(name, "preset", PRESETS)
    return PRESET_TABLE[name]

"""normlab: learning social norms from instruction and evaluation.

A tested implementation of the norm-learning system of the paper in
``shared/paper`` ("Learning social norms from instruction and evaluation"):
feature GridWorlds, softmax value iteration (Algorithm 1), one likelihood-based
learner for both kinds of feedback, automated teachers, stochastic metrics,
state abstraction and the Figure 2 experiments.

The package is layered, bottom to top (a module imports only its own layer or lower ones;
``tests/test_layers.py`` checks it):

- :mod:`normlab.base`: argument checks, the numeric tolerance, atomic files, safe text, config files, lazy exports;
- :mod:`normlab.core`: the paper's model (worlds, feedback, planning, learning, metrics, teachers and
  their registry of specs, abstraction, the episode step, the evidence a person has seen);
- :mod:`normlab.run`: training runs, Figure 2's experiments, claims, diagnostics, cost;
- :mod:`normlab.teach`: teaching sessions, their file format and limits, scripted people;
- :mod:`normlab.views`: the palette, renderers, plots, figures, widgets, static page twins;
- :mod:`normlab.sweeps` and :mod:`normlab.study`: sweeps of experiments, the class study (above
  the views, because both write figures of their results);
- the command line, :mod:`normlab.cli` (its parts in :mod:`normlab.commands`), on top.

The flat paths of earlier versions (``normlab.worlds``, ``normlab.session``, ...) still import:
they are aliases of the moved modules (:mod:`normlab._legacy`).
"""

from typing import TYPE_CHECKING

from . import _legacy
from .base.config_files import ConfigLimits
from .base.lazy import lazy_exports
from .base.version import __version__
from .core.abstraction import StateAbstraction, block_abstraction
from .core.feedback import RATINGS, Evaluation, Feedback, Instruction, feedback_from_dict
from .core.learning import (
    Learner,
    LearnerConfig,
    LearnerStep,
    evaluation_pseudo_loss,
    instruction_nll,
    masked_argmax,
)
from .core.metrics import goal_success, markov_chain, violation_rate
from .core.planning import Plan, hard_value_iteration, soft_value_iteration
from .core.teachers import (
    SCRIPTS_REWARD,
    DemonstrationTeacher,
    EvaluativeTeacher,
    HumanTeacher,
    LearnerSensitiveTeacher,
    LearnerView,
    MixedTeacher,
    NoPathError,
    Teacher,
    advantage,
    context_reward,
    path_costs,
    policy_evaluation,
    scripts_advantage,
)
from .core.worlds import (
    ACTION_DELTAS,
    FEATURE_NAMES,
    PAPER_MAPS,
    Action,
    Feature,
    GridWorld,
    World,
    named_world,
    paper_world,
    rooms_world,
)
from .run.training import KINDS, TrainingConfig, TrainingRun, train, train_batch

if TYPE_CHECKING:  # imported when first used (normlab.base.lazy): `normlab reproduce` needs none of them
    from .sweeps.sweep import run_sweep
    from .sweeps.sweep_config import SweepConfig, load_sweep
    from .teach.session import TeachingSession
    from .teach.session_limits import Limits

#: the public names imported when first read, and their modules
LAZY = {
    "run_sweep": ".sweeps.sweep",
    "SweepConfig": ".sweeps.sweep_config",
    "load_sweep": ".sweeps.sweep_config",
    "TeachingSession": ".teach.session",
    "Limits": ".teach.session_limits",
}

_legacy.install()


def _old_module(name: str):
    """``normlab.worlds`` and the other flat module names of earlier versions, as attributes."""
    module = _legacy.module_for(name)
    if module is None:
        raise AttributeError(f"module 'normlab' has no attribute {name!r}")
    return module


__getattr__, __dir__ = lazy_exports(__name__, LAZY, globals(), fallback=_old_module)


__all__ = [
    "__version__",
    "ACTION_DELTAS",
    "Action",
    "ConfigLimits",
    "DemonstrationTeacher",
    "Evaluation",
    "EvaluativeTeacher",
    "FEATURE_NAMES",
    "Feature",
    "Feedback",
    "GridWorld",
    "HumanTeacher",
    "Instruction",
    "KINDS",
    "Learner",
    "LearnerConfig",
    "LearnerSensitiveTeacher",
    "LearnerStep",
    "LearnerView",
    "Limits",
    "MixedTeacher",
    "NoPathError",
    "PAPER_MAPS",
    "Plan",
    "RATINGS",
    "SCRIPTS_REWARD",
    "StateAbstraction",
    "SweepConfig",
    "Teacher",
    "TeachingSession",
    "TrainingConfig",
    "TrainingRun",
    "World",
    "advantage",
    "block_abstraction",
    "context_reward",
    "evaluation_pseudo_loss",
    "feedback_from_dict",
    "goal_success",
    "hard_value_iteration",
    "instruction_nll",
    "load_sweep",
    "markov_chain",
    "masked_argmax",
    "named_world",
    "paper_world",
    "path_costs",
    "policy_evaluation",
    "rooms_world",
    "run_sweep",
    "scripts_advantage",
    "soft_value_iteration",
    "train",
    "train_batch",
    "violation_rate",
]

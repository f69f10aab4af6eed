"""normlab: learning social norms from instruction and evaluation.

A tested implementation of the norm-learning system of the paper in
``shared/paper`` ("Learning social norms from instruction and evaluation"):
feature GridWorlds, softmax value iteration (Algorithm 1), one likelihood-based
learner for both kinds of feedback, automated teachers, stochastic metrics,
state abstraction and the Figure 2 experiments.
"""

from .abstraction import StateAbstraction, block_abstraction
from .config_files import ConfigLimits
from .feedback import RATINGS, Evaluation, Feedback, Instruction, feedback_from_dict
from .learning import (
    Learner,
    LearnerConfig,
    LearnerStep,
    evaluation_pseudo_loss,
    instruction_nll,
    masked_argmax,
)
from .metrics import goal_success, markov_chain, violation_rate
from .planning import Plan, hard_value_iteration, soft_value_iteration
from .session import TeachingSession
from .session_limits import Limits
from .sweep import run_sweep
from .sweep_config import SweepConfig, load_sweep
from .teachers import (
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
from .training import KINDS, TrainingConfig, TrainingRun, train, train_batch
from .worlds import (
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

__version__ = "0.1.0"

__all__ = [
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

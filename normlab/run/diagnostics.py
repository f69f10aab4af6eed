"""Diagnostics that explain a result: where the robot spends its steps, where violations come from.

The experiments' curves say *what* happens; these say *why*:

- :func:`visit_counts` counts the steps a run spent in each state, and :func:`stalls` finds the
  (state, proposal, instruction) triples that repeat most (the 6x6 "stall": the robot stands on
  one orange cell proposing STAY while the teacher says UP, for most of the run).
- :func:`per_state_violations` splits the stochastic violation rate (Sec. IV-C) into the
  contribution of each state; they sum to :func:`normlab.violation_rate`.
- :func:`reference_policies` and :func:`violation_floors` give the levels a learner can be
  judged against: the demonstrator's own policy, and the optimum under the teacher's R*
  (planned by Algorithm 1 at the learner's beta, and its hard limit). A curve that plateaus at
  such a floor has learned what that reference knows; the per-state contributions show where
  the floor comes from (e.g. the one 3x3 state from which the R* optimum cuts through yellow).
- :func:`action_ties` shows how close the robot's best actions are in a state (aliasing).

Shape letters: ``S`` states, ``A`` actions, ``F`` features, ``T`` steps.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from ..base.checks import check_choice, check_int
from ..core import backend
from ..core.learning import LearnerConfig
from ..core.metrics import check_policy_np
from ..core.planning import hard_value_iteration_np
from ..core.teachers import DemonstrationTeacher, EvaluativeTeacher
from ..core.worlds import World
from .training import TrainingRun

__all__ = [
    "visit_counts",
    "Stall",
    "stalls",
    "per_state_violations",
    "REFERENCE_POLICIES",
    "reference_policies",
    "violation_floors",
    "action_ties",
]


def visit_counts(run: TrainingRun, n_states: int) -> np.ndarray:
    """(S,) the number of steps the robot stood in each state during ``run`` (its proposals' states)."""
    n_states = check_int(n_states, "n_states", 1)
    states = np.asarray(run.state[1:], dtype=np.int64)
    if states.size and (states.min() < 0 or states.max() >= n_states):
        raise ValueError(f"run visits states {states.min()}..{states.max()}, outside 0..{n_states - 1}")
    return np.bincount(states, minlength=int(n_states))


@dataclass(frozen=True)
class Stall:
    """A (state, proposal, instruction) triple that repeats in a run.

    Attributes:
        state: where the robot stood.
        proposed: the action it proposed (and then took).
        taught: the action the teacher instructed (-1 for an evaluation or no feedback).
        count: how many steps of the run were this triple.
        share: count / the run's steps.
    """

    state: int
    proposed: int
    taught: int
    count: int
    share: float = field(repr=False)


def stalls(run: TrainingRun, top: int = 5) -> list[Stall]:
    """The ``top`` most frequent (state, proposal, instruction) triples of ``run``, most frequent first."""
    top = check_int(top, "top", 1)
    triples = Counter(zip(run.state[1:].tolist(), run.action[1:].tolist(), run.taught_action[1:].tolist()))
    n = max(run.n_steps, 1)
    return [Stall(s, a, t, c, c / n) for (s, a, t), c in triples.most_common(int(top))]


def per_state_violations(policy, world: World, violating_features=None, definition: str = "paper") -> np.ndarray:
    """Each state's share of the stochastic violation rate: policy (..., S, A) -> (..., S).

    Entry s is (1/|S|) sum_a pi(a|s) sum_s' T(s'|s, a) B(s, a, s'), with B as in
    :func:`normlab.violation_rate` (``definition="scripts"`` also counts STAY and wall bumps);
    the entries sum to the violation rate.
    """
    pi = check_policy_np(policy, world)
    check_choice(definition, "definition", ("paper", "scripts"))
    trans = world.transitions_np
    bad = world.violation_mask(violating_features).astype(np.float64)
    viol = np.einsum("saz,z->sa", trans, bad)
    if definition == "scripts":
        stay = np.diagonal(trans, axis1=0, axis2=2).T
        viol = np.minimum(viol + stay, 1.0)
    return np.einsum("...sa,sa->...s", pi, viol) / world.n_states


#: The names of :func:`reference_policies`, in order.
REFERENCE_POLICIES: tuple[str, ...] = ("demonstrator", "R* optimum (Algorithm 1)", "R* optimum (hard)")


def reference_policies(
    world: World, config: LearnerConfig | None = None, reward=None, names=None
) -> dict[str, np.ndarray]:
    """The policies a learner can be judged against, each (S, A).

    - ``"demonstrator"``: the demonstration teacher's action in every state (one-hot; STAY on goals;
      uniform where no goal can be reached),
    - ``"R* optimum (Algorithm 1)"``: Algorithm 1 under the teacher's R* at the learner's beta, gamma
      and sweeps (``config``),
    - ``"R* optimum (hard)"``: its beta -> infinity limit (uniform over the maximising actions;
      planned in numpy, :func:`~normlab.core.planning.hard_value_iteration_np`).

    ``reward``: the R* weights (F,); the evaluative teacher's (:func:`normlab.context_reward`) by default.
    ``names``: some of :data:`REFERENCE_POLICIES` (all by default), to plan only those: a figure
    that draws the demonstrator's and the hard optimum's floors needs neither Algorithm 1 nor torch.
    """
    names = REFERENCE_POLICIES if names is None else tuple(check_choice(n, "names", REFERENCE_POLICIES) for n in names)
    config = config if config is not None else LearnerConfig()
    r = EvaluativeTeacher(world).reward_weights if reward is None else np.asarray(reward, dtype=np.float64)
    out = {}
    if "demonstrator" in names:
        demo = DemonstrationTeacher(world)
        shown = np.full((world.n_states, world.n_actions), 1.0 / world.n_actions)
        has = demo.actions >= 0
        shown[has] = np.eye(world.n_actions)[demo.actions[has]]
        out["demonstrator"] = shown
    if "R* optimum (Algorithm 1)" in names:
        out["R* optimum (Algorithm 1)"] = backend.plan(world, r, config.beta, config.gamma, config.iterations)["policy"]
    if "R* optimum (hard)" in names:
        out["R* optimum (hard)"] = hard_value_iteration_np(world, r, config.gamma, config.iterations)["policy"]
    return {n: out[n] for n in REFERENCE_POLICIES if n in out}


def violation_floors(
    world: World, config: LearnerConfig | None = None, definition: str = "paper", names=None
) -> dict[str, float]:
    """The stochastic violation rate of each :func:`reference_policies` policy (the floors to draw);
    ``names`` as there (all by default)."""
    return {
        name: float(per_state_violations(pi, world, definition=definition).sum())
        for name, pi in reference_policies(world, config, names=names).items()
    }


def action_ties(policy_row, tolerance: float = 1e-3) -> list[int]:
    """The actions whose probability is within ``tolerance`` of the largest in one state: policy_row (A,)."""
    p = np.asarray(policy_row, dtype=np.float64)
    if p.ndim != 1 or not np.all(np.isfinite(p)):
        raise ValueError(f"policy_row must be a finite (A,) vector, got shape {p.shape}")
    return [int(a) for a in np.flatnonzero(p >= p.max() - tolerance)]

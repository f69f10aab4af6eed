"""The paper's Figure 2, batched: worlds x teachers x seeds, all runs of a world at once.

:func:`run_figure2` trains every run of one world in a single
:func:`normlab.training.train_batch` call, records the per-step curves, and (for
the abstract 3x3) also evaluates the learned weights on the 6x6 ground world
through the abstraction's lift. :func:`write_results` writes ``curves.csv``
(one row per world, teacher, seed and step), ``mean_curves.csv`` (seed means,
runs that ended early padded with their last value), ``summary.json`` and
``config.json`` (which reproduces the run).

Presets: ``"paper"`` follows the paper; ``"reference"`` switches on every choice
of the authors' scripts (reference notes): the fixed R*, the scripts' advantage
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

import csv
import json
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

from .abstraction import StateAbstraction, block_abstraction
from .learning import LearnerConfig, fast_plan
from .teachers import DemonstrationTeacher, EvaluativeTeacher, LearnerSensitiveTeacher, MixedTeacher, Teacher
from .training import KINDS, TrainingConfig, TrainingRun, kernel_metrics, train_batch
from .worlds import World, paper_world

__all__ = [
    "ExperimentConfig",
    "ConditionResult",
    "ExperimentResult",
    "PAPER_MIXTURES",
    "SENSITIVE",
    "make_teacher",
    "run_figure2",
    "write_results",
    "pad_curves",
]

#: Figure 2's P(instruct) values, from pure demonstration to pure evaluation.
PAPER_MIXTURES: tuple[float, ...] = (1.0, 0.9, 0.7, 0.5, 0.3, 0.1, 0.0)
#: Label of the learner-sensitive teacher (the eighth curve).
SENSITIVE = "sensitive"


@dataclass(frozen=True)
class ExperimentConfig:
    """Everything that defines a Figure-2 run (written to ``config.json``)."""

    worlds: tuple[str, ...] = ("6x6", "3x3")
    """Paper worlds to train on; the 3x3 is the abstraction of the 6x6."""
    mixtures: tuple[float, ...] = PAPER_MIXTURES
    """P(instruct) of each fixed-mixture teacher."""
    sensitive: bool = True
    """Add the learner-sensitive teacher as an eighth curve."""
    seeds: int = 10
    """Seeds per condition (Fig. 2: mean of 10)."""
    seed: int = 0
    """Base seed: run (seed index i) uses ``np.random.default_rng([seed, i])`` in every condition."""
    episodes: int = 20
    """Episodes per run."""
    max_steps: int = 100
    """Step limit of an episode."""
    preset: Literal["paper", "reference"] = "paper"
    """``"paper"`` or ``"reference"`` (every choice of the authors' scripts)."""
    beta: float = 10.0
    gamma: float = 0.9
    iterations: int = 50
    learning_rate: float = 1e-3
    instruction_batch: int = 100
    instruction_steps: int = 100
    violating_features: tuple[int, ...] = (3,)
    """The context V (Fig. 2: {3})."""
    ground: str = "6x6"
    """Ground world on which weights learned on a smaller world are also evaluated."""

    def __post_init__(self) -> None:
        if self.preset not in ("paper", "reference"):
            raise ValueError(f"preset must be 'paper' or 'reference', got {self.preset!r}")
        if not self.worlds:
            raise ValueError("worlds must name at least one paper world")
        for w in self.worlds:
            paper_world(w)  # raises on an unknown name
        for p in self.mixtures:
            if not 0 <= p <= 1:
                raise ValueError(f"mixtures must be probabilities in [0, 1], got {p!r}")
        if not self.mixtures and not self.sensitive:
            raise ValueError("no teachers: give mixtures or sensitive=True")
        if self.seeds < 1:
            raise ValueError(f"seeds must be >= 1, got {self.seeds!r}")
        self.learner_config()
        self.training_config()

    def learner_config(self) -> LearnerConfig:
        return LearnerConfig(
            beta=self.beta,
            gamma=self.gamma,
            iterations=self.iterations,
            learning_rate=self.learning_rate,
            instruction_batch=self.instruction_batch,
            instruction_steps=self.instruction_steps,
            evaluation_scaling="clipped_ratio" if self.preset == "reference" else "paper",
        )

    def training_config(self) -> TrainingConfig:
        return TrainingConfig(
            episodes=self.episodes,
            max_steps=self.max_steps,
            violation_definition="scripts" if self.preset == "reference" else "paper",
        )

    def teacher_labels(self) -> list[str]:
        return [_mix_label(p) for p in self.mixtures] + ([SENSITIVE] if self.sensitive else [])


def _mix_label(p: float) -> str:
    return f"{p:g}"


def make_teacher(world: World, label: str, preset: str = "paper") -> Teacher:
    """A fresh teacher for one run: a mixture ``"0.5"`` or ``"sensitive"``."""
    if preset == "reference":
        demo = DemonstrationTeacher(world, goal="first")
        ev = EvaluativeTeacher(world, reward="scripts", advantage="scripts", gamma=0.99, sweeps=100)
    else:
        demo = DemonstrationTeacher(world)
        ev = EvaluativeTeacher(world)
    if label == SENSITIVE:
        return LearnerSensitiveTeacher(demo, ev)
    return MixedTeacher(demo, ev, float(label))


@dataclass(frozen=True)
class ConditionResult:
    """The runs of one (world, teacher) condition, one per seed."""

    world: str
    teacher: str
    runs: tuple[TrainingRun, ...] = field(repr=False)
    ground_goal_success: tuple[np.ndarray, ...] | None = field(default=None, repr=False)
    """Per run (T+1,): goal success of the learned weights on the ground world."""
    ground_violations: tuple[np.ndarray, ...] | None = field(default=None, repr=False)

    def mean(self, attribute: str) -> np.ndarray:
        """Seed mean of a per-step curve, runs padded with their last value: (T_max + 1,)."""
        if attribute == "ground_goal_success":
            curves = self.ground_goal_success
        elif attribute == "ground_violations":
            curves = self.ground_violations
        else:
            curves = [getattr(r, attribute) for r in self.runs]
        return pad_curves(curves).mean(0)


@dataclass(frozen=True)
class ExperimentResult:
    config: ExperimentConfig
    conditions: tuple[ConditionResult, ...] = field(repr=False)
    seconds: float = 0.0

    def condition(self, world: str, teacher: str) -> ConditionResult:
        for c in self.conditions:
            if c.world == world and c.teacher == teacher:
                return c
        raise KeyError(f"no condition ({world!r}, {teacher!r})")

    def summary(self) -> dict:
        """Per condition: final and mean curves' key numbers and teacher effort."""
        out = {}
        for c in self.conditions:
            gs, pv = c.mean("goal_success"), c.mean("violations")
            entry = {
                "steps_mean": float(np.mean([r.n_steps for r in c.runs])),
                "instructions_mean": float(np.mean([r.n_instructions for r in c.runs])),
                "evaluations_mean": float(np.mean([r.n_evaluations for r in c.runs])),
                "final_goal_success": float(gs[-1]),
                "final_violations": float(pv[-1]),
                "mean_goal_success": float(gs.mean()),
                "mean_violations": float(pv.mean()),
                "min_goal_success_after_start": float(gs[1:].min()) if len(gs) > 1 else float(gs[0]),
                "first_step_goal_success_0.9": _first_at_least(gs, 0.9),
            }
            if c.ground_goal_success is not None:
                ggs, gpv = c.mean("ground_goal_success"), c.mean("ground_violations")
                entry.update(final_ground_goal_success=float(ggs[-1]), final_ground_violations=float(gpv[-1]))
            out[f"{c.world}/{c.teacher}"] = entry
        return out


def _first_at_least(curve: np.ndarray, level: float) -> int | None:
    hits = np.flatnonzero(curve >= level)
    return int(hits[0]) if len(hits) else None


def pad_curves(curves: Sequence[np.ndarray]) -> np.ndarray:
    """Stack curves of different lengths, padding each with its last value: (N, T_max + 1, ...)."""
    n = max(len(c) for c in curves)
    return np.stack([np.concatenate([c, np.repeat(c[-1:], n - len(c), axis=0)]) for c in curves])


def _ground_metrics(ground: World, weights: np.ndarray, cfg: ExperimentConfig) -> tuple[np.ndarray, np.ndarray]:
    """Goal success and violations on the ground world of weights (T, F) learned elsewhere."""
    pi = fast_plan(ground, weights, cfg.beta, cfg.gamma, cfg.iterations)["policy"]
    return kernel_metrics(ground, pi, cfg.training_config().violation_definition)


def _abstraction_of(ground: World, world: World) -> StateAbstraction | None:
    """The block abstraction of ``ground`` whose abstract world is ``world``, if there is one."""
    if world.name == ground.name or ground.rows % world.rows or ground.cols % world.cols:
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
    ground = paper_world(cfg.ground, cfg.violating_features)
    conditions = []
    for name in cfg.worlds:
        world = paper_world(name, cfg.violating_features)
        teachers = [make_teacher(world, lab, cfg.preset) for lab in labels for _ in range(cfg.seeds)]
        rngs = [np.random.default_rng([cfg.seed, i]) for _ in labels for i in range(cfg.seeds)]
        runs = train_batch(world, teachers, rngs, cfg.learner_config(), cfg.training_config(), progress)
        abst = _abstraction_of(ground, world)
        for j, lab in enumerate(labels):
            chunk = tuple(runs[j * cfg.seeds : (j + 1) * cfg.seeds])
            ggs = gpv = None
            if abst is not None:
                pairs = [_ground_metrics(ground, abst.lift_weights(r.weights).numpy(), cfg) for r in chunk]
                ggs = tuple(p[0] for p in pairs)
                gpv = tuple(p[1] for p in pairs)
            conditions.append(ConditionResult(name, lab, chunk, ggs, gpv))
    return ExperimentResult(cfg, tuple(conditions), time.perf_counter() - t0)


def _fmt(x) -> str:
    """A CSV cell: 6 significant digits, empty for a missing value (None or NaN)."""
    return "" if x is None or np.isnan(x) else f"{x:.6g}"


def write_results(result: ExperimentResult, out: str | Path) -> dict[str, Path]:
    """Write curves.csv, mean_curves.csv, summary.json and config.json into ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    n_features = result.conditions[0].runs[0].weights.shape[1]
    wcols = [f"w_{i}" for i in range(n_features)]
    paths = {}
    paths["curves"] = out / "curves.csv"
    with open(paths["curves"], "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(
            [
                "world",
                "teacher",
                "p_instruct",
                "seed",
                "step",
                "episode",
                "kind",
                "value",
                "goal_success",
                "violations",
                "ground_goal_success",
                "ground_violations",
                *wcols,
            ]
        )
        for c in result.conditions:
            p = "" if c.teacher == SENSITIVE else c.teacher
            for i, r in enumerate(c.runs):
                ggs = c.ground_goal_success[i] if c.ground_goal_success is not None else None
                gpv = c.ground_violations[i] if c.ground_violations is not None else None
                for t in range(r.n_steps + 1):
                    wr.writerow(
                        [
                            c.world,
                            c.teacher,
                            p,
                            i,
                            t,
                            int(r.episode[t]),
                            KINDS[r.kind[t]],
                            _fmt(r.value[t]),
                            _fmt(r.goal_success[t]),
                            _fmt(r.violations[t]),
                            _fmt(None if ggs is None else ggs[t]),
                            _fmt(None if gpv is None else gpv[t]),
                            *map(_fmt, r.weights[t]),
                        ]
                    )
    paths["mean_curves"] = out / "mean_curves.csv"
    with open(paths["mean_curves"], "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(
            [
                "world",
                "teacher",
                "step",
                "goal_success",
                "violations",
                "ground_goal_success",
                "ground_violations",
                *wcols,
            ]
        )
        for c in result.conditions:
            gs, pv, w = c.mean("goal_success"), c.mean("violations"), c.mean("weights")
            ggs = c.mean("ground_goal_success") if c.ground_goal_success is not None else None
            gpv = c.mean("ground_violations") if c.ground_violations is not None else None
            for t in range(len(gs)):
                wr.writerow(
                    [
                        c.world,
                        c.teacher,
                        t,
                        _fmt(gs[t]),
                        _fmt(pv[t]),
                        _fmt(None if ggs is None else ggs[t]),
                        _fmt(None if gpv is None else gpv[t]),
                        *map(_fmt, w[t]),
                    ]
                )
    paths["summary"] = out / "summary.json"
    paths["summary"].write_text(
        json.dumps({"seconds": round(result.seconds, 2), "conditions": result.summary()}, indent=2) + "\n"
    )
    paths["config"] = out / "config.json"
    paths["config"].write_text(json.dumps(asdict(result.config), indent=2) + "\n")
    return paths


def load_config(path: str | Path) -> ExperimentConfig:
    """The :class:`ExperimentConfig` stored in a ``config.json``."""
    data = json.loads(Path(path).read_text())
    for key in ("worlds", "mixtures", "violating_features"):
        if key in data:
            data[key] = tuple(data[key])
    return ExperimentConfig(**data)

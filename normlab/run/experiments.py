"""The paper's Figure 2, batched: worlds x teachers x seeds, all runs of a world at once.

:func:`run_figure2` trains every run of one world in a single
:func:`normlab.run.training.train_batch` call, records the per-step curves, and (for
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
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Literal

import numpy as np

from ..base.atomic import check_output_folder as atomic_check_output_folder
from ..base.atomic import staged_directory
from ..base.checks import (
    ArgumentTypeError,
    check_bool,
    check_choice,
    check_int,
    check_probability,
    check_seed,
    is_int,
    is_number,
)
from ..base.config_files import DEFAULT_CONFIG_LIMITS, ConfigLimits, parse_json, read_config_text
from ..base.text import short
from ..core import backend
from ..core.abstraction import StateAbstraction, block_abstraction
from ..core.learning import LearnerConfig
from ..core.teacher_specs import (
    LEARNER_SENSITIVE,
    MIXTURE_FAMILY,
    mixture_name,
    mixture_p,
    registered,
    teacher_settings,
    teacher_spec,
)
from ..core.teachers import Teacher
from ..core.worlds import World, named_world
from .training import KINDS, TrainingConfig, TrainingRun, train_batch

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

#: Figure 2's P(instruct) values, from pure demonstration to pure evaluation.
PAPER_MIXTURES: tuple[float, ...] = (1.0, 0.9, 0.7, 0.5, 0.3, 0.1, 0.0)
#: Name of the learner-sensitive teacher (the eighth curve; :data:`~normlab.core.teacher_specs.LEARNER_SENSITIVE`).
SENSITIVE = LEARNER_SENSITIVE.name
#: The files an output folder of :func:`write_results` (and ``normlab reproduce``) may hold.
OUTPUT_FILES: tuple[str, ...] = (
    "curves.csv",
    "mean_curves.csv",
    "summary.json",
    "config.json",
    "figure2.png",
    "figure2.pdf",
    "abstraction.png",
)


@dataclass(frozen=True)
class ExperimentConfig:
    """Everything that defines a Figure-2 run (written to ``config.json``)."""

    worlds: tuple[str, ...] = ("6x6", "3x3")
    """Worlds to train on (:func:`~normlab.core.worlds.named_world`: paper worlds or generated
    ``"rooms-RxC"``); the 3x3 is the abstraction of the 6x6."""
    mixtures: tuple[float, ...] = PAPER_MIXTURES
    """P(instruct) of each fixed-mixture teacher."""
    sensitive: bool = True
    """Add the learner-sensitive teacher (the registered teacher ``"sensitive"``) as an eighth curve."""
    teachers: tuple[str, ...] = ()
    """More registered teachers by name (:mod:`normlab.core.teacher_specs`), after the mixtures and the
    learner-sensitive teacher."""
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
    teacher_params: tuple = ()
    """Parameters of registered teachers that differ from their defaults, given as ``{teacher:
    {parameter: value}}`` (e.g. ``{"sensitive": {"w_score": 2.0}}``, the parameters of
    :class:`~normlab.core.teachers.LearnerSensitiveTeacher`) and kept as pairs ``((teacher,
    ((parameter, value), ...)), ...)`` in the registry's order, defaults left out. In a config file
    and a sweep each is a setting ``<teacher>_<parameter>`` (``sensitive_w_score``)."""

    def __post_init__(self) -> None:
        check_choice(self.preset, "preset", ("paper", "reference"))
        worlds = _tuple_of(self.worlds, "worlds", "name")
        if not worlds:
            raise ValueError("worlds must name at least one paper world")
        if len(set(worlds)) != len(worlds):
            raise ValueError(f"worlds must not repeat a world, got {list(worlds)}")
        mixtures = _tuple_of(self.mixtures, "mixtures", "number")
        for p in mixtures:
            check_probability(p, "each of mixtures (a probability of instructing)")
        labels = [mixture_name(p) for p in mixtures]
        if len(set(labels)) != len(labels):
            raise ValueError(f"mixtures must not repeat a value, got {list(mixtures)}")
        check_bool(self.sensitive, "sensitive")
        teachers = _tuple_of(self.teachers, "teachers", "name")
        for name in teachers:
            spec = teacher_spec(name)
            if spec.family is not None:
                raise ValueError(f"teachers names registered teachers; give the mixture {name!r} in mixtures")
            if spec is LEARNER_SENSITIVE:
                raise ValueError(f"teachers: give the learner-sensitive teacher {name!r} as sensitive=True")
        if len(set(teachers)) != len(teachers):
            raise ValueError(f"teachers must not repeat a teacher, got {list(teachers)}")
        if not mixtures and not self.sensitive and not teachers:
            raise ValueError("no teachers: give mixtures, sensitive=True or teachers")
        check_int(self.seeds, "seeds", 1)
        check_seed(self.seed)
        context = _tuple_of(self.violating_features, "violating_features", "int")
        object.__setattr__(self, "teacher_params", _normal_params(self.teacher_params))
        for name, value in (
            ("worlds", worlds),
            ("mixtures", mixtures),
            ("teachers", teachers),
            ("violating_features", context),
        ):
            object.__setattr__(self, name, value)  # frozen: lists become tuples once, here
        if not isinstance(self.ground, str):
            raise ArgumentTypeError(f"ground must be a world name, got {self.ground!r}")
        for w in (*worlds, self.ground):
            named_world(w, context)  # raises on an unknown name or a feature the world lacks
        self.learner_config()
        self.training_config()

    def params_of(self, teacher: str) -> dict:
        """Every parameter of ``teacher`` (a name of the registry) in this config: its defaults, changed."""
        spec = teacher_spec(teacher)
        return spec.params(dict(dict(self.teacher_params).get(spec.name, ())), prefix=f"{spec.name}_")

    def build_teacher(self, world: World, teacher: str) -> Teacher:
        """A fresh ``teacher`` (a name of :meth:`teacher_labels`) for one run on ``world``."""
        return teacher_spec(teacher).make(world, self.params_of(teacher), self.preset)

    def setting(self, name: str):
        """The value of a setting of :func:`config_settings`: a field, or a teacher's parameter (its default too)."""
        flat = teacher_settings()
        if name in flat:
            teacher, param = flat[name]
            return self.params_of(teacher)[param]
        if name not in _FIELDS:
            raise ValueError(f"unknown setting {name!r}")
        return getattr(self, name)

    def to_dict(self) -> dict:
        """The settings as ``config.json`` holds them (:meth:`from_dict` and :func:`load_config` read them back).

        Teachers' parameters are flat settings ``<teacher>_<parameter>`` after the fields, written
        only where they differ from their defaults, and ``teachers`` only when it names one: a
        Figure 2 folder reads exactly as before either existed.
        """
        out = asdict(self)
        del out["teacher_params"]
        if not self.teachers:
            del out["teachers"]
        for teacher, changes in self.teacher_params:
            out.update({f"{teacher}_{k}": v for k, v in changes})
        return out

    @classmethod
    def from_dict(cls, data: dict) -> ExperimentConfig:
        """The config of a :meth:`to_dict` dict (flat ``<teacher>_<parameter>`` settings too); ValueError naming a bad one."""
        if not isinstance(data, dict):
            raise ArgumentTypeError(f"settings must be a mapping, got {type(data).__name__}")
        flat = teacher_settings()
        unknown = [k for k in data if k not in _FIELDS and k not in flat]
        if unknown:
            raise ValueError(f"unknown settings {sorted(unknown, key=str)}")
        kwargs = {k: v for k, v in data.items() if k in _FIELDS}
        params: dict[str, dict] = {}
        if "teacher_params" in kwargs:
            params = {t: dict(ps) for t, ps in _params_mapping(kwargs.pop("teacher_params")).items()}
        for key in (k for k in data if k in flat):
            teacher, param = flat[key]
            if param in params.setdefault(teacher, {}):
                raise ValueError(f"setting {key!r} is given twice (also in teacher_params)")
            params[teacher][param] = data[key]
        return cls(**kwargs, teacher_params=params)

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
        """The names of the config's teachers, in the order of its runs: mixtures, learner-sensitive, ``teachers``."""
        return [mixture_name(p) for p in self.mixtures] + ([SENSITIVE] if self.sensitive else []) + list(self.teachers)

    @staticmethod
    def teacher_choice(names) -> dict:
        """The settings ``mixtures``, ``sensitive`` and ``teachers`` that run exactly the teachers ``names``."""
        out: dict = {"mixtures": [], "sensitive": False, "teachers": []}
        for name in names:
            spec = teacher_spec(name)
            if spec.family == MIXTURE_FAMILY:
                out["mixtures"].append(spec.p_instruct)
            elif spec is LEARNER_SENSITIVE:
                out["sensitive"] = True
            else:
                out["teachers"].append(spec.name)
        return out


_FIELDS = frozenset(f.name for f in fields(ExperimentConfig))


def config_settings() -> tuple[str, ...]:
    """The settings a config file or a sweep may give: ExperimentConfig's fields, then the teachers' parameters."""
    return tuple(f.name for f in fields(ExperimentConfig) if f.name != "teacher_params") + tuple(teacher_settings())


def _params_mapping(value) -> dict:
    """``teacher_params`` as ``{teacher: {parameter: value}}``: from a mapping, or the kept pairs."""
    if isinstance(value, dict):
        items = value.items()
    elif isinstance(value, (tuple, list)) and all(isinstance(x, (tuple, list)) and len(x) == 2 for x in value):
        items = value
    else:
        raise ArgumentTypeError(f"teacher_params must map teachers to their parameters, got {value!r:.80}")
    out = {}
    for teacher, changes in items:
        if isinstance(changes, (tuple, list)):
            try:
                changes = dict(changes)
            except (TypeError, ValueError):
                raise ArgumentTypeError(f"teacher_params of {teacher!r} must map parameters to values") from None
        if not isinstance(changes, dict):
            raise ArgumentTypeError(f"teacher_params of {teacher!r} must map parameters to values, got {changes!r:.60}")
        out[teacher] = changes
    return out


def _normal_params(value) -> tuple:
    """``teacher_params`` checked, in the registry's order, the values at their defaults left out."""
    given = _params_mapping(value)
    for teacher in given:
        spec = teacher_spec(teacher)
        if spec.family is not None or not spec.parameters:
            raise ValueError(f"teacher_params: teacher {teacher!r} has no parameters")
    out = []
    for spec in registered():
        if spec.name not in given:
            continue
        checked = spec.params(given[spec.name], prefix=f"{spec.name}_")
        changed = tuple(
            (p.name, checked[p.name])
            for p in spec.parameters
            if not (checked[p.name] == p.default and type(checked[p.name]) is type(p.default))
        )
        if changed:
            out.append((spec.name, changed))
    return tuple(out)


def _tuple_of(values, name: str, kind) -> tuple:
    """``values`` (a tuple or list) as a tuple, every item a ``kind``: "name", "int" or "number"."""
    if not isinstance(values, (tuple, list)):
        raise ArgumentTypeError(f"{name} must be a list, got {values!r}")
    test = {"name": lambda v: isinstance(v, str), "int": is_int, "number": is_number}[kind]
    for v in values:
        if not test(v):
            raise ArgumentTypeError(f"{name} must be a list of {kind}s, got {v!r} in {list(values)!r}")
    return tuple(values)


def make_teacher(world: World, label: str, preset: str = "paper", **params) -> Teacher:
    """A fresh teacher for one run: a mixture ``"0.5"``, ``"sensitive"`` or another registered teacher.

    ``params``: the teacher's parameters that differ from its defaults (for ``"sensitive"``:
    ``rule``, ``bias``, ``w_last``, ``w_score``, ``w_setback``, ``memory``). The registry's
    :meth:`~normlab.core.teacher_specs.TeacherSpec.make`.
    """
    return teacher_spec(label).make(world, params, preset)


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
    seconds: float | None = 0.0
    """Wall time of the computation; None where it would make the files depend on the machine (sweeps)."""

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


def _fmt(x) -> str:
    """A CSV cell: 6 significant digits, empty for a missing value (None or NaN)."""
    return "" if x is None or np.isnan(x) else f"{x:.6g}"


def check_output_folder(out) -> Path:
    """``out`` as a Path if results can be written there, else a ValueError/OSError saying why.

    ``out`` may be missing (it is created), or a folder that holds only :data:`OUTPUT_FILES`
    (an earlier output folder: it is replaced as a whole, so no stale file remains). A file, or a
    folder holding anything else, is refused: replacing it would delete what is not ours. The
    parent must be a folder (created if missing) where a new folder can be made.
    """
    return atomic_check_output_folder(out, _refuse_foreign)


def _refuse_foreign(folder: Path, shown: Path) -> None:
    try:
        entries = sorted(os.listdir(folder))
    except OSError as e:
        raise type(e)(e.errno, f"cannot read the output folder {str(shown)!r}: {e.strerror}") from None
    foreign = [e for e in entries if e not in OUTPUT_FILES]
    if foreign:
        listed = ", ".join(foreign[:5]) + (", ..." if len(foreign) > 5 else "")
        raise ValueError(
            f"output folder {str(shown)!r} holds files that normlab did not write ({listed}); "
            "it would be replaced as a whole: give a new folder or an earlier output folder"
        )


def output_stage(out):
    """A context manager: a temporary folder beside ``out`` that becomes ``out`` when the block ends.

    ``out`` is checked first (:func:`check_output_folder`) and the temporary folder made at once,
    so a bad output path fails before any computing. On an exception (KeyboardInterrupt included)
    the temporary folder is removed and ``out`` is left as it was.
    """
    out = check_output_folder(out)
    return staged_directory(out, may_replace=lambda t: _refuse_foreign(t, out))


def write_results(
    result: ExperimentResult, out: str | Path, extra: Callable[[Path], None] | None = None
) -> dict[str, Path]:
    """Write curves.csv, mean_curves.csv, summary.json and config.json into ``out``, all or nothing.

    The files are written into a temporary folder beside ``out`` (then ``extra(folder)``, which may
    add figures) and the folder is moved into place as a whole (:func:`output_stage`): an
    interrupted or failed write leaves ``out`` as it was, and a rerun into an earlier output
    folder leaves no file of the earlier run. See :func:`check_output_folder` for what ``out``
    may be. Returns the paths of the four files in ``out``.
    """
    with output_stage(out) as stage:
        paths = write_files(result, stage)
        if extra is not None:
            extra(stage)
    return final_paths(paths, out)


def final_paths(paths: dict[str, Path], out) -> dict[str, Path]:
    """The paths of files written into a stage of ``out``, once the stage has become ``out``."""
    out = Path(out)
    final = Path(os.path.realpath(out)) if out.is_symlink() else out
    return {k: final / p.name for k, p in paths.items()}


def write_files(result: ExperimentResult, out: Path) -> dict[str, Path]:
    """Write the four result files into the existing folder ``out`` (no staging: see :func:`write_results`)."""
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
            p = c.teacher if mixture_p(c.teacher) is not None else ""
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
    seconds = None if result.seconds is None else round(result.seconds, 2)
    paths["summary"].write_text(json.dumps({"seconds": seconds, "conditions": result.summary()}, indent=2) + "\n")
    paths["config"] = out / "config.json"
    paths["config"].write_text(json.dumps(result.config.to_dict(), indent=2) + "\n")
    return paths


def load_config(path: str | Path, limits: ConfigLimits = DEFAULT_CONFIG_LIMITS) -> ExperimentConfig:
    """The :class:`ExperimentConfig` stored in a ``config.json``; ValueError/OSError naming what is wrong.

    The file is bounded by ``limits`` (:class:`~normlab.base.config_files.ConfigLimits`: its size, then
    every count of the experiment), and a key given twice is refused.
    """
    path = Path(path)
    where = f"config file {str(path)!r}"
    data = parse_json(read_config_text(path, where, limits), where)
    if not isinstance(data, dict):
        raise ValueError(f"{where} must hold a JSON object, got {type(data).__name__}")
    known = set(config_settings()) | {"teacher_params"}
    unknown = sorted(set(data) - known, key=str)
    if unknown:
        raise ValueError(f"{where} has unknown settings {unknown}")
    for key in ("worlds", "mixtures", "teachers", "violating_features"):
        if key in data:
            if not isinstance(data[key], list):
                raise ValueError(f"{where}: {key!r} must be a list, got {short(data[key])}")
            data[key] = tuple(data[key])
    try:
        cfg = ExperimentConfig.from_dict(data)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{where}: {e}") from None
    limits.check_experiment(cfg, where)
    return cfg

"""The settings of a Figure-2 run: :class:`ExperimentConfig` (what ``config.json`` holds) and :func:`load_config`.

The presets ``"paper"`` and ``"reference"`` it chooses between are the table of
:mod:`normlab.core.presets`; :mod:`normlab.run.experiments` runs a config and
:mod:`normlab.run.results` writes what it gives.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Literal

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
from ..core.learning import LearnerConfig
from ..core.presets import PRESETS, preset_named
from ..core.teacher_specs import (
    LEARNER_SENSITIVE,
    MIXTURE_FAMILY,
    mixture_name,
    registered,
    teacher_settings,
    teacher_spec,
)
from ..core.teachers import Teacher
from ..core.worlds import World, named_world
from .training import TrainingConfig

__all__ = [
    "ExperimentConfig",
    "PAPER_MIXTURES",
    "SENSITIVE",
    "load_config",
    "config_settings",
]

#: Figure 2's P(instruct) values, from pure demonstration to pure evaluation.
PAPER_MIXTURES: tuple[float, ...] = (1.0, 0.9, 0.7, 0.5, 0.3, 0.1, 0.0)
#: Name of the learner-sensitive teacher (the eighth curve; :data:`~normlab.core.teacher_specs.LEARNER_SENSITIVE`).
SENSITIVE = LEARNER_SENSITIVE.name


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
    """``"paper"`` or ``"reference"`` (every choice of the authors' scripts): a row of
    :data:`~normlab.core.presets.PRESET_TABLE`."""
    # the learner's settings, with LearnerConfig's defaults (one definition: core.learning)
    beta: float = LearnerConfig.beta
    gamma: float = LearnerConfig.gamma
    iterations: int = LearnerConfig.iterations
    learning_rate: float = LearnerConfig.learning_rate
    instruction_batch: int = LearnerConfig.instruction_batch
    instruction_steps: int = LearnerConfig.instruction_steps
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
        check_choice(self.preset, "preset", PRESETS)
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
            evaluation_scaling=preset_named(self.preset).evaluation_scaling,
        )

    def training_config(self) -> TrainingConfig:
        return TrainingConfig(
            episodes=self.episodes,
            max_steps=self.max_steps,
            violation_definition=preset_named(self.preset).violation_definition,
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

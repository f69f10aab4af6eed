"""Teachers as data: a registry of :class:`TeacherSpec` (name, parameters, how to build one, label, colour).

A teacher of an experiment, a sweep or a teaching session is named by a string, and every
consumer asks that name's spec instead of testing the string: Figure 2's runs build it
(:meth:`TeacherSpec.make`), the cost estimate asks its share of instructions, the figures its
label, colour and line style, a config file its parameters. A name is

- a registered teacher (:func:`register`): ``"sensitive"``, the learner-sensitive teacher of
  Sec. III-A's findings (:class:`~normlab.core.teachers.LearnerSensitiveTeacher`); or
- a member of the mixture family, named by its probability of instructing ``p`` written as
  ``f"{p:g}"`` (``"1"``, ``"0.5"``, ``"0"``): demonstration with probability p, else evaluation
  (:class:`~normlab.core.teachers.MixedTeacher`, the seven curves of Fig. 2); :func:`mixture`.

A spec is registered once, where it is defined, as Gymnasium registers its environments; its
parameters are data with defaults (as CleanRL's ``Args``), so a config holds only the values that
differ (:class:`~normlab.run.experiments.ExperimentConfig` ``teacher_params``; in a config file a
flat setting ``<teacher>_<parameter>``, e.g. ``sensitive_w_score``, :func:`teacher_settings`).
Adding a teacher is its class and one :func:`register` call (CONTRIBUTING.md).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import lru_cache

from ..base.checks import ArgumentTypeError, check_choice, check_probability
from .presets import PRESETS, preset_named
from .teachers import (
    DemonstrationTeacher,
    EvaluativeTeacher,
    LearnerSensitiveTeacher,
    MixedTeacher,
    Teacher,
    check_sensitive_params,
)
from .worlds import World

__all__ = [
    "Parameter",
    "TeacherSpec",
    "PRESETS",
    "MIXTURE_FAMILY",
    "LEARNER_SENSITIVE",
    "register",
    "unregister",
    "registered",
    "teacher_spec",
    "mixture",
    "mixture_name",
    "mixture_p",
    "teacher_settings",
    "paper_parts",
]

#: The family name of the mixtures (:attr:`TeacherSpec.family`).
MIXTURE_FAMILY = "mixture"


@dataclass(frozen=True)
class Parameter:
    """One parameter of a teacher: its name (an argument of the teacher's class), default and meaning."""

    name: str
    default: object
    doc: str = ""


@dataclass(frozen=True)
class TeacherSpec:
    """A teacher as data: what a config names, how to build one for a run, and how it is drawn.

    Attributes:
        name: its name in configs, result files (the ``teacher`` column, ``summary.json``'s
            ``"world/teacher"`` keys), sweeps (``teacher: NAME``) and the command line.
        build: ``build(world, params, preset) -> Teacher``, a fresh teacher for one run; ``params``
            holds every parameter, checked; ``preset`` is ``"paper"`` or ``"reference"`` (the
            authors' scripts' demonstrator and evaluator, :func:`paper_parts`). Randomness is not
            an argument: a teacher draws from the generator handed to each ``feedback`` call.
        label: its legend text (``"learner-sensitive"``, ``"A:E = 0.7:0.3"``).
        colour: its line colour (hex, at least 3:1 on white); None for a mixture, coloured along
            :data:`~normlab.views.style.MIXTURE_COLOURS` by its place among the config's mixtures.
        short_label: the legend text under a title "A:E"; the label if None.
        dashed: drawn dashed (a teacher whose share of instructions changes).
        parameters: its parameters with their defaults.
        check: ``check(prefix=..., **params) -> dict`` checks every parameter (errors name
            ``prefix + name``); None: any value is taken.
        p_instruct: a constant probability of instructing (the mixtures); None otherwise.
        instruct_share: ``instruct_share(params) -> float``, the share of steps that instruct for the
            cost estimate (:mod:`normlab.run.cost`); p_instruct if None, else 0.5.
        family: :data:`MIXTURE_FAMILY` for the mixtures, None for a registered teacher.
        doc: one line on what it does.
    """

    name: str
    build: Callable[[World, dict, str], Teacher]
    label: str
    colour: str | None = None
    short_label: str | None = None
    dashed: bool = False
    parameters: tuple[Parameter, ...] = ()
    check: Callable[..., dict] | None = None
    p_instruct: float | None = None
    instruct_share: Callable[[dict], float] | None = None
    family: str | None = None
    doc: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name or self.name != self.name.strip() or "/" in self.name:
            raise ValueError(
                f"a teacher's name must be a non-empty string without '/' or edge spaces, got {self.name!r}"
            )
        if not callable(self.build):
            raise ArgumentTypeError(f"teacher {self.name!r}: build must be callable, got {self.build!r:.60}")
        names = [p.name for p in self.parameters]
        if len(set(names)) != len(names):
            raise ValueError(f"teacher {self.name!r}: parameters must not repeat a name, got {names}")

    @property
    def legend(self) -> str:
        """The legend text under a title "A:E" (:attr:`short_label`, else :attr:`label`)."""
        return self.short_label if self.short_label is not None else self.label

    def defaults(self) -> dict:
        """Every parameter at its default: ``{name: default}``."""
        return {p.name: p.default for p in self.parameters}

    def params(self, changes: Mapping | None = None, prefix: str = "") -> dict:
        """Every parameter, the defaults updated with ``changes``, checked; errors name ``prefix + name``."""
        changes = {} if changes is None else changes
        if not isinstance(changes, Mapping):
            raise ArgumentTypeError(f"{prefix or 'parameters'} must be a mapping of parameters, got {changes!r:.60}")
        unknown = [k for k in changes if k not in self.defaults()]
        if unknown:
            known = ", ".join(p.name for p in self.parameters) or "none"
            raise ValueError(f"teacher {self.name!r} has no parameter {unknown[0]!r} (its parameters: {known})")
        out = {**self.defaults(), **changes}
        return dict(self.check(**out, prefix=prefix)) if self.check is not None else out

    def make(self, world: World, params: Mapping | None = None, preset: str = "paper") -> Teacher:
        """A fresh teacher for one run on ``world`` (``params``: changes from the defaults)."""
        check_choice(preset, "preset", PRESETS)
        return self.build(world, self.params(params), preset)

    def share(self, params: Mapping | None = None) -> float:
        """The share of steps that instruct, for the cost estimate (see :attr:`instruct_share`)."""
        if self.instruct_share is not None:
            return float(self.instruct_share(self.params(params)))
        return self.p_instruct if self.p_instruct is not None else 0.5


_REGISTRY: dict[str, TeacherSpec] = {}


def register(spec: TeacherSpec) -> TeacherSpec:
    """Add ``spec`` to the registry (once: a name may not be taken twice, nor be a P(instruct)); returns it."""
    if not isinstance(spec, TeacherSpec):
        raise ArgumentTypeError(f"register takes a TeacherSpec, got {spec!r:.60}")
    if spec.name in _REGISTRY:
        raise ValueError(f"a teacher named {spec.name!r} is registered already")
    if mixture_p(spec.name) is not None or spec.family is not None:
        raise ValueError(f"{spec.name!r} names a mixture (a P(instruct)); give a registered teacher another name")
    _REGISTRY[spec.name] = spec
    return spec


def unregister(name: str) -> TeacherSpec:
    """Take a registered teacher out again (a test or a notebook that registered one for a while); returns it."""
    if not isinstance(name, str) or name not in _REGISTRY or _REGISTRY[name] is LEARNER_SENSITIVE:
        known = ", ".join(repr(n) for n in _REGISTRY if _REGISTRY[n] is not LEARNER_SENSITIVE) or "none"
        raise ValueError(f"no teacher {name!r} to unregister (the built-in 'sensitive' stays; registered: {known})")
    return _REGISTRY.pop(name)


def registered() -> tuple[TeacherSpec, ...]:
    """The registered teachers (not the mixture family), in the order of registration."""
    return tuple(_REGISTRY.values())


def mixture_p(name) -> float | None:
    """The P(instruct) of a mixture's name (``"0.5"`` -> 0.5), None for any other string."""
    if not isinstance(name, str):
        return None
    try:
        p = float(name)
    except ValueError:
        return None
    return p if 0.0 <= p <= 1.0 else None


def mixture_name(p: float) -> str:
    """The name of the mixture that instructs with probability ``p``: ``f"{p:g}"``."""
    return f"{check_probability(p, 'P(instruct)'):g}"


def paper_parts(world: World, preset: str = "paper") -> tuple[DemonstrationTeacher, EvaluativeTeacher]:
    """The demonstrator and evaluator of a preset: the paper's, or the authors' scripts' (``"reference"``)."""
    row = preset_named(preset)  # the table of normlab.core.presets
    return DemonstrationTeacher(world, **dict(row.demonstrator)), EvaluativeTeacher(world, **dict(row.evaluator))


def mixture(p: float) -> TeacherSpec:
    """The spec of the mixture that instructs with probability ``p`` (a member of the mixture family)."""
    name = mixture_name(p)
    p = float(p)
    return TeacherSpec(
        name=name,
        build=lambda world, params, preset: MixedTeacher(*paper_parts(world, preset), p),
        label=f"A:E = {p:g}:{1 - p:.1g}",
        short_label=f"{p:g}:{1 - p:.1g}",
        p_instruct=p,
        family=MIXTURE_FAMILY,
        doc=f"demonstrates with probability {p:g}, else evaluates (Fig. 2)",
    )


@lru_cache(maxsize=256)
def _mixture_spec(p: float) -> TeacherSpec:
    """:func:`mixture` made once per P for :func:`teacher_spec` (a frozen spec): a results file's
    rows name a few mixtures thousands of times (building a spec per row took half of reading
    Figure 2's mean_curves.csv)."""
    return mixture(p)


def teacher_spec(name) -> TeacherSpec:
    """The spec that ``name`` names: a registered teacher or a mixture (its P(instruct)).

    An unknown name is a ValueError that names it and the known names.
    """
    if isinstance(name, str) and name in _REGISTRY:
        return _REGISTRY[name]
    p = mixture_p(name)
    if p is not None:
        return _mixture_spec(p)
    known = ", ".join(repr(n) for n in _REGISTRY)
    shown = repr(name) if len(repr(name)) <= 60 else repr(name)[:57] + "..."
    raise ValueError(
        f"teacher must be a probability of instructing in [0, 1] (a mixture) or one of {known}, got {shown}"
    )


def teacher_settings() -> dict[str, tuple[str, str]]:
    """The flat settings of the registered teachers' parameters: ``{"sensitive_w_score": ("sensitive", "w_score")}``."""
    return {f"{s.name}_{p.name}": (s.name, p.name) for s in _REGISTRY.values() for p in s.parameters}


def _sensitive_share(params: dict) -> float:
    """Its starting rate sigmoid(bias); 1 for rule='scripts', whose rate follows the metrics (the dearest case)."""
    if params["rule"] == "scripts":
        return 1.0
    return 1.0 / (1.0 + math.exp(-params["bias"]))


#: The learner-sensitive teacher (Sec. III-A's findings), Figure 2's eighth curve.
LEARNER_SENSITIVE = register(
    TeacherSpec(
        name="sensitive",
        build=lambda world, params, preset: LearnerSensitiveTeacher(*paper_parts(world, preset), **params),
        label="learner-sensitive",
        colour="#000000",
        dashed=True,
        parameters=(
            Parameter("rule", "findings", "``findings`` (normlab's, from the study) or ``scripts`` (the authors')"),
            Parameter("bias", 2.0, "the logit of instructing at the start"),
            Parameter("w_last", 1.0, "how much an appropriate last proposal lowers that logit"),
            Parameter("w_score", 4.0, "how much the accumulated score lowers it"),
            Parameter("w_setback", 5.0, "how much a setback after accumulated success raises it"),
            Parameter("memory", 0.9, "the weight of the past in the accumulated score, in [0, 1)"),
        ),
        check=check_sensitive_params,
        instruct_share=_sensitive_share,
        doc="instructs at the start and after a setback, evaluates once the robot does well",
    )
)

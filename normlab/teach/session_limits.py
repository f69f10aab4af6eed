"""What a session file may ask for, and how its fields are read: bounded work, errors that name the field.

A session file is something a student mails to an instructor, so the loader treats it as
untrusted: every field is read through a checker below that raises a ``ValueError`` naming the
field and the value, and the work the file can ask for (world size, sweeps, gradient steps,
recorded steps, bytes) is bounded by a :class:`Limits`. The defaults (:data:`DEFAULT_LIMITS`)
are far above any teaching session a person gives; to load a bigger file on purpose, pass
``limits=Limits(max_work=1e12, ...)`` (or ``dataclasses.replace(DEFAULT_LIMITS, ...)``) to
:meth:`~normlab.teach.session.TeachingSession.load` / ``from_json``.

Shape letters: ``S`` states, ``A`` actions, ``F`` features.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, fields

import numpy as np

from ..base.checks import check_int, check_number, is_bool, is_int, is_number
from ..base.text import short
from ..core.feedback import EVALUATION, INSTRUCTION, kind_named

__all__ = [
    "Limits",
    "DEFAULT_LIMITS",
    "replay_work",
    "file_int",
    "file_number",
    "file_numbers",
    "file_str",
    "file_bool",
    "file_list",
    "short",
]

#: An integral float above this may not be the integer its writer meant (float64 has 53 bits).
_EXACT_FLOAT_INT = 2**53


@dataclass(frozen=True)
class Limits:
    """Bounds on what a session file may ask the loader to do (see the module docstring).

    The error for a file over a limit names the limit and the value; raise the limit on purpose
    with ``Limits(<field>=...)``. Work is counted in *cell sweeps*: one (s, a) entry in one sweep
    of Algorithm 1, forward or backward (about 4e8 a second on one core of the machine in the
    README's performance table), summed over the replay of every recorded step.
    """

    max_bytes: int = 64 * 2**20
    """Size of the file (64 MiB; a 10,000-step session of the 6x6 is about 7 MB)."""
    max_recorded_steps: int = 50_000
    """Recorded steps (the replay takes every one)."""
    max_states: int = 1024
    """States S of the world (a 32x32 grid); its dense transitions hold S * A * S floats."""
    max_actions: int = 8
    """Actions A of a general world (grids have 5)."""
    max_features: int = 256
    """Features F."""
    max_iterations: int = 1000
    """Sweeps of Algorithm 1 in the learner's config (paper: 50)."""
    max_instruction_steps: int = 10_000
    """Gradient steps per instruction in the learner's config (paper: 100)."""
    max_instruction_batch: int = 100_000
    """Instruction batch of the learner's config (paper: 100)."""
    max_work: float = 2e10
    """Cell sweeps of the whole replay (about a minute here; 5,000 instructions on the 6x6 at the paper's settings are 9e9)."""

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name == "max_work":
                check_number(v, "Limits.max_work", 0, low_open=True, finite=False)
            else:
                check_int(v, f"Limits.{f.name}", 1)

    def check(self, name: str, value: float, what: str) -> None:
        """Raise ValueError if ``value`` (``what`` the file asks for) exceeds the limit ``name``."""
        limit = getattr(self, name)
        if value > limit:
            raise ValueError(
                f"session file is over the loader's limit {name} = {limit:,.6g}: {what} is {value:,.6g}; "
                f"if you trust the file, load it with limits=Limits({name}=...)"
            )


#: The limits :meth:`~normlab.teach.session.TeachingSession.load` uses unless given others.
DEFAULT_LIMITS = Limits()


def replay_work(kinds: Sequence[str], config, taught: tuple[int, int], ground: tuple[int, int] | None) -> float:
    """Cell sweeps of replaying steps of ``kinds`` (see :class:`Limits`).

    taught, ground: (S, A) of the taught world and of the ground world when teaching on an
    abstraction (None without). A step plans and measures its policy (the goal-success walk is
    S steps of S * A); an instruction adds ``instruction_steps`` forward and backward passes, an
    evaluation one.
    """
    s, a = taught
    plan = float(config.iterations) * s * a
    measure = plan + float(s) * s * a
    if ground is not None:
        gs, ga = ground
        measure += float(config.iterations) * gs * ga + float(gs) * gs * ga
    losses = [kind_named(k).likelihood for k in kinds]  # a step costs what its kind's update costs
    n_instr = losses.count(INSTRUCTION.likelihood)
    n_eval = losses.count(EVALUATION.likelihood)
    return len(kinds) * measure + n_instr * 2 * plan * config.instruction_steps + n_eval * 2 * plan


def _where(where: str, key: str) -> str:
    return f"session file: {where}'{key}'" if where else f"session file: '{key}'"


def file_int(value, where: str, key: str, low: int | None = None, high: int | None = None) -> int:
    """An int field of a file: a JSON integer (or an integral float, as the JavaScript twin may write one)."""
    ok = is_int(value)
    if not ok and isinstance(value, float) and value.is_integer() and abs(value) <= _EXACT_FLOAT_INT:
        ok, value = True, int(value)
    rng = ""
    if low is not None and high is not None:
        rng = f" in {low}..{high}"
    elif low is not None:
        rng = f" >= {low}"
    if not ok:
        raise ValueError(f"{_where(where, key)} must be an integer{rng}, got {short(value)}")
    v = int(value)
    if (low is not None and v < low) or (high is not None and v > high):
        raise ValueError(f"{_where(where, key)} must be an integer{rng}, got {v}")
    return v


def file_number(value, where: str, key: str, low: float | None = None, high: float | None = None) -> float:
    """A finite number field of a file (``null`` is not a number here)."""
    if not is_number(value):
        raise ValueError(f"{_where(where, key)} must be a number, got {short(value)}")
    v = float(value)
    if not math.isfinite(v) or (low is not None and v < low) or (high is not None and v > high):
        rng = f" in [{low}, {high}]" if low is not None and high is not None else ""
        raise ValueError(f"{_where(where, key)} must be a finite number{rng}, got {short(value)}")
    return v


def file_numbers(value, where: str, key: str, n: int, low: float | None = None, high: float | None = None):
    """A list of ``n`` finite numbers -> float64 array (n,)."""
    if not isinstance(value, (list, tuple)) or len(value) != n:
        got = f"{len(value)} entries" if isinstance(value, (list, tuple)) else short(value)
        raise ValueError(f"{_where(where, key)} must be a list of {n} numbers, got {got}")
    return np.array([file_number(x, where, f"{key}[{j}]", low, high) for j, x in enumerate(value)], dtype=np.float64)


def file_str(value, where: str, key: str, choices: Sequence[str] | None = None) -> str:
    if not isinstance(value, str) or (choices is not None and value not in choices):
        expected = f"one of {list(choices)}" if choices is not None else "a string"
        raise ValueError(f"{_where(where, key)} must be {expected}, got {short(value)}")
    return value


def file_bool(value, where: str, key: str) -> bool:
    if not is_bool(value):
        raise ValueError(f"{_where(where, key)} must be true or false, got {short(value)}")
    return bool(value)


def file_list(value, where: str, key: str, max_len: int | None = None) -> list:
    if not isinstance(value, (list, tuple)):
        raise ValueError(f"{_where(where, key)} must be a list, got {short(value)}")
    if max_len is not None and len(value) > max_len:
        raise ValueError(f"{_where(where, key)} has {len(value)} entries, more than {max_len}")
    return list(value)

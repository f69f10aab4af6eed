"""Answer checks for the book's "your turn" cells: the reader fills in a value and gets feedback.

Every exercise with a checkable answer registers a check under its label (the ``{exercise}``
label in the chapter), in the module of its chapter (``normlab/exercises/chNN.py``). A check
computes the right answer from normlab itself, so no answer is hard-coded in a notebook, and
tells the reader whether their value is right without raising, so a notebook with an
unanswered exercise still runs top to bottom (the book's cells are tests too):

    >>> from normlab.exercises import check, verdict
    >>> check("ex-worlds-count", None)
    ex-worlds-count: not answered yet (replace None, run again).
    >>> verdict("ex-worlds-count", 8)
    'ex-worlds-count: correct.'

:func:`check` prints the verdict (and returns nothing, so a cell that ends with it shows it
once); :func:`verdict` returns it without printing, for solutions that assert on it.

Shape letters: as in the rest of normlab.
"""

from __future__ import annotations

import importlib
import math
import pkgutil
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

__all__ = ["Check", "register", "check", "verdict", "checks", "answer_of"]


@dataclass(frozen=True)
class Check:
    """An exercise's check.

    Attributes:
        label: the exercise's label in the book (``ex-...``).
        answer: computes the right answer from normlab (no argument).
        tolerance: how close a numeric answer must be (absolute), 0 for exact.
        hint: said when the answer is wrong.
    """

    label: str
    answer: Callable[[], object]
    tolerance: float = 0.0
    hint: str = ""


_CHECKS: dict[str, Check] = {}


def register(label: str, tolerance: float = 0.0, hint: str = "") -> Callable:
    """Decorator: register ``fn`` (no arguments, returns the right answer) as the check of ``label``."""

    def wrap(fn: Callable[[], object]) -> Callable[[], object]:
        if label in _CHECKS:
            raise ValueError(f"exercise {label!r} has two checks")
        _CHECKS[label] = Check(label, fn, float(tolerance), hint)
        return fn

    return wrap


def _load_all() -> None:
    for mod in pkgutil.iter_modules(__path__):
        importlib.import_module(f"{__name__}.{mod.name}")


def checks() -> dict[str, Check]:
    """Every registered check, by label."""
    _load_all()
    return dict(_CHECKS)


def answer_of(label: str):
    """The right answer of an exercise (for tests and for the solutions)."""
    table = checks()
    if label not in table:
        raise ValueError(f"no exercise {label!r}: known are {sorted(table)}")
    return table[label].answer()


def _same(mine, right, tolerance: float) -> bool:
    if isinstance(right, (bool, np.bool_)):
        return isinstance(mine, (bool, np.bool_)) and bool(mine) == bool(right)
    if isinstance(right, str):
        return isinstance(mine, str) and mine.strip().lower() == right.strip().lower()
    if isinstance(right, (set, frozenset)):
        try:
            return set(mine) == set(right)
        except TypeError:
            return False
    try:
        a = np.asarray(mine, dtype=np.float64)
        b = np.asarray(right, dtype=np.float64)
    except (TypeError, ValueError):
        return False
    return a.shape == b.shape and bool(np.all(np.abs(a - b) <= tolerance))


def verdict(label: str, mine) -> str:
    """Whether ``mine`` answers exercise ``label``: "correct", "not quite" (with a hint) or "not answered yet"."""
    table = checks()
    if label not in table:
        return f"{label}: no such exercise (known: {', '.join(sorted(table))})"
    if mine is None or mine is Ellipsis or (isinstance(mine, float) and math.isnan(mine)):
        return f"{label}: not answered yet (replace None, run again)."
    c = table[label]
    if _same(mine, c.answer(), c.tolerance):
        return f"{label}: correct."
    return f"{label}: not quite ({mine!r})." + (f" Hint: {c.hint}" if c.hint else "")


def check(label: str, mine) -> None:
    """Print the :func:`verdict` of ``mine`` for exercise ``label`` (never raises; returns None)."""
    print(verdict(label, mine))

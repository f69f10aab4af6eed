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

import copy
import enum
import importlib
import math
import pkgutil
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

__all__ = ["Check", "register", "check", "verdict", "checks", "answer_of", "page_check"]


@dataclass(frozen=True)
class Check:
    """An exercise's check.

    Attributes:
        label: the exercise's label in the book (``ex-...``).
        answer: computes the right answer from normlab (no argument).
        tolerance: how close a numeric answer must be (absolute), 0 for exact.
        hint: said when the answer is wrong.
        choices: the answers a reader picks from, when the answer is a choice (the static page
            shows them as radio buttons; each is judged by :func:`verdict`).
    """

    label: str
    answer: Callable[[], object]
    tolerance: float = 0.0
    hint: str = ""
    choices: tuple = ()


_CHECKS: dict[str, Check] = {}


def register(label: str, tolerance: float = 0.0, hint: str = "", choices=()) -> Callable:
    """Decorator: register ``fn`` (no arguments, returns the right answer) as the check of ``label``."""

    def wrap(fn: Callable[[], object]) -> Callable[[], object]:
        if label in _CHECKS:
            raise ValueError(f"exercise {label!r} has two checks")
        _CHECKS[label] = Check(label, fn, float(tolerance), hint, tuple(choices))
        return fn

    return wrap


def _load_all() -> None:
    for mod in pkgutil.iter_modules(__path__):
        importlib.import_module(f"{__name__}.{mod.name}")


def checks() -> dict[str, Check]:
    """Every registered check, by label."""
    _load_all()
    return dict(_CHECKS)


_ANSWERS: dict[str, object] = {}


def _right_answer(check: Check):
    """``check.answer()``, computed once (some train a robot; every answer is deterministic)."""
    if check.label not in _ANSWERS:
        _ANSWERS[check.label] = check.answer()
    return _ANSWERS[check.label]


def answer_of(label: str):
    """The right answer of an exercise (for tests and for the solutions; a copy, so changing it changes no check)."""
    table = checks()
    if label not in table:
        raise ValueError(f"no exercise {label!r}: known are {sorted(table)}")
    return copy.deepcopy(_right_answer(table[label]))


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
    if _same(mine, _right_answer(c), c.tolerance):
        return f"{label}: correct."
    return f"{label}: not quite ({mine!r})." + (f" Hint: {c.hint}" if c.hint else "")


def check(label: str, mine) -> None:
    """Print the :func:`verdict` of ``mine`` for exercise ``label`` (never raises; returns None)."""
    print(verdict(label, mine))


def _choice_text(choice) -> str:
    return choice.name if isinstance(choice, enum.Enum) else str(choice)


def page_check(label: str) -> dict | None:
    """What a static book page needs to check exercise ``label`` without a kernel (JSON-able), or None.

    Made from the same :class:`Check` as :func:`verdict`, so the page's answers are not typed twice:

    - a choice: ``{"kind": "choice", "choices": [{"text", "correct"}, ...]}``, each choice judged
      here by :func:`verdict`;
    - a number, or numbers: ``{"kind": "number" | "numbers" | "set", "answer", "tolerance"}``, which
      the page compares as :func:`verdict` does (same shape, every number within the tolerance; a
      set: the same members);

    both with ``label``, ``hint`` and ``prompt`` (what the input asks for). None for answers the
    page cannot take (text without choices, nested arrays, None).
    """
    table = checks()
    if label not in table:
        raise ValueError(f"no exercise {label!r}: known are {sorted(table)}")
    c = table[label]
    base = {"label": label, "hint": c.hint}
    if c.choices:
        choices = [{"text": _choice_text(x), "correct": verdict(label, x) == f"{label}: correct."} for x in c.choices]
        if sum(x["correct"] for x in choices) != 1:
            raise ValueError(f"exercise {label!r}: exactly one of its choices must be correct, got {choices}")
        return base | {"kind": "choice", "choices": choices, "prompt": "Your answer"}
    right = _right_answer(c)
    if isinstance(right, (bool, np.bool_, str)) or right is None:
        return None
    if isinstance(right, (set, frozenset)):
        members = sorted(right)
        if not all(isinstance(x, (int, np.integer)) for x in members):
            return None
        prompt = "Your answer (whole numbers, separated by commas)"
        return base | {"kind": "set", "answer": [int(x) for x in members], "tolerance": 0.0, "prompt": prompt}
    try:
        value = np.asarray(right, dtype=np.float64)
    except (TypeError, ValueError):
        return None
    if value.ndim == 0:
        return base | {
            "kind": "number",
            "answer": float(value),
            "tolerance": c.tolerance,
            "prompt": "Your answer (a number)",
        }
    if value.ndim == 1:
        prompt = f"Your answer ({value.size} numbers, separated by commas)"
        return base | {"kind": "numbers", "answer": value.tolist(), "tolerance": c.tolerance, "prompt": prompt}
    return None

"""The checks of the book's "write it yourself" exercises: the reader's function against normlab's.

A coding exercise gives a skeleton function with ``# TODO`` lines that raises
``NotImplementedError`` until it is filled in. Its check (``check_softmax_vi`` in chapter 3's
module, and so on) runs the reader's function on a few seeded random cases, computes the same
outputs with normlab, and returns one verdict, never an exception:

- ``not written yet`` while the skeleton raises ``NotImplementedError`` (or returns None);
- on the first case that differs: which case, which output and entry (state, action, feature),
  expected and got, and a hint: when the reader's outputs are those of a known mistake (a
  *mistake* is a wrong implementation the check runs too) that mistake's hint, otherwise the
  hint of the first output that differs;
- ``correct`` when every case agrees within the tolerance.

Shape letters: ``S`` states, ``A`` actions, ``F`` features.
"""

from __future__ import annotations

import textwrap
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ..core.worlds import Action, Feature, GridWorld, World

__all__ = ["Output", "Case", "Mistake", "WrongReturn", "function_verdict", "entry_name", "random_grid", "random_world"]

#: How close the reader's numbers must be to normlab's: |got - expected| <= ATOL + RTOL |expected|.
RTOL = 1e-6
ATOL = 1e-9


@dataclass(frozen=True)
class Output:
    """One output of the exercise's function.

    Attributes:
        name: as the exercise names it ("Q", "V", "pi", ...).
        axes: the name of each dimension: "state", "action" or "feature" (() for a number).
        hint: said when this output is the first to differ and no known mistake explains it.
    """

    name: str
    axes: tuple[str, ...]
    hint: str


@dataclass(frozen=True)
class Case:
    """One random case: what it is (for the verdict), the arguments, and normlab's outputs by name."""

    description: str
    args: tuple
    expected: dict[str, np.ndarray]


@dataclass(frozen=True)
class Mistake:
    """A known wrong implementation: its outputs (same arguments, same names as the right ones) and its hint."""

    hint: str
    outputs: Callable[..., dict[str, np.ndarray]]


class WrongReturn(Exception):
    """Raised by an exercise's ``unpack`` when the reader's function returns the wrong kind of thing."""


def random_grid(rng: np.random.Generator, rows: tuple[int, int] = (1, 3), cols: tuple[int, int] = (2, 4)) -> GridWorld:
    """A random small grid world of the paper's five colours with one green goal cell and no context.

    rows and cols are inclusive ranges; the start cell is the top-left one (its colour).
    """
    fmap = rng.integers(0, 4, size=(int(rng.integers(rows[0], rows[1] + 1)), int(rng.integers(cols[0], cols[1] + 1))))
    if fmap.size < 2:
        fmap = np.concatenate([fmap, rng.integers(0, 4, size=(1, 1))], axis=1)
    flat = fmap.reshape(-1)
    flat[int(rng.integers(1, flat.size))] = Feature.GREEN
    return GridWorld(
        fmap, violating_features=(), start_features=(int(flat[0]),), n_features=len(Feature), name="random grid"
    )


def random_world(rng: np.random.Generator, n_states: int) -> World:
    """A random stochastic world: one-hot colours (state 1 green, the goal), every T(.|s, a) a random distribution."""
    colours = rng.integers(0, 4, size=n_states)
    colours[1] = Feature.GREEN
    trans = rng.dirichlet(np.full(n_states, 0.5), size=(n_states, len(Action)))
    return World(
        np.eye(len(Feature))[colours],
        trans,
        violating_features=(),
        start_features=(int(colours[0]),),
        name="random stochastic world",
    )


def entry_name(axes: Sequence[str], index: Sequence[int]) -> str:
    """``("state", "action"), (2, 1)`` -> ``"state 2, action RIGHT"``; a feature also gets its colour."""
    parts = []
    for axis, i in zip(axes, index):
        i = int(i)
        if axis == "action" and 0 <= i < len(Action):
            parts.append(f"action {Action(i).name}")
        elif axis == "feature" and 0 <= i < len(Feature):
            parts.append(f"feature {i} ({Feature(i).name.lower()})")
        else:
            parts.append(f"{axis} {i}")
    return ", ".join(parts)


def _close(got: np.ndarray, expected: np.ndarray) -> np.ndarray:
    return np.abs(got - expected) <= ATOL + RTOL * np.abs(expected)


def _as_arrays(got: dict, outputs: Sequence[Output], case: Case) -> dict[str, np.ndarray] | str:
    """The reader's outputs as float arrays of the expected shapes, or what is wrong with them."""
    arrays = {}
    for out in outputs:
        try:
            x = np.asarray(got[out.name], dtype=np.float64)
        except (TypeError, ValueError):
            return f"{out.name} is not numbers (got {type(got[out.name]).__name__})"
        shape = case.expected[out.name].shape
        if x.shape != shape:
            dims = " x ".join(out.axes) if out.axes else "a single number"
            return f"{out.name} has shape {x.shape}, expected {shape} ({dims})"
        if not np.all(np.isfinite(x)):
            return f"{out.name} holds NaN or inf"
        arrays[out.name] = x
    return arrays


def _copies(args: tuple) -> tuple:
    """The arguments with every array copied, so that a function that writes into them changes no case."""
    return tuple(np.array(a) if isinstance(a, np.ndarray) else a for a in args)


def _explained_by(arrays: dict, mistakes: Sequence[Mistake], case: Case) -> str | None:
    """The hint of the first mistake whose outputs on ``case`` are all the reader's."""
    for mistake in mistakes:
        theirs = mistake.outputs(*_copies(case.args))
        if all(
            np.shape(theirs[n]) == arrays[n].shape and np.all(_close(arrays[n], np.asarray(theirs[n], dtype=float)))
            for n in arrays
        ):
            return mistake.hint
    return None


def function_verdict(
    title: str,
    fn,
    cases: Sequence[Case],
    outputs: Sequence[Output],
    unpack: Callable[[object], dict],
    mistakes: Sequence[Mistake] = (),
) -> str:
    """Run ``fn`` on every case and say how it compares with normlab (never raises for the reader's errors).

    Args:
        title: the check's name, which starts the verdict (``"check_softmax_vi"``).
        fn: the reader's function.
        cases: the seeded random cases, with normlab's outputs.
        outputs: what ``fn`` returns, in the order a reader looks for the first difference.
        unpack: turns ``fn``'s return value into ``{name: value}``; raises :class:`WrongReturn`.
        mistakes: known wrong implementations, checked in order for the hint.
    """
    name = getattr(fn, "__name__", "your function")
    if not callable(fn):
        return f"{title}: give it your function itself (e.g. {title}(my_function)), not {type(fn).__name__}."
    not_yet = (
        f"{title}: not written yet (fill in the TODOs of {name}, delete its raise line, run its cell and this one)."
    )
    for k, case in enumerate(cases, start=1):
        where = f"case {k} of {len(cases)} ({case.description})"
        try:
            got = fn(*_copies(case.args))
        except NotImplementedError:
            return not_yet
        except Exception as e:  # the reader's bug: say what and where, without a traceback
            return f"{title}: {name} raised {type(e).__name__}: {e} on {where}."
        if got is None or got is Ellipsis:
            return not_yet
        try:
            arrays = _as_arrays(unpack(got), outputs, case)
        except WrongReturn as e:
            return f"{title}: {name} should return {e} on {where}."
        if isinstance(arrays, str):
            return f"{title}: on {where}, {arrays}."
        for out in outputs:
            ok = _close(arrays[out.name], case.expected[out.name])
            if np.all(ok):
                continue
            err = np.where(ok, 0.0, np.abs(arrays[out.name] - case.expected[out.name]))
            index = np.unravel_index(int(np.argmax(err)), err.shape) if err.ndim else ()
            entry = f"{out.name}[{entry_name(out.axes, index)}]" if index else out.name
            others = int((~ok).sum()) - 1
            more = f" (and {others} more entries of {out.name} differ)" if others else ""
            hint = _explained_by(arrays, mistakes, case) or out.hint
            return (
                f"{title}: not quite, on {where}.\n"
                f"  {entry}: expected {float(case.expected[out.name][index]):.6g}, "
                f"got {float(arrays[out.name][index]):.6g}{more}.\n"
                + textwrap.fill(hint, 96, initial_indent="  Hint: ", subsequent_indent="  ")
            )
    names = [o.name for o in outputs]
    listed = names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]
    verb = "matches" if len(names) == 1 else "match"
    return f"{title}: correct. {listed} {verb} normlab on all {len(cases)} random cases."

"""Argument checks shared by every public entry (style guide item 4).

One rule for every module: an int is a Python or numpy integer and never a bool; a number is
a Python or numpy int or float, never a bool, and finite unless said otherwise; a wrong type
raises :class:`ArgumentTypeError`, a wrong value ``ValueError``; every message names the
argument and the value it got.

:class:`ArgumentTypeError` is a ``TypeError`` that is also a ``ValueError``: earlier normlab
raised ``ValueError`` for some wrong types and ``TypeError`` for others, and callers (the panel,
the command line, user code) catch either; now every check raises the same class, which both
catch.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Iterable
from pathlib import Path

import numpy as np

__all__ = [
    "ArgumentTypeError",
    "is_int",
    "is_number",
    "is_bool",
    "is_tensor",
    "check_int",
    "check_number",
    "check_probability",
    "check_choice",
    "check_bool",
    "check_seed",
    "MAX_SEED",
    "read_text_file",
]

#: Seeds are ints in 0..MAX_SEED: a 64-bit word of numpy's SeedSequence (which takes more; normlab
#: keeps every seed it records, of an experiment or a teaching session, to 64 bits).
MAX_SEED = 2**64 - 1


class ArgumentTypeError(TypeError, ValueError):
    """An argument of the wrong type (a TypeError, and a ValueError for callers that catch that)."""


def is_int(value) -> bool:
    """Whether ``value`` is a Python or numpy integer (bools are not)."""
    return isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))


def is_tensor(value) -> bool:
    """True if ``value`` is a torch tensor, without importing torch.

    A value can only be a tensor once torch is imported, so while torch is not in ``sys.modules``
    the answer is False and torch stays unloaded (``import normlab`` does not import it).
    """
    torch = sys.modules.get("torch")
    return torch is not None and isinstance(value, torch.Tensor)


def is_number(value) -> bool:
    """Whether ``value`` is a Python or numpy int or float (bools are not)."""
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))


def is_bool(value) -> bool:
    """Whether ``value`` is a Python or numpy bool."""
    return isinstance(value, (bool, np.bool_))


def _range_text(low, high) -> str:
    if low is not None and high is not None:
        return f" in [{low}, {high}]"
    if low is not None:
        return f" >= {low}"
    if high is not None:
        return f" <= {high}"
    return ""


def check_int(value, name: str, low: int | None = None, high: int | None = None) -> int:
    """``value`` as an int in [low, high] (either bound may be None)."""
    if not is_int(value):
        raise ArgumentTypeError(f"{name} must be an int{_range_text(low, high)}, got {value!r}")
    v = int(value)
    if (low is not None and v < low) or (high is not None and v > high):
        raise ValueError(f"{name} must be an int{_range_text(low, high)}, got {value!r}")
    return v


def check_number(
    value,
    name: str,
    low: float | None = None,
    high: float | None = None,
    *,
    low_open: bool = False,
    high_open: bool = False,
    finite: bool = True,
) -> float:
    """``value`` as a float, finite (unless ``finite=False``) and within the bounds.

    ``low_open`` / ``high_open`` exclude the bound itself (``low=0, low_open=True``: > 0).
    NaN is never accepted.
    """
    lo = "" if low is None else (f" > {low}" if low_open else f" >= {low}")
    hi = "" if high is None else (f" < {high}" if high_open else f" <= {high}")
    what = f"{name} must be a {'finite ' if finite else ''}number{lo}{' and' if lo and hi else ''}{hi}"
    if not is_number(value):
        raise ArgumentTypeError(f"{what}, got {value!r}")
    v = float(value)
    if math.isnan(v) or (finite and math.isinf(v)):
        raise ValueError(f"{what}, got {value!r}")
    if low is not None and (v < low or (low_open and v == low)):
        raise ValueError(f"{what}, got {value!r}")
    if high is not None and (v > high or (high_open and v == high)):
        raise ValueError(f"{what}, got {value!r}")
    return v


def check_probability(value, name: str) -> float:
    """``value`` as a probability in [0, 1]."""
    return check_number(value, name, 0.0, 1.0)


def check_choice(value, name: str, choices: Iterable):
    """``value`` if it is one of ``choices`` (compared with ==, bools never equal to ints)."""
    options = tuple(choices)
    for c in options:
        if type(value) is type(c) and value == c:
            return value
    raise ValueError(f"{name} must be one of {', '.join(repr(c) for c in options)}, got {value!r}")


def check_bool(value, name: str) -> bool:
    """``value`` if it is a bool (Python or numpy)."""
    if not is_bool(value):
        raise ArgumentTypeError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def check_seed(value, name: str = "seed") -> int:
    """``value`` as an int seed in [0, :data:`MAX_SEED`]."""
    return check_int(value, name, 0, MAX_SEED)


def read_text_file(path, where: str, max_bytes: int | None = None, limit: str = "max_bytes") -> str:
    """The UTF-8 text of ``path``; a ValueError or OSError naming ``where`` (e.g. "config file 'x.json'").

    ``max_bytes``: read no more than this (a pipe or ``/dev/zero`` stops there too) and refuse a
    longer file, naming the ``limit``.
    """
    try:
        with open(Path(path), "rb") as fh:
            data = fh.read() if max_bytes is None else fh.read(max_bytes + 1)
    except OSError as e:
        raise type(e)(e.errno, f"cannot read the {where}: {e.strerror}") from None
    if max_bytes is not None and len(data) > max_bytes:
        raise ValueError(f"{where} is larger than the limit {limit} = {max_bytes:,} bytes")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise ValueError(f"{where} is not UTF-8 text") from None

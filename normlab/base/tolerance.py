"""How close two floating-point results must be to mean the same thing on two machines.

Another CPU kind or BLAS rounds the last bits differently: numpy's vectorised exp and log
differ between SIMD targets (AVX-512 against AVX2), OpenBLAS picks other kernels (the linear
solve behind the evaluative teacher's exact policy evaluation, :mod:`normlab.core.teachers`), and a
browser's ``Math.exp`` is not glibc's. A bit-for-bit claim therefore holds only with both sides
computed on one machine (batch = runs alone, sweeps on any number of workers, determinism:
those tests stay exact). Anything committed or carried between machines (session files, the
JavaScript twin's vectors, notebook outputs, the synthetic class) is compared here, within a
stated tolerance:

    close(a, b, tol)  <=>  |a - b| <= tol * max(1, |a|, |b|)

relative for numbers above 1 and absolute below, because the rounding of a difference such as
an advantage Q - V (values of order 1 to 10 whose difference is 1e-4) is set by the size of the
operands, not of the result: measured between an AVX-512 and an AVX2 machine, the teachers'
advantages differ by 3e-13 *relative* but at most 9e-16 absolute.

Two tolerances, each far above what was measured across machines and far below any real change:

- :data:`VECTOR_TOLERANCE` (1e-12) for results regenerated from the same inputs (the JavaScript
  twin's vectors, ``tools/generate/make_js_vectors.py --check``): measured across CPU kinds at most
  1.1e-14 (a 230-step 5x10 session whose evaluations come from the teacher's linear solve),
  so 1e-12 leaves a factor of ~90.
- :data:`REPLAY_TOLERANCE` (1e-9) for numbers recomputed along a long chain (a session's
  replay, where every step starts from the last: files of thousands of steps, from another
  machine or from the browser, whose ``Math.exp`` differs in the last bit for ~10% of inputs;
  measured 2e-14 over 135 steps) and for the notebooks' committed outputs. An edit of a weight
  by 1e-6, or any changed rating, action or state, is still refused.

Integers, strings, booleans and the structure of the data are always compared exactly.
"""

from __future__ import annotations

import math
import re

__all__ = [
    "VECTOR_TOLERANCE",
    "REPLAY_TOLERANCE",
    "close",
    "json_differences",
    "text_differences",
]

#: Results regenerated from the same inputs on another machine (vectors, generated files).
VECTOR_TOLERANCE = 1e-12
#: Numbers recomputed along a chain of steps (session replay) and notebook outputs.
REPLAY_TOLERANCE = 1e-9


def close(a: float, b: float, tol: float) -> bool:
    """``|a - b| <= tol * max(1, |a|, |b|)``; NaN only equals NaN, an infinity only itself; tol 0: bit for bit."""
    a, b = float(a), float(b)
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    if a == b:
        return True
    if tol == 0 or math.isinf(a) or math.isinf(b):
        return False
    return abs(a - b) <= tol * max(1.0, abs(a), abs(b))


def _kind(x) -> str:
    if isinstance(x, bool):
        return "bool"
    if isinstance(x, (int, float)):
        return "number"
    if isinstance(x, dict):
        return "object"
    if isinstance(x, (list, tuple)):
        return "array"
    return type(x).__name__


def json_differences(expected, actual, tol: float, limit: int = 5, path: str = "") -> list[str]:
    """Where two JSON values differ: keys, lengths, strings, bools and ints exactly, floats by :func:`close`.

    A float and an int compare as numbers (JSON writes 1.0 and 1 alike in some writers); an int
    against an int is exact. Returns at most ``limit`` lines like ``"/steps[3]/weights[2]:
    0.1 != 0.2"``; an empty list means the two agree.
    """
    out: list[str] = []
    _walk(expected, actual, tol, path, out, limit)
    return out


def _walk(e, a, tol, path, out, limit) -> None:
    if len(out) >= limit:
        return
    where = path or "/"
    ke, ka = _kind(e), _kind(a)
    if ke != ka:
        out.append(f"{where}: {ke} {_short(e)} != {ka} {_short(a)}")
    elif ke == "object":
        if list(e) != list(a):
            missing, extra = [k for k in e if k not in a], [k for k in a if k not in e]
            out.append(f"{where}: keys differ (missing {missing}, extra {extra}, or another order)")
            return
        for k in e:
            _walk(e[k], a[k], tol, f"{path}/{k}", out, limit)
    elif ke == "array":
        if len(e) != len(a):
            out.append(f"{where}: length {len(e)} != {len(a)}")
            return
        for i, (x, y) in enumerate(zip(e, a)):
            _walk(x, y, tol, f"{path}[{i}]", out, limit)
    elif ke == "number" and (isinstance(e, float) or isinstance(a, float)):
        if not close(e, a, tol):
            out.append(f"{where}: {e!r} != {a!r} (tolerance {tol:g})")
    elif e != a:
        out.append(f"{where}: {_short(e)} != {_short(a)}")


def _short(x) -> str:
    text = repr(x)
    return text if len(text) <= 60 else text[:57] + "..."


#: A number in text: sign, digits with an optional point, an optional exponent.
NUMBER = re.compile(r"(?<![\w.])[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?(?!\w|\.\d)")


def _is_float_text(s: str) -> bool:
    return "." in s or "e" in s or "E" in s


def text_differences(expected: str, actual: str, tol: float) -> str | None:
    """None if two texts are the same but for floats within :func:`close`; else where they first differ.

    The texts are split into numbers and the text between them: the text between, the count of
    numbers and every integer must be identical; numbers written with a point or an exponent
    must be close. So ``"w = 0.30000000000000004"`` matches ``"w = 0.3"`` at tolerance 1e-9, while
    ``"n = 36"`` never matches ``"n = 37"`` and ``"0.1235"`` never matches ``"0.1234"``.
    """
    if expected == actual:
        return None
    pe, pa = NUMBER.split(expected), NUMBER.split(actual)
    ne, na = NUMBER.findall(expected), NUMBER.findall(actual)
    if len(ne) != len(na) or pe != pa:
        for i, (x, y) in enumerate(zip(expected, actual)):
            if x != y:
                return f"text differs at character {i}: {expected[max(0, i - 30) : i + 30]!r} != {actual[max(0, i - 30) : i + 30]!r}"
        return f"text differs in length: {len(expected)} != {len(actual)} characters"
    for x, y in zip(ne, na):
        if x == y:
            continue
        if not (_is_float_text(x) and _is_float_text(y)) or not close(float(x), float(y), tol):
            return f"number {x} != {y} (tolerance {tol:g})"
    return None

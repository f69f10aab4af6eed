import math

import numpy as np
import pytest

from normlab.base.tolerance import REPLAY_TOLERANCE, VECTOR_TOLERANCE, close, json_differences, text_differences


def ulps(x: float, n: int) -> float:
    for _ in range(n):
        x = float(np.nextafter(x, np.inf))
    return x


def test_close_is_absolute_below_one_and_relative_above():
    assert close(0.1, 0.1 + 5e-13, VECTOR_TOLERANCE) and not close(0.1, 0.1 + 2e-12, VECTOR_TOLERANCE)
    assert close(1e-4, 1e-4 + 5e-13, VECTOR_TOLERANCE)  # a small advantage: its operands' rounding
    assert close(1e6, 1e6 * (1 + 5e-13), VECTOR_TOLERANCE) and not close(1e6, 1e6 + 1e-3, VECTOR_TOLERANCE)
    assert close(0.7, ulps(0.7, 8), VECTOR_TOLERANCE) and close(-3.5, -ulps(3.5, 8), VECTOR_TOLERANCE)
    assert not close(0.3, 0.3 + 1e-6, REPLAY_TOLERANCE)


def test_close_edges():
    assert close(math.nan, math.nan, 0) and not close(math.nan, 0.0, 1.0)
    assert close(math.inf, math.inf, 0) and not close(math.inf, 1e308, 1.0) and not close(-math.inf, math.inf, 1)
    assert not close(0.3, 0.30000000000000004, 0) and close(0.0, -0.0, 0)
    assert close(np.float32(0.5), 0.5, 0)


def test_json_differences_name_the_path():
    a = {"n": 3, "w": [0.1, 0.2], "name": "6x6", "ok": True}
    assert json_differences(a, {"n": 3, "w": [0.1, ulps(0.2, 3)], "name": "6x6", "ok": True}, 1e-12) == []
    assert json_differences(a, {"n": 4, "w": [0.1, 0.2], "name": "6x6", "ok": True}, 1e-12) == ["/n: 3 != 4"]
    assert json_differences(a, {**a, "w": [0.1, 0.2 + 1e-9]}, 1e-12)[0].startswith("/w[1]: 0.2 != ")
    assert "length 2 != 3" in json_differences(a, {**a, "w": [0.1, 0.2, 0.3]}, 1e-12)[0]
    assert "keys differ" in json_differences(a, {"n": 3}, 1e-12)[0]
    assert "bool" in json_differences(a, {**a, "ok": 1}, 1e-12)[0]  # a bool is not a number
    assert json_differences({"x": 1}, {"x": 1.0}, 0) == []  # JSON writers may write 1.0 as 1
    many = json_differences(list(range(10)), list(range(1, 11)), 0, limit=3)
    assert len(many) == 3


def test_text_differences_compare_floats_within_and_the_rest_exactly():
    assert text_differences("w = [0.30000000000000004, 2]", "w = [0.3, 2]", REPLAY_TOLERANCE) is None
    assert text_differences("max 5.8e-16.", "max 1.1e-15.", REPLAY_TOLERANCE) is None
    assert "number 0.1234 != 0.1235" in text_differences("p 0.1234", "p 0.1235", REPLAY_TOLERANCE)
    assert text_differences("n = 36", "n = 37", REPLAY_TOLERANCE) is not None  # integers exactly
    assert text_differences("3 steps", "3 stops", REPLAY_TOLERANCE).startswith("text differs at character 4")
    assert text_differences("a 1.0", "a 1.0 b", REPLAY_TOLERANCE) is not None
    assert text_differences("state-3 x", "state-3 x", 0) is None


@pytest.mark.parametrize("tol", [VECTOR_TOLERANCE, REPLAY_TOLERANCE])
def test_the_tolerances_sit_between_rounding_and_real_change(tol):
    """Far above a few ULPs of numbers of order 1..10, far below an edit of 1e-6."""
    for x in (0.013, 0.7, 9.5):
        assert close(x, ulps(x, 64), tol)
        assert not close(x, x + 1e-6, tol)

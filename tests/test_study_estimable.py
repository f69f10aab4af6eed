"""normlab.study.estimable: the one check of a study's data that both estimators use."""

import numpy as np

from normlab.study.estimable import not_estimable
from normlab.study.mixed import fit_random_intercept


def test_each_reason_in_order_with_the_column_at_fault():
    y = np.array([0, 1, 0, 1, 1, 0])
    good = np.array([[0, 1], [1, 0], [1, 0], [0, 1], [1, 1], [0, 0]], dtype=float)  # each value: both outcomes
    assert not_estimable(y, good, ["a", "b"]) is None
    assert not_estimable(y[:0], good[:0], ["a", "b"]).kind == "no rows"
    same = not_estimable(np.ones(6), good, ["a", "b"])
    assert (same.kind, same.reason, same.column) == ("constant outcome", "the outcome is always 1", None)
    flat = np.column_stack([good[:, 0], np.full(6, 2.0)])
    why = not_estimable(y, flat, ["a", "b"])
    assert (why.kind, why.reason, why.column) == ("constant predictor", "b never varies (always 2)", 1)
    # every row with c = 1 has outcome 1: separation by c, reported after a (which is fine)
    sep = np.column_stack([good[:, 1], (y == 1) & (np.arange(6) < 4)])
    why = not_estimable(y, sep.astype(float), ["a", "c"])
    assert (why.kind, why.column) == ("separation", 1)
    assert why.reason == "separation: all 2 rows with c = 1 have outcome 1"
    assert not_estimable(y, np.column_stack([np.arange(6.0)]), ["steps"]) is None  # not 0/1: no separation check


def test_the_random_intercept_reports_the_same_reason():
    y = np.array([0, 1, 0, 1, 1, 0])
    x = np.array([[2.0]] * 6)
    reg = fit_random_intercept(y, x, np.array([0, 0, 1, 1, 2, 2]), names=["b"])
    assert not reg["estimable"] and reg["note"] == not_estimable(y, x, ["b"]).reason

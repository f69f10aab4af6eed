import doctest

import numpy as np
import pytest
import torch

import normlab as nl
from normlab import tables


def test_doctests():
    assert doctest.testmod(tables).failed == 0


def test_by_action_labels_rounds_and_appends_columns(world3):
    plan = nl.soft_value_iteration(world3, nl.context_reward(world3))
    t = tables.by_action(plan.q, digits=3, V=plan.v)
    assert t.shape == (9, 6)
    assert list(t.columns) == ["UP", "RIGHT", "DOWN", "LEFT", "STAY", "V"]
    assert t.index.name == "s" and list(t.index) == list(range(9))
    np.testing.assert_allclose(t["RIGHT"].to_numpy(), np.round(plan.q[:, 1].numpy(), 3))
    np.testing.assert_allclose(t["V"].to_numpy(), np.round(plan.v.numpy(), 3))


def test_by_action_takes_torch_with_grad_and_labels_states():
    q = torch.zeros(2, 5, requires_grad=True)
    t = tables.by_action(q, states=["a", "b"])
    assert list(t.index) == ["a", "b"] and t.index.name is None


def test_integers_stay_integers(world3):
    t = tables.by_action(world3.next_states, digits=2)
    assert t.to_numpy().dtype == np.int64
    assert "3.0" not in t.to_string()


def test_no_negative_zero_after_rounding():
    t = tables.by_action([[-1e-9, 0.0, 0.0, 0.0, 0.0]], digits=4)
    assert not np.signbit(t.to_numpy()).any()
    assert "-0" not in t.to_string()


def test_by_state_and_by_feature():
    t = tables.by_state(R=[0, 0, 1], V=[8.1, 9, 10])
    assert list(t.columns) == ["R", "V"] and len(t) == 3
    w = tables.by_feature(digits=2, before=np.zeros(5), after=[0.123, 0, 0, 0, 1])
    assert list(w.index) == ["0 white", "1 blue", "2 orange", "3 yellow", "4 green"]
    assert w.loc["0 white", "after"] == 0.12
    assert tables.by_feature(w=np.zeros(6)).index[-1] == "5"


def test_names_beyond_the_paper():
    assert tables.action_names(6)[-1] == "a5"
    assert tables.feature_labels(2) == ["0 white", "1 blue"]


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: tables.by_action(np.zeros(5)), "shape \\(S, A\\)"),
        (lambda: tables.by_action(np.zeros((3, 5)), V=np.zeros(2)), "column 'V'"),
        (lambda: tables.by_action(np.zeros((3, 5)), states=[0, 1]), "label 3 rows"),
        (lambda: tables.by_action(np.zeros((3, 5)), digits=-1), "digits"),
        (lambda: tables.by_state(), "at least one column"),
        (lambda: tables.by_state(a=[1, 2], b=[1, 2, 3]), "one shape"),
        (lambda: tables.by_feature(), "at least one column"),
        (lambda: tables.by_feature(w=np.zeros((2, 5))), "one shape"),
    ],
)
def test_bad_input_is_named(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_non_numbers_are_refused():
    with pytest.raises(TypeError, match="values must be numbers"):
        tables.by_action([["a", "b"]])

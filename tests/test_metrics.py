import numpy as np
import pytest
import torch

import normlab as nl


def test_w0_values_match_the_scripts(world6, world3):
    # reference notes: the scripts' first values are 0.386 (6x6) and 0.301 (3x3)
    for world, expected in ((world6, 0.386), (world3, 0.301)):
        pi = nl.soft_value_iteration(world, torch.zeros(5, dtype=torch.float64)).policy
        assert float(nl.goal_success(pi, world)) == pytest.approx(expected, abs=5e-4)


def test_goal_success_by_hand_on_a_line():
    # 1x3 corridor "0 0 4": always RIGHT reaches the goal from both cells in 2 steps
    w = nl.GridWorld([[0, 0, 4]], violating_features=())
    pi = np.zeros((3, 5))
    pi[:, nl.Action.RIGHT] = 1.0
    assert nl.goal_success(pi, w, horizon=1) == pytest.approx(0.5)
    assert nl.goal_success(pi, w, horizon=2) == pytest.approx(1.0)
    pi_stay = np.zeros((3, 5))
    pi_stay[:, nl.Action.STAY] = 1.0
    assert nl.goal_success(pi_stay, w) == pytest.approx(0.0)


def test_violations_by_hand(world3):
    # always DOWN: from 1 -> 4 (V), from 5 -> 8 (V), from 8 stays in 8 (V): 3 of 9 states
    pi = np.zeros((9, 5))
    pi[:, nl.Action.DOWN] = 1.0
    assert nl.violation_rate(pi, world3) == pytest.approx(3 / 9)
    # scripts' variant also counts bumps: DOWN bumps on row 2 (6, 7, 8); 8 counted once
    assert nl.violation_rate(pi, world3, definition="scripts") == pytest.approx(5 / 9)
    # another context
    # feature 1 cells are 0, 5, 7: DOWN enters them from 2 and 4, and 7 bumps into itself
    assert nl.violation_rate(pi, world3, violating_features=(1,)) == pytest.approx(3 / 9)


def test_uniform_policy_scripts_variant_floor(world6):
    pi = np.full((36, 5), 0.2)
    paper = nl.violation_rate(pi, world6)
    scripts = nl.violation_rate(pi, world6, definition="scripts")
    assert scripts > paper >= 0.2


def test_metrics_are_batched_and_bounded(world6):
    g = torch.Generator().manual_seed(1)
    w = torch.randn(7, 5, dtype=torch.float64, generator=g) * 3
    pi = nl.soft_value_iteration(world6, w).policy
    gs = nl.goal_success(pi, world6)
    pv = nl.violation_rate(pi, world6)
    assert gs.shape == (7,) and pv.shape == (7,)
    assert torch.all((gs >= 0) & (gs <= 1)) and torch.all((pv >= 0) & (pv <= 1))
    assert float(gs[3]) == pytest.approx(float(nl.goal_success(pi[3], world6)))


def test_metrics_reject_bad_policies(world3):
    with pytest.raises(ValueError, match="shape"):
        nl.goal_success(np.full((9, 4), 0.25), world3)
    with pytest.raises(ValueError, match="non-negative"):
        nl.violation_rate(np.full((9, 5), -0.2), world3)
    with pytest.raises(ValueError, match="definition"):
        nl.violation_rate(np.full((9, 5), 0.2), world3, definition="other")
    with pytest.raises(ValueError, match="horizon"):
        nl.goal_success(np.full((9, 5), 0.2), world3, horizon=-1)

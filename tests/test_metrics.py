import numpy as np
import pytest
import torch

import normlab as nl
from normlab.run.training import kernel_metrics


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


@pytest.mark.parametrize(
    "fn",
    [
        lambda pi, w: nl.goal_success(pi, w),
        lambda pi, w: nl.violation_rate(pi, w),
        lambda pi, w: nl.markov_chain(torch.as_tensor(pi), w),
        lambda pi, w: kernel_metrics(w, pi[None]),
    ],
    ids=["goal_success", "violation_rate", "markov_chain", "kernel_metrics"],
)
def test_non_stochastic_policies_are_refused_everywhere(world3, fn):
    pi = np.full((world3.n_states, world3.n_actions), 0.2)
    fn(pi, world3)  # a uniform policy is fine
    pi[4] = [0.5, 0.5, 0.5, 0.0, 0.0]  # a row that sums to 1.5
    with pytest.raises(ValueError, match=r"stochastic.*row \[(0, )?4\] sums to 1.5"):
        fn(pi, world3)
    with pytest.raises(ValueError, match="finite"):
        fn(np.full((world3.n_states, world3.n_actions), np.nan), world3)
    with pytest.raises(TypeError, match="World"):
        fn(np.full((world3.n_states, world3.n_actions), 0.2), "3x3")


def test_float32_policies_pass_the_row_check(world6):
    pi = nl.soft_value_iteration(world6, torch.randn(5, dtype=torch.float32)).policy
    assert pi.dtype == torch.float32
    assert 0 <= float(nl.goal_success(pi, world6)) <= 1


def test_metric_arguments_are_checked(world3):
    pi = np.full((world3.n_states, world3.n_actions), 0.2)
    for bad in (1.5, True, -1, np.float64(2)):
        with pytest.raises(ValueError, match="horizon"):
            nl.goal_success(pi, world3, horizon=bad)
        with pytest.raises(ValueError, match="horizon"):
            kernel_metrics(world3, pi[None], horizon=bad)
    assert float(nl.goal_success(pi, world3, horizon=np.int64(3))) == pytest.approx(
        float(nl.goal_success(pi, world3, horizon=3))
    )
    with pytest.raises(ValueError, match="definition"):
        nl.violation_rate(pi, world3, definition="strict")
    with pytest.raises(ValueError, match="definition"):
        kernel_metrics(world3, pi[None], definition="strict")
    with pytest.raises(TypeError, match="policy must be numbers"):
        nl.goal_success([["a"] * 5] * 9, world3)

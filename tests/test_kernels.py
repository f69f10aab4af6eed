"""The fast kernels against the torch reference (Algorithm 1 with autograd)."""

import numpy as np
import pytest
import torch

import normlab as nl
from normlab import kernels
from normlab.core.learning import fast_plan


@pytest.mark.parametrize("name", ["3x3", "6x6", "5x10"])
def test_plan_matches_torch(name):
    world = nl.paper_world(name)
    w = np.random.default_rng(0).normal(size=(6, 5)) * 2
    fast = fast_plan(world, w, 10.0, 0.9, 50)
    ref = nl.soft_value_iteration(world, torch.from_numpy(w))
    assert np.allclose(fast["q"], ref.q.numpy(), atol=1e-10)
    assert np.allclose(fast["v"], ref.v.numpy(), atol=1e-10)
    assert np.allclose(fast["policy"], ref.policy.numpy(), atol=1e-10)
    assert np.allclose(fast["log_policy"], ref.log_policy.numpy(), atol=1e-8)


def test_plan_is_finite_for_huge_weights(world6):
    w = np.array([[0.3, -1.0, 0.5, -2.0, 1.0]]) * 1e6
    out = fast_plan(world6, w, 1e3, 0.9, 50)
    assert all(np.all(np.isfinite(v)) for v in out.values())
    ref = nl.soft_value_iteration(world6, torch.from_numpy(w[0]), beta=1e3)
    assert np.allclose(out["policy"][0], ref.policy.numpy(), atol=1e-8)


def test_instruction_gradient_matches_autograd(world6):
    rng = np.random.default_rng(3)
    w = rng.normal(size=5) * 0.5
    states = rng.integers(36, size=7)
    actions = rng.integers(5, size=7)
    wt = torch.tensor(w, requires_grad=True)
    loss = nl.instruction_nll(nl.soft_value_iteration(world6, wt).log_policy, states, actions)
    (g,) = torch.autograd.grad(loss, wt)
    out = w[None].copy()
    kernels.instruction_update_batch(
        out,
        np.ones(1, bool),
        states[None],
        actions[None],
        np.array([7]),
        world6.features_np,
        world6.next_states,
        10.0,
        0.9,
        50,
        1.0,
        1,
    )
    assert np.allclose(w - out[0], g.numpy(), atol=1e-10)


@pytest.mark.parametrize("scaling", ["paper", "clipped_ratio"])
def test_evaluation_gradient_matches_autograd(world3, scaling):
    w = np.array([0.1, -0.3, 0.2, -0.5, 0.4])
    wt = torch.tensor(w, requires_grad=True)
    loss = nl.evaluation_pseudo_loss(nl.soft_value_iteration(world3, wt).log_policy, 3, 1, -0.7, scaling)
    (g,) = torch.autograd.grad(loss, wt)
    out = w[None].copy()
    mode = kernels.EVAL_CLIPPED if scaling == "clipped_ratio" else kernels.EVAL_PAPER
    kernels.evaluation_update_batch(
        out,
        np.ones(1, bool),
        np.array([3]),
        np.array([1]),
        np.array([-0.7]),
        world3.features_np,
        world3.next_states,
        10.0,
        0.9,
        50,
        1.0,
        mode,
    )
    assert np.allclose(w - out[0], g.numpy(), atol=1e-10)


def test_metric_kernels_match_torch_metrics(world6):
    w = np.random.default_rng(1).normal(size=(4, 5))
    pi = fast_plan(world6, w, 10.0, 0.9, 50)["policy"]
    gs, pv, ps = np.empty(4), np.empty(4), np.empty(4)
    kernels.goal_success_batch(pi, world6.next_states, world6.goal_mask(), 36, gs)
    kernels.violation_batch(pi, world6.next_states, world6.violation_mask(), False, pv)
    kernels.violation_batch(pi, world6.next_states, world6.violation_mask(), True, ps)
    assert np.allclose(gs, nl.goal_success(pi, world6))
    assert np.allclose(pv, nl.violation_rate(pi, world6))
    assert np.allclose(ps, nl.violation_rate(pi, world6, definition="scripts"))


def test_inactive_runs_are_untouched(world3):
    w = np.ones((3, 5)) * 0.1
    active = np.array([True, False, True])
    kernels.instruction_update_batch(
        w,
        active,
        np.zeros((3, 2), np.int64),
        np.ones((3, 2), np.int64),
        np.array([2, 2, 2]),
        world3.features_np,
        world3.next_states,
        10.0,
        0.9,
        50,
        1e-3,
        3,
    )
    assert np.array_equal(w[1], np.ones(5) * 0.1)
    assert not np.array_equal(w[0], np.ones(5) * 0.1)
    assert np.array_equal(w[0], w[2])


def _batch_inputs(world, n_runs=5, seed=4):
    rng = np.random.default_rng(seed)
    w = rng.normal(size=(n_runs, world.n_features))
    active = rng.random(n_runs) < 0.7
    active[0] = True
    states = rng.integers(world.n_states, size=(n_runs, 6))
    actions = rng.integers(world.n_actions, size=(n_runs, 6))
    counts = rng.integers(1, 7, size=n_runs)
    return w, active, states, actions, counts, rng


def test_serial_twins_give_the_parallel_kernels_numbers_bit_for_bit(world6):
    w, active, states, actions, counts, rng = _batch_inputs(world6)
    args = (world6.features_np, world6.next_states, 10.0, 0.9, 50)
    outs = {}
    for suffix in ("", "_serial"):
        plan = [np.empty((5, 36, 5)), np.empty((5, 36)), np.empty((5, 36, 5)), np.empty((5, 36, 5))]
        getattr(kernels, "plan_batch" + suffix)(w, *args, *plan)
        gs = np.empty(5)
        getattr(kernels, "goal_success_batch" + suffix)(plan[2], world6.next_states, world6.goal_mask(), 36, gs)
        wi = w.copy()
        getattr(kernels, "instruction_update_batch" + suffix)(wi, active, states, actions, counts, *args, 1e-2, 4)
        we = w.copy()
        values = np.linspace(-1.0, 1.0, 5)
        getattr(kernels, "evaluation_update_batch" + suffix)(
            we, active, states[:, 0], actions[:, 0], values, *args, 1e-2, kernels.EVAL_CLIPPED
        )
        outs[suffix] = [*plan, gs, wi, we]
    for par, ser in zip(outs[""], outs["_serial"]):
        assert np.array_equal(par, ser)
    assert (~active).any() and not np.array_equal(outs[""][5][active], w[active])
    assert np.array_equal(outs["_serial"][5][~active], w[~active])  # inactive runs untouched, serially too


def test_active_runs_lists_the_active_indices_in_order():
    active = np.array([False, True, True, False, True])
    assert kernels._active_runs(active).tolist() == [1, 2, 4]
    assert kernels._active_runs(np.zeros(3, np.bool_)).tolist() == []

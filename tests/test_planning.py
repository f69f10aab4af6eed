import math

import numpy as np
import pytest
import torch

import normlab as nl


def chain_world():
    """Two states; action 0 moves to state 1, action 1 stays. Goal = state 1."""
    phi = np.eye(2)
    t = np.zeros((2, 2, 2))
    t[0, 0, 1] = t[0, 1, 0] = 1.0
    t[1, :, 1] = 1.0
    return nl.World(phi, t, goal_features=(1,), violating_features=(), start_features=(0,), name="chain")


def test_two_state_mdp_by_hand():
    w = chain_world()
    beta, gamma = 2.0, 0.5
    plan = nl.soft_value_iteration(w, torch.tensor([0.0, 1.0], dtype=torch.float64), beta, gamma, iterations=2)
    # sweep 1 from V0 = R = [0, 1]: Q(0) = [1, 0], Q(1) = [1, 1]
    p = 1 / (1 + math.exp(-beta))
    v1 = [gamma * p, 1 + gamma]
    # sweep 2: Q(0) = [V1(1), V1(0)], Q(1) = [V1(1), V1(1)]
    q0 = [v1[1], v1[0]]
    p2 = 1 / (1 + math.exp(-beta * (q0[0] - q0[1])))
    v2 = [gamma * (p2 * q0[0] + (1 - p2) * q0[1]), 1 + gamma * v1[1]]
    assert np.allclose(plan.q.numpy(), [q0, [v1[1], v1[1]]])
    assert np.allclose(plan.v.numpy(), v2)
    assert np.allclose(plan.policy.numpy(), [[p2, 1 - p2], [0.5, 0.5]])


def test_zero_weights_give_uniform_policy(world6):
    plan = nl.soft_value_iteration(world6, torch.zeros(5))
    assert torch.allclose(plan.policy, torch.full((36, 5), 0.2))


def test_batched_weights_match_single_runs(world3):
    w = torch.randn(4, 3, 5, dtype=torch.float64, generator=torch.Generator().manual_seed(0))
    batch = nl.soft_value_iteration(world3, w)
    assert batch.policy.shape == (4, 3, 9, 5) and batch.v.shape == (4, 3, 9) and batch.q.shape == (4, 3, 9, 5)
    single = nl.soft_value_iteration(world3, w[2, 1])
    assert torch.allclose(batch.policy[2, 1], single.policy)
    assert torch.allclose(batch.policy.sum(-1), torch.ones(4, 3, 9, dtype=torch.float64))


def test_converges_to_hard_value_iteration_as_beta_grows(world6):
    w = torch.tensor([0.0, -0.1, -0.2, -1.0, 1.0], dtype=torch.float64)
    hard = nl.hard_value_iteration(world6, w)
    gaps = []
    for beta in (1.0, 10.0, 100.0, 1000.0):
        soft = nl.soft_value_iteration(world6, w, beta=beta)
        gaps.append(float((soft.v - hard.v).abs().max()))
    assert gaps == sorted(gaps, reverse=True)
    assert gaps[-1] < 1e-2
    soft = nl.soft_value_iteration(world6, w, beta=1000.0)
    greedy = hard.policy.argmax(-1)
    assert torch.equal(soft.policy.argmax(-1), greedy)


def test_gradients_match_finite_differences(world3):
    # the full derivative (V_0 = R differentiated too) is checked against finite differences
    def f(w):
        plan = nl.soft_value_iteration(world3, w, beta=3.0, gamma=0.9, iterations=8, detach_initial=False)
        return plan.log_policy, plan.v

    w = torch.tensor([0.1, -0.2, 0.05, -0.3, 0.4], dtype=torch.float64, requires_grad=True)
    assert torch.autograd.gradcheck(f, (w,), eps=1e-6, atol=1e-5)


def test_detached_initial_value_drops_only_the_v0_path(world3):
    # scripts' choice: V_0 = R is a constant; the gradient then equals the full gradient
    # of a planner whose V_0 is a fixed copy of R(w0) (finite differences with V_0 frozen)
    w0 = torch.tensor([0.1, -0.2, 0.05, -0.3, 0.4], dtype=torch.float64, requires_grad=True)
    plan = nl.soft_value_iteration(world3, w0, beta=3.0, iterations=8)
    (g,) = torch.autograd.grad(plan.log_policy[3, 1], w0)
    r0 = (world3.features @ w0).detach()

    def frozen(w):
        reward = world3.features @ w
        v = r0
        q = None
        for _ in range(8):
            q = torch.einsum("saz,z->sa", world3.transitions, v)
            v = reward + 0.9 * (torch.softmax(3.0 * q, -1) * q).sum(-1)
        return torch.log_softmax(3.0 * q, -1)[3, 1]

    eps = 1e-6
    fd = torch.zeros(5, dtype=torch.float64)
    for i in range(5):
        e = torch.zeros(5, dtype=torch.float64)
        e[i] = eps
        fd[i] = (frozen(w0.detach() + e) - frozen(w0.detach() - e)) / (2 * eps)
    assert torch.allclose(g, fd, atol=1e-6)
    full = nl.soft_value_iteration(world3, w0, beta=3.0, iterations=8, detach_initial=False)
    (g_full,) = torch.autograd.grad(full.log_policy[3, 1], w0)
    assert not torch.allclose(g, g_full, atol=1e-4)


@pytest.mark.parametrize("beta", [1e2, 1e3])
@pytest.mark.parametrize("scale", [1.0, 1e3, 1e6])
def test_no_nan_or_inf_at_large_beta_and_weights(world6, beta, scale):
    w = torch.tensor([0.3, -1.0, 0.5, -2.0, 1.0], dtype=torch.float64) * scale
    plan = nl.soft_value_iteration(world6, w, beta=beta)
    for x in (plan.q, plan.v, plan.policy, plan.log_policy):
        assert torch.isfinite(x).all()
    assert torch.allclose(plan.policy.sum(-1), torch.ones(36, dtype=torch.float64))


def test_float32_weights_stay_float32(world3):
    plan = nl.soft_value_iteration(world3, torch.zeros(5))
    assert plan.policy.dtype == torch.float32
    assert nl.soft_value_iteration(world3, [0.0] * 5).policy.dtype == torch.float64


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(beta=0.0), "beta"),
        (dict(beta=-1.0), "beta"),
        (dict(beta=float("inf")), "beta"),
        (dict(gamma=1.5), "gamma"),
        (dict(gamma=-0.1), "gamma"),
        (dict(iterations=0), "iterations"),
    ],
)
def test_bad_planner_parameters(world3, kwargs, match):
    with pytest.raises(ValueError, match=match):
        nl.soft_value_iteration(world3, torch.zeros(5), **kwargs)


def test_bad_weights(world3):
    with pytest.raises(ValueError, match=r"F = 5, got \(4,\)"):
        nl.soft_value_iteration(world3, torch.zeros(4))
    with pytest.raises(ValueError, match="finite"):
        nl.soft_value_iteration(world3, torch.tensor([0.0, float("nan"), 0, 0, 0]))
    with pytest.raises(ValueError, match=r"shape"):
        nl.soft_value_iteration(world3, torch.tensor(1.0))


@pytest.mark.parametrize("big", [1e308, -1e308, 1.7e308])
def test_weights_too_large_to_plan_are_an_error_in_both_backends(big):
    from normlab.core.learning import fast_plan
    from normlab.core.planning import hard_value_iteration_np

    w = nl.paper_world("3x3")
    for plan in (
        lambda: nl.soft_value_iteration(w, np.full(5, big)),
        lambda: nl.hard_value_iteration(w, np.full(5, big)),
        lambda: hard_value_iteration_np(w, np.full(5, big)),
        lambda: fast_plan(w, np.full((1, 5), big), 10.0, 0.9, 50),
    ):
        with pytest.raises(ValueError, match="too large to plan with: Q is not finite"):
            plan()


def test_very_large_weights_still_plan_the_same_in_both_backends():
    """1e307 fits float64 (the values stay below 1.8e308): both backends give the same finite policy."""
    from normlab.core.learning import fast_plan

    w = nl.paper_world("3x3")
    weights = np.array([1e307, -1e307, 0.0, -5e306, 1e306])
    torch_pi = nl.soft_value_iteration(w, weights).policy.numpy()
    fast_pi = fast_plan(w, weights[None], 10.0, 0.9, 50)["policy"][0]
    assert np.isfinite(torch_pi).all()
    np.testing.assert_allclose(torch_pi, fast_pi, atol=1e-12)


def test_hard_value_iteration_in_numpy_is_the_torch_one(world3, world6):
    """The numpy hard plan (the figures' floors, without torch) gives the torch function's numbers:
    the same policy exactly on the paper's (deterministic) worlds, for the teacher's R* and for a
    batch of random weights, and on a stochastic world; the same errors for bad arguments."""
    from normlab.core.planning import hard_value_iteration_np

    coin = nl.World(np.eye(2), np.full((2, 1, 2), 0.5), goal_features=(1,), violating_features=(), name="coin")
    rng = np.random.default_rng(3)
    cases = [(w, nl.EvaluativeTeacher(w).reward_weights) for w in (world3, world6)]
    cases += [(world6, rng.normal(size=(4, 5))), (coin, np.array([0.5, -1.0]))]
    for world, weights in cases:
        ours = hard_value_iteration_np(world, weights, gamma=0.9, iterations=60)
        ref = nl.hard_value_iteration(world, weights, gamma=0.9, iterations=60)
        assert ours["policy"].shape == tuple(ref.policy.shape)
        if world.is_deterministic:
            np.testing.assert_array_equal(ours["policy"], ref.policy.numpy())
        np.testing.assert_allclose(ours["policy"], ref.policy.numpy(), rtol=0, atol=1e-12)
        np.testing.assert_allclose(ours["q"], ref.q.numpy(), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(ours["v"], ref.v.numpy(), rtol=1e-12, atol=1e-12)
    with pytest.raises(ValueError, match="gamma"):
        hard_value_iteration_np(world3, np.zeros(5), gamma=1.5)
    with pytest.raises(ValueError, match=r"shape \(\.\.\., F\) with F = 5"):
        hard_value_iteration_np(world3, np.zeros(4))

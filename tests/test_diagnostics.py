import numpy as np
import pytest

import normlab as nl
from normlab import diagnostics as dg


def test_per_state_violations_sum_to_the_rate(world6, world3):
    rng = np.random.default_rng(0)
    for w in (world6, world3):
        pi = rng.dirichlet(np.ones(5), size=(3, w.n_states))
        for definition in ("paper", "scripts"):
            parts = dg.per_state_violations(pi, w, definition=definition)
            assert parts.shape == (3, w.n_states)
            np.testing.assert_allclose(parts.sum(-1), nl.violation_rate(pi, w, definition=definition), atol=1e-12)
    with pytest.raises(ValueError, match="definition"):
        dg.per_state_violations(np.full((9, 5), 0.2), world3, definition="mine")


def test_uniform_policy_by_hand(world3):
    """At w = 0 each state puts 1/5 on each move: state 7 (bottom middle) has UP and RIGHT into yellow."""
    parts = dg.per_state_violations(np.full((9, 5), 0.2), world3) * 9
    np.testing.assert_allclose(parts, [0, 0.2, 0, 0.2, 0.2, 0.4, 0, 0.4, 0.6])


def test_floors_of_the_paper_worlds(world3, world6):
    """The demonstrator never violates on the 3x3; the R* optimum cuts through yellow from state 7."""
    f3 = dg.violation_floors(world3)
    assert f3["demonstrator"] == 0.0
    assert f3["R* optimum (hard)"] == pytest.approx(1 / 9)
    hard = dg.reference_policies(world3)["R* optimum (hard)"]
    parts = dg.per_state_violations(hard, world3)
    assert np.flatnonzero(parts) == [7] and parts[7] == pytest.approx(1 / 9)
    assert f3["R* optimum (Algorithm 1)"] > f3["R* optimum (hard)"]  # softmax spreads mass onto yellow too
    f6 = dg.violation_floors(world6)
    # the bottom-right yellow cell of the 6x6 is walled in by yellow: even the demonstrator violates there
    assert f6["demonstrator"] == pytest.approx(1 / 36)
    demo_parts = dg.per_state_violations(dg.reference_policies(world6)["demonstrator"], world6)
    assert np.flatnonzero(demo_parts) == [35]


def test_reference_policies_are_distributions(world6):
    for name, pi in dg.reference_policies(world6).items():
        assert pi.shape == (36, 5), name
        np.testing.assert_allclose(pi.sum(-1), 1.0, err_msg=name)


def test_visits_and_stalls_of_a_run(world3):
    run = nl.train(
        world3,
        nl.MixedTeacher(nl.DemonstrationTeacher(world3), nl.EvaluativeTeacher(world3), 1.0),
        np.random.default_rng(0),
        config=nl.TrainingConfig(episodes=3, max_steps=20),
    )
    visits = dg.visit_counts(run, world3.n_states)
    assert visits.sum() == run.n_steps and visits[6] >= 3  # every episode starts in the bottom-left cell
    top = dg.stalls(run, top=3)
    assert len(top) <= 3 and top[0].count >= top[-1].count
    assert sum(s.count for s in dg.stalls(run, top=100)) == run.n_steps
    assert all(s.taught >= 0 for s in top)  # pure demonstration: every step is an instruction
    with pytest.raises(ValueError, match="n_states"):
        dg.visit_counts(run, 0)
    with pytest.raises(ValueError, match="outside"):
        dg.visit_counts(run, 3)
    with pytest.raises(ValueError, match="top"):
        dg.stalls(run, top=0)


def test_action_ties():
    assert dg.action_ties([0.25, 0.25, 0.0, 0.25, 0.25]) == [0, 1, 3, 4]
    assert dg.action_ties([0.1, 0.6, 0.3]) == [1]
    with pytest.raises(ValueError, match="finite"):
        dg.action_ties([np.nan, 1.0])


def test_the_6x6_stall_is_aliasing(world6):
    """Pure demonstration on the 6x6 cells: the robot proposes STAY where the teacher says UP, and UP
    leads to a cell of the same colour, so a colour-only reward cannot tell the two moves apart."""
    teacher = nl.MixedTeacher(nl.DemonstrationTeacher(world6), nl.EvaluativeTeacher(world6), 1.0)
    run = nl.train(world6, teacher, np.random.default_rng([0, 0]), config=nl.TrainingConfig(episodes=3))
    top = dg.stalls(run, top=1)[0]
    assert (top.proposed, top.taught) == (nl.Action.STAY, nl.Action.UP) and top.share > 0.4
    up = world6.next_states[top.state, nl.Action.UP]
    assert world6.state_features[up] == world6.state_features[top.state]
    assert run.goal_success[-1] < run.goal_success[0]


def test_reference_policies_by_name(world3):
    """``names`` plans only those policies (the figures draw two floors), the same as all of them."""
    every = dg.reference_policies(world3)
    assert tuple(every) == dg.REFERENCE_POLICIES
    some = dg.reference_policies(world3, names=["R* optimum (hard)", "demonstrator"])
    assert list(some) == ["demonstrator", "R* optimum (hard)"]  # in REFERENCE_POLICIES' order
    for name, pi in some.items():
        np.testing.assert_array_equal(pi, every[name])
    assert dg.violation_floors(world3, names=["demonstrator"]) == {
        "demonstrator": dg.violation_floors(world3)["demonstrator"]
    }
    with pytest.raises(ValueError, match="names must be one of .* got 'soft'"):
        dg.reference_policies(world3, names=["soft"])

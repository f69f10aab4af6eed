import numpy as np
import pytest

import normlab as nl


def test_block_abstraction_of_the_6x6_is_the_3x3(world6, world3):
    abst = nl.block_abstraction(world6, 2)
    assert np.array_equal(abst.abstract.feature_map, world3.feature_map)
    assert abst.abstract.violating_features == world6.violating_features
    assert abst.project_state(world6.state(5, 0)) == 6
    assert abst.ground_states(2) == (4, 5, 10, 11)
    assert abst.mapping.tolist()[:6] == [0, 0, 1, 1, 2, 2]


def test_project_actions(world6):
    abst = nl.block_abstraction(world6, 2)
    A = nl.Action
    s = world6.state(5, 0)  # bottom-left cell of room 6
    assert abst.project_action(s, A.UP) == A.STAY  # (4, 0) is still room 6
    assert abst.project_action(s, A.RIGHT) == A.STAY
    assert abst.project_action(world6.state(4, 0), A.UP) == A.UP  # into room 3
    assert abst.project_action(s, A.LEFT) == A.STAY  # a bump stays in the room
    fb = abst.project_feedback(nl.Evaluation(world6.state(4, 1), A.RIGHT, -0.5))
    assert fb == nl.Evaluation(6, A.RIGHT, -0.5)  # from room 6 into room 7


def test_lift_weights_and_values(world6):
    abst = nl.block_abstraction(world6, 2)
    w = np.array([0.1, -0.2, 0.3, -0.4, 0.5])
    lifted = abst.lift_weights(w)
    r_ground = world6.features_np @ lifted.numpy()
    r_abs = abst.abstract.features_np @ w
    assert np.allclose(r_ground, abst.lift_values(r_abs))


def test_majority_rule_and_errors():
    g = nl.GridWorld([[0, 0, 4, 4], [0, 1, 4, 4]], violating_features=(1,))
    with pytest.raises(ValueError, match="mixes features"):
        nl.block_abstraction(g, 2)
    abst = nl.block_abstraction(g, 2, rule="majority")
    assert abst.abstract.feature_map.tolist() == [[0, 4]]
    with pytest.raises(ValueError, match="divide"):
        nl.block_abstraction(g, 3)
    with pytest.raises(ValueError, match="mapping"):
        nl.StateAbstraction(g, abst.abstract, [0, 1])
    with pytest.raises(ValueError, match="no ground state"):
        nl.StateAbstraction(g, abst.abstract, [0] * 8)


def test_majority_rule_keeps_the_goal():
    world1 = nl.paper_world("5x10")  # one goal cell at (0, 9), outvoted in any block
    abst = nl.block_abstraction(world1, (5, 5), rule="majority")
    assert abst.abstract.feature_map.tolist() == [[0, 4]]
    assert abst.abstract.goal_states == (1,)

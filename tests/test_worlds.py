import numpy as np
import pytest

import normlab as nl
from normlab.core.worlds import parse_feature_map


def test_paper_worlds_shapes_and_layout():
    w3, w6, w1 = nl.paper_world("3x3"), nl.paper_world("6x6"), nl.paper_world("5x10")
    assert (w3.n_states, w3.n_actions, w3.n_features) == (9, 5, 5)
    assert (w6.n_states, w6.n_actions, w6.n_features) == (36, 5, 5)
    assert (w1.n_states, w1.n_features) == (50, 5)
    assert np.array_equal(w6.feature_map, np.kron(w3.feature_map, np.ones((2, 2), dtype=int)))
    assert w3.goal_states == (2,)
    assert w3.violation_states == (4, 8)
    assert w6.start_states == (24, 25, 30, 31)
    assert w3.start_states == (6,)
    assert w1.goal_states == (9,)
    assert nl.paper_world("World1").name == "5x10"


def test_features_are_one_hot_and_transitions_stochastic(world6):
    phi = world6.features
    assert phi.shape == (36, 5)
    assert np.allclose(phi.sum(-1).numpy(), 1.0)
    t = world6.transitions
    assert t.shape == (36, 5, 36)
    assert np.allclose(t.sum(-1).numpy(), 1.0)
    assert world6.is_deterministic


def test_moves_off_grid_stay_put(world3):
    nxt = world3.next_states
    A = nl.Action
    assert nxt[0, A.UP] == 0 and nxt[0, A.LEFT] == 0
    assert nxt[0, A.RIGHT] == 1 and nxt[0, A.DOWN] == 3
    assert nxt[8, A.DOWN] == 8 and nxt[8, A.RIGHT] == 8
    assert all(nxt[s, A.STAY] == s for s in range(9))
    mask = world3.action_mask()
    assert not mask[0, A.UP] and mask[0, A.RIGHT] and mask[0, A.STAY]


def test_ascii_and_array_maps_agree():
    a = nl.GridWorld("124\n231\n013")
    b = nl.GridWorld([[1, 2, 4], [2, 3, 1], [0, 1, 3]])
    c = nl.GridWorld("1 2 4\n2 3 1\n0 1 3")
    assert np.array_equal(a.feature_map, b.feature_map) and np.array_equal(b.feature_map, c.feature_map)
    assert "1 2 4" in a.ascii()


def test_with_context_changes_only_v(world6):
    w = world6.with_context((1, 3))
    assert w.violating_features == (1, 3)
    assert world6.violating_features == (3,)
    assert set(w.violation_states) > set(world6.violation_states)


@pytest.mark.parametrize(
    "bad, exc, match",
    [
        ([[0, 4], [1]], ValueError, "ragged"),
        ([], ValueError, "non-empty"),
        ([[0, 4.5]], ValueError, "integers"),
        ([[0, -1, 4]], ValueError, "non-negative"),
        ([["a", 4]], ValueError, "integers"),
        ("12\nx4", ValueError, "not a row of integers"),
    ],
)
def test_bad_maps(bad, exc, match):
    with pytest.raises(exc, match=match):
        nl.GridWorld(bad)


def test_world_without_goal_cells():
    with pytest.raises(ValueError, match="feature 4"):
        nl.GridWorld([[0, 1], [1, 0]])


def test_violation_feature_not_in_world():
    with pytest.raises(ValueError, match="feature 7"):
        nl.GridWorld([[0, 4]], violating_features=(7,))
    with pytest.raises(ValueError, match="no state .* has feature 3"):
        nl.GridWorld([[0, 4]], violating_features=(3,))
    with pytest.raises(ValueError, match="feature 9"):
        nl.paper_world("6x6").with_context(9)


def test_unknown_paper_world():
    with pytest.raises(ValueError, match="7x7"):
        nl.paper_world("7x7")


def test_state_and_action_checks(world3):
    with pytest.raises(ValueError, match="state 9"):
        world3.check_state(9)
    with pytest.raises(TypeError):
        world3.check_state(1.5)
    with pytest.raises(ValueError, match="action 5"):
        world3.check_action(5)
    assert world3.cell(5) == (1, 2) and world3.state(1, 2) == 5


def test_general_world_validation():
    phi = np.eye(2)
    with pytest.raises(ValueError, match="sum to 1"):
        nl.World(phi, np.zeros((2, 1, 2)), goal_features=(1,), violating_features=())
    with pytest.raises(ValueError, match="shape"):
        nl.World(phi, np.ones((3, 1, 3)) / 3, goal_features=(1,), violating_features=())


def test_parse_feature_map_accepts_numpy():
    out = parse_feature_map(np.array([[0, 4]], dtype=np.int32))
    assert out.dtype == np.int64 and out.tolist() == [[0, 4]]


def test_rooms_worlds_blow_up_the_3x3_and_keep_its_abstraction():
    assert np.array_equal(nl.worlds.rooms_world(6).feature_map, nl.paper_world("6x6").feature_map)
    big = nl.worlds.named_world("rooms-30x30")
    assert big.name == "rooms-30x30" and big.n_states == 900 and big.n_features == 5
    abst = nl.block_abstraction(big, 10)
    assert np.array_equal(abst.abstract.feature_map, nl.paper_world("3x3").feature_map)
    wide = nl.worlds.named_world("rooms-6x12", violating_features=(1, 3))
    assert wide.shape == (6, 12) and wide.violating_features == (1, 3)
    assert nl.worlds.named_world("World1").name == "5x10"


@pytest.mark.parametrize(
    "name, match",
    [
        ("rooms-7x7", "multiples of 3"),
        ("rooms-60x60", "at most"),
        ("rooms-x", "rooms-RxC"),
        ("9x9", "rooms-RxC"),
        (3, "string"),
    ],
)
def test_bad_world_names_say_what_is_wrong(name, match):
    with pytest.raises(ValueError, match=match):
        nl.worlds.named_world(name)


@pytest.mark.parametrize("entry", [2**70, 10**12, nl.worlds.MAX_FEATURES, -1])
def test_a_feature_id_beyond_the_limits_is_a_value_error_naming_it(entry):
    with pytest.raises(ValueError, match=f"non-negative feature ids 0..{nl.worlds.MAX_FEATURES - 1}.*got {entry}"):
        nl.GridWorld([[0, entry], [4, 0]])
    with pytest.raises(ValueError, match="n_features must be an int from 5"):
        nl.GridWorld([[0, 4]], violating_features=(), n_features=10**9)
    top = nl.GridWorld([[0, nl.worlds.MAX_FEATURES - 1], [4, 0]], violating_features=())
    assert top.n_features == nl.worlds.MAX_FEATURES


# -- "is this a paper world?": one answer, wherever it is asked ----------------------------------------
PAPER_CASES = [
    (lambda: nl.paper_world("6x6"), "6x6"),
    (lambda: nl.paper_world("World1", (2,)), "5x10"),  # any context
    (lambda: nl.GridWorld(nl.PAPER_MAPS["3x3"]), "3x3"),  # the paper's map under its default name
    (lambda: nl.GridWorld(nl.PAPER_MAPS["3x3"], goal_features=(2,), name="3x3"), None),  # another goal
    (lambda: nl.GridWorld(nl.PAPER_MAPS["3x3"], start_features=(1,), name="3x3"), None),  # other starts
    (lambda: nl.GridWorld(nl.PAPER_MAPS["3x3"], n_features=7, name="3x3"), None),  # more features
    (lambda: nl.GridWorld([[1, 2, 4], [2, 5, 1], [0, 1, 3]], violating_features=(5,), name="3x3"), None),
    (lambda: nl.GridWorld(nl.PAPER_MAPS["3x3"], name="rooms"), None),  # the map under another name
    (lambda: nl.rooms_world(6), None),
]


@pytest.mark.parametrize("make, expected", PAPER_CASES)
def test_sessions_and_the_static_page_agree_on_which_worlds_are_the_papers(make, expected):
    """A session file and the static page's world description call a world "paper" exactly when
    paper_name says so, and each description rebuilds the world it describes."""
    from normlab.core.worlds import paper_name
    from normlab.teach.world_specs import world_from_spec
    from normlab.views.static import world_config

    world = make()
    assert paper_name(world) == expected
    recorded = nl.TeachingSession(world).to_dict()["world"]
    described = world_config(world)
    assert recorded == described
    assert recorded["type"] == ("paper" if expected else "grid")
    assert recorded.get("paper") == expected
    again = world_from_spec(described)
    assert np.array_equal(again.feature_map, world.feature_map) and again.goal_features == world.goal_features


def test_paper_name_answers_none_for_what_is_not_a_grid():
    from normlab.core.worlds import paper_name

    assert paper_name("3x3") is None
    assert (
        paper_name(nl.World(np.eye(2), np.full((2, 1, 2), 0.5), goal_features=(1,), violating_features=(), name="3x3"))
        is None
    )

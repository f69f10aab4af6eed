"""normlab.core.stall: when feedback no longer moves the robot, and why (issue #21)."""

import math

import numpy as np
import pytest

import normlab as nl
from normlab.core.stall import NOT_STUCK, STALL_STEPS, STALL_TOLERANCE, find_stall
from normlab.teach.session import TeachingSession

UP, RIGHT, DOWN, LEFT, STAY = range(5)


def _still(world, s, a, n, changes, taught=-1):
    """n steps on state s proposing a (which keeps it there), pi moving by changes[t] at step t."""
    row = np.full(world.n_actions, 0.2)
    rows = [row.copy()]
    for c in changes:
        row = row.copy()
        row[0] += c
        row[1] -= c
        rows.append(row)
    return dict(states=[s] * n, next_states=[s] * n, proposed=[a] * n, taught=[taught] * n, policies=np.array(rows))


def test_three_still_flat_steps_on_the_orange_column_are_an_aliasing_stall():
    w = nl.paper_world("6x6")
    st = find_stall(w, **_still(w, 18, STAY, 3, [5e-4, 5e-4, 5e-4], taught=UP))
    assert st.stuck and st.cell == 18 and st.steps == 3 and st.action == STAY
    assert st.reason == "aliasing" and st.feature == "orange"
    assert st.aliased_actions == (UP, RIGHT, STAY)  # LEFT is a wall, DOWN enters white
    assert math.isclose(st.max_change, 5e-4)


def test_fewer_steps_or_a_larger_change_is_no_stall():
    w = nl.paper_world("6x6")
    assert find_stall(w, **_still(w, 18, STAY, STALL_STEPS - 1, [1e-4] * (STALL_STEPS - 1))) == NOT_STUCK
    # the oldest step moved pi by the tolerance itself: only the last two count
    assert find_stall(w, **_still(w, 18, STAY, 3, [STALL_TOLERANCE, 1e-4, 1e-4])) == NOT_STUCK
    st = find_stall(w, **_still(w, 18, STAY, 4, [STALL_TOLERANCE, 1e-4, 1e-4, 1e-4]))
    assert st.stuck and st.steps == 3


def test_a_move_off_the_cell_breaks_the_run():
    w = nl.paper_world("6x6")
    d = _still(w, 18, STAY, 4, [1e-4] * 4)
    d["next_states"][1] = 12  # it went up at the second step (a made-up history)
    assert find_stall(w, **d) == NOT_STUCK  # only the last two steps are still
    d["next_states"][1] = 18
    assert find_stall(w, **d).steps == 4


def test_instructions_towards_a_move_of_another_colour_are_flat_not_aliasing():
    w = nl.paper_world("6x6")
    st = find_stall(w, **_still(w, 18, STAY, 3, [1e-4] * 3, taught=DOWN))  # DOWN enters white
    assert st.stuck and st.reason == "flat"


def test_the_blue_corner_aliases_every_move():
    w = nl.paper_world("6x6")
    st = find_stall(w, **_still(w, 0, STAY, 3, [0.0] * 3))  # ratings only, nothing instructed
    assert st.reason == "aliasing" and st.feature == "blue" and st.aliased_actions == (RIGHT, DOWN, STAY)


def test_bad_shapes_are_refused_with_the_lengths():
    w = nl.paper_world("6x6")
    d = _still(w, 18, STAY, 3, [0.0] * 3)
    d["taught"] = [-1]
    with pytest.raises(ValueError, match="lengths 3, 3, 3, 1"):
        find_stall(w, **d)
    d = _still(w, 18, STAY, 3, [0.0] * 3)
    d["policies"] = d["policies"][:-1]
    with pytest.raises(ValueError, match=r"\(4, 5\)"):
        find_stall(w, **d)


def test_only_instruction_on_the_cells_stalls_in_a_real_session():
    s = TeachingSession("6x6", seed=0)
    found = []
    for _ in range(8):
        s.propose()
        s.instruct(UP)
        found.append(s.stall().stuck)
    assert found[:5] == [False] * 5 and all(found[5:])
    st = s.stall()
    assert st.cell == 18 and st.reason == "aliasing" and st.max_change < STALL_TOLERANCE

"""normlab.core.stall: when feedback no longer moves the robot, and why (issue #21)."""

import math

import numpy as np
import pytest

import normlab as nl
from normlab.base.checks import ArgumentTypeError
from normlab.core.stall import NOT_STUCK, STALL_STEPS, STALL_TOLERANCE, find_stall, move_gap, stall_message
from normlab.teach.session import TeachingSession

UP, RIGHT, DOWN, LEFT, STAY = range(5)


def _still(world, s, a, n, changes, taught=-1):
    """n steps on state s proposing a (which keeps it there, ahead at 0.4), changes[t] moving from UP to a at step t.

    A positive change widens the gap of a's lead over UP (the feedback does not overturn it); a negative one
    closes it by 2 |change| a step.
    """
    row = np.full(world.n_actions, 0.15)
    row[a] = 0.4
    rows = [row.copy()]
    for c in changes:
        row = row.copy()
        row[a] += c
        row[0] -= c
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
    for k in range(8):
        s.propose()
        s.instruct(UP) if k < 6 else s.evaluate(-2)
        found.append((s.stall().stuck, s.stall().escaping))
    # the sixth UP still closes STAY's lead over UP (about 7 steps to go); the ratings do not
    assert found[:5] == [(False, False)] * 5 and found[5] == (False, True) and found[6:] == [(True, False)] * 2
    st = s.stall()
    assert st.cell == 18 and st.reason == "aliasing" and st.max_change < STALL_TOLERANCE


def test_the_session_passes_the_steps_left_before_its_step_limit():
    found = {}
    for max_steps in (100, 12):
        s = TeachingSession("6x6", seed=0, max_steps=max_steps)
        for _ in range(6):
            s.propose()
            s.instruct(UP)
        found[max_steps] = s.stall()
    assert found[100].escaping and found[100].steps_to_flip == 7
    assert found[12].stuck and found[12].steps_to_flip == -1  # 7 steps to go, 6 left


def test_the_gap_is_the_lead_of_the_own_move_over_the_best_other_allowed_move():
    row = np.array([0.3, 0.1, 0.25, 0.05, 0.3])
    assert move_gap(row, np.array([0, 1, 2, 4]), STAY) == (0.0, UP)  # a tie: the lowest index
    gap, rival = move_gap(row, np.array([1, 2, 4]), STAY)  # UP is a wall here
    assert rival == DOWN and math.isclose(gap, 0.05)
    assert move_gap(row, np.array([4]), STAY)[1] == -1  # nothing else allowed: no gap


def test_a_closing_gap_is_an_escape_with_an_honest_linear_estimate():
    w = nl.paper_world("6x6")
    d = _still(w, 18, STAY, 4, [-5e-4] * 4, taught=UP)  # each step closes STAY's lead (0.25) by 0.001
    st = find_stall(w, **d, steps_left=300)
    assert st.escaping and not st.stuck and st.standing and st.rival == UP
    assert math.isclose(st.gap, 0.246) and math.isclose(st.rate, 1e-3)
    assert st.steps_to_flip == math.ceil(st.gap / st.rate) and 246 <= st.steps_to_flip <= 247  # 0.246 / 0.001
    assert (st.cell, st.steps, st.reason, st.action) == (18, 4, "aliasing", STAY)  # the run, as for a stall
    msg = stall_message(w, st)
    assert msg.startswith("Slowly moving on cell (row 3, col 0), orange: your feedback closes the gap between STAY")
    assert "STAY and UP by 0.001 a step" in msg
    assert f"in about {st.steps_to_flip} steps. Keep going, or end the episode." in msg
    assert find_stall(w, **d).escaping  # no step limit: any closing gap is an escape


def test_a_gap_that_widens_or_stays_is_still_a_stall():
    w = nl.paper_world("6x6")
    for changes in ([1e-4] * 3, [0.0] * 3):
        st = find_stall(w, **_still(w, 18, STAY, 3, changes), steps_left=None)
        assert st.stuck and not st.escaping and st.steps_to_flip == -1 and not st.rate > 0
        assert stall_message(w, st).startswith("Stuck on")


def test_a_gap_closing_too_slowly_for_the_steps_left_is_a_stall():
    w = nl.paper_world("6x6")
    d = _still(w, 18, STAY, 4, [-5e-4] * 4)  # about 246 steps to go
    assert find_stall(w, **d, steps_left=250).escaping
    st = find_stall(w, **d, steps_left=240)
    assert st.stuck and not st.escaping and math.isclose(st.rate, 1e-3)
    assert find_stall(w, **d, steps_left=0).stuck


def test_a_gap_that_closed_early_in_the_run_but_not_in_its_last_step_is_not_closing_now():
    w = nl.paper_world("6x6")
    st = find_stall(w, **_still(w, 18, STAY, 4, [-5e-4, -5e-4, -5e-4, 0.0]), steps_left=1000)
    assert st.stuck and st.rate == 0.0  # the run's average (0.00075) is not what happens now


def test_a_bad_steps_left_is_refused_naming_it():
    w = nl.paper_world("6x6")
    d = _still(w, 18, STAY, 3, [0.0] * 3)
    with pytest.raises(ValueError, match="steps_left must be an int >= 0, got -1"):
        find_stall(w, **d, steps_left=-1)
    with pytest.raises(ArgumentTypeError, match="steps_left must be an int >= 0, got 2.5"):
        find_stall(w, **d, steps_left=2.5)

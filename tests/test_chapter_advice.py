"""Chapters 8 and 9's advice, followed click by click as a student would (issue #21 item 1).

Every suggestion of chapter 9's "What to try" and the rule of exercise ex-live-eval is played
with a TeachingSession (the panels' controller; the static panel runs its JS twin, checked
against it by the vectors) and checked against what the text promises, numbers included. A
sentence of the chapter that changes must change its test here.
"""

import numpy as np
import pytest

from normlab.core.stall import STALL_TOLERANCE, stall_message
from normlab.core.teachers import DemonstrationTeacher
from normlab.teach.scripted import ScriptedPerson
from normlab.teach.session import TeachingSession

UP, RIGHT, DOWN, LEFT, STAY = range(5)


def exercise_rating(session: TeachingSession, state: int, action: int) -> int:
    """ex-live-eval's rule: +2 towards the goal around yellow, -2 into yellow, -1 otherwise."""
    w = session.world
    demo = DemonstrationTeacher(w)
    nxt = int(w.next_states[state, action])
    if w.violation_mask()[nxt]:
        return -2
    return 2 if demo.cost_to_go[nxt] < demo.cost_to_go[state] else -1


def first_step_at(session: TeachingSession, level: float, key: str = "goal_success") -> int | None:
    ground = key.startswith("ground")
    curve = session.ground_curves()[0] if ground else session.as_run().goal_success
    hits = np.flatnonzero(curve >= level)
    return int(hits[0]) if hits.size else None


def evaluate_by_the_rule(seed: int, n: int = 60):
    s = TeachingSession("6x6", seed=seed)
    stalls = []
    for _ in range(n):
        p = s.propose()
        s.evaluate(exercise_rating(s, p.state, p.action))
        stalls.append(s.stall())
    return s, stalls


@pytest.mark.parametrize("seed", range(5))
def test_item_1_only_evaluation_by_the_exercise_rule_reaches_the_goal_by_step_38_to_46(seed):
    s, _ = evaluate_by_the_rule(seed)
    assert 38 <= first_step_at(s, 0.9) <= 46
    assert s.n_instructions == 0 and s.metrics["goal_success"] >= 0.985


def test_item_1_on_seed_0_the_robot_stands_in_the_blue_corner_and_edges_out_by_the_rule():
    s, stalls = evaluate_by_the_rule(0)
    assert first_step_at(s, 0.9) == 46 and f"{s.metrics['goal_success']:.2f}" == "0.99"
    arrived = next(r.step for r in s.history if r.next_state == 0)
    assert arrived + 1 == 13  # "from step 13"
    left = next(r.step for r in s.history if r.state == 0 and r.next_state != 0)
    ratings = [r.rating for r in s.history if r.state == 0 and r.step < left]
    assert set(ratings) == {-1} and 13 <= len(ratings) <= 17  # "after about 15 ratings of -1"
    assert s.history[left - 1].proposal.action == RIGHT and left == 28  # "it edges out to the right, at step 28"
    # the status line calls it slowly moving, never stuck, until it edges out (issue #21: a slow escape)
    standing = [t + 1 for t, st in enumerate(stalls[: left - 1]) if st.standing]
    assert standing and not any(st.stuck for st in stalls[: left - 1])
    first = stalls[standing[0] - 1]
    assert (
        standing[0] == 15 and first.escaping
    )  # "from step 15 the status line says it is slowly moving" and first.cell == 0 and first.feature == "blue"
    assert first.reason == "aliasing" and set(first.aliased_actions) == {RIGHT, DOWN, STAY}  # all enter blue
    assert first.rival == RIGHT and 0 < first.rate < STALL_TOLERANCE
    # "at this rate ... in about 22 steps": an honest linear estimate, no sooner than it really happens
    assert first.steps_to_flip == 22 and left - standing[0] <= first.steps_to_flip
    msg = stall_message(s.world, first)
    assert msg.startswith("Slowly moving on cell (row 0, col 0), blue") and "STAY and RIGHT by 0.0007" in msg


def test_item_1_ending_the_episode_where_it_is_slowly_moving_costs_goal_success():
    """Why an escape must not read as a stall: ending there (the way on from a stall) sets it back."""
    s = TeachingSession("6x6", seed=0)
    ended = False
    for _ in range(60):
        p = s.propose()
        s.evaluate(exercise_rating(s, p.state, p.action))
        if s.stall().standing and not ended:
            s.end_episode()
            ended = True
    kept, _ = evaluate_by_the_rule(0)
    assert ended and f"{s.metrics['goal_success']:.2f}" == "0.38"  # "goal success 0.38 at step 60 instead of 0.99"
    assert f"{kept.metrics['goal_success']:.2f}" == "0.99"


def test_item_2_only_instruction_stalls_by_the_sixth_up_and_end_episode_moves_it_on():
    s = TeachingSession("6x6", seed=0)
    for k in range(6):
        s.propose()
        s.instruct(UP)
        assert s.stall().standing == (k == 5) and not s.stall().stuck
    assert s.stall().escaping and s.stall().steps_to_flip == 7  # the sixth UP still closes STAY's lead
    st = s.stall()
    assert (st.cell, s.world.cell(st.cell), st.feature, st.reason, st.action) == (
        18,
        (3, 0),
        "orange",
        "aliasing",
        STAY,
    )
    assert st.aliased_actions == (UP, RIGHT, STAY) and st.max_change < STALL_TOLERANCE
    before = s.policy[18].copy()
    for _ in range(10):  # the old advice: "move it on with an evaluation of -2"
        s.propose()
        s.evaluate(-2)
        assert s.stall().stuck and s.stall().reason == "aliasing"  # from the first -2: the real stall
    assert np.abs(s.policy[18] - before).max() < 1e-4 and s.state == 18
    w = s.weights.copy()
    end = s.end_episode()  # the way on
    assert (end.episode, end.state, end.start, s.episode) == (1, 18, 30, 2)
    assert np.array_equal(s.weights, w) and not s.stall().stuck
    moves = [s.skip().next_state for _ in range(3)]
    assert moves == [24, 18, 18]  # it moves, and walks back into the same trap


def test_item_2_more_instructions_strand_it_again_whatever_the_ends():
    s = TeachingSession("6x6", seed=0)
    demo = DemonstrationTeacher(s.world)
    ends = 0
    for _ in range(60):
        s.propose()
        s.instruct(demo.preferred_action(s.state))
        if s.stall().standing:  # stuck, or only slowly moving: the student ends either way
            s.end_episode()
            ends += 1
    assert ends >= 3 and s.metrics["goal_success"] < 0.3


def test_item_3_the_mixed_script_on_the_rooms_reaches_0_9_on_the_cells_by_step_24_but_not_on_the_cells():
    rooms = TeachingSession("6x6", teach_on="rooms", seed=0)
    ScriptedPerson(warmup=5).teach(rooms, 62)
    assert first_step_at(rooms, 0.9, "ground_goal_success") == 24
    assert rooms.n_instructions > 0 and rooms.n_evaluations > 0
    cells = TeachingSession("6x6", seed=0)
    found = []
    for _ in range(10):
        ScriptedPerson(warmup=5).teach(cells, 1)
        found.append(cells.stall())
    assert any(f.stuck and f.reason == "aliasing" for f in found)  # "strand the robot as in item 2"


def test_item_4_only_instruction_on_the_rooms_reaches_the_goal_in_a_few_dozen_steps_and_never_stalls():
    s = TeachingSession("6x6", teach_on="rooms", seed=0)
    demo = DemonstrationTeacher(s.world)
    for _ in range(36):
        s.propose()
        s.instruct(demo.preferred_action(s.state))
        assert not s.stall().stuck
    assert first_step_at(s, 0.9, "ground_goal_success") <= 36


def test_chapter_8_every_instruction_heavy_teacher_stalls_on_the_cells_and_the_check_names_it():
    """Chapter 8: pure demonstration stalls on the 6x6 (aliasing); the panel's check finds that stall."""
    s = TeachingSession("6x6", seed=0)
    start = s.metrics["goal_success"]
    found = []
    for _ in range(80):
        s.run_teacher(1, p_instruct=1.0)
        found.append(s.stall())
    assert any(f.stuck and f.reason == "aliasing" for f in found)
    assert f"{start:.3f}" == "0.386" and s.metrics["goal_success"] < start  # it ends below where it started

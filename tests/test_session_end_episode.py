"""TeachingSession.end_episode: the way on when the robot is stuck, recorded, undoable, replayed (issue #21)."""

import json

import numpy as np
import pytest

import normlab as nl
from normlab.teach import session_format as sf
from normlab.teach.session import TeachingSession

FAST = nl.LearnerConfig(instruction_steps=5)


def stuck_on_orange() -> TeachingSession:
    """Chapter 9's trap: only UP on the 6x6 cells; by step 6 the robot stands on state 18 proposing STAY.

    The check calls it slowly moving (the sixth UP still closes STAY's lead; ratings would leave it stuck).
    """
    s = TeachingSession("6x6", seed=0)
    for _ in range(6):
        s.propose()
        s.instruct("UP")
    assert s.stall().escaping and s.state == 18
    return s


def test_ending_draws_the_next_episodes_start_and_learns_nothing():
    s = stuck_on_orange()
    w, n = s.weights.copy(), s.n_steps
    end = s.end_episode()
    assert end == sf.EpisodeEnd(after_step=6, episode=1, state=18, start=s.state, chosen=False, source="person")
    starts = s.world.start_states
    draw = np.random.default_rng([0, 1, 2]).integers(len(starts))  # the start stream of episode 2
    assert s.state == starts[draw] and s.episode == 2
    assert np.array_equal(s.weights, w) and s.n_steps == n and not s.stall().standing
    step = s.skip()
    assert step.episode == 2 and step.state == end.start


def test_starting_from_a_chosen_cell_and_refusing_a_goal_or_a_non_state():
    s = stuck_on_orange()
    end = s.end_episode(start=13)
    assert end.chosen and end.start == 13 and s.state == 13 and s.episode == 2
    before = s.to_json()
    for bad in (4, 36, -1, 2.0, True, "13", None.__class__):
        with pytest.raises(
            ValueError, match=r"start must be a non-goal cell of '6x6'.*goal states \[4, 5, 10, 11\], got"
        ):
            s.end_episode(start=bad)
    with pytest.raises(ValueError, match="source must be one of"):
        s.end_episode(source="teacher")
    assert s.to_json() == before  # refused without a change


def test_rooms_take_a_room():
    s = TeachingSession("6x6", teach_on="rooms", seed=0, config=FAST)
    with pytest.raises(ValueError, match="non-goal room"):
        s.end_episode(start=s.world.goal_states[0])
    s.end_episode(start=0)
    assert s.state == 0


def test_undo_takes_back_the_end_then_the_steps_as_the_replay_does():
    s = stuck_on_orange()
    s.end_episode(start=13)
    s.propose()
    s.evaluate(2)
    s.end_episode()
    ref = json.loads(s.to_json())
    undone = s.undo()
    assert isinstance(undone, sf.EpisodeEnd) and not undone.chosen
    again = TeachingSession.from_json(s.to_json())
    other = TeachingSession.from_json(json.dumps(ref))
    assert other._undo_by_replay() == undone
    assert other.to_dict() == s.to_dict() == again.to_dict()
    assert s.undo().kind == "evaluation"
    assert s.undo() == sf.EpisodeEnd(6, 1, 18, 13, True, "person")
    assert s.state == 18 and s.stall().escaping and s.episode == 1
    assert (
        s.to_dict()
        == TeachingSession.from_json(
            json.dumps({**ref, "steps": ref["steps"][:6], "episode_ends": [], "n_steps": 6})
        ).to_dict()
    )


def test_an_end_before_the_first_step_is_undone_too():
    s = TeachingSession("3x3", seed=3, config=FAST)
    first = s.state
    s.end_episode(start=1)
    assert s.undo().after_step == 0 and s.state == first
    with pytest.raises(ValueError, match="nothing to undo"):
        s.undo()


def test_a_session_with_ends_replays_bit_for_bit_and_is_checked():
    s = stuck_on_orange()
    s.end_episode()
    s.skip()
    s.end_episode(start=20, source="scripted")
    s.end_episode()  # two in a row
    s.run_teacher(3)
    d = s.to_dict()
    assert d["version"] == 3 and len(d["episode_ends"]) == 3
    back = TeachingSession.from_json(json.dumps(d), tolerance=0.0)
    assert back.to_dict() == d and back.episode_ends == s.episode_ends

    def refused(edit, match):
        e = json.loads(json.dumps(d))
        edit(e)
        with pytest.raises(ValueError, match=match):
            TeachingSession.from_json(json.dumps(e))

    refused(lambda e: e["episode_ends"][2].update(start=21), "'start' differs at episode end 3")
    refused(lambda e: e["episode_ends"][1].update(start=21), "'state' differs at episode end 3")  # chosen: taken
    refused(lambda e: e["episode_ends"][0].update(start=21), "'start' differs at episode end 1")
    refused(lambda e: e["episode_ends"][1].update(start=4), "start must be a non-goal cell")
    refused(lambda e: e["episode_ends"][0].update(after_step=8), r"'after_step' must be .*8")
    refused(lambda e: e["episode_ends"][2].update(after_step=2), "after_step")  # out of order
    refused(lambda e: e["episode_ends"][0].pop("chosen"), "episode end 1 lacks 'chosen'")
    refused(lambda e: e["episode_ends"][0].update(mood=1), "episode end 1 has unknown fields")
    refused(lambda e: e["episode_ends"][0].update(source="teacher"), "'source' must be one of")
    refused(lambda e: e.update(episode_ends={}), "'episode_ends' must be a list")
    refused(lambda e: e.update(version=2), "'episode_ends' is a field of version 3 files, not of version 2")
    # a version 2 file (no ends) still reads, and is written back as version 3
    v2 = TeachingSession("3x3", seed=1, config=FAST)
    v2.instruct("UP")
    old = v2.to_dict()
    old["version"] = 2
    old.pop("episode_ends")
    assert TeachingSession.from_json(json.dumps(old)).to_dict() == v2.to_dict()
    # non-strict keeps the feedback and the ends
    assert TeachingSession.from_json(json.dumps(d), strict=False).episode_ends == s.episode_ends

import json
import math

import numpy as np
import pytest

import normlab as nl
from normlab.teach.scripted import ScriptedPerson
from normlab.teach.session import FORMAT, VERSION, Proposal, TeachingSession, replay
from normlab.teach.session_format import step_to_dict

FAST = nl.LearnerConfig(instruction_steps=10)


def snapshot(s: TeachingSession) -> tuple:
    """Everything observable about a session's state."""
    return (s.to_json(), s.weights.tobytes(), s.learner.rng.bit_generator.state, s.n_steps, s.proposal)


def mixed(seed=3, n=12, world="6x6", **kw) -> TeachingSession:
    s = TeachingSession(world, seed=seed, config=FAST, **kw)
    s.instruct(nl.Action.UP)
    s.propose()
    s.evaluate(2)
    s.skip()
    s.run_teacher(n, p_instruct=0.5)
    s.propose()
    s.evaluate(-1)
    return s


# -- propose ---------------------------------------------------------------------------------------
def test_propose_is_masked_argmax_and_stable(world6):
    s = TeachingSession("6x6")
    p = s.propose()
    assert isinstance(p, Proposal)
    assert p.state in world6.start_states and p.step == 1 and p.episode == 1
    assert p.action == s.learner.propose(p.state)
    np.testing.assert_array_equal(p.policy, s.learner.policy[p.state])
    assert p.policy.shape == (world6.n_actions,)
    assert s.propose() is p  # nothing changes until feedback is given
    with pytest.raises(AttributeError):
        p.action = 0


def test_same_seed_same_start_and_different_seeds_vary():
    starts = {TeachingSession("6x6", seed=k).propose().state for k in range(12)}
    assert len(starts) > 1
    assert TeachingSession("6x6", seed=5).propose().state == TeachingSession("6x6", seed=5).propose().state


# -- instruct / evaluate / skip -------------------------------------------------------------------
def test_instruct_uses_the_learner_and_robot_takes_its_own_action(world6):
    s = TeachingSession("6x6", config=FAST)
    p = s.propose()
    ref = nl.Learner(world6, FAST, rng=np.random.default_rng([0, 0]))
    rec = s.instruct(nl.Action.RIGHT)
    ref.instruct(p.state, nl.Action.RIGHT)
    np.testing.assert_array_equal(s.weights, ref.weights)
    assert rec.kind == "instruction" and rec.action == nl.Action.RIGHT and rec.source == "person"
    assert rec.proposal is p and rec.state == p.state
    assert rec.next_state == world6.next_states[p.state, p.action]  # its own proposal, not the instruction
    assert s.state == rec.next_state and s.proposal is None
    assert s.n_instructions == 1 and s.n_evaluations == 0 and s.n_steps == 1
    assert 0 <= rec.goal_success <= 1 and 0 <= rec.violations <= 1
    assert math.isnan(rec.value) and math.isnan(rec.ground_goal_success)


def test_instruct_accepts_names():
    s = TeachingSession("3x3", config=FAST)
    assert s.instruct("left").action == nl.Action.LEFT


def test_evaluate_rating_times_scale(world6):
    s = TeachingSession("6x6", rating_scale=0.5)
    p = s.propose()
    ref = nl.Learner(world6, rng=np.random.default_rng([0, 0]))
    rec = s.evaluate(-2)
    ref.evaluate(p.state, p.action, -1.0)
    np.testing.assert_array_equal(s.weights, ref.weights)
    assert rec.kind == "evaluation" and rec.rating == -2 and rec.value == -1.0
    assert not np.array_equal(s.weights, np.zeros(5))
    assert s.n_evaluations == 1


def test_skip_changes_no_weights():
    s = TeachingSession("6x6")
    p = s.propose()
    rec = s.skip()
    assert rec.kind == "none" and rec.feedback is None and s.n_skips == 1
    np.testing.assert_array_equal(s.weights, np.zeros(5))
    assert s.state == rec.next_state == nl.paper_world("6x6").next_states[p.state, p.action]


def test_episode_restarts_at_step_limit():
    s = TeachingSession("6x6", max_steps=3)
    for _ in range(7):
        s.skip()
    eps = [r.episode for r in s.history]
    assert eps == [1, 1, 1, 2, 2, 2, 3]
    assert [r.episode_done for r in s.history][:3] == [False, False, True]
    assert s.history[3].state in s.world.start_states


def test_episode_restarts_on_goal():
    s = TeachingSession("3x3", config=FAST, seed=1)
    demo = nl.DemonstrationTeacher(s.world)
    for _ in range(200):
        p = s.propose()
        rec = s.instruct(demo.preferred_action(p.state))
        if rec.episode_done and s.world.goal_mask()[rec.next_state]:
            break
    else:
        pytest.fail("the robot never reached the goal")
    assert s.episode == rec.episode + 1 and s.state in s.world.start_states


# -- run_teacher ----------------------------------------------------------------------------------
@pytest.mark.parametrize("p", [0.0, 1.0])
def test_run_teacher_pure(p):
    s = TeachingSession("6x6", config=FAST)
    recs = s.run_teacher(6, p_instruct=p)
    assert len(recs) == 6 and s.n_steps == 6 and all(r.source == "teacher" for r in recs)
    assert s.n_instructions == (6 if p == 1.0 else 0) and s.n_evaluations == (0 if p == 1.0 else 6)
    if p == 0.0:  # the automated evaluator gives advantages, not ratings
        assert all(r.rating is None and math.isfinite(r.value) for r in recs)


def test_run_teacher_custom_and_bad():
    s = TeachingSession("6x6", config=FAST)
    s.run_teacher(3, teacher=nl.DemonstrationTeacher(s.world))
    assert s.n_instructions == 3
    before = snapshot(s)
    for bad in (0, -1, 2.5, True):
        with pytest.raises(ValueError, match="n_steps"):
            s.run_teacher(bad)
    with pytest.raises(ValueError, match="p_instruct"):
        s.run_teacher(2, p_instruct=1.5)
    with pytest.raises(TypeError, match="Teacher"):
        s.run_teacher(2, teacher=object())
    with pytest.raises(ValueError, match="one of 'sensitive', got 'demo'"):  # a name must be registered
        s.run_teacher(2, teacher="demo")
    assert snapshot(s) == before


# -- undo / reset ---------------------------------------------------------------------------------
def test_undo_is_exact():
    s = mixed()
    steps = s.history
    for k in range(len(steps) - 1, len(steps) - 6, -1):
        undone = s.undo()
        assert undone.step == k + 1
        assert s.n_steps == k
        np.testing.assert_array_equal(s.weights, steps[k - 1].weights)
        assert s.state == steps[k].state  # the robot is back where it stood
        ref = mixed()  # a session that never took those steps: same as replaying up to k
        ref_replay = replay({**ref.to_dict(), "steps": ref.to_dict()["steps"][:k], "n_steps": k})
        assert s.to_json() == ref_replay.to_json()
        assert s.learner.rng.bit_generator.state == ref_replay.learner.rng.bit_generator.state


def _whole_state(s: TeachingSession) -> tuple:
    """Everything a session holds that a later step could depend on."""
    L = s.learner
    return (
        s.to_json(),
        s.weights.tobytes(),
        L.policy.tobytes(),
        L.rng.bit_generator.state,
        [(b.state, b.action) for b in L.buffer],
        [(h.index, h.feedback, h.weights.tobytes()) for h in L.history],
        s._es,
        s.proposal is None,
    )


@pytest.mark.parametrize("world, teach_on", [("6x6", None), ("6x6", "rooms"), ("3x3", None)])
def test_undo_by_snapshot_is_undo_by_replay_bit_for_bit(world, teach_on):
    a = mixed(seed=4, n=9, world=world, teach_on=teach_on)
    b = mixed(seed=4, n=9, world=world, teach_on=teach_on)
    for _ in range(5):
        assert step_to_dict(a.undo()) == step_to_dict(b._undo_by_replay())
        assert _whole_state(a) == _whole_state(b)
    # and both go on alike: the snapshot left nothing stale behind (caches, the episode, the generator)
    a.instruct(nl.Action.DOWN), b.instruct(nl.Action.DOWN)
    a.run_teacher(4), b.run_teacher(4)
    assert _whole_state(a) == _whole_state(b)
    while a.n_steps:
        a.undo()
    assert _whole_state(a) == _whole_state(a.fresh()) and a.weights.tolist() == [0.0] * 5


def test_undo_then_continue_equals_never_given():
    a = TeachingSession("6x6", config=FAST, seed=2)
    a.instruct(nl.Action.UP)
    a.instruct(nl.Action.LEFT)
    a.undo()
    a.instruct(nl.Action.RIGHT)
    a.run_teacher(4)
    b = TeachingSession("6x6", config=FAST, seed=2)
    b.instruct(nl.Action.UP)
    b.instruct(nl.Action.RIGHT)
    b.run_teacher(4)
    assert a.to_json() == b.to_json()


def test_undo_nothing_and_reset():
    s = TeachingSession("6x6")
    with pytest.raises(ValueError, match="nothing to undo"):
        s.undo()
    first = s.propose()
    s.skip()
    s.instruct(0)
    s.reset()
    assert s.n_steps == 0 and s.proposal is None
    np.testing.assert_array_equal(s.weights, np.zeros(5))
    assert s.propose().state == first.state


# -- abstraction ----------------------------------------------------------------------------------
def test_teach_on_rooms_reports_both_worlds():
    s = TeachingSession("6x6", teach_on="rooms", config=FAST)
    assert s.world.n_states == 9 and s.ground.n_states == 36
    s.run_teacher(8)
    rec = s.history[-1]
    assert math.isfinite(rec.ground_goal_success) and math.isfinite(rec.ground_violations)
    np.testing.assert_array_equal(s.ground_weights, s.weights)  # lift_weights: same reward on features
    ground_pi = s.ground_policy()
    assert ground_pi.shape == (36, 5)
    assert rec.ground_goal_success == pytest.approx(float(nl.goal_success(ground_pi, s.ground)), abs=1e-9)
    assert rec.ground_violations == pytest.approx(float(nl.violation_rate(ground_pi, s.ground)), abs=1e-9)
    gs, pv = s.ground_curves()
    assert len(gs) == len(pv) == 9
    via_block = TeachingSession("6x6", teach_on=nl.block_abstraction(nl.paper_world("6x6"), 2), config=FAST)
    via_block.run_teacher(8)
    np.testing.assert_array_equal(via_block.weights, s.weights)


def test_context_and_bad_settings():
    s = TeachingSession("6x6", context=(1, 3))
    assert s.ground.violating_features == (1, 3)
    with pytest.raises(ValueError, match="unknown paper world"):
        TeachingSession("7x7")
    with pytest.raises(ValueError, match="feature 9"):
        TeachingSession("6x6", context=9)
    with pytest.raises(ValueError, match="divide"):
        TeachingSession("3x3", teach_on="rooms")
    with pytest.raises(TypeError, match="world"):
        TeachingSession(36)
    with pytest.raises(ValueError, match="seed"):
        TeachingSession("6x6", seed=-1)
    with pytest.raises(ValueError, match="rating_scale"):
        TeachingSession("6x6", rating_scale=0)


# -- bad feedback leaves the session intact -------------------------------------------------------
@pytest.mark.parametrize("rating", [3, -3, 1.5, "2", None, True])
def test_bad_rating(rating):
    s = mixed(n=2)
    s.propose()
    before = snapshot(s)
    with pytest.raises(ValueError, match="rating"):
        s.evaluate(rating)
    assert snapshot(s) == before


def test_evaluate_without_proposal():
    s = mixed(n=2)
    before = snapshot(s)
    with pytest.raises(ValueError, match="propose"):
        s.evaluate(1)
    assert snapshot(s) == before


@pytest.mark.parametrize("action,exc", [(5, ValueError), (-1, ValueError), ("north", ValueError), (1.0, TypeError)])
def test_bad_action(action, exc):
    s = mixed(n=2)
    before = snapshot(s)
    with pytest.raises(exc, match="action"):
        s.instruct(action)
    assert snapshot(s) == before


# -- persistence ----------------------------------------------------------------------------------
def test_save_load_round_trip_loses_nothing(tmp_path):
    s = mixed(world="6x6", context=(1, 3), teach_on="rooms")
    path = s.save(tmp_path / "s.json")
    d = json.loads(path.read_text())
    assert d["format"] == FORMAT and d["version"] == VERSION and d["n_steps"] == s.n_steps
    t = TeachingSession.load(path)
    assert t.to_json() == s.to_json()
    assert t.weights.tobytes() == s.weights.tobytes()
    assert t.ground.violating_features == (1, 3) and t.abstraction is not None
    for a, b in zip(s.history, t.history):
        assert (a.kind, a.rating, a.source, a.state, a.next_state) == (
            b.kind,
            b.rating,
            b.source,
            b.state,
            b.next_state,
        )
        assert a.weights.tobytes() == b.weights.tobytes()
    # the loaded session goes on exactly as the original
    s.run_teacher(3)
    t.run_teacher(3)
    assert t.to_json() == s.to_json()
    assert list(tmp_path.iterdir()) == [path]  # no temp files left


def test_replay_is_bit_for_bit():
    s = mixed(n=20)
    r = replay(s.to_json())
    assert r.weights.tobytes() == s.weights.tobytes()
    assert [x.weights.tobytes() for x in r.history] == [x.weights.tobytes() for x in s.history]
    assert r.learner.rng.bit_generator.state == s.learner.rng.bit_generator.state
    assert r.learner.buffer == s.learner.buffer


def test_tampered_weights_detected():
    d = mixed(n=2).to_dict()
    d["steps"][1]["weights"][0] += 1e-6  # an edit: far beyond another machine's last bits (CROSS_TOLERANCE)
    with pytest.raises(ValueError, match="weights differ at step 2"):
        replay(d)
    assert replay(d, strict=False).n_steps == len(d["steps"])
    d["steps"][1]["weights"][0] -= 1e-6 - 1e-12  # within the tolerance: loads; bit for bit: refused
    assert replay(d).n_steps == len(d["steps"])
    with pytest.raises(ValueError, match="weights differ at step 2"):
        TeachingSession.from_json(d, tolerance=0.0)


def test_custom_grid_world_round_trip():
    g = nl.GridWorld("0 1 4\n0 3 0\n0 0 0", name="mine")
    s = TeachingSession(g, config=FAST)
    s.run_teacher(5)
    t = TeachingSession.from_json(s.to_json())
    assert t.ground.name == "mine" and t.to_json() == s.to_json()


@pytest.mark.parametrize(
    "text,match",
    [
        ("this is not json {", "not JSON"),
        ("[1, 2, 3]", "JSON object"),
        ('{"format": "jupyter-notebook", "version": 1}', "format"),
        (json.dumps({"nbformat": 4, "cells": []}), "format"),
        (b"\xff\xfe\x00", "UTF-8"),
    ],
)
def test_not_a_session(tmp_path, text, match):
    p = tmp_path / "bad.json"
    p.write_bytes(text if isinstance(text, bytes) else text.encode())
    with pytest.raises(ValueError, match=match):
        TeachingSession.load(p)


def test_wrong_version_and_missing_fields():
    d = mixed(n=1).to_dict()
    for bad in (4, 0, 1.5, "3", True):
        with pytest.raises(ValueError, match="unsupported session version"):
            replay({**d, "version": bad})
    with pytest.raises(ValueError, match="steps"):
        replay({k: v for k, v in d.items() if k != "steps"})
    broken = json.loads(json.dumps(d))
    del broken["steps"][0]["kind"]
    with pytest.raises(ValueError, match="step 1 lacks 'kind'"):
        replay(broken)
    broken = json.loads(json.dumps(d))
    broken["steps"][2]["rating"] = 7
    with pytest.raises(ValueError, match="rating 7"):
        replay(broken)


def test_restore_checks_world_and_keeps_session(tmp_path):
    other = TeachingSession("3x3", config=FAST)
    other.run_teacher(3)
    p3 = other.save(tmp_path / "3x3.json")
    s = mixed(n=3)
    before = snapshot(s)
    with pytest.raises(ValueError, match="session of world '3x3', not of '6x6'"):
        s.restore(p3)
    with pytest.raises(ValueError, match="not of '6x6'"):
        TeachingSession.load(p3, world="6x6")
    with pytest.raises(ValueError, match="no session file"):
        s.restore(tmp_path / "missing.json")
    (tmp_path / "junk.json").write_text("{not json")
    with pytest.raises(ValueError, match="not JSON"):
        s.restore(tmp_path / "junk.json")
    assert snapshot(s) == before
    same = mixed(n=7)
    s.restore(same.save(tmp_path / "6x6.json"))
    assert s.to_json() == same.to_json()


def test_save_is_atomic(tmp_path, monkeypatch):
    s = mixed(n=2)
    path = s.save(tmp_path / "s.json")
    good = path.read_text()
    s.run_teacher(2)

    def boom(*a, **k):
        raise OSError("disk full")

    monkeypatch.setattr("normlab.base.atomic.os.replace", boom)  # the call save makes, through atomic_write_text
    with pytest.raises(OSError, match="disk full"):
        s.save(path)
    assert path.read_text() == good  # the recorded session is not lost
    assert list(tmp_path.iterdir()) == [path]
    with pytest.raises(ValueError, match="directory"):
        s.save(tmp_path)


def test_as_run_matches_history():
    s = mixed(n=5)
    run = s.as_run()
    assert run.n_steps == s.n_steps
    assert run.n_instructions == s.n_instructions and run.n_evaluations == s.n_evaluations
    np.testing.assert_array_equal(run.weights[-1], s.weights)
    np.testing.assert_array_equal(run.weights[0], np.zeros(5))


# -- the scripted person --------------------------------------------------------------------------
def test_scripted_person_follows_the_study():
    s = TeachingSession("6x6", teach_on="rooms", config=FAST)
    person = ScriptedPerson(warmup=3)
    person.teach(s, 40)
    kinds = [r.kind for r in s.history]
    assert kinds[:3] == ["instruction"] * 3  # instructs while starting out
    assert all(r.source == "scripted" for r in s.history)  # a scripted person, never "the person"
    for prev, cur in zip(s.history, s.history[1:]):
        if prev.kind == "evaluation" and prev.rating < 0:
            assert cur.kind == "instruction"  # a setback is followed by an instruction
        if prev.kind == "evaluation" and prev.rating > 0:
            assert cur.kind == "evaluation"
    assert {r.rating for r in s.history if r.kind == "evaluation"} <= set(nl.RATINGS)
    # deterministic
    t = TeachingSession("6x6", teach_on="rooms", config=FAST)
    ScriptedPerson(warmup=3).teach(t, 40)
    assert t.to_json() == s.to_json()


def test_scripted_person_ratings(world3):
    s = TeachingSession(world3)
    person = ScriptedPerson()
    demo = nl.DemonstrationTeacher(world3)
    start = world3.state(2, 0)
    assert person.rating(s, start, demo.preferred_action(start)) == 2
    assert person.rating(s, start, nl.Action.STAY) == -1
    assert person.rating(s, world3.state(2, 1), nl.Action.RIGHT) == -2  # into yellow (V)

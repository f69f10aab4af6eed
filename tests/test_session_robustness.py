"""A session under trouble: interrupts at any point of a step, files from elsewhere, bad paths.

(The property-based versions are in test_session_properties.py, the loader fuzz in
test_session_fuzz.py.)
"""

import dataclasses
import json
import os
import signal
import stat

import numpy as np
import pytest

import normlab as nl
from normlab.teach.session import DEFAULT_LIMITS, Limits, TeachingSession, replay
from normlab.teach.session_format import CROSS_TOLERANCE

FAST = nl.LearnerConfig(instruction_steps=5)


def state_of(s: TeachingSession) -> tuple:
    """Everything a session holds that later steps depend on."""
    return (
        s.to_json(),
        s.weights.tobytes(),
        s.learner.rng.bit_generator.state,
        s.learner.buffer,
        len(s.learner.history),
        s.state,
        s.episode,
    )


def small(seed=2, n=6, **kw) -> TeachingSession:
    s = TeachingSession("3x3", seed=seed, config=FAST, **kw)
    s.instruct(nl.Action.UP)
    s.run_teacher(n)
    return s


# -- interrupts -----------------------------------------------------------------------------------
STEP_INTERNALS = [
    "learner update",
    "normlab.core.learning.Learner.policy_for",
    "normlab.core.backend.measure_unchecked",
    "normlab.core.episode.advance",
    "normlab.core.episode.begin",
    "normlab.core.learning.Learner.commit",
]


@pytest.mark.parametrize("target", STEP_INTERNALS)
@pytest.mark.parametrize("op", ["instruct", "evaluate", "teacher"])
def test_an_interrupt_inside_a_step_leaves_the_session_as_before(monkeypatch, tmp_path, target, op):
    s = small()
    s.propose()
    before = state_of(s)
    ops = {"instruct": lambda: s.instruct(0), "evaluate": lambda: s.evaluate(1), "teacher": lambda: s.run_teacher(3)}

    def interrupt(*a, **k):
        raise KeyboardInterrupt

    updates = ["normlab.core.learning.Learner._instruction_update", "normlab.core.learning.Learner._evaluation_update"]
    for t in updates if target == "learner update" else [target]:
        monkeypatch.setattr(t, interrupt)
    with pytest.raises(KeyboardInterrupt):
        ops[op]()
    monkeypatch.undo()
    assert state_of(s) == before
    # the session saves, reloads, and goes on as one never interrupted
    again = TeachingSession.load(s.save(tmp_path / "s.json"))
    assert again.to_json() == s.to_json()
    ref = small()
    ref.propose()  # s showed its proposal before the interrupted step: so does the reference
    s.instruct(nl.Action.RIGHT)
    ref.instruct(nl.Action.RIGHT)
    assert s.to_json() == ref.to_json()


def test_a_sigint_during_the_commit_lands_after_the_whole_step(monkeypatch):
    s = small()
    real = nl.Learner.commit

    def ctrl_c_mid_commit(self, *a, **k):
        signal.raise_signal(signal.SIGINT)  # held back: the commit block is running
        return real(self, *a, **k)

    monkeypatch.setattr(nl.Learner, "commit", ctrl_c_mid_commit)
    n = s.n_steps
    with pytest.raises(KeyboardInterrupt):
        s.instruct(0)
    monkeypatch.undo()
    assert s.n_steps == n + 1  # the step is whole: recorded and learned
    assert replay(s.to_json()).to_json() == s.to_json()


def test_run_teacher_keeps_the_finished_steps_and_a_stateful_teacher_stays_in_step(monkeypatch, interrupt_step):
    s = TeachingSession("3x3", seed=4, config=FAST)
    teacher = nl.LearnerSensitiveTeacher(nl.DemonstrationTeacher(s.world), nl.EvaluativeTeacher(s.world))
    interrupt_step(3)
    with pytest.raises(KeyboardInterrupt):
        s.run_teacher(5, teacher=teacher)
    monkeypatch.undo()
    assert s.n_steps == 2
    # the teacher's memory holds the two finished steps only: going on equals an uninterrupted run
    s.run_teacher(3, teacher=teacher)
    ref = TeachingSession("3x3", seed=4, config=FAST)
    ref_teacher = nl.LearnerSensitiveTeacher(nl.DemonstrationTeacher(ref.world), nl.EvaluativeTeacher(ref.world))
    ref.run_teacher(5, teacher=ref_teacher)
    assert s.to_json() == ref.to_json() and teacher.score == ref_teacher.score


@pytest.mark.parametrize("op", ["reset", "restore"])
def test_reset_restore_are_all_or_nothing(monkeypatch, tmp_path, op):
    s = small()
    other = small(n=9).save(tmp_path / "other.json")
    before = state_of(s)
    real = nl.Learner.__init__
    calls = []

    def interrupt_late(self, *a, **k):
        calls.append(1)
        if len(calls) == 1:
            raise KeyboardInterrupt
        return real(self, *a, **k)

    monkeypatch.setattr(nl.Learner, "__init__", interrupt_late)
    with pytest.raises(KeyboardInterrupt):
        {"undo": s.undo, "reset": s.reset, "restore": lambda: s.restore(other)}[op]()
    monkeypatch.undo()
    assert state_of(s) == before


def test_an_interrupt_inside_undo_leaves_the_session_as_before(monkeypatch):
    """Undo plans once (before changing anything), then restores the snapshot with interrupts held back."""
    s = small()
    before = state_of(s)
    calls = []

    def interrupt(*a, **k):
        calls.append(1)
        raise KeyboardInterrupt

    monkeypatch.setattr("normlab.core.learning.Learner.policy_for", interrupt)
    with pytest.raises(KeyboardInterrupt):
        s.undo()
    monkeypatch.undo()
    assert calls and state_of(s) == before


# -- files from elsewhere ---------------------------------------------------------------------------
def edited(d: dict, path, value) -> dict:
    d = json.loads(json.dumps(d))
    target = d
    for key in path[:-1]:
        target = target[key]
    target[path[-1]] = value
    return d


# every field of a step, edited to a plausible but wrong value: strict loading must notice
STEP_EDITS = [
    ("episode", 2, "'episode' differs"),
    ("state", 0, "does not replay"),
    ("proposed_action", lambda v: (v + 1) % 5, "does not replay"),
    ("policy", [0.2, 0.2, 0.2, 0.2, 0.2], "'policy' differs"),
    ("next_state", 0, "'next_state' differs"),
    ("episode_done", True, "'episode_done' differs"),
    ("goal_success", 0.5, "'goal_success' differs"),
    ("violations", 0.5, "'violations' differs"),
    ("ground_goal_success", 0.5, "'ground_goal_success' differs"),
    ("ground_violations", 0.5, "'ground_violations' differs"),
    ("weights", [0.0] * 5, "weights differ"),
    ("source", "person", "by the person at step 3 has no rating"),
    ("source", "robot", "source"),
    ("rating", 2, "rating"),
    ("value", 0.25, "weights differ"),  # the value is the feedback: the replay learns something else
    ("kind", "none", "'value' null|'action' -1|differs"),
    ("step", 4, "numbered 4"),
]


@pytest.mark.parametrize("key, value, match", STEP_EDITS, ids=[f"{k}={v}" for k, v, _ in STEP_EDITS])
def test_strict_loading_checks_every_recorded_field(key, value, match):
    s = small()
    d = s.to_dict()
    i = next(j for j, r in enumerate(d["steps"]) if r["kind"] == "evaluation" and r["source"] == "teacher")
    if callable(value):
        value = value(d["steps"][i][key])
    assert d["steps"][i][key] != value
    with pytest.raises(ValueError, match=match):
        TeachingSession.from_json(edited(d, ["steps", i, key], value))


def test_non_strict_keeps_only_the_feedback_and_recomputes_the_rest():
    d = small().to_dict()
    bad = edited(d, ["steps", 2, "goal_success"], 0.5)
    loaded = TeachingSession.from_json(bad, strict=False)
    assert loaded.history[2].goal_success == small().history[2].goal_success  # recomputed, not copied
    with pytest.raises(ValueError, match="source"):
        TeachingSession.from_json(edited(d, ["steps", 2, "source"], "robot"), strict=False)


def test_a_person_rating_must_match_its_value():
    s = TeachingSession("3x3", config=FAST, rating_scale=0.5)
    s.propose()
    s.evaluate(2)
    d = s.to_dict()
    assert d["steps"][0]["value"] == 1.0
    with pytest.raises(ValueError, match="rating 2 but value 2.0"):
        TeachingSession.from_json(edited(d, ["steps", 0, "value"], 2.0))
    with pytest.raises(ValueError, match="rating 1 but value"):
        TeachingSession.from_json(edited(d, ["steps", 0, "rating"], 1))
    with pytest.raises(ValueError, match="rating"):
        TeachingSession.from_json(edited(d, ["rating_scale"], 1.0))


def test_every_file_gets_the_machine_tolerance_for_every_number():
    """One tolerance for every producer: |a - b| <= CROSS_TOLERANCE * max(1, |a|, |b|); tolerance=0 is bit for bit."""
    d = small().to_dict()
    for producer in ("normlab-js 0.1.0", "normlab 0.1.0"):
        d["producer"] = producer
        nudged = edited(d, ["steps", 3, "goal_success"], d["steps"][3]["goal_success"] + CROSS_TOLERANCE / 2)
        TeachingSession.from_json(nudged)  # within the tolerance: another machine's last bits
        with pytest.raises(ValueError, match="'goal_success' differs at step 4"):
            TeachingSession.from_json(nudged, tolerance=0.0)  # bit for bit: the machine that wrote it
        far = edited(d, ["steps", 3, "goal_success"], d["steps"][3]["goal_success"] + 1e-6)
        with pytest.raises(ValueError, match="'goal_success' differs at step 4"):
            TeachingSession.from_json(far)


def _ulps(x: float, n: int) -> float:
    """x moved by n units in the last place (n < 0: down)."""
    for _ in range(abs(n)):
        x = float(np.nextafter(x, np.inf if n > 0 else -np.inf))
    return x


def _as_if_from_another_machine(d: dict, rng: np.random.Generator) -> tuple[dict, int]:
    """Every recomputed float of every step moved by 1-8 ULPs either way (what another CPU kind gives)."""
    out = json.loads(json.dumps(d))
    moved = 0
    for step in out["steps"]:
        for key in ("weights", "policy"):
            step[key] = [_ulps(v, int(rng.choice([-1, 1]) * rng.integers(1, 9))) for v in step[key]]
            moved += len(step[key])
        for key in ("goal_success", "violations"):
            step[key] = _ulps(step[key], int(rng.choice([-1, 1]) * rng.integers(1, 9)))
            moved += 1
    return out, moved


@pytest.mark.parametrize("world,teach_on", [("3x3", None), ("6x6", "rooms"), ("5x10", None)])
def test_a_file_from_another_machine_loads_strictly_and_an_edit_does_not(tmp_path, world, teach_on):
    s = TeachingSession(world, teach_on=teach_on, seed=4, config=FAST)
    s.instruct(nl.Action.UP)
    s.propose()
    s.evaluate(2)
    s.run_teacher(12)  # automated evaluations: the teacher's linear solve, the machine-sensitive part
    s.propose()
    s.evaluate(-1)
    path = s.save(tmp_path / "laptop.json")
    other, moved = _as_if_from_another_machine(json.loads(path.read_text()), np.random.default_rng(0))
    assert moved > 100 and other != json.loads(path.read_text())
    (tmp_path / "instructor.json").write_text(json.dumps(other))
    again = TeachingSession.load(tmp_path / "instructor.json")  # strict=True: every field of every step
    np.testing.assert_allclose(again.weights, s.weights, rtol=0, atol=1e-15)
    with pytest.raises(ValueError, match="does not replay exactly"):
        TeachingSession.load(tmp_path / "instructor.json", tolerance=0.0)
    # real edits are refused, within the same tolerance
    weight = edited(other, ["steps", 5, "weights", 3], other["steps"][5]["weights"][3] + 1e-6)
    with pytest.raises(ValueError, match="weights differ at step 6"):
        TeachingSession.from_json(weight)
    person = next(i for i, r in enumerate(other["steps"]) if r["kind"] == "evaluation" and r["source"] == "person")
    value = 1 * other["rating_scale"]  # a consistent edit: rating 1 and its f
    rating = edited(edited(other, ["steps", person, "rating"], 1), ["steps", person, "value"], value)
    with pytest.raises(ValueError, match="differs at step|does not replay"):
        TeachingSession.from_json(rating)
    action = next(i for i, r in enumerate(other["steps"]) if r["kind"] == "instruction")
    shown = edited(other, ["steps", action, "action"], (other["steps"][action]["action"] + 1) % 5)
    with pytest.raises(ValueError, match="differs at step|does not replay"):
        TeachingSession.from_json(shown)


def _forced(session: TeachingSession, action: int) -> None:
    """Skip with the robot's proposal replaced by ``action`` (what a file of another machine may record)."""
    prop = session.propose()
    session._proposal = dataclasses.replace(prop, action=action)
    session.skip()


def test_a_near_tie_broken_the_other_way_replays_and_a_real_choice_does_not():
    s = TeachingSession("3x3", seed=0, config=FAST)
    prop = s.propose()
    assert prop.state == 6 and prop.action == nl.Action.UP  # w = 0: UP, RIGHT, STAY tie at 0.2
    assert prop.policy[nl.Action.RIGHT] == prop.policy[nl.Action.UP]
    _forced(s, nl.Action.RIGHT)  # another machine's rounding could pick RIGHT
    s.instruct(nl.Action.UP)
    d = s.to_dict()
    again = TeachingSession.from_json(d)  # strict, within the tolerance: the file's choice is taken
    assert [r.proposal.action for r in again.history] == [nl.Action.RIGHT, again.history[1].proposal.action]
    assert again.to_dict()["steps"] == d["steps"]
    with pytest.raises(ValueError, match="step 1 does not replay"):
        TeachingSession.from_json(d, tolerance=0.0)  # bit for bit: only this machine's argmax
    # a proposal that is not near the argmax is refused, whatever the tolerance
    t = TeachingSession("3x3", seed=0, config=FAST)
    t.instruct(nl.Action.UP)
    prop = t.propose()
    worse = min((a for a in range(5) if t._rules.action_mask[prop.state, a]), key=lambda a: prop.policy[a])
    assert prop.policy[prop.action] - prop.policy[worse] > 1e-6
    _forced(t, worse)
    with pytest.raises(ValueError, match="step 2 does not replay"):
        TeachingSession.from_json(t.to_dict())
    with pytest.raises(ValueError, match="step 2 does not replay"):
        TeachingSession.from_json(t.to_dict(), strict=False)


def test_a_file_of_another_context_or_world_is_refused_with_which(tmp_path):
    s = TeachingSession("3x3", config=FAST)
    theirs = TeachingSession("3x3", context=(1, 3), config=FAST)
    theirs.run_teacher(3)
    path = theirs.save(tmp_path / "theirs.json")
    before = state_of(s)
    with pytest.raises(ValueError, match=r"another context: prohibited features V = \[1, 3\], not V = \[3\]"):
        s.restore(path)
    with pytest.raises(ValueError, match="another context"):
        TeachingSession.load(path, world="3x3")
    with pytest.raises(ValueError, match="session of world '3x3', not of '6x6'"):
        TeachingSession.load(path, world=nl.paper_world("6x6").with_context((1, 3)))
    assert state_of(s) == before
    TeachingSession.load(path, world=nl.paper_world("3x3").with_context((3, 1)))  # same context, another order


MALFORMED = [
    (["seed"], -1, "'seed'"),
    (["seed"], 1.5, "'seed'"),
    (["seed"], "0", "'seed'"),
    (["seed"], 2**70, "'seed'"),
    (["rating_scale"], 0, "rating_scale"),
    (["rating_scale"], "1", "rating_scale"),
    (["max_steps"], 0, "max_steps"),
    (["max_steps"], True, "max_steps"),
    (["n_steps"], 99, "n_steps"),
    (["producer"], 7, "producer"),
    (["teach_on"], "kitchen", "teach_on"),
    (["teach_on"], [2, 2, 2], "teach_on"),
    (["teach_on"], {"mapping": [0]}, "teach_on"),
    (["config"], [], "config"),
    (["config", "iterations"], 2.5, "iterations"),
    (["config", "beta"], None, "beta"),
    (["config", "learning_rate"], 1e999, "learning_rate"),
    (["config", "warp"], 9, "unknown learner settings"),
    (["world"], "3x3", "'world'"),
    (["world", "type"], "hex", "unknown world type"),
    (["world", "paper"], "7x7", "paper"),
    (["world", "goal_features"], [3], "goal_features"),
    (["world", "violating_features"], [9], "violating_features"),
    (["world", "violating_features"], "3", "violating_features"),
    (["world", "name"], ["x"], "name"),
    (["world", "extra"], 1, "unknown fields"),
    (["steps", 0, "state"], 1e999, "'state'"),
    (["steps", 0, "state"], 99, "'state'"),
    (["steps", 0, "state"], "6", "'state'"),
    (["steps", 0, "state"], True, "'state'"),
    (["steps", 0, "action"], 5, "'action'"),
    (["steps", 0, "policy"], [0.2] * 4, "'policy'"),
    (["steps", 0, "policy"], "uniform", "'policy'"),
    (["steps", 0, "policy"], [0.2, 0.2, 0.2, 0.2, "x"], r"'policy\[4\]'"),
    (["steps", 0, "policy"], [1.5, 0, 0, 0, 0], "'policy"),
    (["steps", 0, "weights"], [0.0] * 6, "'weights'"),
    (["steps", 0, "weights"], [[0.0]] * 5, r"'weights\[0\]'"),
    (["steps", 0, "goal_success"], "high", "'goal_success'"),
    (["steps", 0, "goal_success"], 2.0, "'goal_success'"),
    (["steps", 0, "episode_done"], 0, "'episode_done'"),
    (["steps", 0, "rating"], True, "rating True"),
    (["steps", 0, "kind"], ["instruction"], "unknown kind"),
    (["steps", 0, "extra"], 1, "unknown fields"),
    (["steps", 0], [], "must be an object"),
    (["steps"], {}, "'steps' must be a list"),
    (["version"], True, "version"),
    (["surprise"], 1, "unknown fields"),
]


@pytest.mark.parametrize(
    "path, value, match", MALFORMED, ids=[f"{'.'.join(map(str, p))}={v!r:.20}" for p, v, _ in MALFORMED]
)
def test_every_malformed_field_is_a_value_error_that_names_it(path, value, match):
    d = small(n=2).to_dict()
    with pytest.raises(ValueError, match=match):
        TeachingSession.from_json(edited(d, path, value))  # as a dict: JSON text cannot even hold 1e999


def test_nan_and_infinity_in_a_file_name_their_field():
    text = small(n=1).to_json(indent=None)
    with pytest.raises(ValueError, match=r"'seed' must be an integer.*got NaN"):
        TeachingSession.from_json(text.replace('"seed": 2', '"seed": NaN'))
    first = json.loads(text)["steps"][0]["weights"][0]
    with pytest.raises(ValueError, match=r"step 1 'weights\[0\]' must be a number, got -Infinity"):
        TeachingSession.from_json(text.replace(repr(first), "-Infinity", 1))
    d = small(n=1).to_dict()
    d["rating_scale"] = float("inf")  # a dict handed over directly goes through JSON too
    with pytest.raises(ValueError, match="'rating_scale' must be a number, got Infinity"):
        TeachingSession.from_json(d)


@pytest.mark.parametrize(
    "source, match",
    [
        ("[" * 50_000 + "]" * 50_000, "nested too deeply|not JSON"),
        ('{"format": "normlab.teaching-session", "version": 1, "seed": ' + "9" * 5000 + "}", "not usable JSON"),
        (b"\xef\xbb\xbf{}", "not JSON|format"),
        ({"format": "normlab.teaching-session", "x": object()}, "not JSON data"),
        ({"format": "normlab.teaching-session", "x": np.float32(1)}, "not JSON data"),
    ],
)
def test_hostile_json_is_a_value_error(source, match):
    with pytest.raises(ValueError, match=match):
        TeachingSession.from_json(source)


# -- bounded work ------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "path, value, limit",
    [
        (["config", "iterations"], 10**9, "max_iterations"),
        (["config", "instruction_steps"], 10**9, "max_instruction_steps"),
        (["config", "instruction_batch"], 10**9, "max_instruction_batch"),
        (["world"], {"type": "grid", "feature_map": [[0] * 100] * 100 + [[4] * 100], "n_features": 5,
                     "goal_features": [4], "violating_features": [], "start_features": [0], "name": "big"},
         "max_states"),
        (["world"], {"type": "grid", "feature_map": [[0, 4]], "n_features": 10**6,
                     "goal_features": [4], "violating_features": [], "start_features": [0], "name": "wide"},
         "max_features|n_features"),
    ],
)  # fmt: skip
def test_a_small_file_cannot_ask_for_enormous_work(path, value, limit):
    d = small(n=1).to_dict()
    with pytest.raises(ValueError, match=limit):
        TeachingSession.from_json(edited(d, path, value))


def test_the_limits_name_themselves_and_can_be_raised_on_purpose():
    d = small(n=3).to_dict()
    with pytest.raises(ValueError, match=r"max_work.*limits=Limits\(max_work=\.\.\.\)"):
        TeachingSession.from_json(d, limits=Limits(max_work=1e3))
    with pytest.raises(ValueError, match="max_recorded_steps"):
        TeachingSession.from_json(d, limits=Limits(max_recorded_steps=2))
    with pytest.raises(ValueError, match="max_bytes"):
        TeachingSession.from_json(json.dumps(d), limits=Limits(max_bytes=100))
    big = edited(d, ["config", "iterations"], 2000)
    with pytest.raises(ValueError, match="max_iterations = 1,000: config.iterations .* is 2,000"):
        TeachingSession.from_json(big, strict=False)
    assert TeachingSession.from_json(big, strict=False, limits=Limits(max_iterations=2000)).config.iterations == 2000
    with pytest.raises(ValueError, match="Limits.max_states"):
        Limits(max_states=0)
    with pytest.raises(TypeError, match="limits"):
        TeachingSession.from_json(d, limits={"max_work": 1})
    assert DEFAULT_LIMITS.max_work >= 5_000 * 100 * 2 * 50 * 36 * 5  # 5,000 instructions on the 6x6 load


def test_load_reads_no_more_than_the_byte_limit(tmp_path):
    path = tmp_path / "huge.json"
    path.write_bytes(b" " * 2000 + small(n=1).to_json().encode())
    with pytest.raises(ValueError, match="max_bytes"):
        TeachingSession.load(path, limits=Limits(max_bytes=1000))
    assert TeachingSession.load(path).n_steps == 2


# -- saving --------------------------------------------------------------------------------------------
def test_save_keeps_the_mode_and_the_symlink(tmp_path):
    s = small(n=1)
    real = tmp_path / "real.json"
    s.save(real)
    real.chmod(0o600)
    link = tmp_path / "link.json"
    link.symlink_to(real)
    s.run_teacher(2)
    s.save(link)
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert stat.S_IMODE(real.stat().st_mode) == 0o600
    assert TeachingSession.load(link).to_json() == s.to_json()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.json", "real.json"]


def test_save_errors_name_the_users_path(tmp_path):
    s = small(n=1)
    bad = tmp_path / "missing-folder" / "s.json"
    with pytest.raises(OSError) as e:
        s.save(bad)
    assert str(bad) in str(e.value) and ".tmp" not in str(e.value)
    with pytest.raises(TypeError, match="path"):
        s.save(42)
    with pytest.raises(TypeError, match="path"):
        TeachingSession.load(None)


def test_seed_and_numbers_of_the_session_are_checked():
    for kw, match in [
        (dict(seed=2**64), "seed"),
        (dict(seed=1.0), "seed"),
        (dict(rating_scale=float("inf")), "rating_scale"),
        (dict(max_steps=2.0), "max_steps"),
    ]:
        with pytest.raises(ValueError, match=match):
            TeachingSession("3x3", **kw)
    assert TeachingSession("3x3", rating_scale=np.float32(0.5)).rating_scale == 0.5


def test_an_abstraction_is_saved_under_the_sessions_context():
    six = nl.paper_world("6x6")
    s = TeachingSession(six, context=(1, 3), teach_on=nl.block_abstraction(six, 2), config=FAST)
    s.run_teacher(2)
    d = s.to_dict()
    assert d["teach_on"]["world"]["violating_features"] == d["world"]["violating_features"] == [1, 3]
    assert TeachingSession.from_json(d).to_dict() == d


# -- threads --------------------------------------------------------------------------------------
def test_concurrent_calls_take_turns_and_the_file_still_loads():
    """Two threads teaching one session (a panel and a script, say): every call is whole, in some order."""
    import threading

    s = TeachingSession("3x3", seed=1, config=FAST)
    errors = []
    start = threading.Barrier(2)

    def person(ops):
        start.wait()
        try:
            for op in ops:
                if op == "instruct":
                    s.instruct(nl.Action.UP)
                elif op == "evaluate":
                    s.propose()
                    try:
                        s.evaluate(1)
                    except ValueError as e:  # the other thread's step took the proposal: a clear refusal
                        assert "call propose()" in str(e)
                        errors.append("no proposal")
                else:
                    s.skip()
        except Exception as e:  # anything else is a failure of the session
            errors.append(repr(e))

    ops = ["skip", "instruct", "evaluate"] * 8
    threads = [threading.Thread(target=person, args=(ops,)), threading.Thread(target=person, args=(ops[::-1],))]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    assert not any(t.is_alive() for t in threads)
    assert all(e == "no proposal" for e in errors), errors
    assert s.n_steps == 2 * len(ops) - errors.count("no proposal")
    assert [r.step for r in s.history] == list(range(1, s.n_steps + 1))
    again = TeachingSession.from_json(s.to_json(), tolerance=0.0)  # strict, bit for bit: same machine
    assert again.to_json() == s.to_json()


def test_the_lock_is_the_sessions_own():
    s = small()
    other = s.fresh()
    assert other._lock is not s._lock
    lock = s._lock
    s.undo()  # adopts a replayed session, keeps its own lock
    s.restore(other.to_json())
    assert s._lock is lock


def test_a_copied_or_pickled_session_has_its_own_lock_and_goes_on_alike():
    import copy
    import pickle

    s = small()
    for twin in (copy.deepcopy(s), pickle.loads(pickle.dumps(s))):
        assert twin._lock is not s._lock and twin.to_json() == s.to_json()
        twin.instruct(nl.Action.RIGHT)
        assert twin.n_steps == s.n_steps + 1
    s.instruct(nl.Action.RIGHT)
    assert s.to_json() == twin.to_json()

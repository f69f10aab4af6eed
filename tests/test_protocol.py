"""The teaching protocols (free, study), who gave each step, and what its giver saw (session format 2)."""

import json

import pytest

import normlab as nl
from normlab.teach import session_format as sf
from normlab.teach.session import TeachingSession

FAST = nl.LearnerConfig(instruction_steps=10)


def study(**kw) -> TeachingSession:
    return TeachingSession("3x3", config=FAST, protocol="study", **kw)


def test_the_study_protocol_instructs_without_seeing_and_evaluates_what_it_showed():
    s = study()
    a = s.instruct("up")  # chosen first: the proposal was never shown
    assert (a.saw_proposal, a.saw_move, a.source) == (False, True, "person")
    p = s.propose()  # the person asked for the robot's plan: they evaluate it
    with pytest.raises(ValueError, match="study protocol instructs without seeing the proposal"):
        s.instruct("up")
    assert s.n_steps == 1 and s.proposal is p  # the refusal changed nothing
    b = s.evaluate(2)
    assert (b.saw_proposal, b.kind, b.proposal) == (True, "evaluation", p)
    c = s.skip()  # a skip without looking
    assert (c.kind, c.saw_proposal) == ("none", False)


def test_the_free_protocol_records_whether_the_proposal_was_on_screen():
    s = TeachingSession("3x3", config=FAST)
    assert s.instruct("up").saw_proposal is False  # a script that never looked
    s.propose()
    assert s.instruct("up").saw_proposal is True  # the free protocol allows it
    steps = s.run_teacher(2)
    assert all(st.source == "teacher" and st.saw_proposal for st in steps)


def test_scripted_steps_are_marked_and_rate_like_a_person():
    s = study()
    s.propose()
    e = s.evaluate(-2, source="scripted", saw_move=False)
    assert (e.source, e.rating, e.value, e.saw_move) == ("scripted", -2, -2.0 * s.rating_scale, False)
    for bad in ("teacher", "robot", None):
        with pytest.raises(ValueError, match="source must be one of"):
            s.instruct("up", source=bad)
    with pytest.raises(TypeError, match="saw_move"):
        s.skip(saw_move="yes")
    assert s.n_steps == 1


@pytest.mark.parametrize("protocol", ["free", "study", "Study", None, 1])
def test_protocol_is_checked_and_recorded(protocol):
    if protocol not in sf.PROTOCOLS:
        with pytest.raises(ValueError, match="protocol must be one of"):
            TeachingSession("3x3", protocol=protocol)
        return
    s = TeachingSession("3x3", config=FAST, protocol=protocol)
    s.instruct("right", source="scripted")
    s.propose()
    s.evaluate(1)
    d = s.to_dict()
    assert d["version"] == sf.VERSION and d["protocol"] == protocol
    again = TeachingSession.from_json(s.to_json())
    assert again.protocol == protocol
    assert [(r.source, r.saw_proposal, r.saw_move) for r in again.history] == [
        (r.source, r.saw_proposal, r.saw_move) for r in s.history
    ]


def _as_version_1(d: dict) -> dict:
    old = json.loads(json.dumps(d))
    old["version"] = 1
    old.pop("protocol")
    old.pop("episode_ends")
    for st in old["steps"]:
        del st["saw_proposal"], st["saw_move"]
    return old


def test_a_version_1_file_reads_as_the_free_protocol_seen_before_and_after():
    s = TeachingSession("3x3", config=FAST)
    s.propose()
    s.instruct("up")
    s.run_teacher(2)
    s.propose()
    s.evaluate(1)
    old = TeachingSession.from_json(_as_version_1(s.to_dict()))
    assert old.protocol == "free" and old.n_steps == 4
    assert all(r.saw_proposal and r.saw_move for r in old.history)
    assert old.to_dict()["version"] == sf.VERSION and old.to_dict()["steps"] == s.to_dict()["steps"]


@pytest.mark.parametrize(
    "edit, match",
    [
        (lambda d: d.update(protocol="study"), "'protocol' is a field of version 2"),
        (lambda d: d["steps"][0].update(saw_move=True), "'saw_move', a field of version 2"),
    ],
)
def test_a_version_1_file_with_version_2_fields_is_refused(edit, match):
    s = TeachingSession("3x3", config=FAST)
    s.instruct("up")
    old = _as_version_1(s.to_dict())
    edit(old)
    with pytest.raises(ValueError, match=match):
        TeachingSession.from_json(old)


@pytest.mark.parametrize(
    "key, value, match",
    [
        ("saw_proposal", None, "saw_proposal' must be true or false"),
        ("saw_move", 1, "saw_move' must be true or false"),
        ("source", "robot", "source' must be one of"),
    ],
)
def test_version_2_step_fields_are_checked(key, value, match):
    s = TeachingSession("3x3", config=FAST)
    s.instruct("up")
    d = s.to_dict()
    d["steps"][0][key] = value
    with pytest.raises(ValueError, match=match):
        TeachingSession.from_json(d)
    d = s.to_dict()
    del d["steps"][0][key]
    with pytest.raises(ValueError, match=f"step 1 lacks '{key}'"):
        TeachingSession.from_json(d)


def test_a_file_must_record_what_its_protocol_lets_a_giver_see():
    s = study()
    s.instruct("up")
    s.propose()
    s.evaluate(1)
    s.run_teacher(1)
    for i, match in (
        (0, "step 1 instructs after seeing the proposal, which the study protocol does not allow"),
        (1, None),
        (2, None),
    ):
        d = s.to_dict()
        d["steps"][i]["saw_proposal"] = not d["steps"][i]["saw_proposal"]
        if match is None:
            match = (
                "step 2 evaluates a proposal its giver did not see"
                if i == 1
                else "step 3 is the automated teacher's, which sees the proposal"
            )
        with pytest.raises(ValueError, match=match):
            TeachingSession.from_json(d)
    free = s.to_dict()
    free["protocol"] = "free"
    free["steps"][0]["saw_proposal"] = True  # the free protocol allows an instruction after seeing
    assert TeachingSession.from_json(free, strict=False).history[0].saw_proposal is True
    d = s.to_dict()
    d["protocol"] = "bogus"
    with pytest.raises(ValueError, match="'protocol' must be one of"):
        TeachingSession.from_json(d)

"""The class study measured against people whose rule is known, under both protocols.

The scripted people (:mod:`normlab.teach.scripted`) keep their own memory of what they saw; the
analysis computes the evidence from the files (:mod:`normlab.core.evidence`). These tests fail if
the analysis is wrong: predictors swapped, the score taken after the decision, a setback judged by
the score after the bad proposal, evidence counted that the person never saw, or another source's
steps counted as the person's.
"""

from types import SimpleNamespace

import numpy as np
import pytest

import normlab as nl
from normlab.core.demonstrator import DemonstrationTeacher
from normlab.core.evidence import evidence
from normlab.study import StudyConfig, analyse, fit_logit
from normlab.teach.scripted import ReactivePerson, StudyLikePerson
from normlab.teach.session import TeachingSession

FAST = nl.LearnerConfig(instruction_steps=10)
SCRIPTED = StudyConfig(people=("scripted",))


def _class(person, protocol, n_sessions, n_steps, seed):
    out = []
    for k in range(n_sessions):
        s = TeachingSession("6x6", teach_on="rooms", seed=k, protocol=protocol, config=FAST)
        person.teach(s, n_steps, np.random.default_rng([seed, k]))
        out.append(s)
    return out


@pytest.fixture(scope="module")
def reactive():
    """A memoryless person who reacts to the proposal on screen, in each protocol."""
    return {p: analyse(_class(ReactivePerson(), p, 10, 30, 7), SCRIPTED, figure2=None) for p in ("free", "study")}


@pytest.fixture(scope="module")
def study_like():
    """Study-like people under the study protocol: a known logistic rule on their own memory."""
    person = StudyLikePerson()
    sessions = _class(person, "study", 16, 50, 8)
    return person, sessions, analyse(sessions, SCRIPTED, figure2=None)


def _term(reg, name):
    return next(t for t in reg["terms"] if t["term"] == name)


def test_the_free_protocol_makes_a_reactive_person_look_selective_and_the_study_protocol_does_not(reactive):
    # the free protocol: the proposal on screen decides, and consecutive proposals are alike
    free = reactive["free"].regressions
    assert _term(free["last_appropriate"], "last_appropriate")["z"] > 3
    assert _term(free["score"], "score")["z"] > 3
    # the study protocol: nothing on screen before the choice, and no memory: no effect
    study = reactive["study"].regressions
    assert abs(_term(study["last_appropriate"], "last_appropriate")["z"]) < 2
    assert abs(_term(study["score"], "score")["z"]) < 2


def test_the_study_recovers_the_rule_of_people_it_shares_no_code_with(study_like):
    person, _, result = study_like
    # rows where the person's rule 3 applies: after warm-up, not right after a setback
    rows = [r for r in result.steps if r["in_regressions"] and r["step"] >= person.warmup and not r["setback"]]
    y = np.array([r["evaluate_next"] for r in rows], dtype=float)
    X = np.array([[r["last_appropriate"], r["score"]] for r in rows], dtype=float)
    groups = np.array([r["session"] for r in rows], dtype=object)
    reg = fit_logit(y, X, ("last_appropriate", "score"), groups, StudyConfig())
    truth = {"Intercept": person.bias, "last_appropriate": person.appropriate_gain, "score": person.score_gain}
    for name, value in truth.items():
        t = _term(reg, name)
        assert abs(t["coef"] - value) < 3 * t["se"], (name, t, value)
    # swapped predictors would put 3.0 on last_appropriate and 1.5 on score: outside 3 se each
    assert _term(reg, "last_appropriate")["coef"] < _term(reg, "score")["coef"]


def test_the_analysis_sees_what_the_scripted_person_remembered(study_like):
    person, sessions, _ = study_like
    for s in sessions[:4]:
        ev = evidence(s.world, s.history, person.score_rate, person.setback_threshold, ("scripted",))
        m = person.memory(s)
        assert m.steps == s.n_steps
        assert ev.score[-1] == pytest.approx(m.score, abs=1e-12)
        assert bool(ev.last_appropriate[-1]) == m.last_good
        # only evaluations were seen (the study protocol), and nothing else moved the score
        assert list(ev.seen) == [r.kind == "evaluation" for r in s.history]


# -- the evidence, step by step, on hand-made steps ---------------------------------------------------
def _steps(world, plan):
    """Fake steps in the world's start state: plan = [(good?, seen?, source)], good = an optimal proposal."""
    demo = DemonstrationTeacher(world)
    s0 = int(world.start_states[0])
    good = demo.preferred_action(s0)
    bad = next(a for a in range(world.n_actions) if not demo.is_optimal(s0, a))
    return [
        SimpleNamespace(
            state=s0,
            proposal=SimpleNamespace(action=good if ok else bad),
            source=src,
            saw_proposal=seen,
            saw_move=True,
        )
        for ok, seen, src in plan
    ]


def test_the_score_before_a_choice_holds_only_what_was_seen_before_it(world3):
    # rate 0.5: seen good, seen good -> 0.75; an unseen bad one (a blind instruction) changes nothing;
    # a teacher's good one is not the person's evidence
    plan = [(True, True, "person"), (True, True, "person"), (False, False, "person"), (True, True, "teacher")]
    ev = evidence(world3, _steps(world3, plan), score_rate=0.5, threshold=0.5)
    assert list(ev.score_before) == [0.0, 0.5, 0.75, 0.75]
    assert list(ev.score) == [0.5, 0.75, 0.75, 0.75]
    assert list(ev.seen) == [True, True, False, False]
    assert list(ev.last_appropriate) == [1.0, 1.0, 1.0, 1.0]  # the blind step's proposal is not "the last seen"
    moved = evidence(world3, _steps(world3, plan), 0.5, 0.5, evidence_from="shown_or_moved")
    assert list(moved.score) == [0.5, 0.75, 0.375, 0.375] and moved.last_appropriate[2] == 0.0


def test_a_setback_is_judged_by_the_score_before_the_bad_proposal(world3):
    # good, good (score 0.75), bad: before it 0.75 >= 0.5, after it 0.375: a setback
    ev = evidence(world3, _steps(world3, [(True, True, "person")] * 2 + [(False, True, "person")]), 0.5, 0.5)
    assert list(ev.setback) == [False, False, True]
    # a bad proposal at score 0.25 (< 0.5) is no setback, though the score after a good one would pass
    ev = evidence(
        world3, _steps(world3, [(False, True, "person"), (True, True, "person"), (False, True, "person")]), 0.5, 0.5
    )
    assert list(ev.score_before) == [0.0, 0.0, 0.5] and list(ev.setback) == [False, False, True]
    ev = evidence(world3, _steps(world3, [(True, True, "person"), (False, True, "person")]), 0.5, 0.5)
    assert list(ev.setback) == [False, True]  # before 0.5 (>= 0.5), after 0.25


def test_a_choice_is_predicted_by_evidence_up_to_the_step_before_it(study_like):
    _, sessions, result = study_like
    s = sessions[0]
    ev = evidence(s.world, s.history, 0.25, 0.5, ("scripted",))
    rows = [r for r in result.steps if r["session"] == result.sessions[0].id]
    for t, r in enumerate(rows[:-1]):
        if r["in_regressions"]:
            # the row of step t predicts step t+1 from the score after step t: before step t+1's proposal
            assert r["score"] == ev.score_before[t + 1] == ev.score[t]
            assert r["evaluate_next"] == int(s.history[t + 1].kind == "evaluation")


def test_only_the_persons_steps_are_counted_and_other_sources_are_reported():
    s = TeachingSession("3x3", config=FAST, protocol="study")
    s.instruct("up")
    s.propose()
    s.evaluate(1)
    s.run_teacher(3)
    s.propose()
    s.evaluate(2, source="scripted")
    result = analyse([s], figure2=None)
    rows = result.steps
    assert [r["person"] for r in rows] == [1, 1, 0, 0, 0, 0]
    assert result.to_dict()["counts"]["person_steps"] == 2
    entry = result.session_table[0]
    assert (entry["person_steps"], entry["by_teacher"], entry["by_scripted"], entry["other_steps"]) == (2, 3, 1, 4)
    assert any(
        "hold steps that are not the person's" in n and "3 by the teacher, 1 by the scripted" in n for n in result.notes
    )
    with pytest.raises(ValueError, match="people: unknown step source"):
        StudyConfig(people=("robot",))
    with pytest.raises(ValueError, match="evidence_from must be one of"):
        StudyConfig(evidence_from="all")


def test_each_model_reads_its_own_predictor(study_like):
    _, _, result = study_like
    rows = [r for r in result.steps if r["in_regressions"]]
    groups = np.array([r["session"] for r in rows], dtype=object)
    y = np.array([r["evaluate_next"] for r in rows], dtype=float)
    for model, column in (("last_appropriate", "last_appropriate"), ("score", "score")):
        X = np.array([[float(r[column])] for r in rows])
        direct = fit_logit(y, X, (column,), groups, SCRIPTED)
        assert result.regressions[model]["terms"] == direct["terms"], model
    a, b = (_term(result.regressions[m], m)["coef"] for m in ("last_appropriate", "score"))
    assert abs(a - b) > 0.5  # the two predictors give different answers, so a swap shows


#: The shipped class's whole-class coefficients (GLM, random intercept), as README and chapter 11 give them.
#: They depend on the class's files only through discrete records and the score's arithmetic, so another
#: machine reproduces them far inside the tolerance; a changed definition, model or predictor does not.
SHIPPED_TOL = 1e-4  # the pins are rounded to 4 decimals: |error| <= 5e-5
SHIPPED_COEFS = {
    ("last_appropriate", "last_appropriate"): (1.6083, 1.8583),
    ("score", "score"): (1.8566, 2.0837),
    ("setback", "setback"): (0.9168, 1.0397),
    ("reoccurrence", "reoccurs"): (0.9495, 1.0259),
}


def test_the_shipped_class_gives_the_pinned_coefficients():
    from pathlib import Path

    from normlab.study import run_study

    result = run_study(Path(__file__).resolve().parents[1] / "book" / "data" / "class_study", SCRIPTED, figure2=None)
    for (model, term), (glm, mixed) in SHIPPED_COEFS.items():
        reg = result.regressions[model]
        assert _term(reg, term)["coef"] == pytest.approx(glm, abs=SHIPPED_TOL), (model, term)
        assert _term(reg["random_intercept"], term)["coef"] == pytest.approx(mixed, abs=SHIPPED_TOL), (model, term)
    assert [d["model"] for d in result.to_dict()["disagreements"]] == ["course", "reoccurrence_adjusted"]

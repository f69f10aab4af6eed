"""normlab.core.feedback: instructions, evaluations, the rating scale and the records they are stored as."""

import numpy as np
import pytest

import normlab as nl
from normlab.core.feedback import check_rating, is_rating


def test_feedback_records_round_trip():
    for fb in (nl.Instruction(3, nl.Action.LEFT), nl.Evaluation(0, 4, -0.25), nl.Evaluation(np.int64(2), 1, 3)):
        again = nl.feedback_from_dict(fb.to_dict())
        assert again == fb and type(again) is type(fb)
    for bad, match in (
        ({"kind": "evaluation", "state": 0, "action": 1}, "lacks 'value'"),
        ({"kind": "demonstration", "state": 0, "action": 1}, "unknown feedback kind 'demonstration'"),
        ([("kind", "instruction")], "not a feedback record"),
        ({"kind": "instruction", "state": -1, "action": 0}, r"state must be an int >= 0, got -1"),
        ({"kind": "evaluation", "state": 0, "action": 0, "value": float("nan")}, "evaluation value must be a finite"),
    ):
        with pytest.raises(ValueError, match=match):
            nl.feedback_from_dict(bad)


def test_feedback_takes_numpy_scalars_and_refuses_bools():
    assert nl.Evaluation(np.int32(1), np.int64(2), np.float32(0.5)) == nl.Evaluation(1, 2, 0.5)
    with pytest.raises(TypeError, match="state must be an int >= 0, got True"):
        nl.Instruction(True, 0)
    with pytest.raises(TypeError, match="evaluation value must be a finite number, got np.False_"):
        nl.Evaluation(0, 0, np.bool_(False))


def test_check_rating_names_the_argument_and_the_value():
    assert check_rating(np.int64(-2)) == -2 and type(check_rating(np.int64(-2))) is int
    assert [is_rating(r) for r in (*nl.RATINGS, 3, 2.0, True)] == [True] * 5 + [False] * 3
    with pytest.raises(
        ValueError, match=r"score must be one of \(-2, -1, 0, 1, 2\) \(the study's 5-point scale\), got 3"
    ):
        check_rating(3, "score")
    with pytest.raises(TypeError, match="rating must be one of .* got 2.0"):
        check_rating(2.0)


# -- the rating check: one rule for every entry that takes a rating --------------------------------------
GOOD_RATINGS = [-2, 0, 2, np.int64(1), np.int8(-1)]
BAD_RATINGS = [3, -3, 1.5, 2.0, np.float64(1.0), "2", True, np.bool_(True)]


@pytest.mark.parametrize("rating", GOOD_RATINGS + BAD_RATINGS, ids=repr)
def test_every_entry_that_takes_a_rating_accepts_the_same_ones(rating):
    """Evaluation.from_rating, HumanTeacher, TeachingSession.evaluate and a session file's step all
    accept a Python or numpy int of the 5-point scale, and refuse the rest naming the rating."""
    from normlab.teach.session import TeachingSession
    from normlab.teach.session_format import step_from_dict

    def proposed() -> TeachingSession:
        s = TeachingSession("3x3", config=nl.LearnerConfig(instruction_steps=2))
        s.propose()
        return s

    good = any(rating is g for g in GOOD_RATINGS)
    rated = proposed()
    rated.evaluate(1)
    step = dict(rated.to_dict()["steps"][0], rating=rating, value=float(rating) if good else 1.0)
    entries = {
        "Evaluation.from_rating": lambda: nl.Evaluation.from_rating(0, 0, rating),
        "HumanTeacher.evaluate": lambda: nl.HumanTeacher().evaluate(rating),
        "TeachingSession.evaluate": lambda: proposed().evaluate(rating),
        "a session file's step": lambda: step_from_dict(step, 1, 5, 9, 5, 1.0),
    }
    for name, call in entries.items():
        if good:
            call()
            continue
        with pytest.raises(ValueError, match="rating") as e:
            call()
        message = str(e.value).lower()
        assert repr(rating).lower() in message or str(rating).lower() in message, (name, message)


def test_a_rating_is_scaled_as_a_session_scales_it_unless_told():
    """Evaluation.from_rating, a session and HumanTeacher turn a rating into the same f by default."""
    from normlab.core.feedback import DEFAULT_RATING_SCALE
    from normlab.teach.session import TeachingSession

    assert nl.Evaluation.from_rating(0, 0, 2).value == 2 * DEFAULT_RATING_SCALE
    assert nl.Evaluation.from_rating(0, 0, 2, scale=1).value == 2.0
    s = TeachingSession("3x3", config=nl.LearnerConfig(instruction_steps=2))
    s.propose()
    assert s.evaluate(2).value == nl.Evaluation.from_rating(0, 0, 2).value
    assert nl.HumanTeacher().rating_scale == DEFAULT_RATING_SCALE

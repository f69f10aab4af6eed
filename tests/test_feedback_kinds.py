"""The table of feedback kinds: one row per kind, and the consumers (training codes, session steps,
the session file's checks) read it."""

import math

import numpy as np
import pytest

import normlab as nl
from normlab.core import feedback as fb
from normlab.run.training import KINDS


def test_the_table_is_the_kinds_in_code_order():
    rows = (fb.NO_FEEDBACK, *fb.FEEDBACK_KINDS)
    assert [k.code for k in rows] == list(range(len(rows)))
    assert fb.KIND_NAMES == KINDS == ("none", "instruction", "evaluation")
    for k in fb.FEEDBACK_KINDS:
        assert k.cls.kind == k.name and k.likelihood in dir(nl)  # the class says its kind; the loss exists
    assert fb.INSTRUCTION.teaches_action and not fb.INSTRUCTION.has_value
    assert fb.EVALUATION.has_value and fb.EVALUATION.rated and not fb.EVALUATION.teaches_action


def test_kind_of_and_kind_named_give_the_row_or_a_clear_error():
    assert fb.kind_of(nl.Instruction(1, 2)) is fb.INSTRUCTION
    assert fb.kind_of(nl.Evaluation(1, 2, 0.5)) is fb.EVALUATION
    assert fb.kind_of(None) is fb.NO_FEEDBACK
    with pytest.raises(TypeError, match="must be an Instruction or Evaluation, got 'instruction'"):
        fb.kind_of("instruction")
    assert fb.kind_named("evaluation") is fb.EVALUATION and fb.kind_named("none") is fb.NO_FEEDBACK
    with pytest.raises(ValueError, match="unknown feedback kind 'none': expected one of 'instruction', 'evaluation'"):
        fb.kind_named("none", allow_none=False)
    with pytest.raises(ValueError, match="unknown feedback kind 'correction': expected one of 'none', 'instruction'"):
        fb.kind_named("correction")


def test_a_row_rebuilds_the_feedback_of_a_recorded_step():
    i, e = nl.Instruction(3, 1), nl.Evaluation(3, 4, -0.25)
    assert fb.INSTRUCTION.feedback(3, 1, 4, math.nan) == i and fb.EVALUATION.feedback(3, -1, 4, -0.25) == e
    assert fb.NO_FEEDBACK.feedback(3, -1, 4, math.nan) is None
    assert fb.INSTRUCTION.record(i)[0] == 1 and math.isnan(fb.INSTRUCTION.record(i)[1])
    assert fb.EVALUATION.record(e) == (-1, -0.25)
    for item in (i, e):
        assert nl.feedback_from_dict(item.to_dict()) == item
    with pytest.raises(ValueError, match="lacks 'value'"):
        nl.feedback_from_dict({"kind": "evaluation", "state": 1, "action": 2})


def test_a_sessions_steps_and_its_run_record_the_kinds_by_the_table():
    s = nl.TeachingSession(world="3x3", seed=2)
    s.instruct(nl.Action.RIGHT)
    s.propose()
    s.evaluate(1)
    s.skip()
    assert [st.kind for st in s.history] == ["instruction", "evaluation", "none"]
    assert [st.feedback for st in s.history][2] is None
    assert s.history[0].feedback == nl.Instruction(s.history[0].state, int(nl.Action.RIGHT))
    run = s.as_run()
    assert run.kind.tolist() == [0, fb.INSTRUCTION.code, fb.EVALUATION.code, fb.NO_FEEDBACK.code]
    assert run.taught_action.tolist()[1:] == [int(nl.Action.RIGHT), -1, -1]
    assert np.isnan(run.value[[0, 1, 3]]).all() and run.value[2] == 1 * s.rating_scale

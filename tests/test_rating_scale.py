"""The rating scale's default and what it stands on (issue #18 item 7; normlab.teach.rating_scale)."""

import numpy as np
import pytest

from normlab.core.feedback import DEFAULT_RATING_SCALE
from normlab.core.teachers import EvaluativeTeacher, HumanTeacher
from normlab.teach.rating_scale import matched_advantages, scale_sweep, scripted_session, teacher_advantages
from normlab.teach.scripted import ScriptedPerson
from normlab.teach.session import TeachingSession


def test_the_default_is_one_constant():
    assert TeachingSession("3x3").rating_scale == DEFAULT_RATING_SCALE
    assert HumanTeacher().rating_scale == DEFAULT_RATING_SCALE


def test_a_rating_of_one_is_about_the_teachers_median_advantage():
    # The default's reason: +-1 sits at the median |A| the paper's evaluative teacher gives in its own
    # runs (0.20 on the 6x6, 10 seeds x 200 steps), +-2 below its largest ones.
    a = teacher_advantages("6x6", seeds=[0], n_steps=100)
    assert len(a) == 100
    assert np.median(a) / 1.5 <= DEFAULT_RATING_SCALE <= 1.5 * np.median(a)
    assert 2 * DEFAULT_RATING_SCALE < a.max()


def test_the_default_does_not_stall_the_scripted_evaluator_where_1_does():
    # Seed 0 on the 6x6 cells: at scale 1 the evaluator's robot stays in a corner proposing STAY.
    rows = scale_sweep(["6x6"], ["evaluator"], [1.0, DEFAULT_RATING_SCALE], [0], [62])
    goal = {r["scale"]: r["goal"][62] for r in rows}
    assert goal[1.0] < 0.5 < 0.9 < goal[DEFAULT_RATING_SCALE]
    ratio = {r["scale"]: r["f_over_a"] for r in rows}
    # median |f| / median |A| on the same proposals: 25 at scale 1, 2.6 at the default
    assert ratio[1.0] > 10 and ratio[DEFAULT_RATING_SCALE] < 5


def test_matched_advantages_are_the_teachers_values_before_each_step():
    s = TeachingSession("3x3", seed=1, rating_scale=0.3)
    teacher, rater, live = EvaluativeTeacher(s.world), ScriptedPerson(), []
    s.instruct(s.propose().action)
    for _ in range(6):
        p = s.propose()
        live.append(teacher.advantages(s.policy)[p.state, p.action])
        s.evaluate(rater.rating(s, p.state, p.action))
    s.skip()
    fa = matched_advantages(s)
    assert fa.shape == (6, 2)
    np.testing.assert_array_equal(fa[:, 0], [r.rating * 0.3 for r in s.history if r.kind == "evaluation"])
    np.testing.assert_allclose(fa[:, 1], live, rtol=1e-12, atol=1e-15)


def test_scripted_session_is_seeded():
    a, b = (scripted_session("6x6 rooms", "50:50", 3, 0.2, 8) for _ in range(2))
    assert a.to_json() == b.to_json() and a.n_instructions > 0 and a.n_evaluations > 0


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: scripted_session("7x7", "evaluator", 0, 0.2, 5), "unknown world '7x7'"),
        (lambda: scripted_session("3x3", "teacher", 0, 0.2, 5), "unknown person 'teacher'"),
        (lambda: scripted_session("3x3", object(), 0, 0.2, 5), "person must be"),
        (lambda: scale_sweep(["3x3"], ["evaluator"], [0.0], [0], [5]), "rating_scale"),
    ],
)
def test_bad_arguments_are_named(call, match):
    with pytest.raises((ValueError, TypeError), match=match):
        call()

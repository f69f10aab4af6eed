import pytest

from normlab import exercises


def test_every_check_computes_its_answer():
    table = exercises.checks()
    assert "ex-worlds-count" in table
    for label in table:
        exercises.answer_of(label)  # computes without error


def test_verdicts_and_the_printed_check(capsys):
    assert exercises.verdict("ex-worlds-count", None) == (
        "ex-worlds-count: not answered yet (replace None, run again)."
    )
    assert exercises.verdict("ex-worlds-count", 8) == "ex-worlds-count: correct."
    wrong = exercises.verdict("ex-worlds-count", 2)
    assert wrong.startswith("ex-worlds-count: not quite (2).") and "Hint" in wrong
    assert "no such exercise" in exercises.verdict("ex-nope", 1)
    assert exercises.check("ex-worlds-count", 8) is None  # a cell ending with it shows the verdict once
    assert capsys.readouterr().out == "ex-worlds-count: correct.\n"
    with pytest.raises(ValueError, match="no exercise"):
        exercises.answer_of("ex-nope")


def test_two_checks_for_one_label_are_refused():
    with pytest.raises(ValueError, match="two checks"):
        exercises.register("ex-worlds-count")(lambda: 0)

import pytest

from normlab import exercises


def test_every_check_computes_its_answer():
    table = exercises.checks()
    assert "ex-worlds-count" in table
    for label in table:
        exercises.answer_of(label)  # computes without error


def test_check_messages(capsys):
    assert exercises.check("ex-worlds-count", None).endswith(
        "not answered yet: replace None by your answer and run the cell again."
    )
    assert exercises.check("ex-worlds-count", 8) == "ex-worlds-count: correct."
    wrong = exercises.check("ex-worlds-count", 2)
    assert wrong.startswith("ex-worlds-count: not quite (2).") and "Hint" in wrong
    assert "no such exercise" in exercises.check("ex-nope", 1)
    assert "correct" in capsys.readouterr().out  # printed for the notebook reader
    with pytest.raises(ValueError, match="no exercise"):
        exercises.answer_of("ex-nope")


def test_two_checks_for_one_label_are_refused():
    with pytest.raises(ValueError, match="two checks"):
        exercises.register("ex-worlds-count")(lambda: 0)

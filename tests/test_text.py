"""The book's printing: str() of a run or a session wraps at its fields, repr() stays one line."""

import numpy as np

import normlab as nl
from normlab.base.text import PRINT_WIDTH, wrap_fields
from normlab.teach.session import TeachingSession


def _unwrap(text: str) -> str:
    return " ".join(line.strip() for line in text.splitlines()).replace("( ", "(")


def test_wrap_fields_keeps_every_field_and_the_width():
    text = "Name(" + ", ".join(f"field{i}={i * 1000}" for i in range(20)) + ")"
    wrapped = wrap_fields(text, width=40)
    assert max(map(len, wrapped.splitlines())) <= 40
    assert len(wrapped.splitlines()) > 1
    assert _unwrap(wrapped) == text
    assert wrap_fields("Short(a=1)") == "Short(a=1)"


def test_str_of_a_session_and_a_run_fit_the_column():
    session = TeachingSession("6x6", teach_on="rooms", seed=0)
    run = nl.train(
        nl.paper_world("3x3"),
        nl.DemonstrationTeacher(nl.paper_world("3x3")),
        np.random.default_rng(0),
        config=nl.TrainingConfig(episodes=2, max_steps=20),
    )
    for obj in (session, run):
        assert "\n" not in repr(obj)
        assert max(map(len, str(obj).splitlines())) <= PRINT_WIDTH
        assert _unwrap(str(obj)) == repr(obj)

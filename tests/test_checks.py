import math

import numpy as np
import pytest

import normlab as nl
from normlab.base.checks import (
    ArgumentTypeError,
    check_bool,
    check_choice,
    check_int,
    check_number,
    check_probability,
)
from normlab.core.worlds import check_world


def test_check_int_accepts_numpy_and_refuses_bools_and_floats():
    assert check_int(np.int64(3), "n") == 3 and type(check_int(np.int64(3), "n")) is int
    for bad in (True, np.bool_(False), 2.0, "2", None):
        with pytest.raises(ArgumentTypeError, match=r"n must be an int, got"):
            check_int(bad, "n")
    with pytest.raises(ValueError, match=r"n must be an int in \[1, 3\], got 4"):
        check_int(4, "n", 1, 3)


def test_wrong_types_are_both_type_and_value_errors():
    with pytest.raises(TypeError):
        check_int("x", "n")
    with pytest.raises(ValueError):
        check_int("x", "n")


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, np.float32("nan")])
def test_check_number_refuses_non_finite(bad):
    with pytest.raises(ValueError, match="x must be a finite number"):
        check_number(bad, "x")


def test_check_number_bounds_and_infinity_when_allowed():
    assert check_number(np.float32(0.5), "x", 0, 1) == 0.5
    assert check_number(math.inf, "x", 0, finite=False) == math.inf
    with pytest.raises(ValueError, match="x must be a number > 0"):
        check_number(math.nan, "x", 0, low_open=True, finite=False)
    with pytest.raises(ValueError, match="> 0, got 0"):
        check_number(0, "x", 0, low_open=True)
    with pytest.raises(ValueError, match="< 1"):
        check_number(1.0, "x", 0, 1, high_open=True)
    with pytest.raises(ArgumentTypeError, match="got True"):
        check_number(True, "x")
    assert check_probability(1, "p") == 1.0
    with pytest.raises(ValueError, match="p must be"):
        check_probability(1.0000001, "p")


def test_choice_bool_world():
    assert check_choice("paper", "d", ("paper", "scripts")) == "paper"
    with pytest.raises(ValueError, match="d must be one of 'paper', 'scripts', got 1"):
        check_choice(1, "d", ("paper", "scripts"))
    with pytest.raises(ValueError):
        check_choice(True, "k", (1, 2))  # True == 1, but it is not the int 1
    assert check_bool(np.bool_(True), "b") is True
    with pytest.raises(ArgumentTypeError, match="b must be True or False, got 1"):
        check_bool(1, "b")
    w = nl.paper_world("3x3")
    assert check_world(w) is w
    with pytest.raises(ArgumentTypeError, match="world must be a normlab World, got str"):
        check_world("3x3")


def test_experiments_sessions_and_session_files_take_the_same_seeds():
    """One bound, MAX_SEED, for a Figure-2 experiment's base seed, a teaching session's seed and a
    session file's seed."""
    from normlab.base.checks import MAX_SEED, check_seed
    from normlab.run.experiments import ExperimentConfig
    from normlab.teach.session import TeachingSession, replay

    assert check_seed(np.uint64(MAX_SEED)) == MAX_SEED == 2**64 - 1
    with pytest.raises(ValueError, match=rf"seed must be an int in \[0, {MAX_SEED}\], got {MAX_SEED + 1}"):
        check_seed(MAX_SEED + 1)
    with pytest.raises(ArgumentTypeError, match="base seed must be an int"):
        check_seed(1.0, "base seed")
    record = TeachingSession("3x3", seed=MAX_SEED).to_dict()
    assert ExperimentConfig(seed=MAX_SEED).seed == replay(record).seed == MAX_SEED
    for too_big in (MAX_SEED + 1, -1):
        with pytest.raises(ValueError, match="seed"):
            ExperimentConfig(seed=too_big)
        with pytest.raises(ValueError, match="seed"):
            TeachingSession("3x3", seed=too_big)
        with pytest.raises(ValueError, match="seed"):
            replay({**record, "seed": too_big})

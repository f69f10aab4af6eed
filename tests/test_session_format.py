import json
import os

import numpy as np
import pytest

import normlab as nl
from normlab import session_format as sf


@pytest.mark.parametrize(
    "world, paper",
    [
        (nl.paper_world("6x6"), "6x6"),
        (nl.GridWorld("0 1 4\n3 3 0", name="tiny"), None),
        (nl.paper_world("3x3").with_context((1, 3)), None),
    ],
)
def test_world_spec_round_trip(world, paper):
    spec = sf.world_spec(world, paper)
    json.dumps(spec)  # JSON-ready
    back = sf.world_from_spec(spec)
    assert np.array_equal(back.features_np, world.features_np)
    assert np.array_equal(back.next_states, world.next_states)
    assert back.goal_features == world.goal_features and back.violating_features == world.violating_features


def test_general_deterministic_world_round_trip():
    g = nl.paper_world("3x3")
    w = nl.World(g.features_np, g.transitions_np, violating_features=(3,), name="plain")
    back = sf.world_from_spec(sf.world_spec(w, None))
    assert type(back) is nl.World and np.array_equal(back.next_states, g.next_states)


def test_strip_name_compares_maps_only():
    a = sf.world_spec(nl.paper_world("6x6"), None)
    b = sf.world_spec(nl.paper_world("6x6").with_context((1,)), None)
    assert a != b and sf.strip_name(a) == sf.strip_name(b)


@pytest.mark.parametrize(
    "data, match",
    [
        ("{not json", "not JSON"),
        (b"\xff\xfe", "UTF-8"),
        ("[1, 2]", "JSON object"),
        ('{"format": "other"}', "format is 'other'"),
        (json.dumps({"format": sf.FORMAT, "version": 99}), "version 99"),
        (json.dumps({"format": sf.FORMAT, "version": sf.VERSION}), "lacks the field 'world'"),
        (
            json.dumps({"format": sf.FORMAT, "version": sf.VERSION, "world": {}, "config": {}, "seed": 0, "steps": 3}),
            "'steps' must be a list",
        ),
    ],
)
def test_parse_session_names_what_is_wrong(data, match):
    with pytest.raises(ValueError, match=match):
        sf.parse_session(data)


def test_world_from_spec_errors():
    with pytest.raises(ValueError, match="type"):
        sf.world_from_spec({"paper": "6x6"})
    with pytest.raises(ValueError, match="unknown world type"):
        sf.world_from_spec({"type": "hex", "goal_features": [4]})
    with pytest.raises(ValueError, match="lacks"):
        sf.world_from_spec({"type": "grid"})


def test_numbers_without_nan():
    assert sf.num(float("nan")) is None and sf.num(1.5) == 1.5
    assert np.isnan(sf.unnum(None)) and sf.unnum(2) == 2.0


def test_atomic_write_keeps_the_old_file_on_failure(tmp_path, monkeypatch):
    path = tmp_path / "session.json"
    sf.atomic_write_text(path, "old")
    assert path.read_text() == "old"

    def broken(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", broken)
    with pytest.raises(OSError, match="disk full"):
        sf.atomic_write_text(path, "new")
    assert path.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["session.json"]  # no temp file left

"""Fuzzing the session loader with mutated files (hypothesis).

Valid session files of every kind the format has (a paper world, rooms of a paper world, a
custom grid, a general world, an abstraction given as a mapping, a file of the JavaScript
twin) are mutated: a field deleted, replaced by a random JSON value or a number nudged, a
list entry dropped, repeated or swapped, an unknown field added; or the text itself truncated,
a byte flipped, a span repeated. Whatever comes out, loading must

- give a session or a ``ValueError``, never any other exception;
- finish quickly (the limits here are small, so no mutated file may ask for much work);
- if it loads (strict): hold exactly what the file records (every recorded field equals the
  replayed one), and save and reload to itself.
"""

from __future__ import annotations

import copy
import json
import math
import os
import time

import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, event, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

import normlab as nl  # noqa: E402
from normlab.base.tolerance import close  # noqa: E402
from normlab.teach.session import Limits, TeachingSession  # noqa: E402
from normlab.teach.session_format import CROSS_TOLERANCE  # noqa: E402

CONFIG = nl.LearnerConfig(instruction_steps=5, iterations=30)
LIMITS = Limits(max_work=3e7, max_bytes=2**20, max_states=200, max_recorded_steps=400)
EXAMPLES = int(os.environ.get("NORMLAB_EXAMPLES_SCALE", "1"))  # make fuzz: 10
SECONDS = 5.0  # the slowest a mutated file may take to load or be refused


def _session(world, **kw) -> TeachingSession:
    s = TeachingSession(world, config=CONFIG, **kw)
    s.instruct(nl.Action.UP)
    s.propose()
    s.evaluate(-1)
    s.skip()
    s.run_teacher(5, p_instruct=0.5)
    return s


def _files() -> dict[str, dict]:
    g = nl.GridWorld("0 1 4\n0 3 0\n0 0 0", name="custom")
    plain = nl.World(g.features_np, g.transitions_np, violating_features=(3,), name="general")
    six = nl.paper_world("6x6")
    out = {
        "3x3": _session("3x3", seed=1, max_steps=4).to_dict(),
        "6x6 rooms": _session("6x6", seed=2, teach_on="rooms", context=(1, 3)).to_dict(),
        "grid": _session(g, seed=3, rating_scale=0.5).to_dict(),
        "world": _session(plain, seed=4).to_dict(),
        "mapping": _session(six, seed=5, teach_on=nl.block_abstraction(six, 2)).to_dict(),
    }
    js = copy.deepcopy(out["3x3"])
    js["producer"] = "normlab-js 0.1.0"
    js["teach_on"] = None
    out["js"] = js
    return out


FILES = _files()
TEXTS = {k: json.dumps(v, indent=1) for k, v in FILES.items()}

JSON_VALUES = st.recursive(
    st.one_of(
        st.none(),
        st.booleans(),
        st.integers(-(2**70), 2**70),
        st.sampled_from([0, 1, -1, 2, 4, 5, 9, 36, 100, 10**6, 10**9, 2**53 + 1]),
        st.floats(allow_nan=True, allow_infinity=True),
        st.sampled_from([0.0, 0.5, 1.0, 1.5, -0.0, 1e-300, 1e300]),
        st.text(max_size=8),
        st.sampled_from(["instruction", "evaluation", "none", "person", "teacher", "rooms", "6x6", "grid"]),
    ),
    lambda children: st.one_of(
        st.lists(children, max_size=6), st.dictionaries(st.text(max_size=6), children, max_size=4)
    ),
    max_leaves=12,
)


def _paths(node, prefix=()):
    """Every path into a JSON tree (dict keys and list indexes)."""
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node[:8]) if len(node) > 8 else enumerate(node):
            yield from _paths(v, prefix + (i,))


@st.composite
def mutated(draw):
    name = draw(st.sampled_from(sorted(FILES)))
    if draw(st.integers(0, 4)) == 0:  # the text itself
        text = TEXTS[name]
        how = draw(st.sampled_from(["truncate", "flip", "repeat", "insert"]))
        i = draw(st.integers(0, len(text) - 1))
        if how == "truncate":
            text = text[:i]
        elif how == "flip":
            text = text[:i] + chr((ord(text[i]) ^ (1 << draw(st.integers(0, 6)))) or 32) + text[i + 1 :]
        elif how == "repeat":
            j = draw(st.integers(i, min(len(text), i + 200)))
            text = text[:j] + text[i:j] + text[j:]
        else:
            text = (
                text[:i] + draw(st.sampled_from(["{", "}", "[", "]", ",", '"', "-", "e9", "NaN", "\\u0000"])) + text[i:]
            )
        event(f"text: {how}")
        return name, text
    d = copy.deepcopy(FILES[name])
    paths = list(_paths(d))[1:]
    for _ in range(draw(st.integers(1, 3))):
        path = draw(st.sampled_from(paths))
        parent = d
        try:
            for key in path[:-1]:
                parent = parent[key]
            if not isinstance(parent, (dict, list)):
                continue  # an earlier mutation replaced this part of the tree
            value = parent[path[-1]]
        except (KeyError, IndexError, TypeError):
            continue
        how = draw(st.sampled_from(["delete", "replace", "nudge", "drop", "repeat", "swap", "add"]))
        if how in ("drop", "repeat", "swap") and not isinstance(value, list):
            how = "replace"
        if how == "add" and not isinstance(value, dict):
            how = "nudge"
        if how == "delete":
            if isinstance(parent, dict):
                del parent[path[-1]]
            else:
                parent.pop(path[-1])
        elif how == "replace":
            parent[path[-1]] = draw(JSON_VALUES)
        elif how == "nudge":
            if isinstance(value, bool):
                parent[path[-1]] = not value
            elif isinstance(value, (int, float)):
                parent[path[-1]] = value + draw(st.sampled_from([1, -1, 1e-12, -1e-15, 0.5, CROSS_TOLERANCE / 4]))
            else:
                parent[path[-1]] = draw(JSON_VALUES)
        elif how == "drop" and value:
            value.pop(draw(st.integers(0, len(value) - 1)))
        elif how == "repeat" and value:
            value.insert(0, copy.deepcopy(value[draw(st.integers(0, len(value) - 1))]))
        elif how == "swap" and len(value) > 1:
            i, j = draw(st.integers(0, len(value) - 1)), draw(st.integers(0, len(value) - 1))
            value[i], value[j] = value[j], value[i]
        elif how == "add" and isinstance(value, dict):
            value[draw(st.text(min_size=1, max_size=6))] = draw(JSON_VALUES)
        event(f"tree: {how}")
    if draw(st.booleans()):
        return name, d  # as a dict (what the panel hands over), where NaN and inf can appear
    return name, json.dumps(d, allow_nan=True)


def _equal(a, b, tol: float) -> bool:
    """A recorded JSON value equals a replayed one (numbers within tol, NaN/null alike)."""
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_equal(x, y, tol) for x, y in zip(a, b))
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return (math.isnan(a) and math.isnan(b)) or close(a, b, tol)
    return a == b


@settings(max_examples=1000 * EXAMPLES, deadline=None, database=None, suppress_health_check=list(HealthCheck))
@given(case=mutated())
def test_mutated_session_files_load_exactly_or_give_a_value_error(case):
    name, source = case
    t0 = time.perf_counter()
    try:
        s = TeachingSession.from_json(source, limits=LIMITS)
    except ValueError as e:
        assert str(e), "a ValueError must say what is wrong"
        event("refused (ValueError)")
        outcome = "refused"
    else:
        event("loaded")
        outcome = "loaded"
        d = source if isinstance(source, dict) else json.loads(source)
        tol = CROSS_TOLERANCE  # every file, whoever made it (normlab.base.tolerance.close)
        mine = s.to_dict()
        assert len(mine["steps"]) == len(d["steps"])
        for theirs, ours in zip(d["steps"], mine["steps"]):
            for key, value in theirs.items():
                assert _equal(value, ours[key], tol), (key, value, ours[key])
        again = TeachingSession.from_json(s.to_json(), limits=LIMITS)
        assert again.to_json() == s.to_json()
    assert time.perf_counter() - t0 < SECONDS, f"{outcome} in {time.perf_counter() - t0:.1f} s"


def test_the_unmutated_files_load():
    for name, text in TEXTS.items():
        assert TeachingSession.from_json(text, limits=LIMITS).to_dict()["steps"] == FILES[name]["steps"], name


def test_the_golden_files_of_the_javascript_twin_still_load_strictly():
    """js/test/vectors/sessions.json: the files both languages replay (format v1 stays readable)."""
    from pathlib import Path

    vectors = Path(__file__).resolve().parents[1] / "js" / "test" / "vectors" / "sessions.json"
    for name, entry in json.loads(vectors.read_text()).items():
        s = TeachingSession.from_json(entry["session"])
        assert s.to_dict() == entry["session"], name

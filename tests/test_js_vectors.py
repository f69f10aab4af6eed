"""The JavaScript twin's test vectors (js/test/vectors/) are what tools/generate/make_js_vectors.py makes now.

If this fails after a change to normlab or numpy, regenerate with
``python tools/generate/make_js_vectors.py`` and run ``npm test`` in js/. Committed files are compared
within ``normlab.base.tolerance.VECTOR_TOLERANCE`` (they may come from another kind of CPU).
"""

import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


def _load_tool():
    spec = importlib.util.spec_from_file_location("make_js_vectors", ROOT / "tools" / "generate" / "make_js_vectors.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


tool = _load_tool()


def test_every_family_has_a_committed_file():
    assert "random" in tool.FAMILIES
    for name in tool.FAMILIES:
        assert tool.path_of(name).exists(), f"run python tools/generate/make_js_vectors.py {name}"


@pytest.mark.parametrize("name", sorted(tool.FAMILIES))
def test_committed_vectors_equal_fresh_ones(name):
    """Structure, strings and ints exactly; floats within VECTOR_TOLERANCE = 1e-12 (relative to max(1, |x|)).

    The committed files may come from another kind of CPU: regenerated on an AVX2 machine, files
    made on an AVX-512 one differ by up to 1.1e-14 (numpy's exp/log and OpenBLAS's solve round
    differently), while any change of the maths moves them far more.
    """
    assert tool.differences(name) == [], (
        f"{tool.path_of(name).relative_to(ROOT)} is stale: run python tools/generate/make_js_vectors.py {name}"
    )


def _nudge_every_float(obj, ulps: int):
    if isinstance(obj, dict):
        return {k: _nudge_every_float(v, ulps) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_nudge_every_float(v, ulps) for v in obj]
    if isinstance(obj, float) and math.isfinite(obj):
        for _ in range(ulps):
            obj = float(np.nextafter(obj, np.inf))
    return obj


def test_check_flag(tmp_path, capsys):
    assert tool.main(["--check"]) == 0
    assert tool.main(["--out-dir", str(tmp_path), "random", "metrics"]) == 0
    assert tool.main(["--check", "--out-dir", str(tmp_path), "random", "metrics"]) == 0
    # another machine's last bits: every float a few ULPs away is still current, and is not rewritten
    path = tmp_path / "metrics.json"
    data = json.loads(path.read_text(encoding="utf-8"))
    moved = _nudge_every_float(data, 4)
    assert moved != data
    path.write_text(json.dumps(moved), encoding="utf-8")
    assert tool.main(["--check", "--out-dir", str(tmp_path), "metrics"]) == 0
    assert tool.write(["metrics"], tmp_path) == [] and json.loads(path.read_text(encoding="utf-8")) == moved
    # a real change is stale, and the message says where
    moved["cases"][0]["goal_success_H7"] *= 1 + 1e-9
    path.write_text(json.dumps(moved), encoding="utf-8")
    capsys.readouterr()
    assert tool.main(["--check", "--out-dir", str(tmp_path), "metrics"]) == 1
    assert "/cases[0]/goal_success_H7" in capsys.readouterr().err
    assert tool.write(["metrics"], tmp_path) == [path] and tool.main(["--check", "--out-dir", str(tmp_path)]) == 1
    path = tmp_path / "random.json"
    data = json.loads(path.read_text(encoding="utf-8"))
    data["streams"][0]["calls"][0]["out"] += 1  # an integer: exact
    path.write_text(json.dumps(data), encoding="utf-8")
    capsys.readouterr()
    assert tool.main(["--check", "--out-dir", str(tmp_path), "random"]) == 1
    assert "stale" in capsys.readouterr().err
    path.unlink()
    assert tool.main(["--check", "--out-dir", str(tmp_path), "random"]) == 1


def test_generation_is_deterministic():
    assert tool.render("random") == tool.render("random")


def test_random_vectors_round_trip_through_json():
    """Floats parse back to the same double; every int in the file is exact as a JS number (|v| <= 2**53)."""
    data = json.loads((tool.VECTORS_DIR / "random.json").read_text(encoding="utf-8"))

    def walk(obj):
        if isinstance(obj, dict):
            for v in obj.values():
                yield from walk(v)
        elif isinstance(obj, list):
            for v in obj:
                yield from walk(v)
        else:
            yield obj

    values = list(walk(data))
    assert all(abs(v) <= 2**53 for v in values if isinstance(v, int) and not isinstance(v, bool))
    floats = [v for v in values if isinstance(v, float)]
    assert floats and all(float(repr(v)) == v for v in floats)


def test_unknown_family_is_an_error():
    with pytest.raises(SystemExit):
        tool.main(["--check", "no-such-family"])

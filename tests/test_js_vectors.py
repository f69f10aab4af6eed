"""The JavaScript twin's test vectors (js/test/vectors/) are what tools/make_js_vectors.py makes now.

If this fails after a change to normlab or numpy, regenerate with
``python tools/make_js_vectors.py`` and run ``npm test`` in js/.
"""

import importlib.util
import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _load_tool():
    spec = importlib.util.spec_from_file_location("make_js_vectors", ROOT / "tools" / "make_js_vectors.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


tool = _load_tool()


def test_every_family_has_a_committed_file():
    assert "random" in tool.FAMILIES
    for name in tool.FAMILIES:
        assert (tool.VECTORS_DIR / f"{name}.json").exists(), f"run python tools/make_js_vectors.py {name}"


@pytest.mark.parametrize("name", sorted(tool.FAMILIES))
def test_committed_vectors_equal_fresh_ones(name):
    committed = (tool.VECTORS_DIR / f"{name}.json").read_text(encoding="utf-8")
    assert committed == tool.render(name), (
        f"js/test/vectors/{name}.json is stale: run python tools/make_js_vectors.py {name}"
    )


def test_check_flag(tmp_path, capsys):
    assert tool.main(["--check"]) == 0
    assert tool.main(["--out-dir", str(tmp_path), "random"]) == 0
    assert tool.main(["--check", "--out-dir", str(tmp_path), "random"]) == 0
    path = tmp_path / "random.json"
    data = json.loads(path.read_text(encoding="utf-8"))
    data["streams"][0]["calls"][0]["out"] += 1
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

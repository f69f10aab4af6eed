"""Sweep configs: YAML and JSON, grids and lists, shortcuts, and a one-line error naming the setting
for every bad config (exit 2 from the command line, nothing computed, no folder made)."""

import json

import pytest

from normlab.cli import EXIT_USAGE, main
from normlab.sweeps.sweep_config import load_sweep, sweep_from_dict

BASE = {"worlds": ["3x3"], "episodes": 1, "max_steps": 4, "seeds": 2}


def test_grid_and_points_are_crossed_in_order(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(
        "base: {worlds: [3x3], seeds: 3, learning_rate: 1e-3}\n"
        "grid:\n  beta: [5, 10]\n  teacher: [0.5, sensitive]\n"
        "points:\n  - {world: 3x3}\n  - {world: rooms-6x6, episodes: 2}\n"
        "runs_per_task: 2\n"
    )
    sweep = load_sweep(path)
    assert len(sweep.points) == 8 and sweep.runs_per_task == 2
    first = sweep.points[0]
    assert first.worlds == ("3x3",) and first.beta == 5.0 and first.mixtures == (0.5,) and not first.sensitive
    assert first.learning_rate == 1e-3  # YAML 1.1 would read 1e-3 as a string
    assert sweep.points[1].sensitive and sweep.points[1].mixtures == ()
    assert sweep.points[2].beta == 10.0
    assert sweep.points[4].worlds == ("rooms-6x6",) and sweep.points[4].episodes == 2
    assert set(sweep.varying) == {"worlds", "mixtures", "sensitive", "episodes", "beta"}
    assert sweep.n_runs == 8 * 3


def test_json_and_yaml_give_the_same_sweep(tmp_path):
    data = {"base": BASE, "grid": {"sensitive_w_score": [2, 4.0]}}
    (tmp_path / "s.json").write_text(json.dumps(data))
    (tmp_path / "s.yml").write_text("base: " + json.dumps(BASE) + "\ngrid: {sensitive_w_score: [2, 4.0]}\n")
    a, b = load_sweep(tmp_path / "s.json"), load_sweep(tmp_path / "s.yml")
    assert a == b and a.digest == b.digest
    assert [p.setting("sensitive_w_score") for p in a.points] == [2.0, 4.0]  # an int of a float setting is a float
    assert sweep_from_dict({"base": BASE, "grid": {"beta": [10]}}).digest == sweep_from_dict({"base": BASE}).digest


BAD = [
    ("base: [1, 2]", "'base'"),
    ("grid: {beta: 3}", "'beta' must be a non-empty list"),
    ("grid: {beta: []}", "'beta' must be a non-empty list"),
    ("grid: {bta: [1]}", "unknown setting 'bta' (did you mean 'beta'?)"),
    ("base: {wrlds: [3x3]}", "'wrlds'"),
    ("beta: 3", "setting 'beta' must go under 'base', 'grid' or 'points'"),
    ("gird: {beta: [1]}", "unknown key 'gird'"),
    ("points: []", "'points' must be a non-empty list"),
    ("points: [{beta: 0}]", "beta"),
    ("grid: {gamma: [0.9, 1.5]}", "point 1 (gamma=1.5): gamma"),
    ("grid: {seeds: [2, 0]}", "seeds"),
    ("grid: {world: [3x3, 9x9]}", "9x9"),
    ("grid: {world: [rooms-7x7]}", "multiples of 3"),
    ("grid: {world: [rooms-300x300]}", "at most"),
    ("grid: {teacher: [0.5, 2]}", "teacher must be a probability"),
    ("grid: {teacher: [expert]}", "teacher must be a probability"),
    ("grid: {sensitive_memory: [0.5, 1.0]}", "sensitive_memory"),
    ("grid: {sensitive_rule: [findings, mine]}", "sensitive_rule"),
    ("grid: {episodes: [1, 1]}", "same experiment as point 0"),
    ("grid: {beta: [5]}\npoints: [{beta: 6}]", "'beta' is in both grid and points[0]"),
    ("points: [{world: 3x3, worlds: [3x3]}]", "either 'world' or 'worlds'"),
    ("runs_per_task: 0", "runs_per_task"),
    ("grid: {seeds: [100000000000]}", "seeds is 100,000,000,000, over the limit max_seeds"),
    ("base: {worlds: 3x3}", "worlds must be a list"),
    ("{", "not YAML"),
    ("- 1\n- 2", "must hold a mapping"),
]


@pytest.mark.parametrize("text, match", BAD, ids=[b[0] for b in BAD])
def test_bad_configs_are_one_line_naming_the_setting(tmp_path, capsys, monkeypatch, text, match):
    def boom(*a, **k):
        raise AssertionError("computed before checking the config")

    monkeypatch.setattr("normlab.sweeps.sweep.run_task", boom)
    path = tmp_path / "bad.yaml"
    lines = [line for line in text.splitlines()]
    has_base = any(line.startswith("base:") for line in lines) or text.startswith(("{", "-"))
    path.write_text(text if has_base else "base: " + json.dumps(BASE) + "\n" + text)
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out)]) == EXIT_USAGE
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert match in err and err.startswith("normlab sweep: ")
    assert not out.exists()


def test_bad_files_and_flags(tmp_path, capsys):
    out = str(tmp_path / "out")
    (tmp_path / "s.json").write_text("{not json")
    cases = [
        (["sweep", str(tmp_path / "missing.yaml"), "--out", out], "cannot read"),
        (["sweep", str(tmp_path / "s.json"), "--out", out], "not JSON"),
        (["sweep", str(tmp_path / "s.json"), "--out", out, "--retries", "-1"], "--retries"),
        (["sweep", str(tmp_path / "s.json"), "--out", out, "--scheduler", "http://x"], "scheduler"),
        (["sweep", str(tmp_path / "s.json")], "--out"),
    ]
    for argv, match in cases:
        assert main(argv) == EXIT_USAGE
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and match in err, (argv, err)

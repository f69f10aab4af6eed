import json

import numpy as np
import pytest

import normlab as nl
from normlab import experiments as ex

TINY = dict(seeds=2, episodes=2, max_steps=8)


def test_batched_experiment_equals_runs_alone():
    cfg = ex.ExperimentConfig(worlds=("3x3",), mixtures=(1.0, 0.5, 0.0), **TINY)
    result = ex.run_figure2(cfg)
    for label in cfg.teacher_labels():
        cond = result.condition("3x3", label)
        for i, run in enumerate(cond.runs):
            world = nl.paper_world("3x3")
            alone = nl.train(
                world,
                ex.make_teacher(world, label),
                np.random.default_rng([cfg.seed, i]),
                cfg.learner_config(),
                cfg.training_config(),
            )
            assert np.array_equal(run.weights, alone.weights)
            assert np.array_equal(run.violations, alone.violations)


def test_abstract_world_is_also_measured_on_the_ground():
    cfg = ex.ExperimentConfig(worlds=("6x6", "3x3"), mixtures=(0.5,), sensitive=False, **TINY)
    result = ex.run_figure2(cfg)
    assert result.condition("6x6", "0.5").ground_goal_success is None
    cond = result.condition("3x3", "0.5")
    ground = nl.paper_world("6x6")
    w = cond.runs[0].weights[-1]
    pi = nl.soft_value_iteration(ground, w).policy
    assert cond.ground_goal_success[0][-1] == pytest.approx(float(nl.goal_success(pi, ground)))
    assert cond.ground_violations[0][-1] == pytest.approx(float(nl.violation_rate(pi, ground)))


def test_reference_preset_switches_every_scripts_choice():
    cfg = ex.ExperimentConfig(preset="reference", **TINY)
    assert cfg.learner_config().evaluation_scaling == "clipped_ratio"
    assert cfg.training_config().violation_definition == "scripts"
    world = nl.paper_world("6x6")
    t = ex.make_teacher(world, "0.5", "reference")
    assert np.allclose(t.evaluator.reward_weights, nl.SCRIPTS_REWARD)
    assert t.evaluator.gamma == 0.99 and t.evaluator.sweeps == 100 and t.evaluator.advantage == "scripts"
    assert t.demonstrator.cost_to_go[world.goal_states[1]] == 1  # first goal cell only
    p = ex.make_teacher(world, "0.5")
    assert p.evaluator.sweeps is None and p.demonstrator.cost_to_go[world.goal_states[1]] == 0
    assert p.evaluator.advantage == "paper" and p.evaluator.gamma == 0.9


# Measured regression values (not the scripts' printout): the reference preset's two pure teachers
# on the 3x3. There is one start cell and a pure teacher's draws decide nothing (the mixture draw
# never flips, the instruction batch is the whole buffer of under 100 identical-per-state pairs),
# so every seed gives the same run, bit for bit.
REFERENCE_3X3 = {
    "1": (96, [-0.137101317, -0.051594735, 0.005544622, -0.610994652, 0.794146082]),
    "0": (88, [-0.071127929, -0.143478656, 0.002882988, 0.009926615, 0.201796982]),
}


@pytest.mark.parametrize("seed", [0, 1])
def test_reference_preset_pure_teachers_on_the_3x3_are_deterministic(seed):
    cfg = ex.ExperimentConfig(
        worlds=("3x3",), mixtures=(1.0, 0.0), sensitive=False, seeds=2, seed=seed, preset="reference"
    )
    result = ex.run_figure2(cfg)
    for label, (steps, weights) in REFERENCE_3X3.items():
        first, second = result.condition("3x3", label).runs
        assert np.array_equal(first.weights, second.weights)
        assert np.array_equal(first.kind, second.kind) and np.array_equal(first.state, second.state)
        assert first.n_steps == steps
        assert np.allclose(first.weights[-1], weights, atol=1e-6, rtol=0)
    # the first evaluative feedback is the scripts' f for UP from the bottom-left cell at w = 0
    ev = result.condition("3x3", "0").runs[0]
    # a float32 read back as its shortest decimal: within a few float32 ULPs (1.5e-8 here) on any CPU
    assert (ev.state[1], ev.action[1]) == (6, nl.Action.UP) and ev.value[1] == pytest.approx(0.19508076, abs=1e-7)


def test_pad_curves_repeats_the_last_value():
    out = ex.pad_curves([np.array([1.0, 2.0]), np.array([3.0, 4.0, 5.0])])
    assert out.tolist() == [[1, 2, 2], [3, 4, 5]]


def test_config_validation():
    with pytest.raises(ValueError, match="preset"):
        ex.ExperimentConfig(preset="authors")
    with pytest.raises(ValueError, match="7x7"):
        ex.ExperimentConfig(worlds=("7x7",))
    with pytest.raises(ValueError, match="mixtures"):
        ex.ExperimentConfig(mixtures=(1.2,))


def test_cli_smoke(tmp_path, capsys):
    from normlab.cli import main

    out = tmp_path / "fig"
    code = main(
        [
            "reproduce",
            "--worlds",
            "6x6,3x3",
            "--mixtures",
            "1,0",
            "--seeds",
            "2",
            "--episodes",
            "2",
            "--max-steps",
            "5",
            "--out",
            str(out),
            "--quiet",
        ]
    )
    assert code == 0
    for name in (
        "curves.csv",
        "mean_curves.csv",
        "summary.json",
        "config.json",
        "figure2.png",
        "figure2.pdf",
        "abstraction.png",
    ):
        assert (out / name).stat().st_size > 0, name
    lines = (out / "curves.csv").read_text().splitlines()
    header = lines[0].split(",")
    assert header[:5] == ["world", "teacher", "p_instruct", "seed", "step"] and header[-1] == "w_4"
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary["conditions"]) == {f"{w}/{t}" for w in ("6x6", "3x3") for t in ("1", "0", "sensitive")}
    cfg = ex.load_config(out / "config.json")
    assert cfg.mixtures == (1.0, 0.0) and cfg.max_steps == 5
    # config.json reproduces the run exactly
    again = tmp_path / "again"
    assert main(["reproduce", "--config", str(out / "config.json"), "--out", str(again), "--no-figure", "--quiet"]) == 0
    assert (again / "curves.csv").read_text() == (out / "curves.csv").read_text()


def test_cli_bad_input(tmp_path, capsys):
    from normlab.cli import main

    assert main(["reproduce", "--preset", "paper", "--worlds", "9x9", "--out", str(tmp_path)]) == 2
    assert "9x9" in capsys.readouterr().err
    assert main(["reproduce", "--mixtures", "a,b", "--out", str(tmp_path)]) == 2  # one line, no SystemExit
    err = capsys.readouterr().err
    assert "--mixtures" in err and len(err.strip().splitlines()) == 1


def test_run_runs_gives_any_slice_of_a_condition_as_run_figure2_does():
    cfg = ex.ExperimentConfig(worlds=("6x6", "3x3"), mixtures=(0.5,), seeds=3, episodes=1, max_steps=6)
    whole = ex.run_figure2(cfg)
    for world in cfg.worlds:
        for label in cfg.teacher_labels():
            part = ex.run_runs(cfg, world, label, [2, 1])
            cond = whole.condition(world, label)
            for got, i in zip(part.runs, (2, 1)):
                assert np.array_equal(got.weights, cond.runs[i].weights)
                assert np.array_equal(got.goal_success, cond.runs[i].goal_success)
            if cond.ground_goal_success is not None:
                assert np.array_equal(part.ground_goal_success[0], cond.ground_goal_success[2])
    with pytest.raises(ValueError, match="seed index"):
        ex.run_runs(cfg, "3x3", "0.5", [3])
    with pytest.raises(ValueError, match="teacher"):
        ex.run_runs(cfg, "3x3", "0.7", [0])


def test_sensitive_parameters_reach_the_teacher_and_config_json_only_when_changed(tmp_path):
    import inspect

    defaults = inspect.signature(nl.LearnerSensitiveTeacher).parameters
    cfg = ex.ExperimentConfig()
    params = cfg.params_of("sensitive")
    assert params == {k: defaults[k].default for k in params} and len(params) == 6
    assert not any(k.startswith("sensitive_") for k in cfg.to_dict())  # Figure 2's config.json as before
    changed = ex.ExperimentConfig(teacher_params={"sensitive": {"w_score": 2, "memory": 0.5, "bias": 2.0}})
    assert changed.teacher_params == (("sensitive", (("w_score", 2.0), ("memory", 0.5))),)  # defaults left out
    assert changed.to_dict()["sensitive_w_score"] == 2.0 and "sensitive_bias" not in changed.to_dict()
    path = tmp_path / "config.json"
    path.write_text(json.dumps(changed.to_dict()))
    assert ex.load_config(path) == changed
    t = changed.build_teacher(nl.paper_world("3x3"), "sensitive")
    assert (t.w_score, t.memory, t.bias) == (2.0, 0.5, 2.0)
    t = ex.make_teacher(nl.paper_world("3x3"), "sensitive", w_score=3.0)
    assert (t.w_score, t.memory) == (3.0, 0.9)
    with pytest.raises(ValueError, match="sensitive_memory"):
        ex.ExperimentConfig(teacher_params={"sensitive": {"memory": 1.0}})
    with pytest.raises(ValueError, match="sensitive_rule"):
        ex.ExperimentConfig.from_dict({"sensitive_rule": "mine"})
    with pytest.raises(ValueError, match="has no parameter 'w_scor' .*w_score"):
        ex.ExperimentConfig(teacher_params={"sensitive": {"w_scor": 1.0}})


def test_a_config_json_written_with_the_flat_sensitive_fields_still_reads(tmp_path):
    """config.json files of earlier versions held the learner-sensitive teacher's parameters as fields."""
    old = {**ex.ExperimentConfig().to_dict(), "sensitive_rule": "scripts", "sensitive_w_setback": 7, "seeds": 2}
    path = tmp_path / "config.json"
    path.write_text(json.dumps(old))
    cfg = ex.load_config(path)
    assert cfg.params_of("sensitive")["rule"] == "scripts" and cfg.params_of("sensitive")["w_setback"] == 7.0
    assert cfg.setting("sensitive_w_setback") == 7.0 and cfg.setting("sensitive_bias") == 2.0
    assert json.dumps(cfg.to_dict()) == json.dumps({**old, "sensitive_w_setback": 7.0})  # written as it was read
    path.write_text(json.dumps({**old, "sensitive_colour": 1}))
    with pytest.raises(ValueError, match=r"unknown settings \['sensitive_colour'\]"):
        ex.load_config(path)

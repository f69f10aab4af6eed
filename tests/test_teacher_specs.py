"""The teacher registry: names resolve to specs, unknown names fail naming the known ones, and every
consumer (Figure 2's runs, config files, sweeps, cost, figures, sessions) asks the spec."""

import inspect
import json

import numpy as np
import pytest

import normlab as nl
from normlab.core import teacher_specs as ts
from normlab.core.feedback import EVALUATION, INSTRUCTION
from normlab.run import cost
from normlab.run import experiments as ex
from normlab.sweeps.sweep_config import sweep_from_dict
from normlab.views import figures, style


class AlwaysDemonstrate(nl.Teacher):
    """A toy teacher: the demonstrator's action at every step (it draws nothing)."""

    def __init__(self, world, step_cost=1.0):
        self.demo = nl.DemonstrationTeacher(world, step_cost=step_cost)

    def feedback(self, view, rng):
        return self.demo.feedback(view, rng)


@pytest.fixture
def toy():
    spec = ts.register(
        ts.TeacherSpec(
            name="toy-demo",
            build=lambda world, params, preset: AlwaysDemonstrate(world, **params),
            label="always demonstrates",
            colour="#1b7837",
            parameters=(ts.Parameter("step_cost", 1.0, "the demonstrator's cost of a step"),),
            p_instruct=1.0,
        )
    )
    yield spec
    ts.unregister("toy-demo")


def test_a_name_is_a_registered_teacher_or_a_mixture():
    assert ts.teacher_spec("sensitive") is ts.LEARNER_SENSITIVE
    half = ts.teacher_spec("0.5")
    assert (half.name, half.family, half.p_instruct, half.colour) == ("0.5", ts.MIXTURE_FAMILY, 0.5, None)
    assert (half.label, half.legend) == ("A:E = 0.5:0.5", "0.5:0.5")
    assert ts.teacher_spec("1").label == "A:E = 1:0" and ts.teacher_spec("0").label == "A:E = 0:1"
    assert ts.teacher_spec("0.70").name == "0.7"  # one name per mixture
    assert [ts.mixture_p(x) for x in ("0.3", "sensitive", "1.5", "nan", 0.3)] == [0.3, None, None, None, None]
    assert ex.SENSITIVE == "sensitive" and ts.LEARNER_SENSITIVE.legend == "learner-sensitive"


@pytest.mark.parametrize("name", ["expert", "1.5", "-0.1", " ", "", "nan", 2, True, None, ["0.5"]])
def test_an_unknown_teacher_is_one_error_naming_it_and_the_known_names(name):
    with pytest.raises(ValueError) as e:
        ts.teacher_spec(name)
    text = str(e.value)
    assert "probability of instructing in [0, 1]" in text and "'sensitive'" in text and repr(name)[:20] in text


def test_a_name_is_registered_once_and_never_a_probability(toy):
    assert toy in ts.registered() and ts.teacher_spec("toy-demo") is toy
    with pytest.raises(ValueError, match="'toy-demo' is registered already"):
        ts.register(toy)
    with pytest.raises(ValueError, match="names a mixture"):
        ts.register(ts.TeacherSpec("0.25", toy.build, "a quarter"))
    with pytest.raises(ValueError, match="name must be"):
        ts.TeacherSpec("a/b", toy.build, "slash")
    with pytest.raises(ValueError, match="no teacher 'nobody' to unregister"):
        ts.unregister("nobody")
    with pytest.raises(ValueError, match="the built-in 'sensitive' stays"):
        ts.unregister("sensitive")


def test_every_registered_teacher_shows_on_white_and_its_settings_are_not_fields():
    fields = set(ex.config_settings()[: -len(ts.teacher_settings())])
    for spec in ts.registered():
        assert spec.colour is not None and style.contrast_ratio(spec.colour, "#ffffff") >= 3.0, spec.name
    assert not set(ts.teacher_settings()) & fields
    assert ts.teacher_settings()["sensitive_w_score"] == ("sensitive", "w_score")


def test_the_sensitive_specs_defaults_are_its_classes():
    signature = inspect.signature(nl.LearnerSensitiveTeacher).parameters
    assert ts.LEARNER_SENSITIVE.defaults() == {k: signature[k].default for k in ts.LEARNER_SENSITIVE.defaults()}
    assert style.SENSITIVE_COLOUR == ts.LEARNER_SENSITIVE.colour and ts.LEARNER_SENSITIVE.dashed


def test_the_specs_build_what_make_teacher_built(world3):
    for preset in ts.PRESETS:
        m = ts.teacher_spec("0.3").make(world3, preset=preset)
        assert isinstance(m, nl.MixedTeacher) and m.p_instruct == 0.3
        assert m.evaluator.advantage == ("scripts" if preset == "reference" else "paper")
        s = ts.teacher_spec("sensitive").make(world3, {"bias": 1.0}, preset)
        assert isinstance(s, nl.LearnerSensitiveTeacher) and (s.bias, s.w_score) == (1.0, 4.0)
    with pytest.raises(ValueError, match="preset must be one of 'paper', 'reference', got 'mine'"):
        ts.teacher_spec("0.3").make(world3, preset="mine")


def test_a_registered_teacher_runs_in_figure_2_and_round_trips_through_config_json(tmp_path, toy):
    cfg = ex.ExperimentConfig(
        worlds=("3x3",),
        mixtures=(0.0,),
        sensitive=False,
        teachers=("toy-demo",),
        teacher_params={"toy-demo": {"step_cost": 2}},
        seeds=1,
        episodes=1,
        max_steps=4,
    )
    assert cfg.teacher_labels() == ["0", "toy-demo"] and cfg.params_of("toy-demo") == {"step_cost": 2.0}
    assert cfg.to_dict()["teachers"] == ("toy-demo",) and cfg.to_dict()["toy-demo_step_cost"] == 2.0
    path = tmp_path / "config.json"
    path.write_text(json.dumps(cfg.to_dict()))
    assert ex.load_config(path) == cfg
    result = ex.run_figure2(cfg)
    run = result.condition("3x3", "toy-demo").runs[0]
    assert np.all(run.kind[1:] == INSTRUCTION.code) and run.n_instructions == run.n_steps
    assert np.all(result.condition("3x3", "0").runs[0].kind[1:] == EVALUATION.code)
    assert cost.instruct_share(cfg, "toy-demo") == 1.0
    colours = figures.teacher_colours(cfg.teacher_labels())
    assert colours == {"0": style.MIXTURE_COLOURS[0], "toy-demo": "#1b7837"}
    assert figures.teacher_label("toy-demo") == "always demonstrates"


def test_teachers_names_registered_teachers_only(toy):
    with pytest.raises(ValueError, match="give the mixture '0.5' in mixtures"):
        ex.ExperimentConfig(teachers=("0.5",))
    with pytest.raises(ValueError, match="as sensitive=True"):
        ex.ExperimentConfig(teachers=("sensitive",))
    with pytest.raises(ValueError, match="must not repeat"):
        ex.ExperimentConfig(teachers=("toy-demo", "toy-demo"))
    with pytest.raises(ValueError, match="got 'expert'"):
        ex.ExperimentConfig(teachers=("expert",))
    with pytest.raises(ValueError, match="no teachers: give mixtures, sensitive=True or teachers"):
        ex.ExperimentConfig(mixtures=(), sensitive=False)


def test_a_sweep_names_a_registered_teacher_and_its_parameters(toy):
    base = {"worlds": ["3x3"], "seeds": 2, "episodes": 1, "max_steps": 3}
    sweep = sweep_from_dict({"base": base, "grid": {"teacher": [0.5, "sensitive", "toy-demo"]}})
    assert [p.teacher_labels() for p in sweep.points] == [["0.5"], ["sensitive"], ["toy-demo"]]
    assert "teachers" not in sweep.points[1].to_dict()  # a point of 'sensitive' reads as before
    sweep = sweep_from_dict({"base": {**base, "teacher": "toy-demo"}, "grid": {"toy-demo_step_cost": [1, 3]}})
    assert [p.setting("toy-demo_step_cost") for p in sweep.points] == [1.0, 3.0]
    assert "toy-demo_step_cost" in sweep.varying
    with pytest.raises(ValueError, match="teacher must be a probability of instructing .* got 'expert'"):
        sweep_from_dict({"base": base, "grid": {"teacher": ["expert"]}})


def test_a_session_lets_a_registered_teacher_continue(toy):
    s = nl.TeachingSession(world="3x3", seed=1)
    steps = s.run_teacher(3, teacher="toy-demo")
    assert [st.kind for st in steps] == [INSTRUCTION.name] * 3 and all(st.source == "teacher" for st in steps)
    with pytest.raises(ValueError, match="got 'expert'"):
        s.run_teacher(1, teacher="expert")
    assert s.n_steps == 3

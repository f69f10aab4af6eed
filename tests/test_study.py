"""normlab.study: a folder of teaching sessions analysed as the paper's human study (Sec. III-A)."""

import csv
import errno
import importlib.util
import json
import math
import os
import shutil
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import normlab as nl
from normlab.base.safe_text import show_name
from normlab.base.tolerance import VECTOR_TOLERANCE, json_differences
from normlab.cli import main
from normlab.study import (
    DEFAULT_FIGURE2,
    MIXTURES,
    Figure2Reference,
    StudyConfig,
    analyse,
    collect_sessions,
    evidence,
    figure2_condition,
    fit_logit,
    run_study,
    write_study,
)
from normlab.teach.scripted import NoRulePerson, ScriptedPerson, StudyLikePerson
from normlab.teach.session import TeachingSession

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "book" / "data" / "class_study"
#: A small world with many start cells: proposals in new places, so setbacks, are common (and it is fast).
CORRIDOR = nl.GridWorld("00104\n03300\n00000", name="corridor")
#: The scripted people's steps are theirs ("scripted"); ScriptedPerson's too, and a person's.
SCRIPTED = StudyConfig(people=("person", "scripted"))
EFFECTS = {"last_appropriate": "last_appropriate", "score": "score", "setback": "setback"}


def teach(person, n_steps, seed, rng_key, world=CORRIDOR, **kw):
    # rating_scale 1: the scale these seeded sessions were drawn at (the regressions test choices, not
    # the scale; at 0.2 one of the no-rule tests draws p = 0.039, the 1 in 20 of a null effect)
    kw.setdefault("rating_scale", 1.0)
    session = TeachingSession(world, seed=seed, **kw)
    person.teach(session, n_steps, np.random.default_rng(rng_key))
    return session


def coef(result, model, term):
    reg = result.regressions[model]
    assert reg["estimable"], reg["note"]
    return next(t for t in reg["terms"] if t["term"] == term)


@pytest.fixture(scope="module")
def study_like():
    """12 people who follow the known rule (instruct after a setback, evaluate after success)."""
    return [teach(StudyLikePerson(), 50, i, [3, 0, i]) for i in range(12)]


@pytest.fixture(scope="module")
def no_rule():
    """12 people who instruct with probability 0.5 whatever happens."""
    return [teach(NoRulePerson(0.5), 50, i, [3, 1, i]) for i in range(12)]


# -- definitions ----------------------------------------------------------------------------------------
def test_evidence_by_hand():
    world = nl.paper_world("3x3")  # in the centre (state 4) UP and RIGHT tie for the least cost; DOWN does not
    steps = [
        SimpleNamespace(state=4, proposal=SimpleNamespace(action=a), source=src, saw_proposal=True, saw_move=True)
        for a, src in [(0, "person"), (1, "person"), (1, "teacher"), (2, "person"), (0, "person")]
    ]
    ev = evidence(world, steps, score_rate=0.5, threshold=0.5)
    assert ev.appropriate.tolist() == [True, True, True, False, True]
    np.testing.assert_allclose(ev.score_before, [0, 0.5, 0.75, 0.75, 0.375])
    np.testing.assert_allclose(ev.score, [0.5, 0.75, 0.75, 0.375, 0.6875])  # the teacher's step is not evidence
    assert ev.setback.tolist() == [False, False, False, True, False]


def test_rows_pair_a_person_step_with_the_next_person_feedback():
    s = TeachingSession("3x3", seed=1)
    s.propose(), s.instruct(s.world.check_action(0))  # the free protocol: every proposal on screen
    s.propose(), s.evaluate(1)
    s.propose(), s.skip()
    s.propose(), s.evaluate(-1)
    s.run_teacher(2, p_instruct=0.5)
    s.propose(), s.evaluate(2)
    s.propose(), s.instruct(0)
    rows = analyse([s], figure2=None).steps
    assert [r["source"] for r in rows] == ["person"] * 4 + ["teacher"] * 2 + ["person"] * 2
    # step 1 -> 2 (evaluation); 2 -> a skip: no outcome; the skip -> 4 (its proposal was seen); 4 -> a teacher step;
    # teacher steps are no rows; 7 -> 8 (instruction); 8 is last
    assert [r["next_kind"] for r in rows] == ["evaluation", "", "evaluation", "", "", "", "instruction", ""]
    assert [r["in_regressions"] for r in rows] == [1, 0, 1, 0, 0, 0, 1, 0]
    assert [r["evaluate_next"] for r in rows] == [1, "", 1, "", "", "", 0, ""]
    assert rows[4]["score"] == rows[4]["score_before"] == rows[3]["score"]  # teachers' proposals are not evidence
    assert [r["evaluate"] for r in rows] == [0, 1, "", 1, "", "", 1, 0]  # P(evaluate) counts person feedback only


def test_figure2_condition_matches_world_context_and_abstraction():
    assert figure2_condition(TeachingSession("6x6")) == "6x6"
    assert figure2_condition(TeachingSession("6x6", teach_on="rooms")) == "3x3"
    assert figure2_condition(TeachingSession("3x3")) == "3x3"
    assert figure2_condition(TeachingSession("6x6", context=[2])) is None
    assert figure2_condition(TeachingSession("5x10")) is None
    assert figure2_condition(TeachingSession(CORRIDOR)) is None


def test_figure2_reference_reads_the_curves_at_the_sessions_steps(tmp_path):
    (tmp_path / "mean_curves.csv").write_text(
        "world,teacher,step,goal_success,violations\n3x3,0.5,0,0.2,0.3\n3x3,0.5,1,0.4,0.2\n3x3,0.5,2,0.6,0.1\n"
    )
    ref = Figure2Reference.load(tmp_path)
    at = ref.at("3x3", 0.5, 4)  # padded with the last value after step 2
    assert at["final_goal_success"] == 0.6 and at["final_violations"] == 0.1 and at["instructions"] == 2.0
    assert at["mean_goal_success"] == pytest.approx((0.2 + 0.4 + 0.6 * 3) / 5)
    assert ref.at("3x3", 0.5, 1)["final_goal_success"] == 0.4 and ref.at("6x6", 0.5, 1) is None
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "mean_curves.csv").write_text("a,b\n1,2\n")
    with pytest.raises(ValueError, match="not a Figure 2"):
        Figure2Reference.load(tmp_path / "bad")


@pytest.mark.skipif(not (DEFAULT_FIGURE2 / "mean_curves.csv").is_file(), reason="results/fig2 not present")
def test_sessions_are_placed_against_the_matched_mixture():
    s = TeachingSession("3x3", seed=0)
    ScriptedPerson(warmup=3).teach(s, 30)
    result = analyse([s], SCRIPTED)
    row = result.session_table[0]
    share = row["instructions"] / (row["instructions"] + row["evaluations"])
    assert row["condition"] == "3x3" and row["settings_match"] == 1
    assert row["matched_mixture"] == min((1.0, 0.9, 0.7, 0.5, 0.3, 0.1, 0.0), key=lambda p: abs(p - share))
    ref = Figure2Reference.load(DEFAULT_FIGURE2).at("3x3", row["matched_mixture"], 30)
    assert row["ref_final_goal_success"] == ref["final_goal_success"]
    assert set(result.references["session-001"]) == {"1", "0.9", "0.7", "0.5", "0.3", "0.1", "0"}
    assert Figure2Reference.load(DEFAULT_FIGURE2).at("6x6", 1.0, 0)["final_goal_success"] == pytest.approx(0.385898)


# -- the analysis recovers what the scripted people do ----------------------------------------------------
def test_known_rule_is_recovered(study_like):
    result = analyse(study_like, SCRIPTED, figure2=None)
    assert result.share == {"share": 1.0, "used_both": 12, "only_instruction": 0, "only_evaluation": 0, "sessions": 12}
    for model, term in EFFECTS.items():
        c = coef(result, model, term)
        assert c["coef"] > 0 and c["p"] < 0.01, (model, c)
        assert result.regressions[model]["cov_type"] == "cluster" and result.regressions[model]["clusters"] == 12
        assert c["z"] == pytest.approx(c["coef"] / c["se"])
    assert result.regressions["setback"]["outcome"] == "instruct_next"


def test_no_rule_gives_no_significant_effect(no_rule):
    result = analyse(no_rule, SCRIPTED, figure2=None)
    for model, term in EFFECTS.items():
        c = coef(result, model, term)
        assert c["p"] > 0.05, (model, c)


def test_gee_agrees_in_sign(study_like, no_rule):
    gee = analyse(study_like, StudyConfig(method="gee", people=SCRIPTED.people), figure2=None)
    for model, term in EFFECTS.items():
        assert coef(gee, model, term)["coef"] > 0 and coef(gee, model, term)["p"] < 0.01
        assert gee.regressions[model]["cov_type"] == "robust" and "working_correlation" in gee.regressions[model]


def test_share_is_exact_and_single_strategy_sessions_stay_out_of_the_regressions(study_like):
    only_i = teach(NoRulePerson(1.0), 20, 0, 0, world="3x3")
    only_e = teach(NoRulePerson(0.0), 20, 0, 0, world="3x3")
    auto = TeachingSession("3x3", seed=0)
    auto.run_teacher(10)
    sessions = study_like[:3] + [only_i, only_e, auto]
    result = analyse(sessions, SCRIPTED, figure2=None)
    assert result.share == {"share": 0.6, "used_both": 3, "only_instruction": 1, "only_evaluation": 1, "sessions": 5}
    assert result.regressions["score"]["n"] == sum(r["in_regressions"] for r in result.steps) == 3 * 49
    assert any("without person feedback" in n for n in result.notes)
    assert any("one strategy only" in n for n in result.notes)
    wider = analyse(sessions, StudyConfig(include_single=True, people=SCRIPTED.people), figure2=None)
    assert wider.regressions["score"]["n"] == 3 * 49 + 2 * 19


def test_few_sessions_fall_back_to_model_based_errors_and_say_so(study_like):
    result = analyse(study_like[:3], SCRIPTED, figure2=None)
    reg = result.regressions["last_appropriate"]
    assert reg["cov_type"] == "nonrobust" and reg["p_reference"] == "normal" and "only 3 session(s)" in reg["note"]
    assert any(n.startswith("last_appropriate: model-based") for n in result.notes)
    assert "model-based" in reg["estimand"]


def test_fit_logit_reports_what_it_cannot_estimate():
    cfg = StudyConfig()
    g = np.repeat(np.arange(12), 10).astype(object)
    x = np.tile([0.0, 1.0], 60)[:, None]
    assert fit_logit(np.ones(120), x, ("x",), g, cfg)["note"] == "the outcome is always 1"
    assert "never varies" in fit_logit(np.tile([0.0, 1.0], 60), np.zeros((120, 1)), ("x",), g, cfg)["note"]
    sep = fit_logit(x[:, 0].copy(), x, ("x",), g, cfg)
    assert not sep["estimable"] and sep["terms"] == [] and "separation" in sep["note"]
    assert fit_logit(np.zeros(0), np.zeros((0, 1)), ("x",), g[:0], cfg)["note"] == "no rows"
    rare = np.zeros(120)
    rare[[0, 1, 12]] = 1  # a 0/1 predictor seen in two sessions only: no sandwich from that
    y = np.random.default_rng(0).random(120) < 0.5
    reg = fit_logit(y.astype(float), rare[:, None], ("setback",), g, cfg)
    assert reg["cov_type"] == "nonrobust" and reg["event_sessions"] == {"setback": 2} and "setback in 2" in reg["note"]


def test_clustered_p_values_are_calibrated_under_the_null():
    """With 12 sessions of 50 correlated steps and no effect, p < 0.05 about 5% of the time (not 20%)."""
    rng = np.random.default_rng(7)
    cfg = StudyConfig()
    g = np.repeat(np.arange(12), 50).astype(object)
    hits = 0
    for _ in range(200):
        person = np.repeat(rng.normal(0, 1, 12), 50)  # a predictor that drifts per person (like the score)
        x = (person + rng.normal(0, 1, 600) > 0).astype(float)
        y = (rng.random(600) < 1 / (1 + np.exp(-np.repeat(rng.normal(0, 0.5, 12), 50)))).astype(float)
        hits += fit_logit(y, x[:, None], ("x",), g, cfg)["terms"][1]["p"] < 0.05
    assert hits / 200 < 0.1


# -- files, the command and the outputs ------------------------------------------------------------------
def _bad_folder(tmp_path, good):
    folder = tmp_path / "class"
    (folder / "a").mkdir(parents=True)
    good[0].save(folder / "a" / "one.json")
    good[1].save(folder / "a" / "two.json")
    shutil.copy(folder / "a" / "one.json", folder / "a" / "three.json")  # sent twice
    d = json.loads(good[1].to_json())
    d["steps"][3]["weights"][0] += 1e-6
    (folder / "tampered.json").write_text(json.dumps(d))
    (folder / "foreign.json").write_text('{"name": "package", "version": "1.0"}')
    (folder / "list.json").write_text("[1, 2, 3]")
    (folder / "cut.json").write_text(good[0].to_json()[:300])
    (folder / "binary.json").write_bytes(b"\xff\xfe\x00\x01garbage")
    d = json.loads(good[0].to_json())
    d["version"] = 99
    (folder / "future.json").write_text(json.dumps(d))
    d = json.loads(good[0].to_json())
    d["world"] = {"type": "grid", "feature_map": "not a map"}
    (folder / "odd-world.json").write_text(json.dumps(d))
    TeachingSession("3x3").save(folder / "empty.json")
    (folder / "notes.txt").write_text("see email")
    (folder / ".hidden.json").write_text("{}")
    return folder


def test_bad_and_foreign_files_are_reported_never_raised(tmp_path, study_like):
    folder = _bad_folder(tmp_path, study_like)
    sessions, skipped = collect_sessions(folder)
    assert [s.id for s in sessions] == ["a/one", "a/two"] and {s.group for s in sessions} == {"a"}
    reasons = {s.file: s.reason for s in skipped}
    assert set(reasons) == {
        "a/three.json",
        "binary.json",
        "cut.json",
        "empty.json",
        "foreign.json",
        "future.json",
        "list.json",
        "notes.txt",
        "odd-world.json",
        "tampered.json",
    }
    assert "the same session as a/one.json" in reasons["a/three.json"]
    assert "not UTF-8" in reasons["binary.json"]
    assert "not JSON" in reasons["cut.json"]
    assert reasons["empty.json"] == "the session has no steps"
    assert "format is None" in reasons["foreign.json"]
    assert "version 99" in reasons["future.json"]
    assert "expected a JSON object" in reasons["list.json"]
    assert reasons["notes.txt"] == "not a .json file"
    assert "weights differ at step 4" in reasons["tampered.json"] and "changed after" in reasons["tampered.json"]
    assert all("\n" not in r and len(r) <= 300 for r in reasons.values())


def test_cli_writes_json_csv_and_figures(tmp_path, study_like, capsys):
    pytest.importorskip("matplotlib")
    folder = _bad_folder(tmp_path, study_like)
    out = tmp_path / "out"
    assert main(["study", "--people", "person,scripted", str(folder), "--out", str(out), "--figure2", "none"]) == 0
    cap = capsys.readouterr()
    summary = json.loads(cap.out)
    assert summary["sessions"] == 2 and summary["skipped"] == 10 and summary["share_both"] == 1.0
    assert cap.err.count("normlab study: skipped") == 10 and "Traceback" not in cap.err
    for name in ("study.json", "study.csv", "sessions.csv", "p_evaluate.png"):
        assert (out / name).is_file(), name
    assert not (out / "tradeoff.png").exists()  # no Figure 2 reference asked for
    data = json.loads((out / "study.json").read_text(), parse_constant=lambda c: pytest.fail(f"{c} in JSON"))
    assert data["counts"]["sessions"] == 2 and len(data["skipped"]) == 10
    assert data["definitions"]["score_rate"] == 0.25 and data["share_both"]["used_both"] == 2
    assert data["regressions"]["setback"]["formula"] == "instruct_next ~ 1 + setback + last_appropriate + score"
    reg = data["regressions"]["last_appropriate"]
    assert {"coef", "se", "z", "p"} <= set(reg["terms"][1]) and reg["cov_type"] == "nonrobust" and reg["clusters"] == 2
    lines = (out / "study.csv").read_text().splitlines()
    assert len(lines) == 1 + study_like[0].n_steps + study_like[1].n_steps
    assert lines[0].startswith("session,group,step,episode,source,person,kind")
    assert len((out / "sessions.csv").read_text().splitlines()) == 3


@pytest.mark.skipif(not (DEFAULT_FIGURE2 / "mean_curves.csv").is_file(), reason="results/fig2 not present")
def test_cli_draws_the_tradeoff_and_skips_its_own_output(tmp_path, capsys):
    folder = tmp_path / "class"
    folder.mkdir()
    for i in range(2):
        s = TeachingSession("3x3", seed=i)
        ScriptedPerson(warmup=2).teach(s, 12)
        s.save(folder / f"s{i}.json")
    out = folder / "analysis"  # inside the folder: never read back as sessions
    for _ in range(2):
        assert main(["study", "--people", "person,scripted", str(folder), "--out", str(out)]) == 0
    assert json.loads(capsys.readouterr().out.splitlines()[-1])["skipped"] == 0
    assert (out / "tradeoff.png").is_file()


def test_cli_user_errors_are_one_line(tmp_path, capsys):
    (tmp_path / "file").write_text("x")
    (tmp_path / "empty").mkdir()
    cases = [
        (["study", str(tmp_path / "nope"), "--out", str(tmp_path / "o")], 2, "no folder at"),
        (["study", str(tmp_path / "empty"), "--out", str(tmp_path / "file")], 2, "is a file"),
        (
            ["study", str(tmp_path / "empty"), "--out", str(tmp_path / "o"), "--figure2", str(tmp_path)],
            2,
            "mean_curves",
        ),
        (["study", str(tmp_path / "empty"), "--out", str(tmp_path / "o"), "--score-rate", "0"], 2, "score_rate"),
        (["study", str(tmp_path / "empty"), "--out", str(tmp_path / "o"), "--figure2", "none"], 1, "no session file"),
    ]
    for argv, code, text in cases:
        assert main(argv) == code
        err = capsys.readouterr().err
        assert err.startswith("normlab study: ") and text in err and err.count("\n") == 1, err
    assert (tmp_path / "o" / "study.json").is_file()  # even an empty class gets its report


def test_tables_and_plots(study_like):
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    from normlab.study.plots import plot_p_evaluate, plot_tradeoff

    result = analyse(study_like[:4], SCRIPTED, figure2=None)
    reg = result.table("regressions")
    assert list(reg.columns[:4]) == ["model", "outcome", "estimator", "term"]
    assert set(reg["estimator"]) == {SCRIPTED.method, "random-intercept"}
    glm = reg[reg["estimator"] == SCRIPTED.method]
    assert len(glm) == sum(max(1, len(r["terms"])) for r in result.regressions.values())
    mixed = reg[reg["estimator"] == "random-intercept"].set_index(["model", "term"])
    for model, r in result.regressions.items():
        for t in r["random_intercept"]["terms"]:
            assert mixed.loc[(model, t["term"]), "coef"] == t["coef"]
    assert len(result.table("steps")) == 200 and len(result.table("sessions")) == 4
    assert plot_p_evaluate(result).get_ylabel() == "P(evaluate)"
    assert plot_tradeoff(result, "3x3", x="instructions").get_xlabel() == "instructions given"
    with pytest.raises(ValueError, match="unknown table"):
        result.table("nope")


# -- the scripted people and the shipped class ------------------------------------------------------------
def test_scripted_people_are_deterministic_and_check_their_input():
    a = teach(StudyLikePerson(), 15, 0, 5, world="3x3").to_json()
    assert a == teach(StudyLikePerson(), 15, 0, 5, world="3x3").to_json()
    assert teach(StudyLikePerson(), 15, 0, 6, world="3x3").n_steps == 15
    first = teach(StudyLikePerson(warmup=3), 3, 0, 5, world="3x3")
    assert [r.kind for r in first.history] == ["instruction"] * 3 and all(r.source == "scripted" for r in first.history)
    with pytest.raises(ValueError, match="p_instruct"):
        NoRulePerson(1.5)
    with pytest.raises(ValueError, match="setback_threshold"):
        StudyLikePerson(setback_threshold=2)
    with pytest.raises(TypeError, match="Generator"):
        NoRulePerson().teach(TeachingSession("3x3"), 3, rng=0)
    with pytest.raises(ValueError, match="n_steps"):
        StudyLikePerson().teach(TeachingSession("3x3"), 0, np.random.default_rng(0))
    assert StudyLikePerson().p_evaluate(True, 1.0) == pytest.approx(1 / (1 + math.exp(-3.0)))


@pytest.mark.skipif(not SHIPPED.is_dir(), reason="the shipped class is not present")
def test_the_shipped_class_is_what_the_tool_writes():
    spec = importlib.util.spec_from_file_location(
        "make_synthetic_sessions", ROOT / "tools" / "generate" / "make_synthetic_sessions.py"
    )
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    again = tool.teach(StudyLikePerson(), *tool.STUDY_WORLDS[0], seed=0, rng=np.random.default_rng([tool.SEED, 0]))
    # made on another machine maybe: structure and ints exactly, floats within VECTOR_TOLERANCE (1e-12)
    diff = json_differences(
        json.loads((SHIPPED / "study_like" / "person-01.json").read_text()), again.to_dict(), VECTOR_TOLERANCE
    )
    assert diff == [], (
        "book/data/class_study is stale: rerun python tools/generate/make_synthetic_sessions.py (the learner changed?) "
        + "; ".join(diff)
    )
    sessions, skipped = collect_sessions(SHIPPED / "single")
    assert [s.id for s in sessions] == ["evaluates-only-02", "instructs-only-01"] and not skipped
    sessions, skipped = collect_sessions(SHIPPED / "bad")
    assert not sessions and [s.file for s in skipped] == [
        "foreign.json",
        "notes.txt",
        "tampered.json",
        "truncated.json",
    ]
    browser = (SHIPPED / tool.BROWSER).with_suffix(".json")
    assert json.loads(browser.read_text())["producer"].startswith("normlab-js")
    assert TeachingSession.load(browser).n_steps > 40  # within the cross-language tolerance
    assert run_study(SHIPPED / "single", SCRIPTED, figure2=None).share["share"] == 0.0


def test_write_study_refuses_a_file(tmp_path, study_like):
    (tmp_path / "f").write_text("")
    with pytest.raises(ValueError, match="is a file"):
        write_study(analyse(study_like[:1], SCRIPTED, figure2=None), tmp_path / "f")


def test_an_output_folder_under_a_file_is_refused_before_the_study_runs(tmp_path, study_like, capsys):
    """The same check as normlab reproduce (normlab.base.atomic.check_output_folder): exit 2, nothing read."""
    from normlab.study import check_study_folder

    (tmp_path / "f").write_text("")
    with pytest.raises(ValueError, match=r"cannot create the output folder '.*/f/out': '.*/f' is not a folder"):
        check_study_folder(tmp_path / "f" / "out")
    (tmp_path / "sessions").mkdir()
    code, err = _study(capsys, tmp_path / "sessions", tmp_path / "f" / "out")
    assert code == 2 and "is not a folder" in err, err


# -- hostile names and the output folder (issue 19) -------------------------------------------------------
def _tiny(i, world=CORRIDOR):
    """A short, distinct session (6 steps of a study-like person, then a -1 rating)."""
    s = teach(StudyLikePerson(), 6, i, [19, i], world=world)
    s.propose(), s.evaluate(-1)
    return s


def _save(folder, name, session):
    """``session`` saved at ``folder/name`` (str or bytes: any bytes on Linux)."""
    path = os.path.join(os.fsencode(folder), os.fsencode(name))
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(session.to_json())


@pytest.fixture(scope="module")
def small_class(tmp_path_factory):
    folder = tmp_path_factory.mktemp("small") / "class"
    for i, name in enumerate(["a/one.json", "a/two.json", "b/three.json"]):
        _save(folder, name, _tiny(i))
    return folder


def _study(capsys, folder, out, *extra):
    code = main(["study", "--people", "person,scripted", str(folder), "--out", str(out), "--figure2", "none", *extra])
    cap = capsys.readouterr()
    return code, cap.err


def _snapshot(folder: Path) -> dict:
    """The names beside ``folder``, and every entry under it: its mode and (a file) its bytes."""
    inside = {p.relative_to(folder): (p.stat().st_mode, p.is_file() and p.read_bytes()) for p in folder.rglob("*")}
    return {"beside": sorted(os.listdir(folder.parent)), "mode": folder.stat().st_mode, **inside}


def _one_line(err: str) -> None:
    assert err.startswith("normlab study: ") and err.count("\n") == 1 and "Traceback" not in err, err


def _cells(path: Path) -> list[list[str]]:
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.reader(fh))


def _number(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return False
    return True


def test_text_from_names_and_files_never_runs_as_a_formula(tmp_path, capsys):
    folder = tmp_path / "class"
    formula = '=HYPERLINK("http://evil.example/?"&A1,"click")'
    _save(folder, '=HYPERLINK("x")/a.json', _tiny(0, nl.GridWorld(CORRIDOR.feature_map, name=formula)))
    _save(folder, "+cmd/-2.json", _tiny(1, nl.GridWorld(CORRIDOR.feature_map, name="-1")))
    _save(folder, "@SUM(1).json", _tiny(2, nl.GridWorld(CORRIDOR.feature_map, name="\tcmd|' /C calc'!A0")))
    out = tmp_path / "out"
    code, err = _study(capsys, folder, out, "--no-figures")
    assert code == 0, err
    for name in ("study.csv", "sessions.csv"):
        rows = _cells(out / name)
        for row in rows[1:]:
            for cell in row:
                assert cell[:1] not in set("=+-@\t\r\n") or _number(cell), (name, cell)
    table = {r[0]: dict(zip(_cells(out / "sessions.csv")[0], r)) for r in _cells(out / "sessions.csv")[1:]}
    assert set(table) == {"'+cmd/-2", '\'=HYPERLINK("x")/a', "'@SUM(1)"}
    assert table['\'=HYPERLINK("x")/a']["world"] == "'" + formula  # shown as text, whole
    assert table["'+cmd/-2"]["world"] == "'-1" and table["'+cmd/-2"]["group"] == "'+cmd"
    assert table["'@SUM(1)"]["world"].startswith("'\t")
    steps = _cells(out / "study.csv")
    ratings = [r[steps[0].index("rating")] for r in steps[1:]]
    assert "-1" in ratings  # a negative number stays a number
    data = json.loads((out / "study.json").read_text())
    assert {s["world"] for s in data["sessions"]} == {formula, "-1", "\tcmd|' /C calc'!A0"}  # the JSON keeps the text


@pytest.mark.skipif(sys.platform != "linux", reason="file names of any bytes: Linux")
def test_names_of_any_bytes_are_shown_escaped_and_never_end_the_study(tmp_path, capsys):
    folder = tmp_path / "class"
    _save(folder, b"caf\xe9/\xff.json", _tiny(0))  # Latin-1 names, as zips made on Windows give
    _save(folder, b"caf\\xe9/one.json", _tiny(1))  # a literal backslash: another name, another id
    _save(folder, b"line\nbreak.json", _tiny(2))
    (folder / os.fsdecode(b"n\xf6tes.txt")).write_text("x")
    (folder / os.fsdecode(b"bad\xfe.json")).write_text("{")
    out = tmp_path / "out"
    code, err = _study(capsys, folder, out, "--no-figures")
    assert code == 0, err
    assert "skipped n\\xf6tes.txt: not a .json file" in err and "skipped bad\\xfe.json: " in err
    sessions = [r[0] for r in _cells(out / "sessions.csv")[1:]]
    assert sessions == ["caf\\\\xe9/one", "caf\\xe9/\\xff", "line\\u000abreak"]
    data = json.loads((out / "study.json").read_bytes().decode("utf-8"))  # every file is valid UTF-8
    assert [s["group"] for s in data["sessions"]] == ["caf\\\\xe9", "caf\\xe9", None]
    assert sorted(s["file"] for s in data["skipped"]) == ["bad\\xfe.json", "n\\xf6tes.txt"]
    assert data["regressions"]["course"]["clusters"] == 3  # three ids, three sessions
    for name in ("study.csv", "sessions.csv"):
        (out / name).read_bytes().decode("utf-8")


def test_group_names_that_look_like_maths_are_drawn_as_plain_text(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    groups = ["$x^$", "$\\frac{1$", "a$b", "_hidden"]
    folder = tmp_path / "class"
    for i, g in enumerate(groups):
        _save(folder, f"{g}/s.json", _tiny(i, world="3x3"))
    fig2 = tmp_path / "fig2"
    fig2.mkdir()
    rows = [f"3x3,{p},{t},{0.2 * t},{0.1}" for p in ("1", "0.5", "0") for t in range(3)]
    (fig2 / "mean_curves.csv").write_text("world,teacher,step,goal_success,violations\n" + "\n".join(rows) + "\n")
    out = tmp_path / "out"
    code = main(["study", "--people", "person,scripted", str(folder), "--out", str(out), "--figure2", str(fig2)])
    err = capsys.readouterr().err
    assert code == 0, err
    assert sorted(os.listdir(out)) == ["p_evaluate.png", "sessions.csv", "study.csv", "study.json", "tradeoff.png"]
    from matplotlib.figure import Figure

    from normlab.study.plots import plot_p_evaluate, plot_tradeoff

    result = run_study(folder, SCRIPTED, figure2=fig2)
    for plot in (plot_p_evaluate, lambda r, ax: plot_tradeoff(r, "3x3", ax=ax)):
        fig = Figure()
        ax = plot(result, ax=fig.add_subplot())
        fig.canvas.draw()  # mathtext would raise here
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        assert {show_name(g) for g in groups} <= set(labels), labels  # as written (a leading _ too), \\ doubled


def test_a_rerun_without_figures_leaves_no_old_figure(tmp_path, small_class, capsys):
    out = tmp_path / "out"
    assert _study(capsys, small_class, out)[0] == 0
    assert (out / "p_evaluate.png").is_file()
    assert _study(capsys, small_class, out, "--no-figures")[0] == 0
    assert sorted(os.listdir(out)) == ["sessions.csv", "study.csv", "study.json"]
    assert sorted(os.listdir(tmp_path)) == ["out"]  # no temporary folder left beside it


@pytest.mark.parametrize(
    "content",
    [
        {"notes.txt": "mine"},
        {"study.csv": "my own table\n"},
        {"study.json": '{"a": 1}', "study.csv": "x\n"},
        {"study.json": '{"normlab": "0.1", "definitions": {}, "share_both": {}, "regressions": {}}', "sub/x": ""},
    ],
    ids=["foreign-file", "own-study-csv", "foreign-study-json", "sub-folder"],
)
def test_a_folder_normlab_did_not_write_is_refused(tmp_path, small_class, capsys, content):
    out = tmp_path / "out"
    for name, text in content.items():
        (out / name).parent.mkdir(parents=True, exist_ok=True)
        (out / name).write_text(text)
    before = _snapshot(out)
    code, err = _study(capsys, small_class, out)
    assert code == 2
    _one_line(err)
    assert "normlab study did not write" in err or "no study.json that normlab study wrote" in err
    assert _snapshot(out) == before
    with pytest.raises(ValueError, match="replaced as a whole"):
        write_study(analyse([], figure2=None), out)


def test_an_empty_folder_and_an_earlier_study_folder_are_replaced(tmp_path, small_class, capsys):
    out = tmp_path / "out"
    out.mkdir()
    assert _study(capsys, small_class, out)[0] == 0
    first = (out / "study.json").read_bytes()
    assert _study(capsys, small_class, out, "--score-rate", "0.5")[0] == 0
    assert (out / "study.json").read_bytes() != first and sorted(os.listdir(tmp_path)) == ["out"]


def _break_the_second_csv(monkeypatch, error):
    """The second CSV write puts half a row on the disk, then raises ``error``."""
    import normlab.study.output as study

    real, calls = study._csv, []

    def csv_(fh, rows, columns):
        calls.append(1)
        if len(calls) == 2:
            fh.write("session,gro")
            raise error
        return real(fh, rows, columns)

    monkeypatch.setattr(study, "_csv", csv_)


def _break_the_figure(monkeypatch, error):
    """Saving a figure writes the start of a PNG, then raises ``error``."""
    from matplotlib.figure import Figure

    def savefig(self, fh, **kw):
        fh.write(b"\x89PNG\r\n")
        raise error

    monkeypatch.setattr(Figure, "savefig", savefig)


@pytest.mark.parametrize(
    "fault, error, code, text",
    [
        (_break_the_second_csv, OSError(errno.ENOSPC, "No space left on device"), 1, "No space left on device"),
        (_break_the_figure, OSError(errno.ENOSPC, "No space left on device"), 1, "p_evaluate.png"),
        (_break_the_second_csv, KeyboardInterrupt(), 130, "interrupted"),
    ],
    ids=["disk-full-csv", "disk-full-figure", "interrupt"],
)
def test_a_failed_write_leaves_the_previous_folder_byte_identical(
    tmp_path, small_class, capsys, monkeypatch, fault, error, code, text
):
    pytest.importorskip("matplotlib")
    out = tmp_path / "out"
    assert _study(capsys, small_class, out)[0] == 0
    before = _snapshot(out)
    fault(monkeypatch, error)
    got, err = _study(capsys, small_class, out, "--score-rate", "0.5")  # another study.json, were it written
    assert got == code, err
    _one_line(err)
    assert text in err and "is left as it was" in err
    assert _snapshot(out) == before


def test_a_new_folder_is_not_made_when_the_write_fails(tmp_path, small_class, capsys, monkeypatch):
    _break_the_second_csv(monkeypatch, OSError(errno.ENOSPC, "No space left on device"))
    out = tmp_path / "new" / "out"
    code, err = _study(capsys, small_class, out)
    assert code == 1 and "cannot write" in err and "sessions.csv" in err
    assert not out.exists() and os.listdir(tmp_path / "new") == []
    monkeypatch.undo()
    _break_the_second_csv(monkeypatch, OSError(errno.ENOSPC, "No space left on device"))
    with pytest.raises(OSError) as info:
        write_study(analyse([], figure2=None), out)
    assert info.value.errno == errno.ENOSPC and "sessions.csv" in str(info.value)


def test_a_permission_error_exits_1_and_keeps_the_folder(tmp_path, small_class, capsys, monkeypatch):
    out = tmp_path / "out"
    assert _study(capsys, small_class, out, "--no-figures")[0] == 0
    before = _snapshot(out)
    if os.geteuid() != 0:  # a read-only parent stops the temporary folder beside --out
        tmp_path.chmod(0o555)
        try:
            code, err = _study(capsys, small_class, out, "--no-figures")
        finally:
            tmp_path.chmod(0o755)
        assert code == 1 and "Permission denied" in err, err
        _one_line(err)
        assert _snapshot(out) == before
    real = os.rename  # root writes anyway: the move into place is refused instead

    def rename(src, dst, *a, **kw):
        if str(tmp_path) in str(src):
            raise PermissionError(errno.EACCES, "Permission denied")
        return real(src, dst, *a, **kw)

    monkeypatch.setattr(os, "rename", rename)
    code, err = _study(capsys, small_class, out, "--no-figures", "--score-rate", "0.5")
    assert code == 1, err
    _one_line(err)
    assert "Permission denied" in err and "is left as it was" in err
    assert _snapshot(out) == before


def test_the_study_compares_with_figure_2s_own_mixtures():
    """The study's reference points are the mixtures Figure 2 runs by default (one list)."""
    from normlab.run.experiments import PAPER_MIXTURES, ExperimentConfig

    assert MIXTURES is PAPER_MIXTURES
    assert ExperimentConfig().mixtures == MIXTURES == (1.0, 0.9, 0.7, 0.5, 0.3, 0.1, 0.0)


def test_the_n_nodes_flag_reaches_the_random_intercept_and_bad_values_are_named(capsys, small_class, tmp_path):
    code, err = _study(capsys, small_class, tmp_path / "out", "--n-nodes", "7", "--no-figures")
    assert code == 0, err
    regs = json.loads((tmp_path / "out" / "study.json").read_text())["regressions"]
    assert {r["random_intercept"]["n_nodes"] for r in regs.values()} == {7}
    for bad in ("0", "101"):
        code, err = _study(capsys, small_class, tmp_path / f"bad{bad}", "--n-nodes", bad)
        assert code != 0 and bad in err and "n_nodes" in err, err
        _one_line(err)
        assert not (tmp_path / f"bad{bad}").exists()

"""Sessions cross over between the book's static pages (the JavaScript twin) and Python, both ways.

The static page's "download session" writes what ``node js/tools/session.mjs run`` writes here,
through the same js/src/core/session.js; its "upload session" replays a file as ``... replay`` does.
"""

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import normlab as nl
from normlab.teach import session_format as sf
from normlab.teach.session import TeachingSession
from normlab.teach.session_format import CROSS_TOLERANCE

ROOT = Path(__file__).resolve().parents[1]
CLI = ROOT / "js" / "tools" / "session.mjs"
NODE = shutil.which("node")
pytestmark = pytest.mark.skipif(NODE is None, reason="node is not installed")  # CI installs it

SCRIPT = {
    "settings": {"world": "6x6", "seed": 9, "config": {"instruction_steps": 30}},
    "ops": [["instruct", 0], ["evaluate", 2], ["skip"], ["teacher", 110, 1.0], ["end", None], ["evaluate", -1],
            ["undo"], ["end", 20], ["end", 7, "scripted"], ["undo"], ["teacher", 25, 0.4], ["instruct", "left"]],
}  # fmt: skip


def node(*args) -> subprocess.CompletedProcess:
    return subprocess.run([NODE, str(CLI), *map(str, args)], capture_output=True, text=True, timeout=120)


def test_a_browser_session_loads_in_python(tmp_path):
    script = tmp_path / "script.json"
    script.write_text(json.dumps(SCRIPT))
    out = node("run", script)
    assert out.returncode == 0, out.stderr
    browser = json.loads(out.stdout)
    assert browser["producer"].startswith("normlab-js")
    path = tmp_path / "from-the-page.json"
    path.write_text(out.stdout)
    session = TeachingSession.load(path)  # within CROSS_TOLERANCE, as every file
    assert session.n_steps == browser["n_steps"] == 139 and session.n_instructions > 100
    for mine, theirs in zip(session.history, browser["steps"]):
        assert (mine.state, mine.proposal.action, mine.kind, mine.action, mine.rating, mine.next_state) == (
            theirs["state"],
            theirs["proposed_action"],
            theirs["kind"],
            theirs["action"],
            theirs["rating"],
            theirs["next_state"],
        )
        np.testing.assert_allclose(mine.weights, theirs["weights"], rtol=0, atol=CROSS_TOLERANCE)
        assert abs(mine.goal_success - theirs["goal_success"]) < 1e-9
    # its episode ends (one drawn, one chosen; one undone) are the page's
    assert [e.chosen for e in session.episode_ends] == [False, True]
    assert [sf.end_to_dict(e) for e in session.episode_ends] == browser["episode_ends"]
    # the loaded session goes on teaching in Python, and saves and reloads as a Python file
    session.run_teacher(3)
    again = TeachingSession.from_json(session.to_json())
    assert again.to_json() == session.to_json()


def test_an_edited_browser_session_is_refused(tmp_path):
    script = tmp_path / "script.json"
    script.write_text(json.dumps({**SCRIPT, "ops": SCRIPT["ops"][:4]}))
    browser = json.loads(node("run", script).stdout)
    browser["steps"][50]["weights"][3] += 1e-6
    with pytest.raises(ValueError, match="weights differ at step 51"):
        TeachingSession.from_json(json.dumps(browser))
    with pytest.raises(ValueError, match="tolerance must be"):
        TeachingSession.from_json(json.dumps(browser), tolerance=-1.0)


def test_a_python_session_uploads_in_the_browser(tmp_path):
    s = TeachingSession("6x6", teach_on="rooms", seed=4, config=nl.LearnerConfig(instruction_steps=40))
    s.instruct(nl.Action.UP)
    s.run_teacher(104, p_instruct=1.0)
    s.propose()
    s.evaluate(1)
    s.run_teacher(10, p_instruct=0.5)
    out = node("replay", s.save(tmp_path / "python.json"))
    assert out.returncode == 0, out.stderr
    summary = json.loads(out.stdout)
    assert (summary["n_steps"], summary["n_instructions"], summary["n_evaluations"]) == (
        s.n_steps,
        s.n_instructions,
        s.n_evaluations,
    )
    np.testing.assert_allclose(summary["weights"], s.weights, rtol=0, atol=CROSS_TOLERANCE)
    assert (summary["state"], summary["episode"]) == (s.state, s.episode)
    assert abs(summary["goal_success"] - s.metrics["goal_success"]) < 1e-9


def test_the_browser_refuses_a_tampered_python_file(tmp_path):
    s = TeachingSession("3x3", seed=1, config=nl.LearnerConfig(instruction_steps=5))
    s.run_teacher(12)
    d = s.to_dict()
    d["steps"][7]["weights"][0] += 1e-6
    path = tmp_path / "tampered.json"
    path.write_text(json.dumps(d))
    out = node("replay", path)
    assert out.returncode == 2 and "weights differ at step 8" in out.stderr


def test_a_study_protocol_session_crosses_both_ways(tmp_path):
    """Format 2 both ways: the protocol, scripted steps and what each giver saw survive the crossing."""
    script = {
        "settings": {"world": "3x3", "seed": 2, "protocol": "study", "config": {"instruction_steps": 5}},
        "ops": [["instruct", "up"], ["evaluate", 1], ["propose"], ["skip"], ["instruct", 1, "scripted"],
                ["evaluate", -2, "scripted", False], ["teacher", 4, 0.5]],
    }  # fmt: skip
    path = tmp_path / "script.json"
    path.write_text(json.dumps(script))
    out = node("run", path)
    assert out.returncode == 0, out.stderr
    browser = json.loads(out.stdout)
    session = TeachingSession.from_json(out.stdout)  # check_seen included
    assert session.protocol == browser["protocol"] == "study"
    seen = [(r.source, r.kind, r.saw_proposal, r.saw_move) for r in session.history]
    assert seen[:5] == [
        ("person", "instruction", False, True),
        ("person", "evaluation", True, True),
        ("person", "none", True, True),
        ("scripted", "instruction", False, True),
        ("scripted", "evaluation", True, False),
    ]
    # and back: the Python session uploads into the JS twin; an impossible record is refused there
    py = tmp_path / "python.json"
    session.save(py)
    back = node("replay", py)
    assert back.returncode == 0, back.stderr
    assert json.loads(back.stdout)["n_steps"] == session.n_steps
    d = session.to_dict()
    d["steps"][0]["saw_proposal"] = True
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(d))
    refused = node("replay", bad)
    assert refused.returncode == 2
    assert "step 1 instructs after seeing the proposal, which the study protocol does not allow" in refused.stderr

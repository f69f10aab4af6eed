import datetime
import json
import re

import numpy as np
import pytest

pytest.importorskip("ipywidgets")

import normlab as nl  # noqa: E402
from normlab.teach.session import TeachingSession  # noqa: E402
from normlab.views.ui import TeachingPanel, teach  # noqa: E402

FAST = nl.LearnerConfig(instruction_steps=10)


def step_shown(panel) -> int:
    return int(re.search(r"step (\d+)", panel.counters.value).group(1))


def weights_shown(panel) -> str:
    return re.search(r"w = \[([^\]]*)\]", panel.counters.value).group(1)


@pytest.fixture
def panel():
    return TeachingPanel(TeachingSession("6x6", config=FAST))


def is_error(panel) -> bool:
    return "not done" in panel.status.value


def test_import_normlab_does_not_import_ipywidgets():
    import subprocess
    import sys

    code = "import sys, normlab, normlab.teach.session, normlab.views.render; print('ipywidgets' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


def test_panel_shows_the_session(panel):
    assert step_shown(panel) == 0
    assert 'class="normlab-robot"' in panel.grid.value
    assert panel.weights_plot.value.startswith("<svg") and panel.metrics_plot.value.startswith("<svg")
    assert "proposes" in panel.proposal_label.value
    assert "ready" in panel.status.value


def test_instruct_click_updates_view(panel):
    grid, plot, w = panel.grid.value, panel.weights_plot.value, weights_shown(panel)
    panel.instruct_buttons[nl.Action.UP].click()
    assert not is_error(panel), panel.status.value
    assert step_shown(panel) == 1 and panel.session.n_instructions == 1
    assert weights_shown(panel) != w and panel.weights_plot.value != plot
    assert panel.grid.value != grid  # the robot moved
    assert "instructions 1" in panel.counters.value
    assert panel.last_update_ms > 0


def test_evaluate_click_updates_view(panel):
    prop = panel.session.proposal
    w = weights_shown(panel)
    panel.evaluate_buttons[-2].click()
    assert not is_error(panel)
    rec = panel.session.history[-1]
    assert rec.kind == "evaluation" and rec.rating == -2 and rec.proposal == prop
    assert weights_shown(panel) != w and "evaluations 1" in panel.counters.value


def test_skip_undo_reset_teacher(panel):
    panel.skip_button.click()
    panel.instruct_buttons[nl.Action.RIGHT].click()
    assert step_shown(panel) == 2
    panel.undo_button.click()
    assert step_shown(panel) == 1 and "undid step 2" in panel.status.value
    panel.teacher_steps.value = 4
    panel.teacher_p.value = 1.0
    panel.teacher_button.click()
    assert step_shown(panel) == 5 and panel.session.n_instructions == 4
    old = panel.session
    panel.reset_button.click()
    assert step_shown(panel) == 0 and panel.previous_session is old and old.n_steps == 5
    assert "undo brings them back" in panel.status.value
    panel.undo_button.click()  # a reset is undoable
    assert panel.session is old and step_shown(panel) == 5 and "undid the reset" in panel.status.value
    panel.reset_button.click()
    panel.skip_button.click()  # teaching after a reset makes it final: undo takes back the new step only
    panel.undo_button.click()
    panel.undo_button.click()
    assert panel.session is not old and panel.session.n_steps == 0 and "nothing to undo" in panel.status.value


def test_misuse_shows_message_and_keeps_session(panel, tmp_path):
    panel.instruct_buttons[nl.Action.UP].click()
    before = panel.session.to_json()
    panel.session.undo()
    panel.refresh()
    panel.undo_button.click()  # nothing to undo
    assert is_error(panel) and "nothing to undo" in panel.status.value
    panel.path.value = str(tmp_path / "missing.json")
    panel.load_button.click()
    assert is_error(panel) and "no session file" in panel.status.value
    (tmp_path / "junk.json").write_text("not json at all")
    panel.path.value = str(tmp_path / "junk.json")
    panel.load_button.click()
    assert is_error(panel) and "not JSON" in panel.status.value
    panel.path.value = ""
    panel.save_button.click()
    assert is_error(panel) and "file name" in panel.status.value
    panel.world_choice.value = "3x3"
    panel.rooms_choice.value = True
    panel.new_button.click()  # the 3x3 has no 2x2 rooms
    assert is_error(panel) and "divide" in panel.status.value
    panel.session.instruct(nl.Action.UP)
    assert panel.session.to_json() == before  # intact through all of it


def test_save_load_and_upload(panel, tmp_path):
    panel.instruct_buttons[nl.Action.UP].click()
    panel.evaluate_buttons[1].click()
    saved = panel.session.to_json()
    path = tmp_path / "s.json"
    panel.path.value = str(path)
    panel.save_button.click()
    assert "saved 2 steps" in panel.status.value and json.loads(path.read_text())["n_steps"] == 2
    panel.new_button.click()
    assert step_shown(panel) == 0
    panel.load_button.click()
    assert step_shown(panel) == 2 and panel.session.to_json() == saved

    other = TeachingSession("3x3", context=(1, 3), config=FAST)
    other.run_teacher(3)
    panel.upload.value = (
        {
            "name": "x.json",
            "type": "application/json",
            "size": 1,
            "content": memoryview(other.to_json().encode()),
            "last_modified": datetime.datetime(2024, 1, 1, tzinfo=datetime.timezone.utc),
        },
    )
    assert step_shown(panel) == 3 and panel.session.ground.name == "3x3"
    assert panel.world_choice.value == "3x3" and panel.context_toggles[1].value and panel.context_toggles[3].value
    panel.upload.value = (
        {
            "name": "y.json",
            "type": "",
            "size": 1,
            "content": memoryview(b"{}"),
            "last_modified": datetime.datetime(2024, 1, 1, tzinfo=datetime.timezone.utc),
        },
    )
    assert is_error(panel) and "format" in panel.status.value and step_shown(panel) == 3


def test_new_session_with_context_and_rooms(panel):
    panel.context_toggles[1].value = True
    panel.rooms_choice.value = True
    panel.new_button.click()
    s = panel.session
    assert s.ground.violating_features == (1, 3) and s.abstraction is not None
    assert panel.ground_grid.value.startswith("<svg") and "result on 6x6" in panel.ground_grid.value
    panel.instruct_buttons[nl.Action.RIGHT].click()
    assert "ground goal success" in panel.counters.value


def test_policy_toggle_and_teach():
    p = teach("3x3", seed=1)
    with_arrows = p.grid.value
    p.show_policy.value = False
    assert p.grid.value != with_arrows and p.grid.value.count("polygon") <= 1
    with pytest.raises(TypeError, match="TeachingSession"):
        TeachingPanel("6x6")


# -- the explorables of chapters 2 and 3, and the static twins -----------------------------------
def _config_of(html: str) -> dict:
    import html as html_lib

    m = re.search(r'data-config="([^"]*)"', html)
    return json.loads(html_lib.unescape(m.group(1)))


def test_state_explorer_follows_the_slider():
    from normlab.views.ui import StateExplorer

    e = StateExplorer(nl.paper_world("3x3"), state=6)
    assert "s = 6 = 2 &middot; 3 + 0" in e.info.value and "normlab-highlight" in e.view.value
    e.slider.value = 4
    assert "s = 4 = 1 &middot; 3 + 1" in e.info.value and "in the violation set V" in e.info.value
    assert "wall: stays" not in e.info.value  # the centre has no walls
    twin = e._repr_mimebundle_()
    assert {"text/html", "application/vnd.jupyter.widget-view+json"} <= set(twin)
    cfg = _config_of(twin["text/html"])
    assert cfg["state"] == 4 and cfg["world"]["type"] == "paper" and cfg["world"]["paper"] == "3x3"
    with pytest.raises(TypeError, match="GridWorld"):
        StateExplorer(nl.World(np.eye(2), np.eye(2)[:, None, :], goal_features=(1,), violating_features=()))


def test_policy_explorer_replans_on_beta_and_gamma():
    from normlab.views.ui import PolicyExplorer

    world = nl.paper_world("6x6")
    e = PolicyExplorer(world, nl.context_reward(world))
    soft = e.view.value
    e.beta.value = 1000
    assert e.view.value != soft and "beta = 1000" in e.view.value
    e.gamma.value = 0.5
    assert "gamma = 0.50" in e.view.value
    cfg = _config_of(e.static_html())
    assert (cfg["beta"], cfg["gamma"], cfg["iterations"]) == (1000.0, 0.5, 50)
    np.testing.assert_allclose(cfg["weights"], nl.context_reward(world))


def test_policy_slider_is_the_policy_explorer():
    from normlab.views.ui import PolicyExplorer, policy_slider

    world = nl.paper_world("3x3")
    box = policy_slider(world, nl.context_reward(world), beta=10.0, gamma=0.5)
    assert isinstance(box, PolicyExplorer)
    assert box.beta.value == 10 and box.gamma.value == pytest.approx(0.5)


def test_panel_output_carries_its_static_twin(panel):
    panel.instruct_buttons[nl.Action.UP].click()
    twin = panel._repr_mimebundle_()
    assert "application/vnd.jupyter.widget-view+json" in twin  # JupyterLab shows the live panel
    assert '<script src="../_static/explorables/normlab.js">' in twin["text/html"]
    cfg = _config_of(twin["text/html"])
    assert cfg["figure2"] == "normlab-figure2.js"
    again = TeachingSession.from_json(cfg["session"])  # the static panel starts from this very session
    assert again.to_json() == panel.session.to_json()


# -- an interrupt during a click (Ctrl-C, or the kernel's interrupt button) ------------------------------
def _interrupt(*a, **k):
    raise KeyboardInterrupt


@pytest.mark.parametrize(
    "click",
    [
        lambda p: p.instruct_buttons[nl.Action.UP].click(),
        lambda p: p.evaluate_buttons[2].click(),
        lambda p: p.teacher_button.click(),
    ],
    ids=["instruct", "evaluate", "teacher"],
)
def test_an_interrupted_click_leaves_the_panels_session_unchanged(panel, monkeypatch, tmp_path, click):
    panel.instruct_buttons[nl.Action.UP].click()
    before, shown = panel.session.to_json(), step_shown(panel)
    monkeypatch.setattr("normlab.core.learning.Learner._instruction_update", _interrupt)
    monkeypatch.setattr("normlab.core.learning.Learner._evaluation_update", _interrupt)
    with pytest.raises(KeyboardInterrupt):  # the panel does not swallow an interrupt
        click(panel)
    monkeypatch.undo()
    assert panel.session.to_json() == before and step_shown(panel) == shown  # nothing half-done
    path = tmp_path / "s.json"
    panel.path.value = str(path)
    panel.save_button.click()
    assert TeachingSession.load(path).to_json() == before
    panel.instruct_buttons[nl.Action.RIGHT].click()  # and teaching goes on
    assert not is_error(panel) and step_shown(panel) == shown + 1


def test_after_an_interrupted_teacher_run_the_view_shows_the_session(panel, monkeypatch, interrupt_step):
    interrupt_step(3)
    panel.teacher_steps.value = 5
    try:
        panel.teacher_button.click()
    except KeyboardInterrupt:
        pass
    monkeypatch.undo()
    assert panel.session.n_steps == 2  # the two finished steps are kept, whole
    assert step_shown(panel) == 2
    assert "interrupted: the session keeps its 2 whole steps" in panel.status.value


# -- the study protocol ------------------------------------------------------------------------------
def test_the_study_protocol_panel_asks_first_and_hides_the_proposal_until_evaluate():
    p = TeachingPanel(TeachingSession("6x6", config=FAST, protocol="study"))
    s = p.session
    assert s.proposal is None and "proposal is hidden" in p.proposal_label.value
    assert "proposes" not in p.proposal_label.value and "&pi;" not in p.proposal_label.value
    assert all(b.disabled for b in p.instruct_buttons.values()) and all(b.disabled for b in p.evaluate_buttons.values())
    # acting before choosing is refused, and changes nothing
    p.instruct_buttons[nl.Action.UP].click()
    assert is_error(p) and s.n_steps == 0
    # Instruct: the actions, still without the proposal
    p.choose_instruct.click()
    assert s.proposal is None and not p.instruct_buttons[nl.Action.UP].disabled
    p.choose_evaluate.click()  # changing one's mind after choosing is refused
    assert is_error(p) and s.proposal is None
    p.instruct_buttons[nl.Action.UP].click()
    first = s.history[-1]
    assert (first.kind, first.saw_proposal, first.source) == ("instruction", False, "person")
    # Evaluate: the proposal is shown, then rated
    p.choose_evaluate.click()
    assert s.proposal is not None and "proposes" in p.proposal_label.value
    assert p.choose_instruct.disabled and not p.evaluate_buttons[2].disabled
    p.evaluate_buttons[2].click()
    second = s.history[-1]
    assert (second.kind, second.saw_proposal, second.rating) == ("evaluation", True, 2)
    assert "choose: instruct or evaluate?" in p.proposal_label.value  # the next step starts with a choice
    assert TeachingSession.from_json(s.to_json()).protocol == "study"


def test_the_counters_are_the_readers_own_steps(panel):
    panel.instruct_buttons[nl.Action.UP].click()
    panel.teacher_steps.value = 3
    panel.teacher_button.click()
    assert "your instructions 1" in panel.counters.value and "not yours: 3 by the teacher" in panel.counters.value


def test_a_new_session_takes_the_chosen_protocol(panel):
    panel.protocol_choice.value = "study"
    panel.new_button.click()
    assert panel.session.protocol == "study" and "study protocol" in panel.status.value
    assert panel.choice_row.layout.display is None


def test_the_panel_says_when_the_robot_is_stuck_and_ends_the_episode():
    """Chapter 9's trap on the 6x6 cells: only UP; the status line says why, End episode is the way on."""
    p = TeachingPanel(TeachingSession("6x6", seed=0))
    for _ in range(5):
        p.instruct_buttons[nl.Action.UP].click()
        assert "Stuck" not in p.status.value
    p.instruct_buttons[nl.Action.UP].click()
    text = p.status.value  # the sixth UP still closes STAY's lead: slowly moving, its own way on
    assert "Slowly moving on cell (row 3, col 0), orange" in text and "between STAY and UP" in text, text
    assert "in about 7 steps. Keep going, or end the episode." in text and "Stuck" not in text
    assert "start from another cell" not in text  # the stall's way on is for a stall
    p.evaluate_buttons[-2].click()  # a rating does not close it: stuck
    text = p.status.value
    assert "Stuck on cell (row 3, col 0), orange" in text and "aliasing, chapter 8" in text, text
    assert "End the episode" in text and "the robot takes its own move (STAY)" in text
    w = p.session.weights.copy()
    p.end_button.click()
    assert not is_error(p), p.status.value
    assert "ended episode 1" in p.status.value and "Stuck" not in p.status.value
    assert p.session.episode == 2 and np.array_equal(p.session.weights, w)
    # the start menu: a drawn cell or any non-goal cell of the taught world, named by row, col and colour
    labels = dict((v, k) for k, v in p.start_choice.options)
    assert labels[None] == "a start cell, drawn" and 4 not in labels and labels[13] == "cell row 2, col 1 (orange)"
    p.start_choice.value = 35
    p.end_button.click()
    assert p.session.state == 35 and "cell row 5, col 5 (yellow), chosen" in p.status.value
    p.undo_button.click()
    assert "undid the end of episode 2" in p.status.value and p.session.episode == 2
    # the rooms have a room menu
    rooms = TeachingPanel(TeachingSession("6x6", teach_on="rooms", seed=0, config=FAST))
    assert rooms.start_choice.options[1][0].startswith("room row 0, col 0")

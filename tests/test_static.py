"""normlab.views.static: the static teaching panel's settings, a demonstration kept apart from the reader's steps."""

import html
import json
import re

import pytest

import normlab as nl
from normlab.teach.scripted import ScriptedPerson
from normlab.teach.session import TeachingSession
from normlab.views.static import WithDemonstration, panel_config, panel_html

FAST = nl.LearnerConfig(instruction_steps=5)


def _config_of(text: str) -> dict:
    return json.loads(html.unescape(re.search(r'data-config="([^"]*)"', text).group(1)))


@pytest.fixture(scope="module")
def demonstration():
    s = TeachingSession("3x3", config=FAST)
    ScriptedPerson(warmup=2).teach(s, 6)
    return s


def test_the_panel_starts_from_its_session_and_carries_the_demonstration_apart(demonstration):
    fresh = TeachingSession("3x3", config=FAST, protocol="study")
    cfg = panel_config(fresh, demonstration)
    assert cfg["session"] == fresh.to_dict() and cfg["session"]["n_steps"] == 0
    assert cfg["session"]["protocol"] == "study"
    assert [st["source"] for st in cfg["demonstration"]["steps"]] == ["scripted"] * 6
    assert TeachingSession.from_json(cfg["demonstration"]).to_json() == demonstration.to_json()
    assert "demonstration" not in panel_config(fresh)
    assert _config_of(panel_html(fresh, demonstration)) == cfg


def test_a_demonstration_with_a_persons_step_is_refused_naming_it(demonstration):
    mixed = TeachingSession.from_json(demonstration.to_json())
    mixed.instruct("up")  # the person's, not the script's
    with pytest.raises(ValueError, match="step 7 is the person's"):
        panel_config(TeachingSession("3x3"), mixed)
    mixed.undo()
    mixed.run_teacher(1)
    with pytest.raises(ValueError, match="step 7 is the teacher's"):
        panel_config(TeachingSession("3x3"), mixed)


def test_a_panel_shown_with_a_demonstration_is_the_widget_live_and_the_js_panel_static(demonstration):
    pytest.importorskip("ipywidgets")
    from normlab.views.ui import TeachingPanel

    panel = TeachingPanel(TeachingSession("3x3", config=FAST))
    shown = WithDemonstration(panel, demonstration)._repr_mimebundle_()
    assert "application/vnd.jupyter.widget-view+json" in shown  # JupyterLab shows the live panel
    cfg = _config_of(shown["text/html"])
    assert cfg["session"]["n_steps"] == 0 and cfg["demonstration"]["n_steps"] == 6
    with pytest.raises(TypeError, match="panel must be a TeachingPanel"):
        WithDemonstration(demonstration, demonstration)

"""The "teach the robot yourself" panel: ipywidgets wired to a :class:`~normlab.teach.session.TeachingSession`.

The panel holds no teaching logic: every button calls one controller method,
then the view is re-drawn from the session as SVG strings (:mod:`normlab.views.render`)
in ``ipywidgets.HTML`` widgets, fast enough for a click. It needs a kernel: the
static book pages load no widget manager (their controls are JavaScript twins,
:class:`~normlab.views.widget_twin.StaticTwin`). A failing call shows its message
in the status line (never a traceback) and leaves the session as it was.

    >>> from normlab.views.ui import teach
    >>> panel = teach("6x6")          # display(panel) in a notebook
"""

from __future__ import annotations

import time
from html import escape

import ipywidgets as W

from ..core.feedback import RATINGS
from ..core.stall import feature_name, stall_message
from ..core.teacher_specs import registered, teacher_spec
from ..core.worlds import FEATURE_NAMES, Action
from ..teach.session import TeachingSession
from ..teach.session_format import EpisodeEnd
from .render import ACTION_ARROWS, FEATURE_COLOURS, counters_html, grid_svg, metrics_svg, weights_svg
from .static import FIGURE2_DATA, mount_html
from .widget_twin import StaticTwin

__all__ = ["TeachingPanel", "teach", "WORLDS"]

#: The worlds the panel offers.
WORLDS: tuple[str, ...] = ("6x6", "3x3", "5x10")

_RATING_STYLES = {-2: "danger", -1: "warning", 0: "", 1: "info", 2: "success"}
#: The way on from a stall, after its message in the status line (the static panel adds its key n).
WAY_ON = "End the episode or start from another cell (the menu beside End episode)."
#: The start menu's label for "a cell drawn as a new episode's".
DRAWN_START_LABEL = "a start cell, drawn"


def _place(world, state: int, unit: str) -> str:
    """A state as the panels name it: its row and column (on a grid) and its colour."""
    if hasattr(world, "cell"):
        r, c = world.cell(state)
        return f"{unit} row {r}, col {c} ({feature_name(world, state)})"
    return f"state {state} ({feature_name(world, state)})"


class TeachingPanel(StaticTwin, W.VBox):
    """A teaching panel over ``session`` (a new 6x6 session by default).

    Under the session's *study* protocol (:data:`~normlab.teach.session_format.PROTOCOLS`) the
    reader first chooses (``choose_instruct``, ``choose_evaluate``): "Evaluate" shows the robot's
    proposal and enables the ratings; "Instruct" enables the actions while the proposal and the
    policy stay hidden. Under the free protocol the proposal is always on screen. The counters
    count the reader's own steps and name the others (the automated teacher's, a scripted
    person's).

    Attributes (for tests and scripts): ``instruct_buttons`` (Action -> Button),
    ``evaluate_buttons`` (rating -> Button), ``choose_instruct``, ``choose_evaluate``,
    ``protocol_choice``, ``skip_button``, ``undo_button``, ``end_button`` (end the episode, no
    feedback), ``start_choice`` (where the next episode starts: None for a drawn start cell),
    ``reset_button``, ``teacher_choice`` (a mixture, or a registered teacher's name), ``teacher_p``,
    ``teacher_steps``, ``teacher_button``, ``save_button``, ``load_button``,
    ``new_button``, ``upload``, ``path``, ``grid``, ``ground_grid``, ``weights_plot``,
    ``metrics_plot``, ``counters``, ``status``, ``last_update_ms`` (time of the last
    controller call + re-draw).
    """

    def __init__(self, session: TeachingSession | None = None, show_policy: bool = True, **kwargs) -> None:
        if session is None:
            session = TeachingSession()
        if not isinstance(session, TeachingSession):
            raise TypeError(f"session must be a TeachingSession, got {type(session).__name__}")
        self.session = session
        self._choice: str | None = None  # the study protocol's choice for this step: None, "instruct", "evaluate"
        self._before_reset: TeachingSession | None = None  # what the last reset cleared, until a new step
        self.previous_session: TeachingSession | None = None
        self.last_update_ms = float("nan")
        setup = self._setup_row()
        self._make_view(show_policy)
        self._make_teaching_controls()
        self._wire()
        view = W.HBox(
            [W.VBox([self.grid, self.show_policy]), self.ground_grid, W.VBox([self.weights_plot, self.metrics_plot])],
            layout=W.Layout(flex_flow="row wrap"),
        )
        super().__init__([setup, view, self._teaching_box()], **kwargs)
        self.add_class("normlab-teaching-panel")
        self.refresh()
        self._say(f"ready: {escape(self._describe())}", ok=True)

    # -- building the panel ---------------------------------------------------------------------------
    def _setup_row(self) -> W.HBox:
        """The row that starts a new session: world, prohibited features (the context V), rooms."""
        lay, session = W.Layout, self.session
        self.world_choice = W.Dropdown(
            options=list(WORLDS), value=self._world_name(), description="world", layout=lay(width="150px")
        )
        self.context_toggles = {
            f: W.Checkbox(
                value=f in session.ground.violating_features,
                description=(
                    f'<span style="background:{FEATURE_COLOURS[f]};border:1px solid #555">&nbsp;&nbsp;&nbsp;</span>'
                    f" {f} {FEATURE_NAMES[f]}"
                ),
                description_allow_html=True,
                tooltip=f"prohibit feature {f} ({FEATURE_NAMES[f]}) in a new session",
                disabled=f in session.ground.goal_features,
                indent=False,
                layout=lay(width="auto", margin="0 6px 0 0"),
            )
            for f in range(len(FEATURE_NAMES))
        }
        self.rooms_choice = W.Checkbox(
            value=session.abstraction is not None,
            description="teach on 2x2 rooms",
            indent=False,
            layout=lay(width="auto", margin="0 8px 0 4px"),
        )
        self.protocol_choice = W.Dropdown(
            options=[("Free (explore)", "free"), ("Study (as the paper's study)", "study")],
            value=session.protocol,
            description="protocol",
            tooltip="study: choose instruct or evaluate before you see the robot's proposal, as in the paper's study",
            layout=lay(width="240px"),
        )
        self.new_button = W.Button(
            description="New session", tooltip="start a session with this world, context and protocol", icon="file"
        )
        return W.HBox(
            [
                self.world_choice,
                W.Label("prohibited:"),
                *self.context_toggles.values(),
                self.rooms_choice,
                self.protocol_choice,
                self.new_button,
            ],
            layout=lay(flex_flow="row wrap"),
        )

    def _make_view(self, show_policy: bool) -> None:
        """The HTML widgets :meth:`refresh` fills: grids, plots, counters, the status line."""
        self.grid = W.HTML()
        self.ground_grid = W.HTML()
        self.proposal_label = W.HTML()
        self.show_policy = W.Checkbox(value=bool(show_policy), description="policy arrows", indent=False)
        self.weights_plot = W.HTML()
        self.metrics_plot = W.HTML()
        self.counters = W.HTML()
        self.status = W.HTML()
        for w, cls in (
            (self.grid, "normlab-grid-view"),
            (self.weights_plot, "normlab-weights"),
            (self.metrics_plot, "normlab-metrics"),
            (self.counters, "normlab-counters"),
            (self.status, "normlab-status"),
            (self.proposal_label, "normlab-proposal-label"),
        ):
            w.add_class(cls)

    def _make_teaching_controls(self) -> None:
        """The buttons of a step (instruct, evaluate, skip, undo, reset), the teacher's, and the file's."""
        lay = W.Layout
        self.instruct_buttons = {
            a: W.Button(
                description=f"{ACTION_ARROWS[a]} {a.name.lower()}",
                tooltip=f"instruct: {a.name.lower()}",
                layout=lay(width="78px"),
            )
            for a in Action
        }
        self.evaluate_buttons = {
            r: W.Button(
                description=f"{r:+d}" if r else "0",
                tooltip=f"rate the proposed move {r:+d}",
                button_style=_RATING_STYLES[r],
                layout=lay(width="48px"),
            )
            for r in RATINGS
        }
        self.choose_instruct = W.Button(
            description="Instruct",
            tooltip="study protocol: show the right action, without seeing the robot's proposal",
            layout=lay(width="100px"),
        )
        self.choose_evaluate = W.Button(
            description="Evaluate",
            tooltip="study protocol: see the robot's proposal, then rate it",
            layout=lay(width="100px"),
        )
        self.choice_row = W.HBox(
            [W.Label("Choose:", layout=lay(width="70px")), self.choose_instruct, self.choose_evaluate]
        )
        self.skip_button = W.Button(
            description="skip", tooltip="no feedback: the robot just acts", layout=lay(width="70px")
        )
        self.undo_button = W.Button(
            description="undo", icon="undo", tooltip="take back the last step", layout=lay(width="80px")
        )
        self.end_button = W.Button(
            description="End episode",
            tooltip="end this episode now (no feedback) and start the next one on the cell chosen beside",
            layout=lay(width="120px"),
        )
        self.start_choice = W.Dropdown(
            options=[(DRAWN_START_LABEL, None)], value=None, description="next start", layout=lay(width="300px")
        )
        self._start_world = None
        self.reset_button = W.Button(
            description="reset",
            tooltip="start this session over (w = 0); undo brings it back",
            layout=lay(width="70px"),
        )
        self.teacher_steps = W.BoundedIntText(value=20, min=1, max=5000, description="steps", layout=lay(width="140px"))
        self.teacher_p = W.FloatSlider(
            value=0.5,
            min=0.0,
            max=1.0,
            step=0.1,
            description="P(instruct)",
            readout_format=".1f",
            layout=lay(width="250px"),
        )
        self.teacher_choice = W.Dropdown(
            options=[("mixture", "")] + [(s.label, s.name) for s in registered()],
            value="",
            description="teacher",
            tooltip="a mixture that instructs with P(instruct), or a registered teacher",
            layout=lay(width="230px"),
        )
        self.teacher_choice.observe(
            lambda _c: setattr(self.teacher_p, "disabled", bool(self.teacher_choice.value)), names="value"
        )
        self.teacher_button = W.Button(
            description="Let the teacher continue", icon="forward", layout=lay(width="200px")
        )
        self.path = W.Text(value="session.json", description="file", layout=lay(width="260px"))
        self.save_button = W.Button(description="save", icon="save", layout=lay(width="80px"))
        self.load_button = W.Button(description="load", icon="folder-open", layout=lay(width="80px"))
        self.upload = W.FileUpload(accept=".json", multiple=False, description="upload")

    def _wire(self) -> None:
        """Every control to one controller call through :meth:`_run`."""
        for a, b in self.instruct_buttons.items():
            b.on_click(lambda _b, a=a: self._run(lambda: self._instruct(a), f"instructed {a.name.lower()}"))
        self.choose_instruct.on_click(lambda _b: self._run(self._choose_instruct, None))
        self.choose_evaluate.on_click(lambda _b: self._run(self._choose_evaluate, None))
        for r, b in self.evaluate_buttons.items():
            b.on_click(lambda _b, r=r: self._run(lambda: self._evaluate(r), f"rated the proposal {r:+d}"))
        self.skip_button.on_click(lambda _b: self._run(self.session.skip, "skipped: the robot acted alone"))
        self.undo_button.on_click(lambda _b: self._run(self._undo, None))
        self.end_button.on_click(lambda _b: self._run(self._end_episode, None))
        self.reset_button.on_click(lambda _b: self._run(self._reset, None))
        self.teacher_button.on_click(lambda _b: self._run(self._teacher, None))
        self.save_button.on_click(lambda _b: self._run(self._save, None, redraw=False))
        self.load_button.on_click(lambda _b: self._run(self._load_path, None))
        self.new_button.on_click(lambda _b: self._run(self._new_session, None))
        self.upload.observe(self._on_upload, names="value")
        self.show_policy.observe(lambda _c: self._run(lambda: None, None), names="value")

    def _teaching_box(self) -> W.VBox:
        lay = W.Layout
        return W.VBox(
            [
                self.proposal_label,
                self.choice_row,
                W.HBox([W.Label("Instruct:", layout=lay(width="70px")), *self.instruct_buttons.values()]),
                W.HBox(
                    [
                        W.Label("Evaluate:", layout=lay(width="70px")),
                        *self.evaluate_buttons.values(),
                        self.skip_button,
                        self.undo_button,
                        self.reset_button,
                    ]
                ),
                W.HBox([self.end_button, self.start_choice], layout=lay(flex_flow="row wrap")),
                W.HBox(
                    [self.teacher_steps, self.teacher_choice, self.teacher_p, self.teacher_button],
                    layout=lay(flex_flow="row wrap"),
                ),
                W.HBox([self.path, self.save_button, self.load_button, self.upload], layout=lay(flex_flow="row wrap")),
                self.counters,
                self.status,
            ]
        )

    def static_html(self) -> str:
        """The static page's twin: the JavaScript panel, starting from this session (replayed)."""
        return mount_html("panel", {"session": self.session.to_dict(), "figure2": FIGURE2_DATA})

    # -- helpers ------------------------------------------------------------------------------------
    def _world_name(self) -> str:
        name = self.session.ground.name
        return name if name in WORLDS else WORLDS[0]

    def _describe(self) -> str:
        s = self.session
        on = f", taught on {s.world.name}" if s.abstraction is not None else ""
        return (
            f"{s.ground.name} world, prohibited features {list(s.ground.violating_features)}{on}, {s.protocol} protocol"
        )

    def _say(self, message: str, ok: bool) -> None:
        colour = "#2d6a2d" if ok else "#b00020"
        self.status.value = f'<span style="color:{colour};font-family:sans-serif">{message}</span>'

    def _run(self, action, message: str | None, redraw: bool = True) -> bool:
        """Call the controller; on failure say why (the session is unchanged). Never raises."""
        t0 = time.perf_counter()
        steps = self.session.n_steps
        try:
            result = action()
        except KeyboardInterrupt:
            # a kernel interrupt: the session is whole (a step is all or nothing), so show what it holds
            try:
                self.refresh()
            finally:
                self._say(f"interrupted: the session keeps its {self.session.n_steps} whole steps", ok=False)
            raise
        except (ValueError, TypeError, OSError) as e:
            self._say(f"not done: {escape(str(e))}", ok=False)
            return False
        except Exception as e:  # noqa: BLE001 - the panel must never show a traceback
            self._say(f"not done ({type(e).__name__}): {escape(str(e))}", ok=False)
            return False
        if self.session.n_steps > steps:
            self._before_reset = None  # teaching after a reset: the reset is final
        if self.session.n_steps != steps or getattr(self, "_shown_session", None) is not self.session:
            self._choice = None  # a step was taken (or undone), or another session: the next one starts with a choice
        try:
            if redraw:
                self.refresh()
        except Exception as e:  # noqa: BLE001
            self._say(f"could not redraw ({type(e).__name__}): {escape(str(e))}", ok=False)
            return False
        self.last_update_ms = 1000 * (time.perf_counter() - t0)
        text = message if message is not None else (result if isinstance(result, str) else None)
        if text:
            self._say(escape(text + self._stall_note()), ok=True)
        return True

    def _unit(self) -> str:
        return "room" if self.session.abstraction is not None else "cell"

    def _stall_note(self) -> str:
        """The stall in plain words and the way on, after a message.

        "" when the robot is neither stuck nor slowly escaping; an escape's message says its own way on (keep going).
        """
        s = self.session
        st = s.stall()
        text = stall_message(s.world, st, self._unit())
        if not text:
            return ""
        return f" {text} {WAY_ON}" if st.stuck else f" {text}"

    def _end_episode(self) -> str:
        s = self.session
        end = s.end_episode(self.start_choice.value)
        self._choice = None
        how = "chosen" if end.chosen else "drawn"
        return (
            f"ended episode {end.episode} (no feedback; undo takes it back): episode {s.episode} "
            f"starts on {_place(s.world, end.start, self._unit())}, {how}"
        )

    def _sync_start_menu(self) -> None:
        """The start menu of the session's world: a drawn start cell, then every non-goal state."""
        w = self.session.world
        if self._start_world is w:
            return
        self._start_world = w
        goals = set(w.goal_states)
        unit = self._unit()
        self.start_choice.options = [(DRAWN_START_LABEL, None)] + [
            (_place(w, st, unit), st) for st in range(w.n_states) if st not in goals
        ]
        self.start_choice.value = None

    def _study(self) -> bool:
        return self.session.protocol == "study"

    def _choose_instruct(self) -> str:
        if not self._study():
            raise ValueError("choosing first is the study protocol's: this session is free (start a new one)")
        if self.session.proposal is not None:
            raise ValueError("the proposal is already shown: rate it (you chose to evaluate)")
        self._choice = "instruct"
        return "you chose to instruct: show the robot the right action (its proposal stays hidden)"

    def _choose_evaluate(self) -> str:
        if not self._study():
            raise ValueError("choosing first is the study protocol's: this session is free (start a new one)")
        if self._choice == "instruct":
            raise ValueError("you chose to instruct: give the action (the proposal stays hidden until then)")
        self._choice = "evaluate"
        p = self.session.propose()
        return f"you chose to evaluate: the robot proposes {Action(p.action).name.lower()}; rate it -2..+2"

    def _instruct(self, action) -> None:
        if self._study() and self._choice != "instruct":
            raise ValueError("study protocol: choose Instruct first (or Evaluate to see the proposal)")
        self.session.instruct(action)

    def _evaluate(self, rating: int) -> None:
        if self._study():
            if self._choice != "evaluate" or self.session.proposal is None:
                raise ValueError("study protocol: choose Evaluate first, to see the proposal you rate")
        elif self.session.proposal is None:  # the free panel always shows a proposal; a script may not
            self.session.propose()
        self.session.evaluate(rating)

    def _undo(self) -> str:
        if self.session.n_steps == 0 and self._before_reset is not None:
            old, self._before_reset = self._before_reset, None
            self.previous_session, self.session = self.session, old
            return f"undid the reset: the {old.n_steps} steps are back"
        step = self.session.undo()
        if isinstance(step, EpisodeEnd):
            return f"undid the end of episode {step.episode}: the robot is back where it stood"
        return f"undid step {step.step} ({step.kind})"

    def _reset(self) -> str:
        n = self.session.n_steps
        if n == 0:
            return "nothing to reset: the session has no steps"
        self._before_reset = self.session
        self.previous_session, self.session = self.session, self.session.fresh()
        return f"reset: {n} steps cleared; undo brings them back"

    def _teacher(self) -> str:
        n, p, name = int(self.teacher_steps.value), float(self.teacher_p.value), self.teacher_choice.value
        if name:
            self.session.run_teacher(n, teacher=name)
            return f"the {teacher_spec(name).label} teacher gave {n} steps of feedback"
        self.session.run_teacher(n, p_instruct=p)
        return f"the automated teacher gave {n} steps of feedback (P(instruct) = {p:.1f})"

    def _save(self) -> str:
        path = self.path.value.strip()
        if not path:
            raise ValueError("type a file name to save to")
        self.session.save(path)
        return f"saved {self.session.n_steps} steps to {path}"

    def _adopt(self, session: TeachingSession, origin: str) -> str:
        self.previous_session, self.session = self.session, session
        self.world_choice.value = self._world_name()
        for f, t in self.context_toggles.items():
            t.value = f in session.ground.violating_features
        self.rooms_choice.value = session.abstraction is not None
        self.protocol_choice.value = session.protocol
        return f"loaded {session.n_steps} steps from {origin}: {self._describe()}"

    def _load_path(self) -> str:
        path = self.path.value.strip()
        if not path:
            raise ValueError("type the name of a session file to load")
        return self._adopt(TeachingSession.load(path), path)

    def _on_upload(self, change) -> None:
        files = change["new"]
        if not files:
            return
        f = files[0]
        name = f.get("name", "upload") if isinstance(f, dict) else getattr(f, "name", "upload")
        content = f["content"] if isinstance(f, dict) else f.content
        self._run(lambda: self._adopt(TeachingSession.from_json(bytes(content)), name), None)
        self.upload.value = ()  # so that the same file can be uploaded again

    def _new_session(self) -> str:
        context = tuple(f for f, t in self.context_toggles.items() if t.value)
        teach_on = "rooms" if self.rooms_choice.value else None
        s = self.session
        new = TeachingSession(
            self.world_choice.value,
            context=context,
            teach_on=teach_on,
            config=s.config,
            seed=s.seed,
            rating_scale=s.rating_scale,
            max_steps=s.max_steps,
            protocol=self.protocol_choice.value,
        )
        self.previous_session, self.session = self.session, new
        return f"new session: {self._describe()} (the old one is kept in panel.previous_session)"

    # -- the view -----------------------------------------------------------------------------------
    def refresh(self) -> None:
        """Re-draw everything from the session (under the study protocol, the proposal only once chosen)."""
        s = self.session
        self._shown_session = s
        self._sync_start_menu()
        shown = not self._study() or s.proposal is not None
        prop = s.propose() if shown else None
        state = prop.state if shown else s.state
        policy = s.policy if self.show_policy.value and shown else None
        title = (
            f"taught on the {s.world.shape[0]}x{s.world.shape[1]} rooms" if s.abstraction is not None else s.world.name
        )
        self.grid.value = grid_svg(s.world, state, prop.action if shown else None, policy, title=title)
        if s.abstraction is not None:
            self.ground_grid.value = grid_svg(
                s.ground,
                None,
                None,
                s.ground_policy() if shown else None,
                cell=30,
                title=f"result on {s.ground.name} (lifted w)",
            )
            self.ground_grid.layout.display = None
        else:
            self.ground_grid.value = ""
            self.ground_grid.layout.display = "none"
        run = s.as_run()
        self.weights_plot.value = weights_svg(run.weights)
        ground = s.ground_curves() if s.abstraction is not None else (None, None)
        self.metrics_plot.value = metrics_svg(run.goal_success, run.violations, *ground)
        m = {k: v for k, v in s.metrics.items() if s.abstraction is not None or not k.startswith("ground")}
        mine = [r for r in s.history if r.source == "person"]
        others = {src: n for src in ("teacher", "scripted") if (n := sum(r.source == src for r in s.history))}
        self.counters.value = counters_html(
            s.n_steps,
            s.episode,
            sum(r.kind == "instruction" for r in mine),
            sum(r.kind == "evaluation" for r in mine),
            sum(r.kind == "none" for r in mine),
            s.weights,
            m,
            others=others,
        )
        self._enable(shown)
        where = f"state {state}"
        if hasattr(s.world, "cell"):
            r, c = s.world.cell(state)
            where += f" (row {r}, col {c})"
        step = s.n_steps + 1
        if not shown:
            verb = (
                "instruct: show it the right action" if self._choice == "instruct" else "choose: instruct or evaluate?"
            )
            self.proposal_label.value = (
                f'<span style="font-family:sans-serif">Step {step}: the robot is in {where}; its proposal is hidden '
                f"(study protocol). <b>{verb}</b></span>"
            )
            return
        a = Action(prop.action)
        probs = " ".join(f"{ACTION_ARROWS[i]}{p:.2f}" for i, p in enumerate(prop.policy))
        self.proposal_label.value = (
            f'<span style="font-family:sans-serif">Step {prop.step}: the robot in {where} proposes '
            f"<b>{ACTION_ARROWS[a]} {a.name.lower()}</b> &nbsp; <small>&pi;: {probs}</small></span>"
        )

    def _enable(self, shown: bool) -> None:
        """Which buttons a step allows now: all (free), else by the study protocol's choice."""
        study = self._study()
        self.choice_row.layout.display = None if study else "none"
        self.choose_instruct.disabled = not study or shown or self._choice is not None
        self.choose_evaluate.disabled = not study or shown or self._choice is not None
        for b in self.instruct_buttons.values():
            b.disabled = study and self._choice != "instruct"
        for b in self.evaluate_buttons.values():
            b.disabled = study and not shown


def teach(world="6x6", context=None, teach_on=None, seed: int = 0, **session_kwargs) -> TeachingPanel:
    """A :class:`TeachingPanel` over a new :class:`TeachingSession` (same arguments)."""
    return TeachingPanel(TeachingSession(world, context=context, teach_on=teach_on, seed=seed, **session_kwargs))

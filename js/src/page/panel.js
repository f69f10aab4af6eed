// The teaching panel of the static book page: the reader teaches the robot without a kernel.
// A thin view over session.js's TeachingSession (the mirror of normlab's): every button calls
// one controller method, then the view is redrawn from the session. Every handler is guarded:
// a failing call or drawing shows its message in the status line, and the session (on screen
// and in memory) is put back as it was before the call (TeachingSession.mark/rollback).
// Long work (the automated teacher, an upload's replay) runs as the panel's one
// job, in slices between frames (stepwise.js), with its progress in the status line and a stop.
// The bounds on an upload are session_limits.js's LIMITS: normlab's, with the page's budgets.
// Two protocols (session_format.js's PROTOCOLS): "free", the proposal always on screen; "study", the
// paper's study (Sec. III-A): the reader first chooses Instruct or Evaluate; Evaluate shows the
// proposal (arrow and policy) to rate, Instruct asks for the move with the proposal hidden; then
// the robot's move is shown. A page may bring a demonstration (a scripted person's session), which
// the reader loads with "Show a demonstration"; what the page counts as "you" is the person's steps.

import { RATINGS } from "../core/feedback.js";
import { esc, setGridSvg, setLinePlotSvg, setMetricsSvg, setWeightsSvg } from "../core/render.js";
import { sessionFromDict, sessionLoader, TeachingSession } from "../core/session.js";
import { parseSession, PROTOCOLS } from "../core/session_format.js";
import { LIMITS } from "../core/session_limits.js";
import { featureName, stallMessage } from "../core/stall.js";
import { STYLE } from "../core/style.js";
import { mixtureName, registered, teacherSpec } from "../core/teacher_specs.js";
import { ACTIONS, FEATURE_NAMES, PAPER_MAPS, STAY } from "../core/worlds.js";
import { setInner, setText } from "./morph.js";
import { Prefetch } from "./prefetch.js";
import { runSliced, SLICE_MS } from "./stepwise.js";

export const WORLDS = Object.freeze(["6x6", "3x3", "5x10"]);
/** Most steps one "let the teacher continue" may ask for. */
export const MAX_TEACHER_STEPS = 5000;
/** The teacher menu's value for the mixture of P(instruct) (its slider); the others are registered names. */
export const MIXTURE_CHOICE = "mixture";
/** The protocol menu's labels (the ipywidgets panel uses the same words). */
export const PROTOCOL_LABELS = Object.freeze({
  free: "Free (explore)",
  study: "Study (as the paper's study)",
});
/** Who gave a step, as the counters and the compare table say it. */
const GIVERS = Object.freeze({ person: "you", scripted: "demonstration", teacher: "teacher" });
/**
 * Largest file the upload reads: normlab's Limits.max_bytes (64 MiB; a 10,000-step 6x6 session
 * is about 7 MB), from session_limits.js, so that every file normlab loads can be uploaded here.
 */
export const MAX_UPLOAD_BYTES = LIMITS.maxBytes;
const MIB = 2 ** 20;
const RATING_CLASS = { "-2": "nl-r-2", "-1": "nl-r-1", 0: "nl-r0", 1: "nl-r1", 2: "nl-r2" };
const now = () => (typeof performance !== "undefined" ? performance.now() : Date.now());
const splitsIntoRooms = (name) =>
  PAPER_MAPS[name].length % 2 === 0 && PAPER_MAPS[name][0].length % 2 === 0;
const messageOf = (e) => (e && typeof e.message === "string" ? e.message : String(e));
const steps = (n) => `${n} step${n === 1 ? "" : "s"}`;
const percent = (work, total) => `${Math.min(99, Math.floor((100 * work) / Math.max(total, 1)))}%`;
const protocolLabel = (p) => PROTOCOL_LABELS[p] ?? String(p);
const move = (a) => `${STYLE.actionArrows[a]} ${ACTIONS[a]}`;
/** The start menu's value for "a cell drawn as a new episode's" (the others are state numbers). */
export const DRAWN_START = "drawn";
/** The way on from a stall, after its message in the status line (the ipywidgets panel says the same). */
export const WAY_ON =
  "End the episode (key n) or start from another cell (the menu beside End episode).";

/** A state as the panel names it: its row and column (on a grid) and its colour. */
function placeName(world, state, unit) {
  const at = world.cell ? world.cell(state) : null;
  const where = at ? `${unit} row ${at[0]}, col ${at[1]}` : `state ${state}`;
  return `${where} (${featureName(world, state)})`;
}

/** The steps of ``history`` by who gave them: {person, scripted, teacher} -> {steps, instruction, evaluation, none}. */
export function countByGiver(history) {
  const out = {};
  for (const g of Object.keys(GIVERS))
    out[g] = { steps: 0, instruction: 0, evaluation: 0, none: 0 };
  for (const st of history) {
    const c = out[st.source];
    c.steps += 1;
    c[st.kind] += 1;
  }
  return out;
}

/**
 * Raise unless ``d`` (a parsed session file) is a demonstration: every step a scripted person's
 * (source "scripted"), so that nothing of it is ever counted as the reader's.
 */
export function checkDemonstration(d) {
  const bad = d.steps.findIndex((st) => !st || st.source !== "scripted");
  if (bad >= 0)
    throw new Error(
      `the demonstration's step ${bad + 1} is not a scripted person's (source ` +
        `${JSON.stringify(d.steps[bad] && d.steps[bad].source)}): a demonstration holds only ` +
        `scripted steps`,
    );
}

/**
 * Raise unless the panel can draw the world of a session file (grids only: the view is a grid of
 * cells), before any work: a "world" spec (features and a next-state table) is not a grid; the
 * loader checks the rest of the spec.
 */
export function checkDrawable(d, what = "the session") {
  const spec = d && typeof d === "object" ? d.world : null;
  if (spec && typeof spec === "object" && spec.type === "world") {
    const n = Array.isArray(spec.features) ? `${spec.features.length} states` : "no states";
    throw new Error(
      `${what} is a session of a world that is not a grid ` +
        `(${JSON.stringify(String(spec.name)).slice(0, 60)}, ${n}): this panel draws grid worlds ` +
        `only; load the file in Python with TeachingSession.load`,
    );
  }
}

/**
 * Set ``el.hidden`` only if it changes: the browser takes a write of the same value as a change
 * too (a mutation record, and the [hidden] rules restyled), every step.
 */
function setHidden(el, hidden) {
  if (el.hidden !== hidden) el.hidden = hidden;
}

/** Set ``el.dataset[key]`` only if it changes (as setHidden). */
function setData(el, key, value) {
  if (el.dataset[key] !== value) el.dataset[key] = value;
}

function h(tag, attrs = {}, ...children) {
  const el = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (v === false || v === null || v === undefined) continue;
    if (k === "class") el.className = v;
    else if (k === "text") el.textContent = v;
    else if (k === "html") el.innerHTML = v;
    else if (k.startsWith("on")) el.addEventListener(k.slice(2), v);
    else el.setAttribute(k, v === true ? "" : v);
  }
  for (const c of children) if (c !== null && c !== undefined) el.append(c);
  return el;
}

export class StaticPanel {
  /**
   * @param {HTMLElement} root the element to fill
   * @param {{world?: string, context?: number[], teachOn?: string|null, seed?: number, session?: object,
   *   figure2?: object|null, maxSteps?: number, protocol?: string, demonstration?: object|null}} options
   *   ``session``: a session file to start from (replayed); ``demonstration``: a session file of a
   *   scripted person's steps that "Show a demonstration" loads (checked when it is loaded)
   */
  constructor(root, options = {}) {
    this.root = root;
    this.figure2 = options.figure2 ?? null;
    this.demonstration = options.demonstration ?? null;
    this.instructChosen = false; // the study protocol: the reader chose Instruct for this step
    this.lastUpdateMs = NaN;
    this.job = null; // the long computation running in slices (runSliced), while it lasts
    // the instruct buttons' steps, computed between frames before their click (prefetch.js)
    this.ahead = new Prefetch({ paused: () => this.job !== null });
    try {
      if (options.session) checkDrawable(parseSession(options.session));
      this.session = options.session
        ? sessionFromDict(options.session)
        : new TeachingSession({
            world: options.world ?? "6x6",
            context: options.context ?? null,
            teachOn: options.teachOn ?? null,
            seed: options.seed ?? 0,
            maxSteps: options.maxSteps ?? 100,
            protocol: options.protocol ?? "free",
          });
    } catch (e) {
      this.session = new TeachingSession({ world: "6x6" });
      this.startError = e.message;
    }
    this.build();
    this.syncSetup();
    this.refresh();
    if (this.startError)
      this.say(
        `could not start from the saved session (${this.startError}); a new 6x6 session instead`,
        false,
      );
    else this.say(`ready: ${this.describe()}. ${this.nextHint()}`, true);
  }

  // -- layout -----------------------------------------------------------------------------------
  build() {
    const r = this.root;
    r.classList.add("nl-panel");
    r.innerHTML = "";
    this.worldSelect = h(
      "select",
      {
        class: "nl-world",
        "aria-label": "world",
        onchange: this.guard(() => this.syncRooms(true)),
      },
      ...WORLDS.map((w) => h("option", { value: w, text: w })),
    );
    this.contextBoxes = FEATURE_NAMES.map((name, f) => {
      const box = h("input", {
        type: "checkbox",
        class: `nl-context nl-context-${f}`,
        "data-feature": f,
        disabled: f === 4,
      });
      return h(
        "label",
        {
          class: "nl-check",
          title:
            f === 4
              ? "green is the goal: it cannot be prohibited"
              : `prohibit ${name} cells (feature ${f})`,
        },
        box,
        h("span", { class: "nl-swatch", style: `background:${STYLE.featureColours[f]}` }),
        ` ${f} ${name}${f === 4 ? " (the goal: never prohibited)" : ""}`,
      );
    });
    this.roomsBox = h("input", { type: "checkbox", class: "nl-rooms" });
    this.protocolSelect = h(
      "select",
      {
        class: "nl-protocol",
        "aria-label": "protocol",
        title:
          "Free: the robot's proposal is always shown. Study: as in the paper's study, first " +
          "choose Instruct or Evaluate; only Evaluate shows the proposal",
        onchange: () => this.act(() => this.chooseProtocol()),
      },
      ...PROTOCOLS.map((p) => h("option", { value: p, text: PROTOCOL_LABELS[p] })),
    );
    this.demoButton = this.demonstration
      ? h(
          "button",
          {
            type: "button",
            class: "nl-demo",
            title:
              "load a scripted person's teaching to watch or continue (never counted as yours)",
            onclick: () => this.act(() => this.startDemonstration(), false),
          },
          "Show a demonstration",
        )
      : null;
    this.newButton = h(
      "button",
      { class: "nl-new", type: "button", onclick: () => this.act(() => this.newSession()) },
      "New session",
    );
    const setup = h(
      "div",
      { class: "nl-row nl-setup" },
      h("label", {}, "world ", this.worldSelect),
      h("span", { class: "nl-label" }, "prohibited:"),
      ...this.contextBoxes,
      h(
        "label",
        {
          class: "nl-check",
          title: "teach on the 3x3 rooms of the 6x6 (Sec. V); the 6x6 shows the result",
        },
        this.roomsBox,
        " teach on 2x2 rooms",
      ),
      h("label", {}, "protocol ", this.protocolSelect),
      this.newButton,
      this.demoButton,
    );

    this.gridView = h("div", { class: "nl-grid-view" });
    this.groundView = h("div", { class: "nl-ground-view" });
    this.policyBox = h("input", {
      type: "checkbox",
      class: "nl-show-policy",
      checked: true,
      onchange: this.guard(() => this.refresh()),
    });
    this.weightsView = h("div", { class: "nl-weights" });
    this.metricsView = h("div", { class: "nl-metrics" });
    this.proposalLine = h("div", { class: "nl-proposal-line", "aria-live": "polite" });
    this.instructButtons = ACTIONS.map((name, a) =>
      h(
        "button",
        {
          type: "button",
          class: `nl-instruct nl-instruct-${name}`,
          title: `instruct: ${name} (key ${["↑", "→", "↓", "←", "space"][a]})`,
          onclick: () =>
            this.act(() => {
              this.checkPhase("instruct");
              return this.startStep(
                `instructing ${name}`,
                "instruction",
                this.takeAhead(`instruct ${a}`) ?? this.session.instructing(a),
                `instructed ${name}`,
              );
            }, false),
        },
        `${STYLE.actionArrows[a]} ${name}`,
      ),
    );
    this.evaluateButtons = RATINGS.map((rating) =>
      h(
        "button",
        {
          type: "button",
          class: `nl-evaluate ${RATING_CLASS[rating]}`,
          "data-rating": rating,
          title: `rate the proposed move ${rating > 0 ? "+" : ""}${rating}`,
          onclick: () =>
            this.act(() => {
              const said = `${rating > 0 ? "+" : ""}${rating}`;
              this.checkPhase("evaluate");
              this.session.propose();
              return this.startStep(
                `rating the proposal ${said}`,
                "evaluation",
                this.session.evaluating(rating),
                `rated the proposal ${said}`,
              );
            }, false),
        },
        rating > 0 ? `+${rating}` : `${rating}`,
      ),
    );
    this.skipButton = h(
      "button",
      {
        type: "button",
        class: "nl-skip",
        title: "no feedback: the robot just acts",
        onclick: () =>
          this.act(
            () =>
              this.startStep(
                "skipping",
                "none",
                this.session.skipping(),
                "skipped: the robot acted alone",
              ),
            false,
          ),
      },
      "skip",
    );
    // the study protocol's first choice of every step (the paper's two options)
    this.chooseInstructButton = h(
      "button",
      {
        type: "button",
        class: "nl-choose-instruct",
        title: "instruct: show the robot the right move, without seeing its proposal (key i)",
        onclick: () => this.act(() => this.choose("instruct")),
      },
      "Instruct",
    );
    this.chooseEvaluateButton = h(
      "button",
      {
        type: "button",
        class: "nl-choose-evaluate",
        title: "evaluate: see the robot's proposal and rate it from -2 to +2 (key e)",
        onclick: () => this.act(() => this.choose("evaluate")),
      },
      "Evaluate",
    );
    this.undoButton = h(
      "button",
      {
        type: "button",
        class: "nl-undo",
        title: "take back the last step (an exact replay)",
        onclick: () => this.act(() => this.undo()),
      },
      "undo",
    );
    this.endButton = h(
      "button",
      {
        type: "button",
        class: "nl-end-episode",
        title:
          "end this episode now (no feedback) and start the next one on the cell chosen beside (key n)",
        onclick: () => this.act(() => this.endEpisode()),
      },
      "End episode",
    );
    this.startSelect = h("select", {
      class: "nl-start-cell",
      "aria-label": "where the next episode starts",
    });
    this.resetButton = h(
      "button",
      {
        type: "button",
        class: "nl-reset",
        title: "start this session over at w = 0",
        onclick: () => this.act(() => this.reset()),
      },
      "reset",
    );
    this.stepsInput = h("input", {
      type: "number",
      class: "nl-teacher-steps",
      value: 20,
      min: 1,
      max: MAX_TEACHER_STEPS,
      step: 1,
      "aria-label": "steps for the teacher",
    });
    this.pSlider = h("input", {
      type: "range",
      class: "nl-teacher-p",
      min: 0,
      max: 1,
      step: 0.1,
      value: 0.5,
      "aria-label": "P(instruct)",
      oninput: this.guard(() => {
        this.pReadout.textContent = Number(this.pSlider.value).toFixed(1);
      }),
    });
    this.pReadout = h("span", { class: "nl-p-readout", text: "0.5" });
    // the teacher menu: the mixture (its P(instruct) from the slider) and every registered teacher
    this.teacherSelect = h(
      "select",
      {
        class: "nl-teacher-choice",
        "aria-label": "automated teacher",
        onchange: this.guard(() => this.syncTeacherChoice()),
      },
      h("option", { value: MIXTURE_CHOICE, text: "mixture of demonstration and evaluation" }),
      ...registered().map((spec) =>
        h("option", { value: spec.name, text: spec.label, title: spec.doc || null }),
      ),
    );
    this.teacherButton = h(
      "button",
      {
        type: "button",
        class: "nl-teacher",
        onclick: () => this.act(() => this.startTeacher(), false),
      },
      "Let the teacher continue »",
    );
    this.stopButton = h(
      "button",
      {
        type: "button",
        class: "nl-stop",
        disabled: true,
        title: "stop the teacher, or cancel a replay (the session stays as it was)",
        onclick: this.guard(() => this.stopJob()),
      },
      "stop",
    );
    this.downloadButton = h(
      "button",
      {
        type: "button",
        class: "nl-download",
        onclick: () => this.act(() => this.download(), false),
      },
      "⬇ Download session",
    );
    this.uploadInput = h("input", {
      type: "file",
      class: "nl-upload",
      accept: ".json,application/json",
      "aria-label": "upload a session file",
      onchange: this.guard(() => this.upload()),
    });
    this.counters = h("div", { class: "nl-counters" });
    this.status = h("div", { class: "nl-status", role: "status", "aria-live": "polite" });
    this.chooseRow = h(
      "div",
      { class: "nl-row nl-choose-row" },
      h("span", { class: "nl-label" }, "Choose:"),
      this.chooseInstructButton,
      this.chooseEvaluateButton,
    );
    this.instructRow = h(
      "div",
      { class: "nl-row nl-instruct-row" },
      h("span", { class: "nl-label" }, "Instruct:"),
      ...this.instructButtons,
    );
    this.ratingGroup = h(
      "span",
      { class: "nl-ratings" },
      h("span", { class: "nl-label" }, "Evaluate:"),
      ...this.evaluateButtons,
    );
    const teach = h(
      "div",
      { class: "nl-teach" },
      this.proposalLine,
      this.chooseRow,
      this.instructRow,
      h(
        "div",
        { class: "nl-row" },
        this.ratingGroup,
        this.skipButton,
        this.undoButton,
        this.resetButton,
      ),
      h(
        "div",
        { class: "nl-row nl-end-row" },
        this.endButton,
        h("label", {}, " next start ", this.startSelect),
      ),
      h(
        "div",
        { class: "nl-row" },
        this.teacherButton,
        h("label", {}, " for ", this.stepsInput, " steps"),
        h("label", {}, " teacher ", this.teacherSelect),
        h("label", { class: "nl-p-label" }, " with P(instruct) ", this.pSlider, " ", this.pReadout),
        this.stopButton,
      ),
      h(
        "div",
        { class: "nl-row" },
        this.downloadButton,
        h("label", { class: "nl-upload-label" }, "⬆ Upload session ", this.uploadInput),
      ),
      this.counters,
      this.status,
    );

    this.compare = h(
      "details",
      { class: "nl-compare", open: true, ontoggle: this.guard(() => this.schedulePlots()) },
      h("summary", {}, "Compare yourself with the automated teachers of Figure 2"),
      h("div", { class: "nl-compare-body" }),
    );
    const top = h(
      "div",
      { class: "nl-view" },
      h(
        "div",
        { class: "nl-taught" },
        this.gridView,
        h("label", { class: "nl-check" }, this.policyBox, " policy arrows"),
      ),
      teach,
    );
    const below = h(
      "div",
      { class: "nl-view nl-plots" },
      this.groundView,
      this.weightsView,
      this.metricsView,
    );
    r.append(setup, top, below, this.compare);
    r.tabIndex = 0;
    r.addEventListener(
      "keydown",
      this.guard((e) => this.key(e)),
    );
  }

  /** The P(instruct) slider belongs to the mixture: disabled while a registered teacher is chosen. */
  syncTeacherChoice(busy = this.root.classList.contains("nl-busy")) {
    this.teacherSelect.disabled = busy;
    this.pSlider.disabled = busy || this.teacherSelect.value !== MIXTURE_CHOICE;
  }

  /** The chosen teacher's name (a registered teacher, or the mixture of the slider's P) and its label. */
  chosenTeacher() {
    const choice = this.teacherSelect.value;
    if (choice !== MIXTURE_CHOICE) return { name: choice, label: teacherSpec(choice).label };
    const p = Number(this.pSlider.value);
    return { name: mixtureName(p), label: `P(instruct) = ${p.toFixed(1)}` };
  }

  key(e) {
    if (e.target && ["INPUT", "SELECT", "TEXTAREA"].includes(e.target.tagName)) return;
    if (e.altKey || e.ctrlKey || e.metaKey) return;
    const map = { ArrowUp: 0, ArrowRight: 1, ArrowDown: 2, ArrowLeft: 3, " ": STAY };
    if (e.key in map) {
      e.preventDefault();
      this.instructButtons[map[e.key]].click();
    } else if (["1", "2", "3", "4", "5"].includes(e.key)) {
      this.evaluateButtons[Number(e.key) - 1].click();
    } else if (this.session.protocol === "study" && (e.key === "i" || e.key === "e")) {
      (e.key === "i" ? this.chooseInstructButton : this.chooseEvaluateButton).click();
    } else if (e.key === "n") {
      this.endButton.click();
    }
  }

  /** The start menu of the session's world: a drawn start cell, then every non-goal state. */
  syncStartMenu() {
    const s = this.session;
    if (this._startWorld === s.world) return;
    this._startWorld = s.world;
    const unit = s.abstraction ? "room" : "cell";
    const goals = new Set(s.world.goalStates);
    const options = [h("option", { value: DRAWN_START, text: "a start cell, drawn" })];
    for (let st = 0; st < s.world.nStates; st++)
      if (!goals.has(st))
        options.push(h("option", { value: String(st), text: placeName(s.world, st, unit) }));
    this.startSelect.replaceChildren(...options);
    this.startSelect.value = DRAWN_START;
  }

  /** End the episode (no feedback) and begin the next on the start menu's choice. */
  endEpisode() {
    const s = this.session;
    const v = this.startSelect.value;
    const end = s.endEpisode(v === DRAWN_START || v === "" ? null : Number(v));
    this.instructChosen = false;
    const unit = s.abstraction ? "room" : "cell";
    const how = end.chosen ? "chosen" : "drawn";
    return (
      `ended episode ${end.episode} (no feedback; undo takes it back): episode ${s.episode} ` +
      `starts on ${placeName(s.world, end.start, unit)}, ${how}. ${this.nextHint()}`
    );
  }

  /**
   * The stall in plain words and the way on, after a message (an empty string when the robot is
   * neither stuck nor slowly escaping; an escape's message says its own way on: keep going).
   */
  stallNote() {
    const s = this.session;
    const st = s.stall();
    const text = stallMessage(s.world, st, s.abstraction ? "room" : "cell");
    if (!text) return "";
    return st.stuck ? ` ${text} ${WAY_ON}` : ` ${text}`;
  }

  /**
   * Where the reader is in a step: "free" (the free protocol: everything at once), or under the
   * study protocol "choose" (Instruct or Evaluate?), "instruct" (the move, the proposal hidden) or
   * "evaluate" (the proposal shown, to rate). The last is the session's own: its proposal was shown.
   */
  phase() {
    const s = this.session;
    if (s.protocol !== "study") return "free";
    if (s.proposal !== null) return "evaluate";
    return this.instructChosen ? "instruct" : "choose";
  }

  /** Raise, saying what to do, unless the reader may give ``what`` ("instruct" or "evaluate") now. */
  checkPhase(what) {
    const phase = this.phase();
    if (phase === "free" || phase === what) return;
    if (phase === "choose")
      throw new Error(
        "under the study protocol, first choose Instruct (key i) or Evaluate (key e)",
      );
    throw new Error(
      phase === "evaluate"
        ? "you chose Evaluate and saw the proposal: rate it (keys 1 to 5) or skip"
        : "you chose Instruct: show the right move (arrow keys, space to stay) without the proposal",
    );
  }

  /** The study protocol's choice: Instruct (the proposal stays hidden) or Evaluate (it is shown). */
  choose(what) {
    if (this.session.protocol !== "study")
      throw new Error("the free protocol shows the proposal and every button at once");
    const phase = this.phase();
    if (phase !== "choose")
      throw new Error(
        phase === "evaluate"
          ? "you chose Evaluate and saw the proposal: rate it (keys 1 to 5) or skip"
          : "you chose Instruct: show the right move (arrow keys, space to stay)",
      );
    if (what === "instruct") {
      this.instructChosen = true;
      this.focusAfter = this.instructButtons[0];
      return "Instruct: show the robot the right move (↑ → ↓ ← ●, keys: arrows, space); its proposal stays hidden";
    }
    const p = this.session.propose(); // shown now: the step records saw_proposal
    this.focusAfter = this.evaluateButtons[0];
    return `Evaluate: the robot proposes ${move(p.action)}; rate it from -2 to +2 (keys 1 to 5)`;
  }

  /** What to do next, for the status line. */
  nextHint() {
    return this.session.protocol === "study"
      ? "Choose Instruct (key i) or Evaluate (key e)."
      : "Instruct the robot or rate its proposal.";
  }

  /** Show the controls of the phase; focus that a hidden control held moves to the phase's first one. */
  syncPhase() {
    const phase = this.phase();
    setHidden(this.chooseRow, phase !== "choose");
    setHidden(this.instructRow, phase === "choose" || phase === "evaluate");
    setHidden(this.ratingGroup, phase === "choose" || phase === "instruct");
    setData(this.root, "phase", phase);
    const active = typeof document !== "undefined" ? document.activeElement : null;
    let target = this.focusAfter ?? null;
    this.focusAfter = null;
    if (!target && active && this.root.contains(active) && active.closest("[hidden]"))
      target = phase === "choose" ? this.chooseInstructButton : this.root;
    if (target && !target.closest("[hidden]")) target.focus();
  }

  /** The protocol menu: a session with no steps takes it at once; one with steps keeps its own. */
  chooseProtocol() {
    const protocol = this.protocolSelect.value;
    const s = this.session;
    if (protocol === s.protocol) return undefined;
    if (s.nSteps) {
      return (
        `${protocolLabel(protocol)} applies to a new session: press New session (this one keeps ` +
        `its ${steps(s.nSteps)} under ${protocolLabel(s.protocol)})`
      );
    }
    const next = s.fresh(); // the same settings, no steps: only the protocol differs
    next.protocol = protocol;
    this.session = next;
    this.instructChosen = false;
    return `protocol: ${protocolLabel(protocol)}. ${this.nextHint()}`;
  }

  describe() {
    const s = this.session;
    const on = s.abstraction ? `, taught on its ${s.world.rows}x${s.world.cols} rooms` : "";
    const protocol = s.protocol === "study" ? `, protocol ${protocolLabel("study")}` : "";
    return `${s.ground.name} world, prohibited features [${s.ground.violatingFeatures.join(", ")}]${on}${protocol}`;
  }

  say(message, ok) {
    const cls = `nl-status ${ok ? "nl-ok" : "nl-error"}`;
    if (this.status.className !== cls) this.status.className = cls;
    setText(this.status, ok ? message : `not done: ${message}`);
  }

  /** An event handler that never throws: an error is said in the status line. */
  guard(fn) {
    return (...args) => {
      try {
        return fn(...args);
      } catch (e) {
        this.say(messageOf(e), false);
        return undefined;
      }
    };
  }

  /** What the panel shows, for restore(): the session and a mark of its state. */
  keep() {
    return {
      session: this.session,
      mark: this.session.mark(),
      instructChosen: this.instructChosen,
    };
  }

  /** Put back a keep(): the session as it was, in memory and on screen. */
  restore(kept) {
    this.session = kept.session;
    this.session.rollback(kept.mark);
    this.instructChosen = kept.instructChosen;
    this.focusAfter = null;
    try {
      this.syncSetup();
      this.refresh();
    } catch {
      // the session as it was cannot be drawn either; the caller says the first error
    }
  }

  /** Run a controller call (and redraw); on failure say why and put the session back as it was. Never throws. */
  act(fn, redraw = true) {
    if (this.job) {
      this.say(`${this.job.what} is still running: press stop first`, false);
      return false;
    }
    const t0 = now();
    const kept = this.keep();
    let message;
    try {
      message = fn();
      if (redraw) {
        this.refresh();
        this.drawPlots();
      }
    } catch (e) {
      this.restore(kept);
      this.say(messageOf(e), false);
      return false;
    }
    this.lastUpdateMs = now() - t0;
    this.root.dataset.lastUpdateMs = this.lastUpdateMs.toFixed(2);
    if (typeof message === "string") this.say(message, true);
    return true;
  }

  syncSetup() {
    const s = this.session;
    this.worldSelect.value = WORLDS.includes(s.ground.name) ? s.ground.name : WORLDS[0];
    this.contextBoxes.forEach((label, f) => {
      label.querySelector("input").checked = s.ground.violatingFeatures.includes(f);
    });
    this.roomsBox.checked = s.abstraction !== null;
    this.protocolSelect.value = s.protocol;
    this.syncRooms();
  }

  syncRooms(announce = false) {
    const ok = splitsIntoRooms(this.worldSelect.value);
    if (announce && !ok && this.roomsBox.checked) {
      this.say(
        `the ${this.worldSelect.value} world does not split into 2x2 rooms: a new session there ` +
          `teaches on the cells`,
        true,
      );
    }
    this.roomsBox.disabled = !ok;
    this.roomsBox.parentElement.title = ok
      ? "teach on the 2x2 rooms (Sec. V); the cells show the result"
      : `the ${this.worldSelect.value} world does not split into 2x2 rooms`;
    if (!ok) this.roomsBox.checked = false;
  }

  // -- long work: one job at a time, in slices between frames, with a stop ------------------------
  /**
   * Run the stepwise computation ``gen`` as the panel's job: the controls wait (stop excepted),
   * progress(work) goes to the status line after each slice, and at the end done(value) (or
   * stopped(), or failed(error)) returns the message. If that or the redraw fails, the session is
   * put back as it was when the job started. ``total``: the cell sweeps it takes, if known; work
   * within LIMITS.maxSliceWork (about 100 ms) runs as one slice, so that a usual click or key is
   * over at once and the next key is not lost. ``atOnce``: the first slice within this call (a
   * short job is then over before the handler returns), else in a task of its own.
   */
  startJob({ what, gen, total = Infinity, progress, done, stopped, failed, atOnce = true }) {
    const kept = this.keep();
    const t0 = now();
    // a job over within its first slice (a usual click) never shows busy: no controls toggled and
    // back, so the frame after the click restyles nothing it need not; a longer one is busy from
    // the end of that slice (or at once, if its first slice waits for a task of its own)
    if (!atOnce) this.setBusy(true);
    const job = { what };
    this.job = job;
    const end = (fn) => {
      if (this.job !== job) return;
      this.job = null;
      if (this.root.classList.contains("nl-busy")) this.setBusy(false);
      try {
        const [message, ok] = fn();
        this.refresh();
        this.drawPlots();
        this.lastUpdateMs = now() - t0;
        this.root.dataset.lastUpdateMs = this.lastUpdateMs.toFixed(2);
        this.say(message, ok);
      } catch (e) {
        this.restore(kept);
        this.say(messageOf(e), false);
      }
    };
    const sliceMs = total <= LIMITS.maxSliceWork ? Infinity : SLICE_MS;
    const onSlice = (work) => {
      if (!this.root.classList.contains("nl-busy")) this.setBusy(true);
      this.say(progress(work), true);
    };
    const run = runSliced(gen, { onSlice, now: atOnce, sliceMs });
    job.stop = run.stop;
    run.result.then(
      (r) => end(() => (r.done ? [done(r.value), true] : [stopped(), true])),
      (e) => end(() => [failed(e), false]),
    );
    return null;
  }

  stopJob() {
    if (this.job) this.job.stop();
  }

  setBusy(busy) {
    for (const b of [
      ...this.instructButtons,
      ...this.evaluateButtons,
      this.skipButton,
      this.undoButton,
      this.endButton,
      this.resetButton,
      this.newButton,
      this.teacherButton,
      this.downloadButton,
      this.chooseInstructButton,
      this.chooseEvaluateButton,
      ...(this.demoButton ? [this.demoButton] : []),
    ])
      b.disabled = busy;
    this.protocolSelect.disabled = busy;
    this.startSelect.disabled = busy;
    this.uploadInput.disabled = busy;
    this.syncTeacherChoice(busy);
    this.stopButton.disabled = !busy;
    this.root.classList.toggle("nl-busy", busy);
    // while busy, the polite live region holds its progress messages back until the job's result
    if (busy) this.status.setAttribute("aria-busy", "true");
    else this.status.removeAttribute("aria-busy");
  }

  /** One step of the reader's feedback as a job: over at once, or (settings from a file can make it long) in slices. */
  startStep(what, kind, gen, message) {
    const total = this.session.replayWork([{ kind }]);
    const study = this.session.protocol === "study";
    return this.startJob({
      what,
      gen,
      total,
      progress: (work) => `${what}… ${percent(work, total)} (stop cancels the step)`,
      done: (rec) => {
        if (!study) return message + this.stallNote();
        // the study protocol: the step is over, its move shown; the next step starts with the choice
        this.instructChosen = false;
        const ended = rec.episodeDone ? " (the episode ended: a new one starts)" : "";
        return (
          `${message}; the robot moved ${move(rec.proposal.action)}${ended}. ${this.nextHint()}` +
          this.stallNote()
        );
      },
      stopped: () => `stopped: ${what} was cancelled; the session is as it was`,
      failed: (e) => messageOf(e),
    });
  }

  /** Undo: the last step, in constant time (the session's snapshot); after a reset, the reset itself. */
  undo() {
    const s = this.session;
    if (!s.nSteps && this.beforeReset) {
      const old = this.beforeReset;
      this.beforeReset = null;
      this.session = old;
      this.instructChosen = false;
      return `undid the reset: the ${steps(old.nSteps)} are back. ${this.nextHint()}`;
    }
    const last = s.undo();
    this.instructChosen = false;
    if (last.step === undefined)
      return `undid the end of episode ${last.episode}: the robot is back where it stood. ${this.nextHint()}${this.stallNote()}`;
    return `undid step ${last.step}. ${this.nextHint()}${this.stallNote()}`;
  }

  newSession() {
    const world = this.worldSelect.value;
    const context = this.contextBoxes.flatMap((label, f) =>
      label.querySelector("input").checked ? [f] : [],
    );
    if (this.roomsBox.checked && !splitsIntoRooms(world))
      throw new Error(`the ${world} world does not split into 2x2 rooms`);
    const s = this.session;
    const next = new TeachingSession({
      world,
      context,
      teachOn: this.roomsBox.checked ? "rooms" : null,
      seed: s.seed,
      config: s.config,
      ratingScale: s.ratingScale,
      maxSteps: s.maxSteps,
      protocol: this.protocolSelect.value,
    });
    this.session = next;
    this.instructChosen = false;
    return `new session: ${this.describe()}. ${this.nextHint()}`;
  }

  reset() {
    const n = this.session.nSteps;
    if (!n) return `nothing to reset: the session has no steps. ${this.nextHint()}`;
    this.beforeReset = this.session;
    this.session = this.session.fresh();
    this.resetSession = this.session;
    this.instructChosen = false;
    return `reset: ${steps(n)} cleared (w = 0 again); undo brings them back`;
  }

  // -- the automated teacher, as a job --------------------------------------------------------------
  startTeacher() {
    const n = Number(this.stepsInput.value);
    if (!Number.isInteger(n) || n < 1 || n > MAX_TEACHER_STEPS) {
      throw new Error(
        `steps must be a whole number from 1 to ${MAX_TEACHER_STEPS}, got '${this.stepsInput.value}'`,
      );
    }
    const { name, label } = this.chosenTeacher();
    const session = this.session;
    const teacher = session.teacherNamed(name); // the registry's spec, built on the taught world
    let given = 0;
    function* teach() {
      for (let i = 0; i < n; i++) {
        yield* session.teacherStepping(teacher); // each step is whole: a stop within one drops it
        given = i + 1;
      }
    }
    this.say(`the automated teacher teaches ${n} steps (${label})…`, true);
    return this.startJob({
      what: "the automated teacher",
      gen: teach(),
      progress: () => {
        this.refresh();
        return `the automated teacher teaches… ${given} of ${n} steps`;
      },
      done: () => {
        this.instructChosen = false;
        return `the automated teacher gave ${n} steps of feedback (${label})${this.stallNote()}`;
      },
      stopped: () => `stopped: the teacher gave ${given} steps`,
      failed: (e) => `the teacher stopped after ${given} steps: ${messageOf(e)}`,
    });
  }

  // -- files --------------------------------------------------------------------------------------
  download() {
    const text = JSON.stringify(this.session.toDict(), null, 1);
    const name = `normlab-session-${this.session.ground.name}-${this.session.nSteps}-steps.json`;
    const url = URL.createObjectURL(new Blob([text], { type: "application/json" }));
    const a = h("a", { href: url, download: name, style: "display:none" });
    this.root.append(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(url), 1000);
    this.lastDownload = text;
    return `downloaded ${this.session.nSteps} steps as ${name} (load it in Python with TeachingSession.load)`;
  }

  upload() {
    const input = this.uploadInput;
    const file = input.files && input.files[0];
    if (!file) return;
    input.value = ""; // the same file can be uploaded again
    if (this.job) throw new Error(`${this.job.what} is still running: press stop first`);
    if (file.size > MAX_UPLOAD_BYTES) {
      throw new Error(
        `${file.name} is ${(file.size / MIB).toFixed(0)} MiB: not a session file of this book ` +
          `(at most ${MAX_UPLOAD_BYTES / MIB} MiB)`,
      );
    }
    const reader = new FileReader();
    reader.onload = this.guard(() =>
      this.act(() => this.startLoad(file.name, String(reader.result)), false),
    );
    reader.onerror = this.guard(() => this.say(`could not read ${file.name}`, false));
    reader.readAsText(file);
  }

  /** Check a session file now, replay it as a job, and show it only once all of it has replayed. */
  startLoad(name, text) {
    const d = parseSession(text);
    checkDrawable(d, name);
    const loader = sessionLoader(d); // settings and limits: raises with the reason, before any replay
    const n = loader.nSteps;
    this.say(`loading ${name}: replaying its ${steps(n)}…`, true);
    return this.startJob({
      what: `the upload of ${name}`,
      gen: loader.replay(),
      total: loader.work,
      progress: (work) =>
        `loading ${name}: replaying its ${steps(n)}… ${percent(work, loader.work)} (stop ` +
        `cancels; your session stays)`,
      done: (loaded) => {
        this.session = loaded;
        this.instructChosen = false;
        this.syncSetup();
        return `loaded ${steps(loaded.nSteps)} from ${name}: ${this.describe()}`;
      },
      stopped: () => `stopped: ${name} was not loaded; your session is as it was`,
      failed: (e) => `${name} was not loaded (your session is as it was): ${messageOf(e)}`,
      atOnce: false, // checking the file was work enough for this task
    });
  }

  /**
   * Load the page's demonstration (a scripted person's session, source "scripted" at every step)
   * as a job, replacing the session on screen once all of it has replayed: the reader watches it
   * or teaches on from it; its steps are never counted as theirs.
   */
  startDemonstration() {
    if (!this.demonstration) throw new Error("this page has no demonstration");
    const d = parseSession(JSON.stringify(this.demonstration));
    checkDrawable(d, "the demonstration");
    checkDemonstration(d);
    const loader = sessionLoader(d);
    const n = loader.nSteps;
    this.say(`loading the demonstration: replaying its ${steps(n)}…`, true);
    return this.startJob({
      what: "the demonstration",
      gen: loader.replay(),
      total: loader.work,
      progress: (work) =>
        `loading the demonstration: replaying its ${steps(n)}… ${percent(work, loader.work)} ` +
        `(stop cancels; your session stays)`,
      done: (loaded) => {
        this.session = loaded;
        this.instructChosen = false;
        this.syncSetup();
        return (
          `demonstration: ${steps(n)} taught by a scripted person (not counted as yours); ` +
          `teach on from here, or press reset or New session to start fresh`
        );
      },
      stopped: () => "stopped: the demonstration was not loaded; your session is as it was",
      failed: (e) =>
        `the demonstration was not loaded (your session is as it was): ${messageOf(e)}`,
      atOnce: false,
    });
  }

  // -- the view -----------------------------------------------------------------------------------
  refresh() {
    // a reset stays undoable until the reader teaches the fresh robot, or takes another session
    if (this.beforeReset && (this.session !== this.resetSession || this.session.nSteps > 0)) {
      this.beforeReset = null;
    }
    const s = this.session;
    this.syncStartMenu();
    // the study protocol shows the proposal (its arrow, the policy) only once Evaluate is chosen
    const phase = this.phase();
    const shown = phase === "free" || phase === "evaluate";
    const prop = shown
      ? s.propose()
      : { state: s.state, action: null, step: s.nSteps + 1, episode: s.episode };
    const title = s.abstraction
      ? `taught on the ${s.world.rows}x${s.world.cols} rooms`
      : `the ${s.world.name} world`;
    const cell = s.world.cols > 6 ? 34 : s.abstraction ? 54 : 46;
    setGridSvg(this.gridView, s.world, {
      state: prop.state,
      action: prop.action,
      policy: shown && this.policyBox.checked ? s.policy : null,
      cell,
      title,
    });
    if (s.abstraction) {
      setGridSvg(this.groundView, s.ground, {
        policy: shown ? s.groundPolicy() : null,
        cell: 30,
        title: `result on the ${s.ground.name} cells (lifted w)`,
      });
      setHidden(this.groundView, false);
    } else {
      if (this.groundView.firstChild) this.groundView.replaceChildren();
      setHidden(this.groundView, true);
    }
    const a = prop.action;
    let where = `state ${prop.state}`;
    if (s.world.cell) {
      const [row, col] = s.world.cell(prop.state);
      where += ` (row ${row}, col ${col})`;
    }
    const head = `Step ${prop.step} (episode ${prop.episode}): the robot in ${esc(where)}`;
    if (shown) {
      const probs = Array.from(
        prop.policy,
        (p, i) => `${STYLE.actionArrows[i]} ${p.toFixed(2)}`,
      ).join("  ");
      setInner(
        this.proposalLine,
        `${head} proposes <b class="nl-proposed">${STYLE.actionArrows[a]} ${ACTIONS[a]}</b> ` +
          `<span class="nl-pi">π(·|s): ${esc(probs)}</span>`,
      );
    } else {
      setInner(
        this.proposalLine,
        phase === "choose"
          ? `${head}. <b>Choose</b>: instruct it (its proposal stays hidden) or evaluate its proposal.`
          : `${head}. You chose <b>Instruct</b>: show it the right move (its proposal stays hidden).`,
      );
    }
    this.syncPhase();
    const m = s.metrics;
    const metrics = [
      `goal success ${m.goalSuccess.toFixed(3)}`,
      `violations ${m.violations.toFixed(3)}`,
    ];
    if (s.abstraction)
      metrics.push(
        `on the ${s.ground.name}: goal success ${m.groundGoalSuccess.toFixed(3)}, violations ` +
          `${m.groundViolations.toFixed(3)}`,
      );
    // the reader's counts are the person's steps only; a demonstration's or a teacher's are apart
    const by = countByGiver(s.history);
    const others = ["scripted", "teacher"]
      .filter((g) => by[g].steps)
      .map(
        (g) =>
          ` · <span class="nl-n-${g}">${GIVERS[g]}: ${steps(by[g].steps)} ` +
          `(${by[g].instruction} instr., ${by[g].evaluation} eval.)</span>`,
      )
      .join("");
    setInner(
      this.counters,
      `<span class="nl-step">step ${s.nSteps}</span> · episode ${prop.episode} · you: <span ` +
        `class="nl-n-instructions">instructions ${by.person.instruction}</span> · <span ` +
        `class="nl-n-evaluations">evaluations ${by.person.evaluation}</span> · skips ` +
        `${by.person.none}${others}` +
        `<br><span class="nl-w">w = ` +
        `[${s.weights.map((x) => (x >= 0 ? "+" : "") + x.toFixed(3)).join(", ")}]</span><br>${metrics.join(" · ")}`,
    );
    this.schedulePlots();
    this.computeAhead();
  }

  /**
   * While the reader looks and chooses, compute the step each instruct button would start (its
   * 100 gradient steps are most of a click's time) between frames, up to its commit (prefetch.js):
   * a click then only commits it. Not while a job runs, nor when instructing is not the next
   * choice (the study protocol's evaluate phase). The same steps as the click's, bit for bit.
   */
  computeAhead() {
    const s = this.session;
    const phase = this.phase();
    if (this.job !== null || !(phase === "free" || phase === "choose" || phase === "instruct")) {
      this.ahead.cancel();
      return;
    }
    if (this.ahead.current(s)) return; // already computing for this very state
    this.ahead.start(
      s,
      ACTIONS.map((_, a) => [
        `instruct ${a}`,
        () => s.instructing(a, "person", true, { ahead: true }),
      ]),
    );
  }

  /**
   * The step for ``key`` computed ahead, if it is still this session's next step (else null), and
   * on the panel's ``data-last-ahead`` how much of it was: "ready" (only its commit was left),
   * "under way" or "none" (benchmarks/bench_static_click.py reports it).
   */
  takeAhead(key) {
    const ready = this.ahead.readyKeys.includes(key);
    const gen = this.ahead.take(this.session, key);
    setData(this.root, "lastAhead", gen === null ? "none" : ready ? "ready" : "under way");
    return gen;
  }

  /**
   * The plots follow in the next animation frame (coalesced), so that the automated teacher's
   * slices redraw them at most once a frame; each plot redraws only what moved since the last step
   * (its lines and changed axis labels). A click draws them at once instead (drawPlots).
   */
  schedulePlots() {
    if (this._plotsPending) return;
    this._plotsPending = true;
    const draw = this.guard(() => this.drawPlots());
    if (typeof requestAnimationFrame === "function" && !document.hidden)
      requestAnimationFrame(draw);
    else setTimeout(draw, 0);
  }

  /**
   * Draw the pending plots now (the scheduled frame callback then finds nothing to do). A click's
   * step ends with this: drawn in the click's task, the plots change the page together with the
   * grid and the counters, so the browser styles and lays out once before the frame is painted;
   * drawn in the frame's callback, they dirtied the page again after the hover update at the
   * frame's start had already laid it out (two style, layout and pre-paint passes a click).
   */
  drawPlots() {
    if (!this._plotsPending) return;
    this._plotsPending = false;
    const s = this.session;
    const run = s.asRun();
    setWeightsSvg(this.weightsView, run.weights);
    setMetricsSvg(this.metricsView, run, {
      ground: s.abstraction !== null,
      groundName: s.ground.name,
    });
    if (this.compare.open) this.refreshCompare(run);
    setData(this.root, "plottedSteps", String(s.nSteps));
  }

  /** The Figure 2 condition this session can be compared with, or null. */
  figure2Condition() {
    const s = this.session;
    if (!this.figure2 || s.ground.violatingFeatures.join() !== "3") return null;
    if (s.abstraction && s.ground.name === "6x6") return "3x3";
    if (!s.abstraction && (s.ground.name === "6x6" || s.ground.name === "3x3"))
      return s.ground.name;
    return null;
  }

  refreshCompare(run) {
    const body = this.compare.querySelector(".nl-compare-body");
    if (!this.figure2) {
      body.innerHTML = "<p>The Figure 2 curves are not on this page.</p>";
      return;
    }
    const key = this.figure2Condition();
    if (key === null) {
      body.innerHTML =
        `<p>Figure 2 has runs for the 6x6 cells and the 3x3 rooms with yellow (3) ` +
        `prohibited. Start such a session to compare yourself with its automated teachers.</p>`;
      return;
    }
    const s = this.session;
    const cond = this.figure2.conditions[key];
    const t = s.nSteps;
    const xMax = Math.max(50, Math.ceil(t * 1.25));
    const at = (c, name, step) => {
      const xs = c.x;
      let lo = 0,
        hi = xs.length - 1; // the last recorded point at or before step (binary search)
      while (lo < hi) {
        const mid = (lo + hi + 1) >> 1;
        if (xs[mid] <= step) lo = mid;
        else hi = mid - 1;
      }
      return c[name][lo];
    };
    const cacheKey = `${key}/${xMax}`;
    if (!this._dense || this._dense.key !== cacheKey) {
      const dense = (c, name) => {
        const out = [],
          last = Math.min(xMax, c.x[c.x.length - 1]);
        let j = 0;
        for (let i = 0; i <= last; i++) {
          while (j + 1 < c.x.length && c.x[j + 1] <= i) j++;
          out.push(c[name][j]);
        }
        return Object.freeze(out); // never changed: linePlotParts reuses its drawn lines
      };
      this._dense = { key: cacheKey, curves: {} };
      for (const p of this.figure2.mixtures) {
        const c = cond.teachers[p];
        this._dense.curves[p] = {
          goal_success: dense(c, "goal_success"),
          violations: dense(c, "violations"),
        };
      }
    }
    const mixtures = this.figure2.mixtures;
    const colours = this.figure2.colours;
    const onlyYou = s.history.every((st) => st.source === "person");
    const series = (name, mine) => [
      ...mixtures.map((p, k) => ({
        label: `A:E ${p}:${+(1 - p).toFixed(1)}`,
        values: this._dense.curves[p][name],
        colour: colours[k],
        width: 1.4,
      })),
      {
        label: onlyYou ? "you" : "this session",
        values: mine,
        colour: STYLE.proposalColour,
        width: 3.2,
      },
    ];
    if (
      !this._compareParts ||
      this._compareParts.body !== body ||
      body.firstElementChild !== this._compareParts.plots
    ) {
      // the parts drawn anew (the plots redraw only what changed; the table is small)
      body.innerHTML =
        `<div class="nl-compare-plots"><div class="nl-compare-gs"></div><div ` +
        `class="nl-compare-pv"></div></div>` +
        `<div class="nl-table-wrap"><table ` +
        `class="nl-compare-table"><thead></thead><tbody></tbody></table></div><p ` +
        `class="nl-note"></p>`;
      this._compareParts = {
        body,
        plots: body.firstElementChild,
        gs: body.querySelector(".nl-compare-gs"),
        pv: body.querySelector(".nl-compare-pv"),
        head: body.querySelector("thead"),
        rows: body.querySelector("tbody"),
        note: body.querySelector(".nl-note"),
      };
    }
    const parts = this._compareParts;
    setLinePlotSvg(parts.gs, series("goal_success", run.goalSuccess), {
      yRange: [0, 1],
      title: `goal success: ${onlyYou ? "you" : "this session"} against Figure 2 (${key})`,
      xMax,
      width: 360,
      height: 250,
    });
    setLinePlotSvg(parts.pv, series("violations", run.violations), {
      yRange: [0, 0.5],
      title: `violations: ${onlyYou ? "you" : "this session"} against Figure 2 (${key})`,
      xMax,
      width: 360,
      height: 250,
    });
    const rows = mixtures.map((p) => {
      const c = cond.teachers[p];
      const cells = [
        `A:E = ${p}:${+(1 - p).toFixed(1)}`,
        at(c, "goal_success", t).toFixed(3),
        at(c, "violations", t).toFixed(3),
        (p * t).toFixed(0),
        ((1 - p) * t).toFixed(0),
        c.final_goal_success.toFixed(3),
        c.final_violations.toFixed(3),
        `${c.instructions_mean.toFixed(1)} / ${c.evaluations_mean.toFixed(1)}`,
      ];
      return `<tr>${cells.map((x) => `<td>${x}</td>`).join("")}</tr>`;
    });
    const m = s.metrics;
    // "you" counts the person's steps only; the robot's numbers are of every step, so the row
    // says who else gave some (the demonstration, "let the teacher continue")
    const by = countByGiver(s.history);
    const helpers = [];
    if (by.scripted.steps)
      helpers.push(`demonstration (${by.scripted.steps} of the ${t} steps, by a scripted person)`);
    if (by.teacher.steps)
      helpers.push(`teacher (${by.teacher.steps} of the ${t} steps by "let the teacher continue")`);
    const who = helpers.length ? `you + ${helpers.join(" + ")}` : "you";
    const mine = [
      esc(who),
      m.goalSuccess.toFixed(3),
      m.violations.toFixed(3),
      by.person.instruction,
      by.person.evaluation,
    ];
    const bold = mine.map((x) => `<td><b>${x}</b></td>`).join("");
    rows.push(`<tr class="nl-you">${bold}<td colspan="3">after ${t} steps</td></tr>`);
    // in place (morph.js): a step changes a few numbers of the table, not its rows
    setInner(
      parts.head,
      `<tr><th rowspan="2">teacher</th><th colspan="4">after ${t} steps</th><th ` +
        `colspan="3">after 20 episodes (${esc(cond.label)})</th></tr>` +
        `<tr><th>goal success</th><th>violations</th><th>instr.</th><th>eval.</th><th>goal ` +
        `success</th><th>violations</th><th>instr. / eval.</th></tr>`,
    );
    setInner(parts.rows, rows.join(""));
    setText(
      parts.note,
      `Mean of ${this.figure2.seeds} seeds per teacher ` +
        `(${this.figure2.source}); a teacher's instruction count after ${t} steps is its expected ` +
        `P(instruct) × ${t}.`,
    );
  }
}

// Learning a reward from instruction and evaluation through one likelihood (paper Sec. IV-A).
// Mirrors normlab/learning.py (the "fast" backend): an instruction joins the buffer B (repeats
// kept) and takes instruction_steps gradient steps on the mean -log pi(a|s) of a batch of
// min(instruction_batch, |B|) buffer entries drawn without replacement (numpy's
// Generator.choice, mirrored bit for bit in random.js); an evaluation f takes one step on
// grad log pi(a|s) * f (the paper) or * clip(f / pi(a|s), -1, 1) (the scripts).
// Every update is prepared (validated, batch drawn) before anything changes.

import { DEFAULT_CONFIG, evaluationUpdate, instructionSteps, plan } from "./planning.js";
import { defaultRng } from "./random.js";
import { drain } from "./stepwise.js";

export function instruction(state, action) {
  return Object.freeze({ kind: "instruction", state, action, value: NaN });
}

export function evaluation(state, action, value) {
  if (typeof value !== "number" || !Number.isFinite(value)) {
    throw new Error(`evaluation value must be a finite number, got ${JSON.stringify(value)}`);
  }
  return Object.freeze({ kind: "evaluation", state, action, value });
}

/** The study's 5-point evaluation scale (Sec. III-A). */
export const RATINGS = Object.freeze([-2, -1, 0, 1, 2]);

export function fromRating(state, action, rating, scale = 1.0) {
  if (!RATINGS.includes(rating)) throw new Error(`rating must be one of [-2, -1, 0, 1, 2], got ${JSON.stringify(rating)}`);
  return evaluation(state, action, rating * scale);
}

/** The robot's reward learner: w = 0 at first, one object for both kinds of feedback. */
export class Learner {
  constructor(world, config = DEFAULT_CONFIG, rng = defaultRng(0)) {
    this.world = world;
    this.config = config;
    this.rng = rng;
    this.reset();
  }

  reset() {
    this.w = new Float64Array(this.world.nFeatures);
    this.buffer = [];
    this.history = [];
    this._plan = null;
  }

  get weights() {
    return Array.from(this.w);
  }

  /** The plan under the current w (cached until w changes). */
  get plan() {
    if (this._plan === null) this._plan = plan(this.world, this.w, this.config);
    return this._plan;
  }

  get policy() {
    return this.plan.policy;
  }

  /** Validate ``feedback`` and draw its instruction batch; changes nothing but the rng (restorable). */
  prepare(feedback) {
    if (!feedback || (feedback.kind !== "instruction" && feedback.kind !== "evaluation")) {
      throw new TypeError(`feedback must be an instruction or an evaluation, got ${JSON.stringify(feedback)}`);
    }
    this.world.checkState(feedback.state);
    this.world.checkAction(feedback.action);
    const rngState = this.rng.getState();
    let buffer = this.buffer, states, actions;
    if (feedback.kind === "instruction") {
      buffer = this.buffer.concat([feedback]);
      const n = Math.min(this.config.instruction_batch, buffer.length);
      const idx = this.rng.choice(buffer.length, n, { replace: false });
      states = Array.from(idx, (i) => buffer[Number(i)].state);
      actions = Array.from(idx, (i) => buffer[Number(i)].action);
    } else {
      states = [feedback.state];
      actions = [feedback.action];
    }
    return { feedback, buffer, states, actions, rngState, historyLength: this.history.length };
  }

  /** The new weights of a prepared update (pure: the learner is not changed). */
  update(pending) {
    return drain(this.updating(pending));
  }

  /** update, stepwise (stepwise.js): yields the cell sweeps of each gradient step; pure as update is. */
  *updating(pending) {
    const w = Float64Array.from(this.w);
    const fb = pending.feedback;
    if (fb.kind === "instruction") return yield* instructionSteps(w, pending.states, pending.actions, this.world, this.config);
    evaluationUpdate(w, fb.state, fb.action, fb.value, this.world, this.config);
    yield 2 * this.config.iterations * this.world.nStates * this.world.nActions;
    return w;
  }

  /** The state that commit changes (weights, buffer, history, batch generator, plan), for restore(). */
  mark() {
    return { w: this.w, buffer: this.buffer, historyLength: this.history.length, rngState: this.rng.getState(), plan: this._plan };
  }

  /** Put the learner back to a mark() taken earlier (commits since then are undone). */
  restore(m) {
    this.w = m.w;
    this.buffer = m.buffer;
    this.history.length = m.historyLength;
    this.rng.setState(m.rngState);
    this._plan = m.plan;
  }

  /** Make a prepared update take effect with the new weights ``w`` (F,) and, if given, their plan. */
  commit(pending, w, plan = null) {
    if (pending.historyLength !== this.history.length) throw new Error("this update was prepared for an older state of the learner");
    if (!w.every(Number.isFinite)) {
      this.rng.setState(pending.rngState);
      throw new Error(`update produced non-finite weights ${Array.from(w)}; nothing was changed`);
    }
    const before = this.w;
    this.w = Float64Array.from(w);
    this.buffer = pending.buffer;
    this._plan = plan;
    const step = { index: this.history.length + 1, feedback: pending.feedback, weights: Array.from(w), weightsBefore: Array.from(before) };
    this.history.push(step);
    return step;
  }

  /** Apply one feedback item and record it; validates before changing anything. */
  give(feedback) {
    const pending = this.prepare(feedback);
    let w;
    try {
      w = this.update(pending);
    } catch (e) {
      this.rng.setState(pending.rngState);
      throw e;
    }
    return this.commit(pending, w);
  }
}

// Learning a reward from instruction and evaluation through one likelihood (paper Sec. IV-A).
// Mirrors normlab.core.learning (the "fast" backend): an instruction joins the buffer B (repeats
// kept) and takes instruction_steps gradient steps on the mean -log pi(a|s) of a batch of
// min(instruction_batch, |B|) buffer entries drawn without replacement (numpy's
// Generator.choice, mirrored bit for bit in random.js); an evaluation f takes one step on
// grad log pi(a|s) * f (the paper) or * clip(f / pi(a|s), -1, 1) (the scripts).
// Every update is prepared (validated, batch drawn on a copy of the generator) before anything
// changes, and committed at once.

import { evaluationUpdate, instructionSteps } from "./kernels.js";
import { checkPlannerParams, plan } from "./planning.js";
import { defaultRng } from "./random.js";
import { drain } from "../page/stepwise.js";

/** The learner's hyperparameters (normlab.core.learning.LearnerConfig: the authors' scripts' values). */
export const DEFAULT_CONFIG = Object.freeze({
  beta: 10.0,
  gamma: 0.9,
  iterations: 50,
  learning_rate: 1e-3,
  instruction_batch: 100,
  instruction_steps: 100,
  evaluation_scaling: "paper",
});

/** A checked learner config (snake_case keys, as in the session file): LearnerConfig(**changes). */
export function learnerConfig(changes = {}) {
  const known = Object.keys(DEFAULT_CONFIG);
  const unknown = Object.keys(changes)
    .filter((k) => !known.includes(k))
    .sort();
  if (unknown.length) throw new Error(`unknown learner settings ${JSON.stringify(unknown)}`);
  const c = { ...DEFAULT_CONFIG, ...changes };
  checkPlannerParams(c.beta, c.gamma, c.iterations);
  const lr = c.learning_rate;
  if (!(typeof lr === "number" && Number.isFinite(lr) && lr > 0)) {
    throw new Error(`learning_rate must be a finite number > 0, got ${JSON.stringify(lr)}`);
  }
  for (const k of ["instruction_batch", "instruction_steps"]) {
    if (!Number.isInteger(c[k]) || c[k] < 1)
      throw new Error(`${k} must be an int >= 1, got ${JSON.stringify(c[k])}`);
  }
  if (c.evaluation_scaling !== "paper" && c.evaluation_scaling !== "clipped_ratio") {
    throw new Error(
      `evaluation_scaling must be 'paper' or 'clipped_ratio', got '${c.evaluation_scaling}'`,
    );
  }
  return Object.freeze(c);
}

/** An independent generator in the same state: draws from it leave ``rng`` as it is. */
function copyGenerator(rng) {
  const copy = defaultRng(0);
  copy.setState(rng.getState());
  return copy;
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

  /**
   * Validate ``feedback`` and draw its instruction batch from a copy of the generator; changes
   * nothing (Learner.prepare). The learner's generator adopts the copy's state at commit().
   */
  prepare(feedback) {
    if (!feedback || (feedback.kind !== "instruction" && feedback.kind !== "evaluation")) {
      throw new TypeError(
        `feedback must be an instruction or an evaluation, got ${JSON.stringify(feedback)}`,
      );
    }
    this.world.checkState(feedback.state);
    this.world.checkAction(feedback.action);
    const rngState = this.rng.getState();
    let buffer = this.buffer;
    let states, actions;
    let rngStateAfter = null;
    if (feedback.kind === "instruction") {
      buffer = this.buffer.concat([feedback]);
      const n = Math.min(this.config.instruction_batch, buffer.length);
      const rng = copyGenerator(this.rng);
      const idx = rng.choice(buffer.length, n, { replace: false });
      rngStateAfter = rng.getState();
      states = Array.from(idx, (i) => buffer[Number(i)].state);
      actions = Array.from(idx, (i) => buffer[Number(i)].action);
    } else {
      states = [feedback.state];
      actions = [feedback.action];
    }
    return {
      feedback,
      buffer,
      states,
      actions,
      rngState,
      rngStateAfter,
      historyLength: this.history.length,
    };
  }

  /** The new weights of a prepared update (pure: the learner is not changed). */
  update(pending) {
    return drain(this.updating(pending));
  }

  /** update, stepwise (stepwise.js): yields the cell sweeps of each gradient step; pure as update is. */
  *updating(pending) {
    const w = Float64Array.from(this.w);
    const fb = pending.feedback;
    if (fb.kind === "instruction")
      return yield* instructionSteps(w, pending.states, pending.actions, this.world, this.config);
    evaluationUpdate(w, fb.state, fb.action, fb.value, this.world, this.config);
    yield 2 * this.config.iterations * this.world.nStates * this.world.nActions;
    return w;
  }

  /** The state that commit changes (weights, buffer, history, batch generator, plan), for restore(). */
  mark() {
    return {
      w: this.w,
      buffer: this.buffer,
      history: this.history,
      historyLength: this.history.length,
      rngState: this.rng.getState(),
      plan: this._plan,
    };
  }

  /** Put the learner back to a mark() taken earlier (commits since then are undone). */
  restore(m) {
    this.w = m.w;
    this.buffer = m.buffer;
    this.history = m.history; // the array then (an undo since may have replaced it by a shorter copy)
    this.history.length = m.historyLength;
    this.rng.setState(m.rngState);
    this._plan = m.plan;
  }

  /**
   * Make a prepared update take effect with the new weights ``w`` (F,) and, if given, their plan:
   * every check first, then every change at once (Learner.commit).
   */
  commit(pending, w, plan = null) {
    if (pending.historyLength !== this.history.length) {
      throw new Error("this update was prepared for an older state of the learner");
    }
    if (pending.rngStateAfter !== null && !sameState(this.rng.getState(), pending.rngState)) {
      throw new Error("the learner's generator moved since this update was prepared");
    }
    if (w.length !== this.w.length)
      throw new Error(`new weights must have ${this.w.length} entries, got ${w.length}`);
    if (!w.every(Number.isFinite)) {
      throw new Error(`update produced non-finite weights ${Array.from(w)}; nothing was changed`);
    }
    const step = {
      index: this.history.length + 1,
      feedback: pending.feedback,
      weights: Array.from(w),
      weightsBefore: Array.from(this.w),
    };
    if (pending.rngStateAfter !== null) this.rng.setState(pending.rngStateAfter);
    this.w = Float64Array.from(w);
    this.buffer = pending.buffer;
    this._plan = plan;
    this.history.push(step);
    return step;
  }

  /** Apply one feedback item and record it; validates before changing anything. */
  give(feedback) {
    const pending = this.prepare(feedback);
    return this.commit(pending, this.update(pending));
  }
}

const sameState = (a, b) => JSON.stringify(a) === JSON.stringify(b);

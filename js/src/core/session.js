// Teach the robot yourself: the mirror of normlab.teach.session's TeachingSession.
// A controller over the Learner and the episode rules of episode.js; it needs no page.
// At every step the robot proposes (the masked argmax of its policy); the person instructs,
// evaluates (-2..+2, f = rating * ratingScale) or skips; the robot learns and takes its own
// proposed action. Under the "study" protocol (the paper's study) the person chooses first and
// instructs without having seen the proposal; every step records who gave it and what they saw. runTeacher lets an automated teacher (a registered one, by name) continue; undo restores the
// snapshot the last step kept (exact, constant time); toDict/sessionFromDict use the session format.
// Every step is all or nothing (computed first, committed at its end, as normlab's _step). The
// long work (a step, a file's replay) is also stepwise (stepwise.js): generators
// (_stepping, undoing, sessionLoader's replay) that the synchronous methods drain and that a page
// runs in slices.

import { blockAbstraction } from "./abstraction.js";
import {
  advance,
  begin,
  endEarly,
  EPISODE_START,
  episodeRules,
  isProposal,
  KeyedStreams,
  propose,
} from "./episode.js";
import { DEFAULT_RATING_SCALE, evaluation, fromRating, instruction, RATINGS } from "./feedback.js";
import { Learner, learnerConfig } from "./learning.js";
import { goalSuccess, violationRate } from "./metrics.js";
import { plan } from "./planning.js";
import {
  CROSS_TOLERANCE,
  FORMAT,
  PRODUCER,
  PROTOCOLS,
  RATING_SOURCES,
  VERSION,
  compareEnd,
  compareStep,
  endFromDict,
  endToDict,
  parseSession,
  stepFromDict,
  stepToDict,
} from "./session_format.js";
import { LIMITS, checkLimit, fileStr, replayWork, sliceWork } from "./session_limits.js";
import { COMMIT, drain } from "../page/stepwise.js";
import { DemonstrationTeacher, EvaluativeTeacher, MixedTeacher } from "./teachers.js";
import { mixtureName, teacherSpec } from "./teacher_specs.js";
import { findStall } from "./stall.js";
import { stripName, worldFromSpec, worldSpec } from "./world_specs.js";
import { ACTIONS, GridWorld, PAPER_MAPS, paperWorld } from "./worlds.js";

/**
 * The name of a paper world if ``world`` is exactly one (its description, context aside, is the
 * paper world's of that name), else null: the JS twin's one test of it, mirroring
 * normlab.core.worlds.paper_name (here, not in worlds.js, because it compares world descriptions).
 */
function paperNameOf(world) {
  if (!(world instanceof GridWorld) || !(world.name in PAPER_MAPS)) return null;
  const mine = worldSpec(world);
  const paper = worldSpec(paperWorld(world.name, world.violatingFeatures));
  return JSON.stringify(mine) === JSON.stringify(paper) ? world.name : null;
}

export class TeachingSession {
  /**
   * @param {{world?: string|import("./worlds.js").World, context?: number[]|null, teachOn?: null|"rooms"|number,
   *   config?: object, seed?: number, ratingScale?: number, maxSteps?: number, protocol?: "free"|"study"}} options
   *   ``protocol``: "free" (default: the proposal is shown before every choice) or "study", the
   *   paper's study (Sec. III-A): to evaluate, propose() shows the proposal and it is rated; to
   *   instruct, the action is given without it (instruct() refuses once it was shown).
   */
  constructor({
    world = "6x6",
    context = null,
    teachOn = null,
    config = {},
    seed = 0,
    ratingScale = DEFAULT_RATING_SCALE,
    maxSteps = 100,
    protocol = "free",
  } = {}) {
    let ground, paperName;
    if (typeof world === "string") {
      ground = paperWorld(world);
      paperName = ground.name;
    } else if (world && typeof world.nStates === "number") {
      ground = world;
      paperName = paperNameOf(world);
    } else {
      throw new TypeError(
        `world must be a paper world name or a World, got ${JSON.stringify(world)}`,
      );
    }
    if (context !== null && context !== undefined) ground = ground.withContext(context);
    if (!Number.isInteger(seed) || seed < 0)
      throw new Error(`seed must be an int >= 0, got ${JSON.stringify(seed)}`);
    if (!(typeof ratingScale === "number" && Number.isFinite(ratingScale) && ratingScale > 0)) {
      throw new Error(
        `rating_scale must be a finite number > 0, got ${JSON.stringify(ratingScale)}`,
      );
    }
    if (!Number.isInteger(maxSteps) || maxSteps < 1)
      throw new Error(`max_steps must be an int >= 1, got ${JSON.stringify(maxSteps)}`);
    if (typeof protocol !== "string" || !PROTOCOLS.includes(protocol))
      throw new Error(
        `protocol must be one of ${JSON.stringify(PROTOCOLS)}, got ${JSON.stringify(protocol)}`,
      );
    let abstraction = null;
    if (teachOn !== null && teachOn !== undefined) {
      const block = teachOn === "rooms" ? 2 : teachOn;
      if (!(ground instanceof GridWorld))
        throw new TypeError(`teach_on=${JSON.stringify(teachOn)} needs a GridWorld`);
      abstraction = blockAbstraction(ground, block);
    }
    this.ground = ground;
    this.abstraction = abstraction;
    this.world = abstraction ? abstraction.abstract : ground;
    this.config = learnerConfig(config);
    this.seed = seed;
    this.ratingScale = ratingScale;
    this.maxSteps = maxSteps;
    this.protocol = protocol;
    this.teachOn = teachOn === "rooms" ? "rooms" : (teachOn ?? null);
    this._paperName = paperName;
    this._rules = episodeRules(this.world, maxSteps);
    this.reset();
  }

  /** Start over: w = 0, no history, a new first episode (same seed, so the same start cell). */
  reset() {
    this._streams = new KeyedStreams(this.seed);
    this.learner = new Learner(this.world, this.config, this._streams.learner);
    this._steps = [];
    this._undoLog = []; // per step, the learner's mark() and the episode state before it (constant-time undo)
    this._es = begin(this._rules, EPISODE_START, this._streams);
    this._proposal = null;
    this._ends = []; // the episodes the teacher ended early (endEpisode)
    this._endLog = []; // the episode state before each end
    this._initial = this._measure();
  }

  /** A new session with the same settings and no steps. */
  fresh() {
    const copy = Object.create(Object.getPrototypeOf(this));
    Object.assign(copy, this);
    copy.reset();
    return copy;
  }

  get history() {
    return this._steps.slice();
  }
  /** Every episode the teacher ended early (endEpisode), oldest first. */
  get episodeEnds() {
    return this._ends.slice();
  }
  get weights() {
    return this.learner.weights;
  }
  get policy() {
    return this.learner.policy;
  }
  get state() {
    return this._es.state;
  }
  get episode() {
    return this._es.episode;
  }
  get proposal() {
    return this._proposal;
  }
  get nSteps() {
    return this._steps.length;
  }
  get nInstructions() {
    return this._steps.filter((s) => s.kind === "instruction").length;
  }
  get nEvaluations() {
    return this._steps.filter((s) => s.kind === "evaluation").length;
  }
  get nSkips() {
    return this._steps.filter((s) => s.kind === "none").length;
  }

  /** (S, A) the policy of the (lifted) weights on the ground world. */
  groundPolicy() {
    if (!this.abstraction) return this.learner.policy;
    return plan(this.ground, this.abstraction.liftWeights(this.learner.w), this.config).policy;
  }

  get metrics() {
    const s = this._steps[this._steps.length - 1];
    const [gs, pv, ggs, gpv] = s
      ? [s.goalSuccess, s.violations, s.groundGoalSuccess, s.groundViolations]
      : this._initial;
    return { goalSuccess: gs, violations: pv, groundGoalSuccess: ggs, groundViolations: gpv };
  }

  _measure() {
    return drain(this._measuring(this.learner.w, this.learner.policy));
  }

  /** The metrics of weights w (F,) whose policy on the taught world is ``policy`` (S, A), stepwise; changes nothing. */
  *_measuring(w, policy) {
    const world = this.world,
      ground = this.ground;
    const gs = goalSuccess(policy, world),
      pv = violationRate(policy, world);
    yield world.nStates * world.nStates * world.nActions;
    if (!this.abstraction) return [gs, pv, NaN, NaN];
    const g = plan(ground, this.abstraction.liftWeights(w), this.config).policy;
    yield this.config.iterations * ground.nStates * ground.nActions;
    const out = [gs, pv, goalSuccess(g, ground), violationRate(g, ground)];
    yield ground.nStates * ground.nStates * ground.nActions;
    return out;
  }

  /** The cell sweeps of replaying ``steps`` (records of this session's kind) into a fresh session (replayWork). */
  replayWork(steps) {
    const ground = this.abstraction ? [this.ground.nStates, this.ground.nActions] : null;
    return replayWork(
      steps.map((r) => r.kind),
      this.config,
      [this.world.nStates, this.world.nActions],
      ground,
    );
  }

  /** What a step or an undo changes, for rollback() (cheap: references and lengths, nothing is copied). */
  mark() {
    return {
      learner: this.learner,
      learnerMark: this.learner.mark(),
      steps: this._steps,
      nSteps: this._steps.length,
      undoLog: this._undoLog,
      ends: this._ends,
      endLog: this._endLog,
      es: this._es,
      proposal: this._proposal,
      streams: this._streams,
      initial: this._initial,
    };
  }

  /**
   * What a step computed now depends on, by identity and length (every commit, undo, reset, end of
   * an episode or rollback replaces or resizes one of them; the learner's generator is compared by
   * its state): a step computed ahead of its click (page/prefetch.js) is still the step the click
   * would compute while unchangedSince(token) holds.
   */
  token() {
    const l = this.learner;
    return [
      l,
      l.w,
      l.buffer,
      l.history,
      l.history.length,
      JSON.stringify(l.rng.getState()),
      this._steps,
      this._steps.length,
      this._undoLog,
      this._undoLog.length,
      this._ends,
      this._ends.length,
      this._es,
      this._proposal,
      this._streams,
      this.protocol,
      this.config,
      this.world,
    ];
  }

  /** Whether nothing a step depends on changed since ``token`` (a token() of this session). */
  unchangedSince(token) {
    const now = this.token();
    return (
      Array.isArray(token) && token.length === now.length && now.every((x, i) => x === token[i])
    );
  }

  /** Put the session back to a mark() taken earlier: every step, undo or reset since then is taken back. */
  rollback(m) {
    this.learner = m.learner;
    this.learner.restore(m.learnerMark);
    this._steps = m.steps;
    this._steps.length = m.nSteps;
    this._undoLog = m.undoLog;
    this._undoLog.length = m.nSteps;
    this._ends = m.ends;
    this._endLog = m.endLog;
    this._es = m.es;
    this._proposal = m.proposal;
    this._streams = m.streams;
    this._initial = m.initial;
  }

  /** The proposal in the robot's state: its planned action there (masked argmax) and pi(.|s). */
  _makeProposal() {
    const policy = this.learner.policy;
    const A = this.world.nActions;
    const s = this._es.state;
    return Object.freeze({
      state: s,
      action: propose(this._rules, policy, this._es),
      policy: policy.slice(s * A, (s + 1) * A),
      step: this._steps.length + 1,
      episode: this._es.episode,
    });
  }

  /** The robot's current state and planned action; shown for evaluation (a step after it records saw_proposal). */
  propose() {
    if (this._proposal === null) this._proposal = this._makeProposal();
    return this._proposal;
  }

  /**
   * Apply feedback on the current proposal, then let the robot act: all or nothing, stepwise
   * (normlab.teach.session's _step). Everything is computed first without changing the session
   * (the update on a copy of w with the batch drawn from a copy of the generator, its plan, the
   * metrics, the move, the next episode state); then, after the last yield, the learner's commit
   * (which checks before it changes anything) and the session's record are made at once. An
   * error anywhere, or closing the generator early, leaves the session as it was. ``saw``: what
   * the giver saw [before, after]; by default the proposal if it was shown (propose()), and the move.
   * ``ahead``: the step is computed ahead of its click (page/prefetch.js): it yields COMMIT
   * (stepwise.js) once only its commit is left.
   */
  *_stepping(feedback, rating, source, saw = null, ahead = false) {
    const [sawProposal, sawMove] = saw ?? [this._proposal !== null, true];
    const prop = this._proposal ?? this._makeProposal();
    const learner = this.learner;
    const pending = feedback === null ? null : learner.prepare(feedback); // validates first; changes nothing
    let w = learner.w;
    let planned = null;
    let policy = learner.policy;
    if (pending !== null) {
      w = yield* learner.updating(pending);
      if (!w.every(Number.isFinite)) {
        throw new Error(`update produced non-finite weights ${Array.from(w)}; nothing was changed`);
      }
      planned = plan(this.world, w, this.config);
      policy = planned.policy;
      yield this.config.iterations * this.world.nStates * this.world.nActions;
    }
    const moved = advance(this._rules, this._es, prop.action);
    const [gs, pv, ggs, gpv] = yield* this._measuring(w, policy);
    const kind = feedback === null ? "none" : feedback.kind;
    const rec = Object.freeze({
      step: this._steps.length + 1,
      episode: this._es.episode,
      state: prop.state,
      proposal: prop,
      kind,
      action: kind === "instruction" ? feedback.action : -1,
      rating,
      value: kind === "evaluation" ? feedback.value : NaN,
      source,
      weights: Float64Array.from(w),
      goalSuccess: gs,
      violations: pv,
      groundGoalSuccess: ggs,
      groundViolations: gpv,
      nextState: moved.nextState,
      episodeDone: moved.episodeDone,
      sawProposal: Boolean(sawProposal),
      sawMove: Boolean(sawMove),
    });
    const after = begin(this._rules, moved.after, this._streams);
    // everything is computed: a step computed ahead of its click (page/prefetch.js) waits here
    if (ahead) yield COMMIT;
    const before = { learner: learner.mark(), es: this._es };
    if (pending !== null) learner.commit(pending, w, planned); // raises before changing anything
    this._undoLog.push(before);
    this._steps.push(rec);
    this._proposal = null;
    this._es = after;
    return rec;
  }

  /**
   * Show the robot the right action here (0..4 or a name: "up", "right", "down", "left", "stay"); it
   * then acts. ``source``: "person" or "scripted" (a scripted person); ``sawMove``: the giver is
   * shown the robot's move afterwards. Under the study protocol the person instructs instead of
   * asking for the proposal: once propose() has shown it, this raises.
   */
  instruct(action, source = "person", sawMove = true) {
    return drain(this.instructing(action, source, sawMove));
  }

  /**
   * instruct, stepwise: the action is checked now (a bad one raises here), the step is the
   * generator returned. ``ahead``: it yields COMMIT (stepwise.js) before it commits, to wait there
   * for its click (page/prefetch.js); otherwise it yields only the work done.
   */
  instructing(action, source = "person", sawMove = true, { ahead = false } = {}) {
    checkGiver(source, sawMove);
    let a = action;
    if (typeof action === "string") {
      a = ACTIONS.indexOf(action.toLowerCase());
      if (a < 0)
        throw new Error(
          `unknown action '${action}': expected one of ${JSON.stringify([...ACTIONS].sort())}`,
        );
    }
    this.world.checkAction(a);
    if (this.protocol === "study" && this._proposal !== null)
      throw new Error(
        "the study protocol instructs without seeing the proposal, and it has been shown: " +
          "evaluate() it (or skip()); to instruct, do not call propose() first",
      );
    return this._stepping(
      instruction(this.state, a),
      null,
      source,
      [this._proposal !== null, sawMove],
      ahead,
    );
  }

  /** Rate the proposed action on the 5-point scale -2..+2; call propose() first. ``source``, ``sawMove`` as in instruct. */
  evaluate(rating, source = "person", sawMove = true) {
    return drain(this.evaluating(rating, source, sawMove));
  }

  /** evaluate, stepwise: the rating is checked now, the step is the generator returned. */
  evaluating(rating, source = "person", sawMove = true) {
    checkGiver(source, sawMove);
    if (!RATINGS.includes(rating)) {
      throw new Error(
        `rating must be one of [-2, -1, 0, 1, 2] (the study's 5-point scale), got ${JSON.stringify(rating)}`,
      );
    }
    if (this._proposal === null)
      throw new Error(
        "nothing to evaluate: call propose() to see the robot's planned action first",
      );
    const p = this._proposal;
    return this._stepping(fromRating(p.state, p.action, rating, this.ratingScale), rating, source, [
      true,
      sawMove,
    ]);
  }

  /** No feedback: the robot just takes its proposed action (seen or not). ``source``, ``sawMove`` as in instruct. */
  skip(source = "person", sawMove = true) {
    return drain(this.skipping(source, sawMove));
  }

  /** skip, stepwise. */
  skipping(source = "person", sawMove = true) {
    checkGiver(source, sawMove);
    return this._stepping(null, null, source, [this._proposal !== null, sawMove]);
  }

  /** The automated teacher of run_teacher: a MixedTeacher on the taught world (Sec. IV-B). */
  defaultTeacher(pInstruct = 0.5) {
    return new MixedTeacher(
      new DemonstrationTeacher(this.world),
      new EvaluativeTeacher(this.world),
      pInstruct,
    );
  }

  /**
   * Let an automated teacher continue for n steps (its draws at step t from the teacher stream of
   * t): by default the mixture of P(instruct) ``pInstruct``; ``teacher`` a teacher object, or the
   * name of a registered teacher or a mixture (teacher_specs.js), built on the taught world with
   * its default parameters (normlab's run_teacher).
   */
  runTeacher(nSteps, pInstruct = 0.5, teacher = null) {
    if (!Number.isInteger(nSteps) || nSteps < 1)
      throw new Error(`n_steps must be an int >= 1, got ${JSON.stringify(nSteps)}`);
    const t = this.teacherNamed(teacher ?? mixtureName(pInstruct));
    const out = [];
    for (let i = 0; i < nSteps; i++) out.push(this.teacherStep(t));
    return out;
  }

  /** A teacher object as it is, or a name's teacher (teacher_specs.js) built on the taught world. */
  teacherNamed(teacher) {
    if (typeof teacher === "string") return teacherSpec(teacher).make(this.world);
    if (teacher === null || typeof teacher !== "object" || typeof teacher.feedback !== "function")
      throw new Error(
        `teacher must be a teacher (with feedback(view, rng)) or a teacher's name, got ${String(teacher).slice(0, 60)}`,
      );
    return teacher;
  }

  /** One step of an automated teacher (runTeacher is n of these). */
  teacherStep(teacher) {
    return drain(this.teacherStepping(teacher));
  }

  /** teacherStep, stepwise (a page interleaves it with drawing; closed early, the step is not taken). */
  *teacherStepping(teacher) {
    const prop = this.propose();
    const m = this.metrics;
    const view = {
      world: this.world,
      state: prop.state,
      action: prop.action,
      policy: this.learner.policy,
      goalSuccess: m.goalSuccess,
      violations: m.violations,
    };
    const fb = teacher.feedback(view, this._streams.teacher(prop.step));
    return yield* this._stepping(fb, null, "teacher");
  }

  /**
   * Whether the robot is stuck (or slowly escaping) in this episode, and why (normlab's
   * TeachingSession.stall; stall.js's findStall over the steps of the current episode, with the
   * steps left before the step limit; ending it clears a stall).
   */
  stall() {
    const ep = [];
    for (let i = this._steps.length - 1; i >= 0; i--) {
      const r = this._steps[i];
      if (r.episode !== this._es.episode || r.episodeDone) break;
      ep.push(r);
    }
    ep.reverse();
    const A = this.world.nActions,
      s = this._es.state;
    return findStall(
      this.world,
      {
        states: ep.map((r) => r.state),
        nextStates: ep.map((r) => r.nextState),
        proposed: ep.map((r) => r.proposal.action),
        taught: ep.map((r) => r.action),
        policies: [
          ...ep.map((r) => r.proposal.policy),
          this.learner.policy.slice(s * A, (s + 1) * A),
        ],
      },
      undefined,
      undefined,
      this.maxSteps - this._es.t,
    );
  }

  /** ``start`` as a state an episode may start on: any non-goal state of the taught world (check_start). */
  checkStart(start) {
    const w = this.world;
    const goals = w.goalStates;
    if (!Number.isInteger(start) || start < 0 || start >= w.nStates || goals.includes(start)) {
      const where = this.abstraction ? "room" : "cell";
      throw new Error(
        `start must be a non-goal ${where} of '${w.name}': an int in 0..${w.nStates - 1} other ` +
          `than the goal states ${JSON.stringify(Array.from(goals))}, got ${String(JSON.stringify(start)).slice(0, 80)}`,
      );
    }
    return start;
  }

  /**
   * End the current episode now and begin the next one (normlab's end_episode): on ``start`` (any
   * non-goal state) or, with null, on a start cell drawn from the start stream of the next episode.
   * No feedback, no step: the learner is not updated. Recorded (episode_ends), undone like a step.
   */
  endEpisode(start = null, source = "person") {
    if (typeof source !== "string" || !RATING_SOURCES.includes(source))
      throw new Error(
        `source must be one of ${JSON.stringify(RATING_SOURCES)}, got ${JSON.stringify(source)}`,
      );
    const chosen = start !== null;
    if (chosen) this.checkStart(start);
    const es = this._es;
    const after = endEarly(this._rules, es, this._streams, chosen ? start : null);
    const rec = Object.freeze({
      afterStep: this._steps.length,
      episode: es.episode,
      state: es.state,
      start: after.state,
      chosen,
      source,
    });
    this._ends = [...this._ends, rec]; // new arrays: a rollback() to an earlier mark still works
    this._endLog = [...this._endLog, es];
    this._es = after;
    this._proposal = null;
    return rec;
  }

  /**
   * Take back the last step exactly, in constant time: every step keeps the learner's mark() and
   * the episode state from before it, and undo puts them back (normlab's TeachingSession.undo; the
   * mark holds the plan too, so nothing is computed).
   */
  undo() {
    return drain(this.undoing());
  }

  /** undo as a stepwise job (it has no work to spread: it returns at once). */
  // eslint-disable-next-line require-yield
  *undoing() {
    const ends = this._ends;
    if (ends.length && ends[ends.length - 1].afterStep === this._steps.length) {
      const end = ends[ends.length - 1];
      this._es = this._endLog[this._endLog.length - 1];
      this._proposal = null;
      this._ends = ends.slice(0, -1);
      this._endLog = this._endLog.slice(0, -1);
      return end;
    }
    if (!this._steps.length) throw new Error("nothing to undo: the session has no steps");
    const last = this._steps[this._steps.length - 1];
    const before = this._undoLog[this._undoLog.length - 1];
    this.learner.restore(before.learner);
    this.learner.history = this.learner.history.slice(); // a mark taken before the undo keeps the longer one
    this._es = before.es;
    this._proposal = null;
    this._steps = this._steps.slice(0, -1); // new arrays: a rollback() to a mark before the undo still works
    this._undoLog = this._undoLog.slice(0, -1);
    return last;
  }

  /** The old undo, the tests' reference: replay all earlier steps into a fresh session. */
  *undoingByReplay() {
    const n = this._steps.length;
    const lastEnd = this._ends[this._ends.length - 1];
    let last, steps, ends;
    if (lastEnd && lastEnd.afterStep === n) {
      [last, steps, ends] = [lastEnd, this._steps, this._ends.slice(0, -1)];
    } else {
      if (!n) throw new Error("nothing to undo: the session has no steps");
      [last, steps, ends] = [
        this._steps[n - 1],
        this._steps.slice(0, -1),
        this._ends.filter((e) => e.afterStep < n),
      ];
    }
    const again = this.fresh();
    let k = 0;
    for (const rec of steps) {
      for (; k < ends.length && ends[k].afterStep === rec.step - 1; k++) again._replayEnd(ends[k]);
      yield* again._replayStep(rec);
    }
    for (; k < ends.length; k++) again._replayEnd(ends[k]);
    Object.assign(this, again);
    return last;
  }

  /** Make a recorded episode end again (its chosen start, or the start stream's draw). */
  _replayEnd(rec) {
    return this.endEpisode(rec.chosen ? rec.start : null, rec.source);
  }

  /**
   * Give one recorded step's feedback again, stepwise; a recorded proposal within `tolerance` of
   * the argmax (a near tie) is taken.
   */
  *_replayStep(rec, tolerance = 0) {
    let prop = this.propose();
    if (
      rec.state === prop.state &&
      rec.proposal.action !== prop.action &&
      isProposal(this._rules, this.learner.policy, this._es, rec.proposal.action, tolerance)
    ) {
      prop = this._proposal = Object.freeze({ ...prop, action: rec.proposal.action });
    }
    if (rec.state !== prop.state || rec.proposal.action !== prop.action) {
      throw new Error(
        `step ${rec.step} does not replay: recorded state/action ` +
          `${rec.state}/${rec.proposal.action}, replayed ${prop.state}/${prop.action}`,
      );
    }
    let fb = null;
    if (rec.kind === "instruction") fb = instruction(rec.state, this.world.checkAction(rec.action));
    else if (rec.kind === "evaluation") fb = evaluation(rec.state, rec.proposal.action, rec.value);
    return yield* this._stepping(fb, rec.rating, rec.source, [rec.sawProposal, rec.sawMove]);
  }

  /** The session as a JSON-ready object of the session format (VERSION). */
  toDict() {
    return {
      format: FORMAT,
      version: VERSION,
      producer: PRODUCER,
      world: worldSpec(this.ground, this._paperName),
      teach_on: this.teachOn,
      config: { ...this.config },
      seed: this.seed,
      rating_scale: this.ratingScale,
      max_steps: this.maxSteps,
      protocol: this.protocol,
      n_steps: this.nSteps,
      steps: this._steps.map(stepToDict),
      episode_ends: this._ends.map(endToDict),
    };
  }

  toJSON() {
    return this.toDict();
  }

  /** The session as a TrainingRun-like object of per-step arrays (index 0: before any feedback). */
  asRun() {
    const s = this._steps;
    const [gs0, pv0, ggs0, gpv0] = this._initial;
    return {
      goalSuccess: [gs0, ...s.map((r) => r.goalSuccess)],
      violations: [pv0, ...s.map((r) => r.violations)],
      groundGoalSuccess: [ggs0, ...s.map((r) => r.groundGoalSuccess)],
      groundViolations: [gpv0, ...s.map((r) => r.groundViolations)],
      weights: [new Array(this.world.nFeatures).fill(0), ...s.map((r) => Array.from(r.weights))],
      kind: [null, ...s.map((r) => r.kind)],
    };
  }
}

/** Raise unless (source, sawMove) are those of a person's or a scripted person's step (_check_giver). */
function checkGiver(source, sawMove) {
  if (typeof source !== "string" || !RATING_SOURCES.includes(source)) {
    throw new Error(
      `source must be one of ${JSON.stringify(RATING_SOURCES)} (an automated teacher teaches ` +
        `through runTeacher), got ${JSON.stringify(source)}`,
    );
  }
  if (typeof sawMove !== "boolean")
    throw new TypeError(`saw_move must be true or false, got ${JSON.stringify(sawMove)}`);
}

/**
 * Raise unless what step ``r`` says its giver saw is possible under ``protocol``
 * (normlab.teach.session_replay.check_seen): an evaluation rates a proposal that was shown, an
 * automated teacher sees every proposal, and under the study protocol a person (or a scripted
 * person) instructs without having seen it.
 */
export function checkSeen(r, protocol) {
  if (r.source === "teacher" && !r.sawProposal)
    throw new Error(
      `session file: step ${r.step} is the automated teacher's, which sees the proposal`,
    );
  if (r.kind === "evaluation" && !r.sawProposal)
    throw new Error(
      `session file: step ${r.step} evaluates a proposal its giver did not see ('saw_proposal' false)`,
    );
  if (protocol === "study" && r.kind === "instruction" && r.source !== "teacher" && r.sawProposal)
    throw new Error(
      `session file: step ${r.step} instructs after seeing the proposal, which the study ` +
        `protocol does not allow`,
    );
}

/**
 * A session rebuilt from a file (text or object) by replaying its recorded feedback; checks that
 * the replayed numbers equal the recorded ones within ``tolerance`` (default CROSS_TOLERANCE for every
 * file, whoever wrote it; 0: bit for bit). ``limits``: the bounds of session_limits.LIMITS, or others.
 */
export function sessionFromDict(source, options = {}) {
  return drain(sessionLoader(source, options).replay());
}

/**
 * sessionFromDict in two parts: every check that needs no replay (format, settings, limits, the
 * work of the replay) now, and the replay as a stepwise computation. Returns ``{session, nSteps,
 * work, replay}``: ``session`` is the fresh session the replay fills (its world and settings can
 * be looked at first), ``nSteps`` the file's steps, ``work`` the cell sweeps of their replay, and
 * ``replay()`` a generator that returns the session once every step has replayed and compared
 * equal (an error names the first step that does not).
 */
export function sessionLoader(source, { tolerance = null, world = null, limits = LIMITS } = {}) {
  const d = parseSession(source, limits);
  const ground = worldFromSpec(d.world, limits); // its size is checked before it is built
  if (world !== null) {
    const strip = (spec) => JSON.stringify(stripName(spec));
    if (strip(worldSpec(ground)) !== strip(worldSpec(world))) {
      throw new Error(`the file is a session of world '${ground.name}', not of '${world.name}'`);
    }
  }
  let config;
  try {
    config = learnerConfig(d.config);
  } catch (e) {
    throw new Error(`session file has bad settings: ${e.message}`, { cause: e });
  }
  checkLimit("maxIterations", config.iterations, "sweeps of Algorithm 1", limits);
  checkLimit(
    "maxInstructionSteps",
    config.instruction_steps,
    "gradient steps per instruction",
    limits,
  );
  checkLimit("maxInstructionBatch", config.instruction_batch, "instruction batch", limits);
  // the ground world's sizes bound the taught world's (an abstraction is smaller): checked before
  // the session is built, as building it plans and measures once
  checkLimit(
    "maxSliceWork",
    sliceWork(config, [ground.nStates, ground.nActions]),
    "cell sweeps between two chances for the page to draw",
    limits,
  );
  let session;
  try {
    session = new TeachingSession({
      world: d.world.type === "paper" ? d.world.paper : ground,
      context: ground.violatingFeatures,
      teachOn: d.teach_on ?? null,
      config,
      seed: d.seed,
      ratingScale: d.rating_scale ?? 1.0, // a file without one: value = rating (SESSION_KEYS)
      maxSteps: d.max_steps ?? 100,
      protocol: fileStr(d.protocol ?? "free", "", "protocol", PROTOCOLS),
    });
  } catch (e) {
    throw new Error(`session file has bad settings: ${e.message}`, { cause: e });
  }
  const w = session.world;
  const sizes = {
    nStates: w.nStates,
    nActions: w.nActions,
    ratingScale: session.ratingScale,
    version: d.version,
  };
  const steps = d.steps.map((r, i) => stepFromDict(r, i + 1, w.nFeatures, sizes));
  for (const r of steps) checkSeen(r, session.protocol);
  const work = session.replayWork(steps);
  checkLimit("maxWork", work, "cell sweeps of replay work", limits);
  const ends = [];
  for (const [i, r] of (d.episode_ends ?? []).entries()) {
    const after = ends.length ? ends[ends.length - 1].afterStep : 0;
    ends.push(endFromDict(r, i + 1, steps.length, w.nStates, after));
  }
  const tol = tolerance ?? CROSS_TOLERANCE;
  let k = 0;
  function endsAfter(n) {
    for (; k < ends.length && ends[k].afterStep === n; k++) {
      let mine;
      try {
        mine = session._replayEnd(ends[k]);
      } catch (e) {
        throw new Error(`session file does not replay: ${e.message}`, { cause: e });
      }
      compareEnd(ends[k], mine, k + 1);
    }
  }
  function* replay() {
    for (const rec of steps) {
      endsAfter(rec.step - 1);
      let mine;
      try {
        mine = yield* session._replayStep(rec, tol);
      } catch (e) {
        throw new Error(`session file does not replay: ${e.message}`, { cause: e });
      }
      compareStep(rec, mine, tol);
    }
    endsAfter(steps.length);
    return session;
  }
  return { session, nSteps: steps.length, work, replay };
}

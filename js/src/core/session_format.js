// The teaching-session file format, version 1: the mirror of normlab.teach.session_format.
// A session file is a JSON object {format, version, world, teach_on, config, seed,
// rating_scale, max_steps, n_steps, steps: [...]} whose steps record the proposal, the
// feedback and the result of every step. Files written here load in Python
// (TeachingSession.load) and files written by Python load here (sessionFromDict). The world's
// description is world_specs.js's; the bounds on what a file may ask for, session_limits.js's.

import { RATINGS } from "./feedback.js";
import { checkLimit, LIMITS } from "./session_limits.js";
import { close, REPLAY_TOLERANCE } from "./tolerance.js";

export const FORMAT = "normlab.teaching-session";
export const VERSION = 1;
export const STEP_KINDS = Object.freeze(["instruction", "evaluation", "none"]);
export const SOURCES = Object.freeze(["person", "teacher"]);
/** Written into files made here, so that a reader knows whose arithmetic made the weights. */
export const PRODUCER = "normlab-js 0.1.0";
/**
 * How far a replayed number may be from the recorded one, for every file (CROSS_TOLERANCE):
 * |a - b| <= CROSS_TOLERANCE * max(1, |a|, |b|). Another machine, browser or language rounds the
 * last bits differently; tolerance 0 asks for bit for bit.
 */
export const CROSS_TOLERANCE = REPLAY_TOLERANCE;

/** NaN as null (strict JSON has no NaN), and back. */
export const num = (x) => (Number.isNaN(x) ? null : x);
export const unnum = (x) => (x === null ? NaN : Number(x));

export function stepToDict(r) {
  return {
    step: r.step,
    episode: r.episode,
    state: r.state,
    proposed_action: r.proposal.action,
    policy: Array.from(r.proposal.policy),
    kind: r.kind,
    action: r.action,
    rating: r.rating,
    value: num(r.value),
    source: r.source,
    weights: Array.from(r.weights),
    goal_success: num(r.goalSuccess),
    violations: num(r.violations),
    ground_goal_success: num(r.groundGoalSuccess),
    ground_violations: num(r.groundViolations),
    next_state: r.nextState,
    episode_done: r.episodeDone,
  };
}

/** The fields of a step's JSON object (all required; no others): normlab.session_format.STEP_KEYS. */
export const STEP_KEYS = Object.freeze(["step", "episode", "state", "proposed_action", "policy", "kind", "action", "rating",
  "value", "source", "weights", "goal_success", "violations", "ground_goal_success", "ground_violations", "next_state",
  "episode_done"]);
const KEYS = STEP_KEYS;
/** The fields of a session file (normlab.session_format.SESSION_KEYS): no others are accepted. */
export const SESSION_KEYS = Object.freeze(["format", "version", "world", "config", "seed", "steps", "producer", "teach_on",
  "rating_scale", "max_steps", "n_steps"]);

/** The i-th (1-based) step of a file, checked (normlab.session_format.step_from_dict). */
export function stepFromDict(r, i, nFeatures) {
  if (!r || typeof r !== "object" || Array.isArray(r)) throw new Error(`session file: step ${i} must be an object`);
  for (const k of KEYS) if (!(k in r)) throw new Error(`session file: step ${i} lacks '${k}'`);
  const unknown = Object.keys(r).filter((k) => !KEYS.includes(k)).sort();
  if (unknown.length) throw new Error(`session file: step ${i} has unknown fields ${JSON.stringify(unknown)}`);
  if (!STEP_KINDS.includes(r.kind)) throw new Error(`session file: step ${i} has unknown kind ${JSON.stringify(r.kind)}`);
  if (!SOURCES.includes(r.source)) throw new Error(`session file: step ${i} has unknown source ${JSON.stringify(r.source)}`);
  if (typeof r.episode_done !== "boolean") throw new Error(`session file: step ${i} has 'episode_done' ${JSON.stringify(r.episode_done)}, not true or false`);
  for (const k of ["value", "goal_success", "violations", "ground_goal_success", "ground_violations"]) {
    if (r[k] !== null && !(typeof r[k] === "number" && Number.isFinite(r[k]))) {
      throw new Error(`session file: step ${i} has '${k}' ${JSON.stringify(r[k])}, not a finite number or null`);
    }
  }
  if (!Array.isArray(r.policy) || !r.policy.every((x) => typeof x === "number" && Number.isFinite(x))) {
    throw new Error(`session file: step ${i} has a 'policy' that is not a list of finite numbers`);
  }
  if (!STEP_KINDS.includes(r.kind)) throw new Error(`session file: step ${i} has unknown kind ${JSON.stringify(r.kind)}`);
  if (r.rating !== null && !RATINGS.includes(r.rating)) {
    throw new Error(`session file: step ${i} has rating ${JSON.stringify(r.rating)}, not one of [-2, -1, 0, 1, 2]`);
  }
  for (const k of ["step", "episode", "state", "proposed_action", "action", "next_state"]) {
    if (!Number.isInteger(r[k])) throw new Error(`session file: step ${i} is malformed ('${k}' must be an int, got ${JSON.stringify(r[k])})`);
  }
  if (r.step !== i) throw new Error(`session file: step ${i} is numbered ${r.step}`);
  if (!Array.isArray(r.weights) || r.weights.length !== nFeatures || !r.weights.every((x) => typeof x === "number" && Number.isFinite(x))) {
    throw new Error(`session file: step ${i} weights must have ${nFeatures} entries`);
  }
  const value = r.value === null ? NaN : r.value;
  if (r.kind === "evaluation" && !(typeof value === "number" && Number.isFinite(value))) {
    throw new Error(`session file: evaluation at step ${i} has no value`);
  }
  return {
    step: r.step,
    episode: r.episode,
    state: r.state,
    proposal: { state: r.state, action: r.proposed_action, policy: Float64Array.from(r.policy), step: r.step, episode: r.episode },
    kind: r.kind,
    action: r.action,
    rating: r.rating,
    value,
    source: String(r.source),
    weights: Float64Array.from(r.weights),
    goalSuccess: unnum(r.goal_success),
    violations: unnum(r.violations),
    groundGoalSuccess: unnum(r.ground_goal_success),
    groundViolations: unnum(r.ground_violations),
    nextState: r.next_state,
    episodeDone: Boolean(r.episode_done),
  };
}

/** A parsed, checked session object from JSON text (or an object): errors name what is wrong. */
export function parseSession(source, limits = LIMITS) {
  let d = source;
  if (typeof source === "string") {
    checkLimit("maxBytes", source.length, "characters", limits);
    try {
      d = JSON.parse(source);
    } catch (e) {
      throw new Error(`not a normlab session: the data is not JSON (${e.message})`);
    }
  }
  if (!d || typeof d !== "object" || Array.isArray(d)) throw new Error("not a normlab session: expected a JSON object");
  if (d.format !== FORMAT) throw new Error(`not a normlab session: format is ${JSON.stringify(d.format)}, expected '${FORMAT}'`);
  if (d.version !== VERSION) throw new Error(`unsupported session version ${JSON.stringify(d.version)}: this reader reads version ${VERSION} only`);
  for (const k of ["world", "config", "seed", "steps"]) if (!(k in d)) throw new Error(`session file lacks the field '${k}'`);
  const unknown = Object.keys(d).filter((k) => !SESSION_KEYS.includes(k)).sort();
  if (unknown.length) throw new Error(`session file has unknown fields ${JSON.stringify(unknown)} (a file of a newer normlab?)`);
  if (!Array.isArray(d.steps)) throw new Error("session file: 'steps' must be a list");
  checkLimit("maxRecordedSteps", d.steps.length, "recorded steps", limits);
  if (!d.config || typeof d.config !== "object" || Array.isArray(d.config)) {
    throw new Error(`session file: 'config' must be an object of learner settings, got ${JSON.stringify(d.config)}`);
  }
  if (d.n_steps !== undefined && d.n_steps !== null && d.n_steps !== d.steps.length) {
    throw new Error(`session file: 'n_steps' is ${JSON.stringify(d.n_steps)} but the file holds ${d.steps.length} steps`);
  }
  return d;
}

const same = close; // normlab.tolerance.close: |a - b| <= tol * max(1, |a|, |b|)

/**
 * Raise unless every recorded field of a step equals the replayed one (normlab.session_format.compare_step):
 * integers, strings and flags exactly, the evaluation value exactly, numbers within ``tol``.
 */
export function compareStep(recorded, replayed, tol) {
  const n = recorded.step;
  const differ = (key, mine, theirs) => {
    const what = key === "weights" ? "weights differ" : `'${key}' differs`;
    throw new Error(`session file does not replay within ${tol}: ${what} at step ${n} (recorded ${JSON.stringify(Array.from([].concat(theirs))).slice(0, 200)}, replayed ${JSON.stringify(Array.from([].concat(mine))).slice(0, 200)})`);
  };
  for (const [key, mine, theirs] of [["episode", replayed.episode, recorded.episode], ["state", replayed.state, recorded.state],
    ["proposed_action", replayed.proposal.action, recorded.proposal.action], ["kind", replayed.kind, recorded.kind],
    ["action", replayed.action, recorded.action], ["rating", replayed.rating, recorded.rating],
    ["source", replayed.source, recorded.source], ["next_state", replayed.nextState, recorded.nextState],
    ["episode_done", replayed.episodeDone, recorded.episodeDone]]) {
    if (mine !== theirs) differ(key, mine, theirs);
  }
  if (!same(replayed.value, recorded.value, 0)) differ("value", replayed.value, recorded.value);
  for (const [key, mine, theirs] of [["weights", replayed.weights, recorded.weights], ["policy", replayed.proposal.policy, recorded.proposal.policy]]) {
    if (mine.length !== theirs.length || !Array.from(mine).every((x, i) => same(x, theirs[i], tol))) differ(key, Array.from(mine), Array.from(theirs));
  }
  for (const [key, mine, theirs] of [["goal_success", replayed.goalSuccess, recorded.goalSuccess], ["violations", replayed.violations, recorded.violations],
    ["ground_goal_success", replayed.groundGoalSuccess, recorded.groundGoalSuccess], ["ground_violations", replayed.groundViolations, recorded.groundViolations]]) {
    if (!same(mine, theirs, tol)) differ(key, mine, theirs);
  }
}

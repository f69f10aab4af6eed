// The teaching-session file format, version 1: the mirror of normlab/session_format.py.
// A session file is a JSON object {format, version, world, teach_on, config, seed,
// rating_scale, max_steps, n_steps, steps: [...]} whose steps record the proposal, the
// feedback and the result of every step. Files written here load in Python
// (TeachingSession.load) and files written by Python load here (sessionFromDict).

import { GridWorld, World, paperWorld, PAPER_MAPS } from "./worlds.js";
import { RATINGS } from "./learning.js";
import { close } from "./tolerance.js";

export const FORMAT = "normlab.teaching-session";
export const VERSION = 1;
export const STEP_KINDS = Object.freeze(["instruction", "evaluation", "none"]);
export const SOURCES = Object.freeze(["person", "teacher"]);
/** Written into files made here, so that a reader knows whose arithmetic made the weights. */
export const PRODUCER = "normlab-js 0.1.0";

/** NaN as null (strict JSON has no NaN), and back. */
export const num = (x) => (Number.isNaN(x) ? null : x);
export const unnum = (x) => (x === null ? NaN : Number(x));

/** A JSON description of a world (normlab.session_format.world_spec). */
export function worldSpec(world, paperName = null) {
  const base = {
    goal_features: world.goalFeatures.slice(),
    violating_features: world.violatingFeatures.slice(),
    start_features: world.startFeatures.slice(),
    name: world.name,
  };
  if (paperName !== null) return { type: "paper", paper: paperName, ...base };
  if (world instanceof GridWorld) return { type: "grid", feature_map: world.featureMap.map((r) => r.slice()), n_features: world.nFeatures, ...base };
  const S = world.nStates, A = world.nActions, F = world.nFeatures;
  return {
    type: "world",
    features: Array.from({ length: S }, (_, s) => Array.from(world.phi.subarray(s * F, (s + 1) * F))),
    next_states: Array.from({ length: S }, (_, s) => Array.from(world.next.subarray(s * A, (s + 1) * A))),
    ...base,
  };
}

export function worldFromSpec(spec) {
  if (!spec || typeof spec !== "object" || !("type" in spec)) {
    throw new Error(`session file: 'world' must be an object with a 'type', got ${JSON.stringify(spec)}`);
  }
  const need = (k) => {
    if (!(k in spec)) throw new Error(`session file: world description lacks '${k}'`);
    return spec[k];
  };
  const opts = () => ({ goalFeatures: need("goal_features"), violatingFeatures: need("violating_features"), startFeatures: need("start_features"), name: need("name") });
  if (spec.type === "paper") return paperWorld(need("paper"), need("violating_features"));
  if (spec.type === "grid") return new GridWorld(need("feature_map"), { ...opts(), nFeatures: need("n_features") });
  if (spec.type === "world") return new World(need("features"), need("next_states"), opts());
  throw new Error(`session file: unknown world type '${spec.type}'`);
}

/** The name of a paper world if ``world`` is exactly one (map and features), else null. */
export function paperNameOf(world) {
  if (!(world instanceof GridWorld) || !(world.name in PAPER_MAPS)) return null;
  const ref = PAPER_MAPS[world.name];
  const same = world.nFeatures === 5 && JSON.stringify(world.featureMap) === JSON.stringify(ref)
    && JSON.stringify(world.goalFeatures) === "[4]" && JSON.stringify(world.startFeatures) === "[0]";
  return same ? world.name : null;
}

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

/**
 * Bounds on what a file may ask the page to do (normlab.session_limits.Limits, with a smaller
 * budget of work, and one more). Work counts cell sweeps as replay_work does; this code replays
 * 3e7 to 8e7 of them a second (measured in Chromium 156 and node 20 on the 2 busy cores of the
 * machine that built the book: about 6e7 for the test/vectors sessions, 8e7 for instructions,
 * 3e7 for evaluations with 1000 sweeps). So maxWork = 2e9 replays in about 25 s, at most about a
 * minute, in slices with progress and a stop (panel.js), never blocking the page: it admits what a
 * reader teaches here (a 6x6 session of about 1000 instructions at the paper's settings; 135 steps
 * with 118 instructions are 2.3e8) and refuses a 1 KB file asking for hours. maxSliceWork = 6e6
 * (sliceWork: the most work between two chances for the page to draw) is about 100 ms, at most
 * 200 ms: it admits a 32x32 grid (S S A = 5.2e6) and 1000 sweeps on the paper worlds. A caller
 * may pass other limits, as to normlab's loader.
 */
export const LIMITS = Object.freeze({
  maxBytes: 64 * 2 ** 20, maxRecordedSteps: 50000, maxStates: 1024, maxActions: 8, maxFeatures: 256,
  maxIterations: 1000, maxInstructionSteps: 10000, maxInstructionBatch: 100000, maxWork: 2e9, maxSliceWork: 6e6,
});

/** Cell sweeps of replaying steps of ``kinds`` (normlab.session_limits.replay_work). */
export function replayWork(kinds, config, [s, a], ground = null) {
  const plan = config.iterations * s * a;
  let measure = plan + s * s * a;
  if (ground) measure += config.iterations * ground[0] * ground[1] + ground[0] * ground[0] * ground[1];
  const nInstr = kinds.filter((k) => k === "instruction").length, nEval = kinds.filter((k) => k === "evaluation").length;
  return kinds.length * measure + nInstr * 2 * plan * config.instruction_steps + nEval * 2 * plan;
}

/**
 * The most cell sweeps between two yields of a session's stepwise work (stepwise.js): a gradient
 * step (2 K S A), a plan (K S A) or a measure (the goal-success walk, S S A), on the taught world
 * or (plans and measures) on the ground world; a page draws between two of these at the earliest.
 */
export function sliceWork(config, [s, a], ground = null) {
  const k = config.iterations;
  let most = Math.max(2 * k * s * a, s * s * a);
  if (ground) most = Math.max(most, k * ground[0] * ground[1], ground[0] * ground[0] * ground[1]);
  return most;
}

/** Raise unless ``value`` (``what`` the file asks for) is within the limit ``name``. */
export function checkLimit(name, value, what, limits = LIMITS) {
  if (value > limits[name]) {
    throw new Error(`session file asks for ${what} = ${value}, over the page's limit ${name} = ${limits[name]}`);
  }
}

/**
 * Raise unless the world a file's spec describes is within the limits (states, actions, features),
 * before it is built. A malformed spec passes here: worldFromSpec names what is wrong with it.
 */
export function checkWorldSpec(spec, limits = LIMITS) {
  if (!spec || typeof spec !== "object") return;
  const len = (x) => (Array.isArray(x) ? x.length : 0);
  if (spec.type === "grid") {
    const fm = spec.feature_map;
    // a map as text holds at most one cell per character that is not a space
    const cells = typeof fm === "string" ? fm.replace(/\s/g, "").length : Array.isArray(fm) ? fm.reduce((n, row) => n + len(row), 0) : 0;
    checkLimit("maxStates", cells, "world states", limits);
    if (typeof spec.n_features === "number") checkLimit("maxFeatures", spec.n_features, "features", limits);
  } else if (spec.type === "world") {
    checkLimit("maxStates", len(spec.features), "world states", limits);
    checkLimit("maxFeatures", len(len(spec.features) ? spec.features[0] : []), "features", limits);
    checkLimit("maxActions", len(len(spec.next_states) ? spec.next_states[0] : []), "actions", limits);
  }
}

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

// The teaching-session file format, version 1: the mirror of normlab/session_format.py.
// A session file is a JSON object {format, version, world, teach_on, config, seed,
// rating_scale, max_steps, n_steps, steps: [...]} whose steps record the proposal, the
// feedback and the result of every step. Files written here load in Python
// (TeachingSession.load) and files written by Python load here (sessionFromDict).

import { GridWorld, World, paperWorld, PAPER_MAPS } from "./worlds.js";
import { RATINGS } from "./learning.js";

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

const KEYS = ["step", "episode", "state", "proposed_action", "policy", "kind", "action", "rating", "value", "source",
  "weights", "goal_success", "violations", "ground_goal_success", "ground_violations", "next_state", "episode_done"];

/** The i-th (1-based) step of a file, checked (normlab.session_format.step_from_dict). */
export function stepFromDict(r, i, nFeatures) {
  if (!r || typeof r !== "object" || Array.isArray(r)) throw new Error(`session file: step ${i} must be an object`);
  for (const k of KEYS) if (!(k in r)) throw new Error(`session file: step ${i} lacks '${k}'`);
  if (!STEP_KINDS.includes(r.kind)) throw new Error(`session file: step ${i} has unknown kind ${JSON.stringify(r.kind)}`);
  if (r.rating !== null && !RATINGS.includes(r.rating)) {
    throw new Error(`session file: step ${i} has rating ${JSON.stringify(r.rating)}, not one of [-2, -1, 0, 1, 2]`);
  }
  for (const k of ["step", "episode", "state", "proposed_action", "action", "next_state"]) {
    if (!Number.isInteger(r[k])) throw new Error(`session file: step ${i} is malformed ('${k}' must be an int, got ${JSON.stringify(r[k])})`);
  }
  if (r.step !== i) throw new Error(`session file: step ${i} is numbered ${r.step}`);
  if (!Array.isArray(r.weights) || r.weights.length !== nFeatures || !r.weights.every((x) => typeof x === "number")) {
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
export function parseSession(source) {
  let d = source;
  if (typeof source === "string") {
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
  if (!Array.isArray(d.steps)) throw new Error("session file: 'steps' must be a list");
  return d;
}

// The teaching-session file format, version 3 (version 1 and 2 files still read): the mirror of
// normlab.teach.session_format. A session file is a JSON object {format, version, world, teach_on,
// config, seed, rating_scale, max_steps, protocol, n_steps, steps: [...], episode_ends: [...]}
// whose episode ends record the episodes the teacher ended early, and whose steps record the
// proposal, the feedback, who gave it and what they saw, and the result of every step. Files written here load in Python
// (TeachingSession.load) and files written by Python load here (sessionFromDict). The world's
// description is world_specs.js's; the bounds on what a file may ask for, session_limits.js's.

import { RATINGS } from "./feedback.js";
import {
  checkLimit,
  fileBool,
  fileInt,
  fileList,
  fileNumber,
  fileNumbers,
  fileStr,
  LIMITS,
  short,
} from "./session_limits.js";
import { close, REPLAY_TOLERANCE } from "./tolerance.js";

export const FORMAT = "normlab.teaching-session";
/**
 * The version written here (VERSION). Version 2 added the protocol ("protocol"), who gave each step
 * ("source" may be "scripted") and what the giver saw ("saw_proposal", "saw_move"). A version 1
 * file reads as the free protocol, every step seen before and after. Version 3 added the episodes
 * the teacher ended early ("episode_ends"); a version 1 or 2 file has none.
 */
export const VERSION = 3;
/** The versions read here (READ_VERSIONS). */
export const READ_VERSIONS = Object.freeze([1, 2, 3]);
/** The session fields each version added after version 1 (FIELDS_SINCE): refused in older files. */
export const FIELDS_SINCE = Object.freeze({ protocol: 2, episode_ends: 3 });
/** The fields of an episode end's JSON object (END_KEYS): all required, no others. */
export const END_KEYS = Object.freeze([
  "after_step",
  "episode",
  "state",
  "start",
  "chosen",
  "source",
]);
export const STEP_KINDS = Object.freeze(["instruction", "evaluation", "none"]);
/** Who gave a step's feedback: the person, an automated teacher, or a scripted person (a demonstration). */
export const SOURCES = Object.freeze(["person", "teacher", "scripted"]);
/** The sources whose evaluations are ratings on the 5-point scale (an automated teacher gives f itself). */
export const RATING_SOURCES = Object.freeze(["person", "scripted"]);
/**
 * How a session is taught (PROTOCOLS): "free", the proposal is on screen before every choice;
 * "study", the paper's study (Sec. III-A): the person first chooses to instruct or to evaluate, and
 * only an evaluation shows the proposal; an instruction is given without seeing it.
 */
export const PROTOCOLS = Object.freeze(["free", "study"]);
/** The step fields that version 2 added, with what a version 1 step means by them (V1_STEP_DEFAULTS). */
export const V1_STEP_DEFAULTS = Object.freeze({ saw_proposal: true, saw_move: true });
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
    saw_proposal: r.sawProposal,
    saw_move: r.sawMove,
  };
}

/** The fields of a step's JSON object (all required; no others): STEP_KEYS. */
export const STEP_KEYS = Object.freeze([
  "step",
  "episode",
  "state",
  "proposed_action",
  "policy",
  "kind",
  "action",
  "rating",
  "value",
  "source",
  "weights",
  "goal_success",
  "violations",
  "ground_goal_success",
  "ground_violations",
  "next_state",
  "episode_done",
  "saw_proposal",
  "saw_move",
]);
/** The fields of a session file (SESSION_KEYS): no others are accepted. */
export const SESSION_KEYS = Object.freeze([
  "format",
  "version",
  "world",
  "config",
  "seed",
  "steps",
  "producer",
  "teach_on",
  "rating_scale",
  "max_steps",
  "n_steps",
  "protocol",
  "episode_ends",
]);

/** An episode end (EpisodeEnd) as the JSON object of the format. */
export function endToDict(e) {
  return {
    after_step: e.afterStep,
    episode: e.episode,
    state: e.state,
    start: e.start,
    chosen: e.chosen,
    source: e.source,
  };
}

/**
 * The i-th (1-based) episode end of a file, checked (end_from_dict): afterStep in after..nSteps
 * (the ends are in the order they were made), states in the taught world when its size is given.
 */
export function endFromDict(r, i, nSteps, nStates = null, after = 0) {
  if (!r || typeof r !== "object" || Array.isArray(r))
    throw new Error(`session file: episode end ${i} must be an object, got ${short(r)}`);
  for (const k of END_KEYS)
    if (!(k in r)) throw new Error(`session file: episode end ${i} lacks '${k}'`);
  const unknown = Object.keys(r)
    .filter((k) => !END_KEYS.includes(k))
    .sort();
  if (unknown.length)
    throw new Error(`session file: episode end ${i} has unknown fields ${short(unknown)}`);
  const at = `episode end ${i} `;
  const topS = nStates === null ? null : nStates - 1;
  return Object.freeze({
    afterStep: fileInt(r.after_step, at, "after_step", after, nSteps),
    episode: fileInt(r.episode, at, "episode", 1),
    state: fileInt(r.state, at, "state", 0, topS),
    start: fileInt(r.start, at, "start", 0, topS),
    chosen: fileBool(r.chosen, at, "chosen"),
    source: fileStr(r.source, at, "source", RATING_SOURCES),
  });
}

/** Raise unless a replayed episode end equals the recorded one, field by field (compare_end). */
export function compareEnd(recorded, replayed, i) {
  const mine = endToDict(replayed),
    theirs = endToDict(recorded);
  for (const k of END_KEYS) {
    if (mine[k] !== theirs[k])
      throw new Error(
        `session file does not replay exactly: '${k}' differs at episode end ${i} ` +
          `(recorded ${short(theirs[k])}, replayed ${short(mine[k])})`,
      );
  }
}

const KEYS = STEP_KEYS;

/**
 * The i-th (1-based) step of a file, checked (step_from_dict); an error names the step and the
 * field. Every field of STEP_KEYS must be there with its type and range (states and actions in the
 * taught world when its sizes are given), and the feedback fields must agree with the kind: an
 * instruction has an action and no value, an evaluation a finite value (and, from a person or a
 * scripted person, the rating it came from: value = rating * ratingScale), a skip neither. A step
 * of a ``version`` 1 file has no saw_* fields (V1_STEP_DEFAULTS).
 */
export function stepFromDict(
  r,
  i,
  nFeatures,
  { nStates = null, nActions = null, ratingScale = null, version = VERSION } = {},
) {
  if (!r || typeof r !== "object" || Array.isArray(r)) {
    throw new Error(`session file: step ${i} must be an object, got ${short(r)}`);
  }
  if (version === 1) {
    for (const key of Object.keys(V1_STEP_DEFAULTS)) {
      if (key in r)
        throw new Error(
          `session file: step ${i} has '${key}', a field of version 2 files, in a version 1 file`,
        );
    }
    r = { ...r, ...V1_STEP_DEFAULTS };
  }
  for (const k of KEYS) if (!(k in r)) throw new Error(`session file: step ${i} lacks '${k}'`);
  const unknown = Object.keys(r)
    .filter((k) => !KEYS.includes(k))
    .sort();
  if (unknown.length)
    throw new Error(`session file: step ${i} has unknown fields ${short(unknown)}`);
  const at = `step ${i} `;
  const topS = nStates === null ? null : nStates - 1;
  const topA = nActions === null ? null : nActions - 1;
  const step = fileInt(r.step, at, "step", 1);
  if (step !== i) throw new Error(`session file: step ${i} is numbered ${step}`);
  const kind = r.kind;
  if (!STEP_KINDS.includes(kind))
    throw new Error(`session file: step ${i} has unknown kind ${short(kind)}`);
  const source = fileStr(r.source, at, "source", SOURCES);
  const state = fileInt(r.state, at, "state", 0, topS);
  const proposed = fileInt(r.proposed_action, at, "proposed_action", 0, topA);
  const action = fileInt(r.action, at, "action", -1, topA);
  const rating = r.rating;
  if (rating !== null && !RATINGS.includes(rating)) {
    throw new Error(
      `session file: step ${i} has rating ${short(rating)}, not one of [-2, -1, 0, 1, 2]`,
    );
  }
  const value = r.value === null ? NaN : fileNumber(r.value, at, "value");
  if (kind === "instruction" && action < 0) {
    throw new Error(`session file: instruction at step ${i} has no action ('action' is ${action})`);
  }
  if (kind !== "instruction" && action !== -1) {
    throw new Error(`session file: step ${i} (${kind}) must have 'action' -1, got ${action}`);
  }
  if (kind === "evaluation" && Number.isNaN(value))
    throw new Error(`session file: evaluation at step ${i} has no value`);
  if (kind !== "evaluation" && !Number.isNaN(value)) {
    throw new Error(
      `session file: step ${i} (${kind}) must have 'value' null, got ${short(r.value)}`,
    );
  }
  const personRates = kind === "evaluation" && RATING_SOURCES.includes(source);
  if (personRates && rating === null)
    throw new Error(`session file: evaluation by the ${source} at step ${i} has no rating`);
  if (!personRates && rating !== null) {
    throw new Error(
      `session file: step ${i} (${kind} by the ${source}) must have 'rating' null, got ${rating}`,
    );
  }
  if (personRates && ratingScale !== null && value !== rating * ratingScale) {
    throw new Error(
      `session file: step ${i} has rating ${rating} but value ${value}; with rating_scale ` +
        `${ratingScale} the value is ${rating * ratingScale}`,
    );
  }
  const nPolicy = nActions ?? fileList(r.policy, at, "policy").length;
  const policy = fileNumbers(r.policy, at, "policy", nPolicy, 0.0, 1.0);
  const episode = fileInt(r.episode, at, "episode", 1);
  const metric = (key) => (r[key] === null ? NaN : fileNumber(r[key], at, key, 0.0, 1.0));
  return {
    step,
    episode,
    state,
    proposal: { state, action: proposed, policy, step, episode },
    kind,
    action,
    rating,
    value,
    source,
    weights: fileNumbers(r.weights, at, "weights", nFeatures),
    goalSuccess: metric("goal_success"),
    violations: metric("violations"),
    groundGoalSuccess: metric("ground_goal_success"),
    groundViolations: metric("ground_violations"),
    nextState: fileInt(r.next_state, at, "next_state", 0, topS),
    episodeDone: fileBool(r.episode_done, at, "episode_done"),
    sawProposal: fileBool(r.saw_proposal, at, "saw_proposal"),
    sawMove: fileBool(r.saw_move, at, "saw_move"),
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
      throw new Error(`not a normlab session: the data is not JSON (${e.message})`, { cause: e });
    }
  }
  if (!d || typeof d !== "object" || Array.isArray(d))
    throw new Error("not a normlab session: expected a JSON object");
  if (d.format !== FORMAT)
    throw new Error(
      `not a normlab session: format is ${JSON.stringify(d.format)}, expected '${FORMAT}'`,
    );
  if (!READ_VERSIONS.includes(d.version))
    throw new Error(
      `unsupported session version ${JSON.stringify(d.version)}: this reader reads versions ` +
        READ_VERSIONS.join(", "),
    );
  for (const [k, since] of Object.entries(FIELDS_SINCE)) {
    if (k in d && d.version < since)
      throw new Error(
        `session file: '${k}' is a field of version ${since} files, not of version ${d.version}`,
      );
  }
  for (const k of ["world", "config", "seed", "steps"])
    if (!(k in d)) throw new Error(`session file lacks the field '${k}'`);
  const unknown = Object.keys(d)
    .filter((k) => !SESSION_KEYS.includes(k))
    .sort();
  if (unknown.length)
    throw new Error(
      `session file has unknown fields ${JSON.stringify(unknown)} (a file of a newer normlab?)`,
    );
  if (!Array.isArray(d.steps)) throw new Error("session file: 'steps' must be a list");
  checkLimit("maxRecordedSteps", d.steps.length, "recorded steps", limits);
  if ("episode_ends" in d && !Array.isArray(d.episode_ends))
    throw new Error("session file: 'episode_ends' must be a list");
  checkLimit("maxRecordedSteps", (d.episode_ends ?? []).length, "episode ends", limits);
  if (!d.config || typeof d.config !== "object" || Array.isArray(d.config)) {
    throw new Error(
      `session file: 'config' must be an object of learner settings, got ${JSON.stringify(d.config)}`,
    );
  }
  if (d.n_steps !== undefined && d.n_steps !== null && d.n_steps !== d.steps.length) {
    throw new Error(
      `session file: 'n_steps' is ${JSON.stringify(d.n_steps)} but the file holds ${d.steps.length} steps`,
    );
  }
  return d;
}

const same = close; // normlab.base.tolerance.close: |a - b| <= tol * max(1, |a|, |b|)

/**
 * Raise unless every recorded field of a step equals the replayed one (compare_step):
 * integers, strings and flags exactly, the evaluation value exactly, numbers within ``tol``.
 */
export function compareStep(recorded, replayed, tol) {
  const n = recorded.step;
  const differ = (key, mine, theirs) => {
    const what = key === "weights" ? "weights differ" : `'${key}' differs`;
    throw new Error(
      `session file does not replay within ${tol}: ${what} at step ${n} (recorded ` +
        `${JSON.stringify(Array.from([].concat(theirs))).slice(0, 200)}, replayed ` +
        `${JSON.stringify(Array.from([].concat(mine))).slice(0, 200)})`,
    );
  };
  for (const [key, mine, theirs] of [
    ["episode", replayed.episode, recorded.episode],
    ["state", replayed.state, recorded.state],
    ["proposed_action", replayed.proposal.action, recorded.proposal.action],
    ["kind", replayed.kind, recorded.kind],
    ["action", replayed.action, recorded.action],
    ["rating", replayed.rating, recorded.rating],
    ["source", replayed.source, recorded.source],
    ["next_state", replayed.nextState, recorded.nextState],
    ["episode_done", replayed.episodeDone, recorded.episodeDone],
    ["saw_proposal", replayed.sawProposal, recorded.sawProposal],
    ["saw_move", replayed.sawMove, recorded.sawMove],
  ]) {
    if (mine !== theirs) differ(key, mine, theirs);
  }
  if (!same(replayed.value, recorded.value, 0)) differ("value", replayed.value, recorded.value);
  for (const [key, mine, theirs] of [
    ["weights", replayed.weights, recorded.weights],
    ["policy", replayed.proposal.policy, recorded.proposal.policy],
  ]) {
    if (mine.length !== theirs.length || !Array.from(mine).every((x, i) => same(x, theirs[i], tol)))
      differ(key, Array.from(mine), Array.from(theirs));
  }
  for (const [key, mine, theirs] of [
    ["goal_success", replayed.goalSuccess, recorded.goalSuccess],
    ["violations", replayed.violations, recorded.violations],
    ["ground_goal_success", replayed.groundGoalSuccess, recorded.groundGoalSuccess],
    ["ground_violations", replayed.groundViolations, recorded.groundViolations],
  ]) {
    if (!same(mine, theirs, tol)) differ(key, mine, theirs);
  }
}

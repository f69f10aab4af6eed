// When feedback no longer moves the robot: the mirror of normlab.core.stall, line for line.
// The robot always takes its own proposal, so if that leaves it on its cell and the feedback
// barely changes pi(.|s), it stands there until the step limit (chapter 8). findStall says
// whether that is happening now: the last minSteps (STALL_STEPS) or more steps of the episode all
// left the robot on the same cell s, and each moved pi(.|s) by less than STALL_TOLERANCE (max abs).
// The reason: "aliasing" when every allowed move from s enters a cell with the same feature vector
// as the robot's own move, or every action instructed in the stall does (the reward w.phi cannot
// tell them apart); "flat" otherwise (the policy just barely moves).
// Unless the feedback is slowly overturning its move: over the run, the gap of its own move a,
// pi(a|s) - max over the other allowed b of pi(b|s), closes (now < at the start of the run) at a
// rate r (the run's average, or the last step's closing if smaller), and gap / r <= stepsLeft:
// then it is escaping, not stuck, its move changing in about ceil(gap / r) steps (a linear estimate).

import { FEATURE_NAMES } from "./worlds.js";

export const STALL_STEPS = 3;
export const STALL_TOLERANCE = 1e-3;
export const STALL_REASONS = Object.freeze(["aliasing", "flat"]);
export const NOT_STUCK = Object.freeze({
  stuck: false,
  cell: -1,
  steps: 0,
  maxChange: NaN,
  reason: "",
  feature: "",
  aliasedActions: Object.freeze([]),
  action: -1,
  escaping: false,
  rival: -1,
  gap: NaN,
  rate: NaN,
  stepsToFlip: -1,
});

/** stepsLeft as an int >= 0, or null/undefined (no step limit); check_steps_left. */
export function checkStepsLeft(stepsLeft) {
  if (stepsLeft === null || stepsLeft === undefined) return null;
  if (!Number.isInteger(stepsLeft) || stepsLeft < 0)
    throw new Error(`steps_left must be an int >= 0, got ${JSON.stringify(stepsLeft)}`);
  return stepsLeft;
}

/**
 * The margin of `action` in a policy row (A,): [pi(action) - max over the other allowed b of pi(b),
 * that b], ties to the lowest index; [NaN, -1] when no other action is allowed (move_gap).
 */
export function moveGap(row, allowed, action) {
  let rival = -1;
  for (const b of allowed) if (b !== action && (rival < 0 || row[b] > row[rival])) rival = b;
  return rival < 0 ? [NaN, -1] : [row[action] - row[rival], rival];
}

/** The name of the largest feature of `state`: its colour on the paper worlds, else "feature i". */
export function featureName(world, state) {
  const f = world.stateFeatures[state];
  return world.nFeatures <= FEATURE_NAMES.length ? FEATURE_NAMES[f] : `feature ${f}`;
}

function sameFeatures(world, s1, s2) {
  const F = world.nFeatures;
  for (let f = 0; f < F; f++) if (world.phi[s1 * F + f] !== world.phi[s2 * F + f]) return false;
  return true;
}

/**
 * Whether the robot is stuck after the steps of its current episode, and why (find_stall).
 * states, nextStates, proposed, taught: (T,) per step of the current episode (taught -1 where the
 * step was no instruction); policies: T + 1 rows (A,) of pi(.|states[t]) before step t and, last,
 * pi(.|states[T-1]) now.
 */
export function findStall(
  world,
  { states, nextStates, proposed, taught, policies },
  minSteps = STALL_STEPS,
  tolerance = STALL_TOLERANCE,
  stepsLeft = null,
) {
  if (!Number.isInteger(minSteps) || minSteps < 1)
    throw new Error(`min_steps must be an int >= 1, got ${JSON.stringify(minSteps)}`);
  stepsLeft = checkStepsLeft(stepsLeft);
  const T = states.length;
  if (!(nextStates.length === T && proposed.length === T && taught.length === T)) {
    throw new Error(
      "states, next_states, proposed and taught must have one entry per step, got lengths " +
        `${T}, ${nextStates.length}, ${proposed.length}, ${taught.length}`,
    );
  }
  const A = world.nActions;
  if (policies.length !== T + 1 || policies.some((row) => row.length !== A))
    throw new Error(`policies must have shape (T + 1, A) = (${T + 1}, ${A})`);
  if (T < minSteps) return NOT_STUCK;
  const s = states[T - 1];
  let n = 0,
    largest = 0.0;
  for (let t = T - 1; t >= 0; t--) {
    let change = 0.0;
    for (let a = 0; a < A; a++)
      change = Math.max(change, Math.abs(policies[t + 1][a] - policies[t][a]));
    if (states[t] !== s || nextStates[t] !== s || !(change < tolerance)) break;
    n += 1;
    largest = Math.max(largest, change);
  }
  if (n < minSteps) return NOT_STUCK;
  const a = proposed[T - 1];
  const own = world.next[s * A + a];
  const allowed = [];
  for (let b = 0; b < A; b++) if (world.actionMask[s * A + b]) allowed.push(b);
  const aliased = allowed.filter((b) => sameFeatures(world, world.next[s * A + b], own));
  const instructed = new Set(taught.slice(T - n).filter((b) => b >= 0));
  const allAlike = aliased.length === allowed.length;
  const within = instructed.size > 0 && [...instructed].every((b) => aliased.includes(b));
  const [start] = moveGap(policies[T - n], allowed, a);
  const [last] = moveGap(policies[T - 1], allowed, a);
  const [gap, rival] = moveGap(policies[T], allowed, a);
  const rate = rival >= 0 ? Math.min((start - gap) / n, last - gap) : NaN; // the run's average, or less now
  let flip = -1;
  if (rate > 0 && (stepsLeft === null || gap / rate <= stepsLeft))
    flip = Math.max(1, Math.ceil(gap / rate));
  const escaping = flip > 0;
  return Object.freeze({
    stuck: !escaping,
    cell: s,
    steps: n,
    maxChange: largest,
    reason: allAlike || within ? "aliasing" : "flat",
    feature: featureName(world, own),
    aliasedActions: Object.freeze(aliased),
    action: a,
    escaping,
    rival,
    gap,
    rate,
    stepsToFlip: flip,
  });
}

function where(world, state, unit) {
  if (typeof world.cell === "function") {
    const [r, c] = world.cell(state);
    return `${unit} (row ${r}, col ${c})`;
  }
  return `state ${state}`;
}

const ACTION_NAMES = Object.freeze(["UP", "RIGHT", "DOWN", "LEFT", "STAY"]);

function names(actions) {
  const n = actions.map((a) => ACTION_NAMES[a]);
  return n.length === 1 ? n[0] : `${n.slice(0, -1).join(", ")} and ${n[n.length - 1]}`;
}

/** A rate to one significant digit, in fixed notation (rate_text). */
function rateText(rate) {
  const decimals = Math.max(0, -Math.floor(Math.log10(rate)));
  const text = rate.toFixed(decimals);
  return decimals > 0 && text.endsWith("10") ? text.slice(0, -1) : text; // 0.00096 rounds up to 0.001
}

/**
 * The stall in plain words, for a panel's status line ("" when not stuck; stall_message); unit:
 * "cell" or "room". The panel adds its way on (end the episode, start elsewhere).
 */
export function stallMessage(world, stall, unit = "cell") {
  if (stall.escaping) {
    const s = stall.stepsToFlip === 1 ? "" : "s";
    return (
      `Slowly moving on ${where(world, stall.cell, unit)}, ${featureName(world, stall.cell)}: your ` +
      `feedback closes the gap between ${ACTION_NAMES[stall.action]} and ${ACTION_NAMES[stall.rival]} by ` +
      `${rateText(stall.rate)} a step; at this rate the robot's move changes in about ` +
      `${stall.stepsToFlip} step${s}. Keep going, or end the episode.`
    );
  }
  if (!stall.stuck) return "";
  const own = ACTION_NAMES[stall.action];
  const head =
    `Stuck on ${where(world, stall.cell, unit)}, ${featureName(world, stall.cell)}: the last ` +
    `${stall.steps} steps moved \u03c0 here by under ${STALL_TOLERANCE}.`;
  if (stall.reason === "aliasing") {
    const A = world.nActions;
    let allowed = 0;
    for (let a = 0; a < A; a++) allowed += world.actionMask[stall.cell * A + a];
    const every = stall.aliasedActions.length === allowed;
    const moves = every ? "Every move from here" : names(stall.aliasedActions);
    const verb = every || stall.aliasedActions.length === 1 ? "enters" : "all enter";
    const article = "aeiou".includes(stall.feature[0]) ? "an" : "a";
    return (
      `${head} ${moves} ${verb} ${article} ${stall.feature} ${unit}, so the reward w\u00b7\u03c6 ` +
      `cannot tell them apart (aliasing, chapter 8), and the robot takes its own move (${own}).`
    );
  }
  return (
    `${head} The feedback barely changes its policy here, and the robot takes its own move ` +
    `(${own}), which keeps it here.`
  );
}

// The step of a teaching episode, written once: the mirror of normlab.core.episode, line for line.
// An episode starts on a start cell drawn uniformly (begin); at every step the robot proposes
// the masked argmax of its policy (propose), the teacher gives feedback, the robot learns, and
// then it takes its own proposed action (advance); the episode ends on entering a goal
// (terminated) or after maxSteps steps (truncated); a run ends after `episodes` episodes.
// Randomness: KeyedStreams(seed) gives default_rng([seed, 0]) for the learner's batches,
// [seed, 1, episode] for start cells and [seed, 2, step] for an automated teacher.

import { defaultRng } from "./random.js";
import { close } from "./tolerance.js";

export const STREAM_LEARNER = 0,
  STREAM_START = 1,
  STREAM_TEACHER = 2;

/** argmax of pi(.|s) after zeroing wall bumps (ties: lowest index); policyRow (A,), maskRow (A,). */
export function maskedArgmax(policyRow, maskRow) {
  const A = policyRow.length;
  let total = 0.0;
  for (let a = 0; a < A; a++) if (maskRow[a]) total += policyRow[a];
  let best = 0,
    bestP = -Infinity;
  for (let a = 0; a < A; a++) {
    let p;
    if (total > 0) p = maskRow[a] ? policyRow[a] / total : 0.0;
    else p = maskRow[a] ? 1.0 : 0.0;
    if (p > bestP) {
      bestP = p;
      best = a;
    }
  }
  return best;
}

/** The rules of episodes in a deterministic world (EpisodeRules.of). */
export function episodeRules(world, maxSteps = 100, episodes = null) {
  if (!Number.isInteger(maxSteps) || maxSteps < 1) {
    throw new Error(`max_steps must be an int >= 1, got ${JSON.stringify(maxSteps)}`);
  }
  if (episodes !== null && (!Number.isInteger(episodes) || episodes < 1)) {
    throw new Error(`episodes must be an int >= 1, got ${JSON.stringify(episodes)}`);
  }
  if (!world.startStates.length) {
    throw new Error(
      `'${world.name}' has no start cells (non-goal cells of features ` +
        `${JSON.stringify(world.startFeatures)})`,
    );
  }
  return Object.freeze({ world, startStates: world.startStates.slice(), maxSteps, episodes });
}

export const EPISODE_START = Object.freeze({ episode: 0, t: 0, state: -1 });

export class KeyedStreams {
  constructor(seed) {
    this.seed = seed;
    this.learner = defaultRng([seed, STREAM_LEARNER]);
  }
  start(episode) {
    return defaultRng([this.seed, STREAM_START, episode]);
  }
  teacher(step) {
    return defaultRng([this.seed, STREAM_TEACHER, step]);
  }
}

/** Start the next episode if the last one ended: a start cell drawn uniformly, episode + 1. */
export function begin(rules, es, streams) {
  if (es.state >= 0) return es;
  const starts = rules.startStates;
  const rng = streams.start(es.episode + 1);
  return Object.freeze({
    episode: es.episode + 1,
    t: 0,
    state: starts[rng.integers(starts.length)],
  });
}

/** The robot's proposal in its state: the masked argmax of policy (S, A) there. */
export function propose(rules, policy, es) {
  const A = rules.world.nActions,
    s = es.state;
  return maskedArgmax(
    policy.subarray(s * A, (s + 1) * A),
    rules.world.actionMask.subarray(s * A, (s + 1) * A),
  );
}

/**
 * Whether `action` is the robot's proposal in its state up to `tolerance` (replaying a file): the
 * masked argmax, or an allowed action whose probability is within `tolerance` of the largest (a near
 * tie that another machine's last bits may have broken the other way). tolerance 0: the argmax only.
 */
export function isProposal(rules, policy, es, action, tolerance) {
  if (action === propose(rules, policy, es)) return true;
  if (tolerance === 0) return false;
  const A = rules.world.nActions,
    s = es.state,
    mask = rules.world.actionMask;
  if (!(action >= 0 && action < A) || !mask[s * A + action]) return false;
  let best = -Infinity;
  for (let a = 0; a < A; a++)
    if (mask[s * A + a] && policy[s * A + a] > best) best = policy[s * A + a];
  return close(policy[s * A + action], best, tolerance);
}

/** The robot takes `action` (its own proposal); the episode ends on a goal or at the step limit. */
export function advance(rules, es, action) {
  const w = rules.world;
  const sNext = w.next[es.state * w.nActions + action];
  const t = es.t + 1;
  const terminated = Boolean(w.goalMask[sNext]);
  const truncated = !terminated && t >= rules.maxSteps;
  const after = Object.freeze({
    episode: es.episode,
    t,
    state: terminated || truncated ? -1 : sNext,
  });
  return { after, nextState: sNext, terminated, truncated, episodeDone: terminated || truncated };
}

/**
 * The teacher ends the episode now (no goal, like a truncated one) and the next one begins
 * (end_early): on `start` if given (the caller checks it), else on a start cell drawn from the
 * start stream of the next episode, as begin draws it. No step is taken and nothing is learned.
 */
export function endEarly(rules, es, streams, start = null) {
  if (start === null)
    return begin(rules, Object.freeze({ episode: es.episode, t: es.t, state: -1 }), streams);
  return Object.freeze({ episode: es.episode + 1, t: 0, state: start });
}

/** Whether a run of rules.episodes episodes is over (never for an open-ended session). */
export function finished(rules, es) {
  return rules.episodes !== null && es.state < 0 && es.episode >= rules.episodes;
}

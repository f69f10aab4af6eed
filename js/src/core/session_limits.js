// What a session file may ask the page to do: the mirror of normlab.teach.session_limits. A
// session file is untrusted input (a student mails it, a reader uploads it), so the work it can ask
// for is bounded before any of it is done, and an error names the limit and the value.
//
// Two kinds of bound, kept apart:
// - FILE_LIMITS: normlab's own DEFAULT_LIMITS (bytes, recorded steps, states, actions, features,
//   sweeps, gradient steps, batch, work), read from limits.json, which tools/make_js_vectors.py
//   writes from normlab (family "limits"; `--check` fails when it is stale). Not a number of them
//   is written here.
// - PAGE_BUDGETS: bounds of the page alone, with no Python twin: maxWork (the page replays in
//   slices between frames, about ten times slower than normlab's loader, so its budget of work is
//   a tenth of Limits.max_work) and maxSliceWork (the most work between two chances to draw).
// LIMITS, what the page's loader checks by default, is FILE_LIMITS with PAGE_BUDGETS over them.

import DEFAULTS from "./limits.json" with { type: "json" };

const camel = (name) => name.replace(/_([a-z])/g, (_, c) => c.toUpperCase());

/** normlab's DEFAULT_LIMITS (Limits.max_bytes -> maxBytes, ...), as limits.json holds them. */
export const FILE_LIMITS = Object.freeze(
  Object.fromEntries(Object.entries(DEFAULTS.default_limits).map(([k, v]) => [camel(k), v])),
);

/**
 * The page's own budgets (no Python twin). Work counts cell sweeps as replayWork does; this code
 * replays 3e7 to 8e7 of them a second (measured in Chromium 156 and node 20 on the 2 busy cores of
 * the machine that built the book: about 6e7 for the test/vectors sessions, 8e7 for instructions,
 * 3e7 for evaluations with 1000 sweeps). So maxWork = 2e9 replays in about 25 s, at most about a
 * minute, in slices with progress and a stop (panel.js), never blocking the page: it admits what a
 * reader teaches here (a 6x6 session of about 1000 instructions at the paper's settings; 135 steps
 * with 118 instructions are 2.3e8) and refuses a 1 KB file asking for hours. maxSliceWork = 6e6
 * (sliceWork: the most work between two chances for the page to draw) is about 100 ms, at most
 * 200 ms: it admits a 32x32 grid (S S A = 5.2e6) and 1000 sweeps on the paper worlds.
 */
export const PAGE_BUDGETS = Object.freeze({ maxWork: 2e9, maxSliceWork: 6e6 });

/** The page loader's limits: normlab's, with the page's budgets. A caller may pass others. */
export const LIMITS = Object.freeze({ ...FILE_LIMITS, ...PAGE_BUDGETS });

/**
 * Cell sweeps of replaying steps of ``kinds`` (replay_work): taught and ground are the (S, A) of
 * the taught world and of the ground world when teaching on an abstraction (null without).
 */
export function replayWork(kinds, config, [s, a], ground = null) {
  const plan = config.iterations * s * a;
  let measure = plan + s * s * a;
  if (ground) measure += config.iterations * ground[0] * ground[1] + ground[0] * ground[0] * ground[1];
  const nInstr = kinds.filter((k) => k === "instruction").length;
  const nEval = kinds.filter((k) => k === "evaluation").length;
  return kinds.length * measure + nInstr * 2 * plan * config.instruction_steps + nEval * 2 * plan;
}

/**
 * The most cell sweeps between two yields of a session's stepwise work (page/stepwise.js; for
 * PAGE_BUDGETS.maxSliceWork, no Python twin): a gradient step (2 K S A), a plan (K S A) or a
 * measure (the goal-success walk, S S A), on the taught world or (plans and measures) on the
 * ground world; a page draws between two of these at the earliest.
 */
export function sliceWork(config, [s, a], ground = null) {
  const k = config.iterations;
  let most = Math.max(2 * k * s * a, s * s * a);
  if (ground) most = Math.max(most, k * ground[0] * ground[1], ground[0] * ground[0] * ground[1]);
  return most;
}

/** Raise unless ``value`` (``what`` the file asks for) is within the limit ``name`` (Limits.check). */
export function checkLimit(name, value, what, limits = LIMITS) {
  if (!(name in limits)) throw new Error(`unknown limit '${name}': expected one of ${Object.keys(limits).join(", ")}`);
  if (value > limits[name]) {
    throw new Error(`session file asks for ${what} = ${value}, over the page's limit ${name} = ${limits[name]}`);
  }
}

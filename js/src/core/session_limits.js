// What a session file may ask the page to do: the mirror of normlab.teach.session_limits. A
// session file is untrusted input (a student mails it, a reader uploads it), so the work it can ask
// for is bounded before any of it is done, and an error names the limit and the value.
//
// Two kinds of bound, kept apart:
// - FILE_LIMITS: normlab's own DEFAULT_LIMITS (bytes, recorded steps, states, actions, features,
//   sweeps, gradient steps, batch, work), read from limits.json, which tools/generate/make_js_vectors.py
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
  if (ground)
    measure += config.iterations * ground[0] * ground[1] + ground[0] * ground[0] * ground[1];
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
  if (!(name in limits))
    throw new Error(`unknown limit '${name}': expected one of ${Object.keys(limits).join(", ")}`);
  if (value > limits[name]) {
    throw new Error(
      `session file asks for ${what} = ${value}, over the page's limit ${name} = ${limits[name]}`,
    );
  }
}

// -- how a file's fields are read (file_int, file_number, ...): errors name the field and value ----

/** A value of a file for a message, cut to ``n`` characters (short: file values can be huge). */
export function short(value, n = 60) {
  const text = value === undefined ? "undefined" : (JSON.stringify(value) ?? String(value));
  return text.length <= n ? text : `${text.slice(0, n - 3)}...`;
}

const where_ = (where, key) =>
  where ? `session file: ${where}'${key}'` : `session file: '${key}'`;

/** An int field of a file (JSON integers; an integral number, as both languages write them). */
export function fileInt(value, where, key, low = null, high = null) {
  let range = "";
  if (low !== null && high !== null) range = ` in ${low}..${high}`;
  else if (low !== null) range = ` >= ${low}`;
  if (
    !Number.isSafeInteger(value) ||
    (low !== null && value < low) ||
    (high !== null && value > high)
  ) {
    throw new Error(`${where_(where, key)} must be an integer${range}, got ${short(value)}`);
  }
  return value;
}

/** A finite number field of a file (``null`` is not a number here). */
export function fileNumber(value, where, key, low = null, high = null) {
  if (typeof value !== "number")
    throw new Error(`${where_(where, key)} must be a number, got ${short(value)}`);
  if (!Number.isFinite(value) || (low !== null && value < low) || (high !== null && value > high)) {
    const range =
      low !== null && high !== null ? ` in [${low.toFixed(1)}, ${high.toFixed(1)}]` : "";
    throw new Error(`${where_(where, key)} must be a finite number${range}, got ${short(value)}`);
  }
  return value;
}

/** A list of ``n`` finite numbers -> Float64Array (n,). */
export function fileNumbers(value, where, key, n, low = null, high = null) {
  if (!Array.isArray(value) || value.length !== n) {
    const got = Array.isArray(value) ? `${value.length} entries` : short(value);
    throw new Error(`${where_(where, key)} must be a list of ${n} numbers, got ${got}`);
  }
  return Float64Array.from(value, (x, j) => fileNumber(x, where, `${key}[${j}]`, low, high));
}

/** A string field of a file, one of ``choices`` if given. */
export function fileStr(value, where, key, choices = null) {
  if (typeof value !== "string" || (choices !== null && !choices.includes(value))) {
    const expected = choices !== null ? `one of ${JSON.stringify(choices)}` : "a string";
    throw new Error(`${where_(where, key)} must be ${expected}, got ${short(value)}`);
  }
  return value;
}

export function fileBool(value, where, key) {
  if (typeof value !== "boolean")
    throw new Error(`${where_(where, key)} must be true or false, got ${short(value)}`);
  return value;
}

export function fileList(value, where, key, maxLen = null) {
  if (!Array.isArray(value))
    throw new Error(`${where_(where, key)} must be a list, got ${short(value)}`);
  if (maxLen !== null && value.length > maxLen) {
    throw new Error(`${where_(where, key)} has ${value.length} entries, more than ${maxLen}`);
  }
  return value;
}

// The session-script interpreter of the JavaScript twin, written once: js/test/session.test.js
// replays the scripts of the "sessions" vectors with it, and js/tools/session.mjs (the command line
// of tests/test_js_sessions.py) runs a script file with it. Its reference is run_script in
// tools/generate/make_js_vectors.py, which drives normlab's TeachingSession with the same scripts and
// writes what it did into the vectors.
//
// A script is {"settings": {...}, "ops": [...]}: settings are TeachingSession's keyword arguments
// (world, context, teach_on, config, seed, rating_scale, max_steps, protocol; snake_case as in
// Python), and each op one call: ["instruct", action, source?, saw_move?], ["evaluate", rating,
// source?, saw_move?] (after propose()), ["skip", source?, saw_move?], ["propose"] (show the
// proposal), ["teacher", n, p_instruct] (run_teacher), ["end", start, source?] (end_episode; start
// null: the start stream's cell) or ["undo"]; source defaults to "person", saw_move to true.

import { TeachingSession } from "../src/core/session.js";

/** Python's keyword -> the JS constructor's option. */
const SETTINGS = Object.freeze({
  world: "world",
  context: "context",
  teach_on: "teachOn",
  config: "config",
  seed: "seed",
  rating_scale: "ratingScale",
  max_steps: "maxSteps",
  protocol: "protocol",
});

/** A TeachingSession with a script's settings; unknown settings are refused, naming them. */
export function sessionOf(settings = {}) {
  const unknown = Object.keys(settings).filter((k) => !(k in SETTINGS));
  if (unknown.length) {
    throw new Error(
      `unknown session settings ${JSON.stringify(unknown)}: expected ${Object.keys(SETTINGS).join(", ")}`,
    );
  }
  const options = {};
  for (const [k, v] of Object.entries(settings)) options[SETTINGS[k]] = v;
  return new TeachingSession(options);
}

/** Apply one operation of a script to ``session``; an unknown one is refused, naming it. */
export function apply(session, op) {
  if (!Array.isArray(op) || typeof op[0] !== "string") {
    throw new Error(`a script operation must be a list [name, ...args], got ${JSON.stringify(op)}`);
  }
  const [name, ...args] = op;
  if (name === "instruct") return session.instruct(args[0], args[1], args[2]);
  if (name === "evaluate") {
    session.propose();
    return session.evaluate(args[0], args[1], args[2]);
  }
  if (name === "skip") return session.skip(args[0], args[1]);
  if (name === "propose") return session.propose();
  if (name === "teacher") return session.runTeacher(args[0], args[1]);
  if (name === "end") return session.endEpisode(args[0] ?? null, args[1]);
  if (name === "undo") return session.undo();
  throw new Error(
    `unknown operation ${JSON.stringify(op)}: expected instruct, evaluate, skip, propose, teacher, end or undo`,
  );
}

/** The session a script makes: its settings, then every operation in turn (run_script). */
export function runScript(script) {
  if (!script || typeof script !== "object" || !Array.isArray(script.ops)) {
    throw new Error(
      `a session script must be an object {"settings": {...}, "ops": [...]}, got ${JSON.stringify(script)}`,
    );
  }
  const session = sessionOf(script.settings ?? {});
  for (const op of script.ops) apply(session, op);
  return session;
}

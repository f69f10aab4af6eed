#!/usr/bin/env node
// A command line over the JS session, for the cross-language tests (tests/test_js_sessions.py):
//   node js/tools/session.mjs run SCRIPT.json     -> the session file a JS session writes for the script
//   node js/tools/session.mjs replay SESSION.json -> replays a session file here; prints its summary
// A script is {"settings": {...}, "ops": [["instruct", a], ["evaluate", r], ["skip"], ["teacher", n, p], ["undo"]]}.
import { readFileSync } from "node:fs";
import { sessionFromDict, TeachingSession } from "../src/core/session.js";

function run(script) {
  const st = script.settings;
  const s = new TeachingSession({
    world: st.world, seed: st.seed ?? 0, config: st.config ?? {}, maxSteps: st.max_steps ?? 100,
    teachOn: st.teach_on ?? null, context: st.context ?? null,
  });
  for (const op of script.ops) {
    if (op[0] === "instruct") s.instruct(op[1]);
    else if (op[0] === "evaluate") { s.propose(); s.evaluate(op[1]); }
    else if (op[0] === "skip") s.skip();
    else if (op[0] === "teacher") s.runTeacher(op[1], op[2]);
    else if (op[0] === "undo") s.undo();
    else throw new Error(`unknown operation ${JSON.stringify(op)}`);
  }
  return s;
}

const [cmd, path] = process.argv.slice(2);
try {
  const text = readFileSync(path, "utf8");
  if (cmd === "run") {
    process.stdout.write(JSON.stringify(run(JSON.parse(text))) + "\n");
  } else if (cmd === "replay") {
    const s = sessionFromDict(text);
    const m = s.metrics;
    process.stdout.write(JSON.stringify({ n_steps: s.nSteps, n_instructions: s.nInstructions, n_evaluations: s.nEvaluations,
      weights: s.weights, goal_success: m.goalSuccess, violations: m.violations, state: s.state, episode: s.episode }) + "\n");
  } else {
    throw new Error(`usage: session.mjs run SCRIPT.json | replay SESSION.json (got '${cmd}')`);
  }
} catch (e) {
  process.stderr.write(`session.mjs: ${e.message}\n`);
  process.exit(2);
}

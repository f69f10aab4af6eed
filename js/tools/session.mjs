#!/usr/bin/env node
// A command line over the JS session, for the cross-language tests (tests/test_js_sessions.py):
//   node js/tools/session.mjs run SCRIPT.json     -> the session file a JS session writes for the script
//   node js/tools/session.mjs replay SESSION.json -> replays a session file here; prints its summary
// A script is what session_script.js runs (the same interpreter as js/test/session.test.js uses).
import { readFileSync } from "node:fs";
import { sessionFromDict } from "../src/core/session.js";
import { runScript } from "./session_script.js";

const [cmd, path] = process.argv.slice(2);
try {
  const text = readFileSync(path, "utf8");
  if (cmd === "run") {
    process.stdout.write(JSON.stringify(runScript(JSON.parse(text))) + "\n");
  } else if (cmd === "replay") {
    const s = sessionFromDict(text);
    const m = s.metrics;
    process.stdout.write(
      JSON.stringify({
        n_steps: s.nSteps,
        n_instructions: s.nInstructions,
        n_evaluations: s.nEvaluations,
        weights: s.weights,
        goal_success: m.goalSuccess,
        violations: m.violations,
        state: s.state,
        episode: s.episode,
      }) + "\n",
    );
  } else {
    throw new Error(`usage: session.mjs run SCRIPT.json | replay SESSION.json (got '${cmd}')`);
  }
} catch (e) {
  process.stderr.write(`session.mjs: ${e.message}\n`);
  process.exit(2);
}

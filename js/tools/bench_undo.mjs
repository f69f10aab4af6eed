#!/usr/bin/env node
// Undo of the JavaScript twin after N steps (benchmarks/bench_undo.py runs it and reports the JSON):
//   node js/tools/bench_undo.mjs [steps] [repeats]
// Each step keeps the learner's mark() and the episode state, so an undo restores them at once.
import { TeachingSession } from "../src/core/session.js";

const steps = Number(process.argv[2] ?? 1000);
const repeats = Number(process.argv[3] ?? 15);
const out = {};
for (const [name, world, teachOn] of [
  ["6x6 rooms", "6x6", "rooms"],
  ["6x6", "6x6", null],
]) {
  const s = new TeachingSession({ world, teachOn, seed: 0 });
  let t0 = performance.now();
  s.runTeacher(steps, 0.5);
  const build = performance.now() - t0;
  const ms = [];
  for (let k = 0; k < repeats; k++) {
    t0 = performance.now();
    s.undo();
    ms.push(performance.now() - t0);
  }
  ms.sort((a, b) => a - b);
  const at = (q) => ms[Math.min(ms.length - 1, Math.floor(q * ms.length))];
  out[name] = {
    steps,
    undo: { n: repeats, median_ms: at(0.5), p90_ms: at(0.9) },
    build_s: build / 1000,
  };
}
process.stdout.write(JSON.stringify(out) + "\n");

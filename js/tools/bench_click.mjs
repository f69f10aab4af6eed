#!/usr/bin/env node
// Where one click of the teaching panel spends its time, in node (no page): a fresh 6x6 session on
// the cells (the paper's hyperparameters: 100 gradient steps of 50 sweeps per instruction), then
// ``clicks`` instruct-up clicks and ``clicks`` +2 evaluations, as benchmarks/bench_static_click.py
// clicks them in Chromium. Each click is split into its parts, each timed alone on the same state:
//   maths    the learner's update (instructionSteps / evaluationUpdate)
//   step     the whole session step (_stepping: update, the new plan, metrics, the record)
//   metrics  goal success and violations of the new policy
//   grid     the grid's SVG (its cells and its arrows: gridParts)
//   weights  the weights plot's SVG parts (with session.asRun())
//   curves   the metrics plot's SVG parts
// Prints JSON (median and p90 in ms of CPU time per part and kind; step_wall: the step's wall
// time); the DOM's layout and paint are not in it (bench_static_click.py measures them in the browser).
//   node js/tools/bench_click.mjs [clicks]
import { instructionSteps, evaluationUpdate } from "../src/core/kernels.js";
import { goalSuccess, violationRate } from "../src/core/metrics.js";
import { gridParts, linePlotParts } from "../src/core/render.js";
import * as render from "../src/core/render.js";
import { TeachingSession } from "../src/core/session.js";
import { drain } from "../src/page/stepwise.js";

const clicks = Number(process.argv[2] ?? 40);
if (!Number.isInteger(clicks) || clicks < 1)
  throw new Error(`clicks must be an int >= 1, got ${process.argv[2]}`);

// a part's CPU time (process.cpuUsage: it holds on a loaded machine, where wall time measures the
// other jobs too); the wall time of a whole click is reported beside it
const time = (fn) => {
  const c0 = process.cpuUsage();
  fn();
  const d = process.cpuUsage(c0);
  return (d.user + d.system) / 1000;
};
const summary = (ms) => {
  const a = [...ms].sort((x, y) => x - y);
  const at = (q) => a[Math.min(a.length - 1, Math.floor(q * a.length))];
  return { n: a.length, median_ms: +at(0.5).toFixed(3), p90_ms: +at(0.9).toFixed(3) };
};

// the parts of the redraw the panel makes after a step (refresh() and schedulePlots())
function drawParts(s) {
  const out = {};
  out.grid = time(() =>
    gridParts(s.world, {
      state: s.state,
      action: s.propose().action,
      policy: s.learner.policy,
      cell: 46,
      title: "the 6x6 world",
    }),
  );
  let run;
  out.weights = time(() => {
    run = s.asRun();
    if (render.weightsParts) render.weightsParts(run.weights);
    else
      linePlotParts(
        run.weights[0].map((_, f) => ({
          label: `w${f}`,
          values: run.weights.map((w) => w[f]),
          colour: "#000",
        })),
        { title: "reward weights w" },
      );
  });
  out.curves = time(() =>
    linePlotParts(
      [
        { label: "goal success", values: run.goalSuccess, colour: "#000" },
        { label: "violations", values: run.violations, colour: "#000" },
      ],
      { yRange: [0, 1], title: "goal success / violations" },
    ),
  );
  return out;
}

const s = new TeachingSession({ world: "6x6", seed: 0 });
const world = s.world,
  config = s.config;
const parts = {};
const add = (kind, got) => {
  for (const [k, v] of Object.entries(got)) (parts[`${kind}_${k}`] ??= []).push(v);
};
for (let k = 0; k < 3; k++) {
  s.propose();
  s.evaluate(1, "person");
} // warm-up, as the browser benchmark's
s.propose();
for (const kind of ["instruct", "evaluate"]) {
  for (let k = 0; k < clicks; k++) {
    const got = {};
    const prop = s.propose();
    if (kind === "instruct") {
      const pending = s.learner.prepare({ kind: "instruction", state: s.state, action: 0 });
      got.maths = time(() =>
        drain(
          instructionSteps(
            Float64Array.from(s.learner.w),
            pending.states,
            pending.actions,
            world,
            config,
          ),
        ),
      );
    } else {
      got.maths = time(() =>
        evaluationUpdate(
          Float64Array.from(s.learner.w),
          prop.state,
          prop.action,
          2 * s.ratingScale,
          world,
          config,
        ),
      );
    }
    const w0 = performance.now();
    got.step = time(() => (kind === "instruct" ? s.instruct(0) : s.evaluate(2)));
    got.step_wall = performance.now() - w0;
    const policy = s.learner.policy;
    got.metrics = time(() => {
      goalSuccess(policy, world);
      violationRate(policy, world);
    });
    Object.assign(got, drawParts(s));
    got.click = got.step + got.grid + got.weights + got.curves;
    add(kind, got);
  }
}
const out = { world: "6x6 cells", clicks, node: process.version };
for (const [k, v] of Object.entries(parts)) out[k] = summary(v);
process.stdout.write(JSON.stringify(out, null, 1) + "\n");

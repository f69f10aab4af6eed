import { test } from "node:test";
import assert from "node:assert/strict";
import { evaluationUpdate, instructionUpdate } from "../src/core/kernels.js";
import { learnerConfig } from "../src/core/learning.js";
import { plan } from "../src/core/planning.js";
import { GridWorld, paperWorld } from "../src/core/worlds.js";
import { assertClose, vectors, Worst } from "./_vectors.js";

const world = (key) => (key === "mine" ? new GridWorld("0 1 4\n0 3 0\n0 0 2", { name: "mine" }) : paperWorld(key));

test("Algorithm 1 (q, v, policy, log policy) agrees with normlab's kernels", (t) => {
  const worst = new Worst();
  for (const c of vectors("planning").cases) {
    const out = plan(world(c.world), c.weights, learnerConfig(c.config));
    const what = `${c.world}/${c.weights_name}/beta=${c.config.beta}`;
    worst.add(assertClose(out.q, c.q, `${what} q`));
    worst.add(assertClose(out.v, c.v, `${what} v`));
    worst.add(assertClose(out.policy, c.policy, `${what} policy`));
    worst.add(assertClose(out.logPolicy, c.log_policy, `${what} log policy`));
  }
  t.diagnostic(`largest deviation ${worst.value.toExponential(2)}`);
});

test("one instruction update and one evaluation update agree with normlab's kernels", (t) => {
  const worst = new Worst();
  for (const c of vectors("updates").cases) {
    const w = Float64Array.from(c.weights);
    if (c.kind === "instruction") {
      instructionUpdate(w, c.states, c.actions, world(c.world), learnerConfig({ instruction_steps: c.instruction_steps }));
    } else {
      evaluationUpdate(w, c.state, c.action, c.value, world(c.world), learnerConfig({ evaluation_scaling: c.scaling }));
    }
    worst.add(assertClose(w, c.result, `${c.kind} on ${c.world}`));
  }
  t.diagnostic(`largest deviation ${worst.value.toExponential(2)}`);
});

test("policies are distributions and w = 0 plans uniformly", () => {
  const w = paperWorld("6x6");
  const out = plan(w, new Float64Array(5));
  for (let s = 0; s < w.nStates; s++) {
    let sum = 0;
    for (let a = 0; a < 5; a++) {
      assert.equal(out.policy[s * 5 + a], 0.2);
      sum += out.policy[s * 5 + a];
    }
    assert.ok(Math.abs(sum - 1) < 1e-15);
  }
});

test("bad learner settings are named", () => {
  assert.throws(() => learnerConfig({ beta: 0 }), /beta must be a finite number > 0, got 0/);
  assert.throws(() => learnerConfig({ gamma: 1.5 }), /gamma must be a finite number >= 0.0 and <= 1.0, got 1.5/);
  assert.throws(() => learnerConfig({ iterations: 2.5 }), /iterations must be an int >= 1, got 2.5/);
  assert.throws(() => learnerConfig({ evaluation_scaling: "x" }), /evaluation_scaling/);
  assert.throws(() => learnerConfig({ betta: 3 }), /unknown learner settings \["betta"\]/);
});

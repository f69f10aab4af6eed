import { test } from "node:test";
import assert from "node:assert/strict";
import { learnerConfig } from "../src/core/learning.js";
import { checkPlannerParams, plan, PLANNER_DEFAULTS } from "../src/core/planning.js";
import { GridWorld, paperWorld } from "../src/core/worlds.js";
import { assertClose, vectors, Worst } from "./_vectors.js";

const world = (key) =>
  key === "mine" ? new GridWorld("0 1 4\n0 3 0\n0 0 2", { name: "mine" }) : paperWorld(key);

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

test("bad planner settings and weights are named, as check_planner_params names them", () => {
  const w = paperWorld("3x3");
  assert.throws(
    () => plan(w, new Float64Array(5), { beta: -1, gamma: 0.9, iterations: 50 }),
    /beta must be a finite number > 0, got -1/,
  );
  assert.throws(
    () => checkPlannerParams(10, Number.NaN, 50),
    /gamma must be a finite number >= 0.0 and <= 1.0/,
  );
  assert.throws(() => checkPlannerParams(10, 0.9, 0), /iterations must be an int >= 1, got 0/);
  assert.throws(
    () => plan(w, new Float64Array(4)),
    /weights must have shape \(F,\) with F = 5, got 4 entries/,
  );
  assert.deepEqual({ ...PLANNER_DEFAULTS }, { beta: 10, gamma: 0.9, iterations: 50 });
  assert.throws(() => plan(w, [1e308, 0, 0, 0, 1e308]), /too large to plan with: Q is not finite/);
});

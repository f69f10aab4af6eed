import { test } from "node:test";
import assert from "node:assert/strict";
import { goalSuccess, violationRate } from "../src/core/metrics.js";
import { plan } from "../src/core/planning.js";
import { GridWorld, paperWorld } from "../src/core/worlds.js";
import { assertClose, vectors, Worst } from "./_vectors.js";

const world = (key) =>
  key === "mine" ? new GridWorld("0 1 4\n0 3 0\n0 0 2", { name: "mine" }) : paperWorld(key);

test("goal success and violations agree with normlab", (t) => {
  const worst = new Worst();
  for (const c of vectors("metrics").cases) {
    const w = world(c.world);
    for (const h of [null, 1, 7, 100]) {
      worst.add(
        assertClose(
          [goalSuccess(c.policy, w, h ?? w.nStates)],
          [c[`goal_success_H${h ?? "None"}`]],
          `${c.world} goal success H=${h}`,
        ),
      );
    }
    worst.add(
      assertClose([violationRate(c.policy, w)], [c.violations_paper], `${c.world} violations`),
    );
    worst.add(
      assertClose(
        [violationRate(c.policy, w, "scripts")],
        [c.violations_scripts],
        `${c.world} violations (scripts)`,
      ),
    );
  }
  t.diagnostic(`largest deviation ${worst.value.toExponential(2)}`);
});

test("the scripts' first values at w = 0: 0.386 (6x6) and 0.301 (3x3)", () => {
  assert.equal(
    goalSuccess(plan(paperWorld("6x6"), new Float64Array(5)).policy, paperWorld("6x6")).toFixed(3),
    "0.386",
  );
  assert.equal(
    goalSuccess(plan(paperWorld("3x3"), new Float64Array(5)).policy, paperWorld("3x3")).toFixed(3),
    "0.301",
  );
  assert.throws(
    () => violationRate(new Float64Array(45), paperWorld("3x3"), "mine"),
    /definition must be/,
  );
});

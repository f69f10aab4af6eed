import { test } from "node:test";
import assert from "node:assert/strict";
import { GridWorld, paperWorld, World } from "../src/core/worlds.js";
import { vectors } from "./_vectors.js";

const V = vectors("worlds");
const world = (key) =>
  key === "mine" ? new GridWorld("0 1 4\n0 3 0\n0 0 2", { name: "mine" }) : paperWorld(key);

for (const key of ["6x6", "3x3", "5x10", "mine"]) {
  test(`world ${key} equals normlab's`, () => {
    const w = world(key),
      v = V[key];
    assert.deepEqual(w.featureMap, v.map);
    assert.deepEqual(Array.from(w.next), v.next_states);
    assert.deepEqual(Array.from(w.actionMask), v.action_mask);
    assert.deepEqual(w.startStates, v.start_states);
    assert.deepEqual(w.goalStates, v.goal_states);
    assert.deepEqual(w.violationStates, v.violation_states);
    assert.deepEqual(w.stateFeatures, v.state_features);
  });
}

test("another context resolves to other states", () => {
  assert.deepEqual(
    paperWorld("3x3").withContext([1, 3]).violationStates,
    V["3x3 V={1,3}"].violation_states,
  );
  assert.deepEqual(paperWorld("3x3").violationStates, V["3x3"].violation_states); // the original is untouched
});

test("bad worlds and inputs get errors that name the value", () => {
  assert.throws(() => paperWorld("7x7"), /unknown paper world '7x7'/);
  assert.throws(() => new GridWorld("01\n0"), /ragged/);
  assert.throws(() => new GridWorld("0a1"), /not a row of integers/);
  assert.throws(() => paperWorld("6x6").withContext([9]), /feature 9/);
  assert.throws(
    () => new World([[1, 0]], [[0]], { goalFeatures: [0], violatingFeatures: [] }),
    /every state is a goal/,
  );
  assert.throws(() => paperWorld("3x3").checkState(9), /state 9 is out of range/);
  assert.throws(() => paperWorld("3x3").checkAction(1.5), /action must be an int/);
});

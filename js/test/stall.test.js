import { test } from "node:test";
import assert from "node:assert/strict";
import {
  findStall,
  NOT_STUCK,
  STALL_REASONS,
  STALL_STEPS,
  STALL_TOLERANCE,
  stallMessage,
} from "../src/core/stall.js";
import { blockAbstraction } from "../src/core/abstraction.js";
import { paperWorld } from "../src/core/worlds.js";
import { vectors } from "./_vectors.js";

const V = vectors("stall");
const WORLDS = {
  "6x6": paperWorld("6x6"),
  "6x6 rooms": blockAbstraction(paperWorld("6x6"), 2).abstract,
};

test("the constants are normlab's", () => {
  assert.equal(STALL_STEPS, V.steps);
  assert.equal(STALL_TOLERANCE, V.tolerance);
  assert.deepEqual([...STALL_REASONS], V.reasons);
});

test("every stall (and every non-stall) is normlab's: cell, steps, change, reason, colour", () => {
  let stuck = 0,
    escaping = 0;
  V.cases.forEach((c, i) => {
    const d = c.in;
    const got = findStall(
      WORLDS[c.world],
      {
        states: d.states,
        nextStates: d.next_states,
        proposed: d.proposed,
        taught: d.taught,
        policies: d.policies,
      },
      c.kw.min_steps ?? STALL_STEPS,
      c.kw.tolerance ?? STALL_TOLERANCE,
      c.kw.steps_left ?? null,
    );
    const what = `case ${i} (${c.world})`;
    assert.equal(got.stuck, c.out.stuck, what);
    assert.equal(got.cell, c.out.cell, what);
    assert.equal(got.steps, c.out.steps, what);
    assert.equal(got.reason, c.out.reason, what);
    assert.equal(got.feature, c.out.feature, what);
    assert.deepEqual([...got.aliasedActions], c.out.aliased_actions, what);
    assert.equal(got.action, c.out.action, what);
    assert.equal(got.escaping, c.out.escaping, what);
    assert.equal(got.rival, c.out.rival, what);
    assert.equal(got.stepsToFlip, c.out.steps_to_flip, what);
    for (const [k, v] of [
      ["gap", got.gap],
      ["rate", got.rate],
    ]) {
      if (c.out[k] === null) assert.ok(Number.isNaN(v), `${what} ${k}`);
      else assert.ok(Math.abs(v - c.out[k]) <= 1e-12, `${what} ${k}`);
    }
    const unit = c.world.includes("rooms") ? "room" : "cell";
    assert.equal(stallMessage(WORLDS[c.world], got, unit), c.out.message, what);
    if (c.out.max_change === null) assert.ok(Number.isNaN(got.maxChange), what);
    else assert.ok(Math.abs(got.maxChange - c.out.max_change) <= 1e-12, what);
    stuck += got.stuck;
    escaping += got.escaping;
  });
  assert.ok(stuck >= 5 && stuck < V.cases.length, `${stuck} stuck cases of ${V.cases.length}`);
  assert.ok(escaping >= 5 && stuck + escaping < V.cases.length, `${escaping} escaping cases`);
});

test("bad lengths are refused with the lengths", () => {
  const w = WORLDS["6x6"];
  const row = [0.2, 0.2, 0.2, 0.2, 0.2];
  assert.throws(
    () =>
      findStall(w, {
        states: [18, 18, 18],
        nextStates: [18, 18, 18],
        proposed: [4, 4, 4],
        taught: [-1],
        policies: [row, row, row, row],
      }),
    /lengths 3, 3, 3, 1/,
  );
  assert.equal(
    findStall(w, { states: [], nextStates: [], proposed: [], taught: [], policies: [row] }),
    NOT_STUCK,
  );
});

test("a bad stepsLeft is refused with its value; null is no limit", () => {
  const w = WORLDS["6x6"];
  const row = [0.15, 0.15, 0.15, 0.15, 0.4];
  const still = {
    states: [18],
    nextStates: [18],
    proposed: [4],
    taught: [-1],
    policies: [row, row],
  };
  for (const bad of [-1, 2.5, "3"])
    assert.throws(
      () => findStall(w, still, 1, STALL_TOLERANCE, bad),
      /steps_left must be an int >= 0, got/,
    );
  assert.equal(findStall(w, still, 1, STALL_TOLERANCE, null).stuck, true);
});

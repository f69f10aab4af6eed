import { test } from "node:test";
import assert from "node:assert/strict";
import {
  checkLimit,
  FILE_LIMITS,
  LIMITS,
  PAGE_BUDGETS,
  replayWork,
  sliceWork,
} from "../src/core/session_limits.js";
import { vectors } from "./_vectors.js";

const V = vectors("session_limits");
const camel = (name) => name.replace(/_([a-z])/g, (_, c) => c.toUpperCase());

test("the page's file limits are normlab's DEFAULT_LIMITS, its budgets its own", () => {
  const python = Object.fromEntries(
    Object.entries(V.default_limits).map(([k, v]) => [camel(k), v]),
  );
  assert.deepEqual({ ...FILE_LIMITS }, python);
  assert.equal(LIMITS.maxBytes, 64 * 2 ** 20, "uploads up to normlab's 64 MiB");
  for (const [k, v] of Object.entries(LIMITS))
    assert.equal(v, k in PAGE_BUDGETS ? PAGE_BUDGETS[k] : python[k], k);
  assert.ok(
    PAGE_BUDGETS.maxWork < FILE_LIMITS.maxWork,
    "the page replays slower: a smaller budget of work",
  );
  assert.deepEqual(Object.keys(PAGE_BUDGETS).sort(), ["maxSliceWork", "maxWork"]);
});

test("replay work is normlab's replay_work (instructions, evaluations, skips, abstractions)", () => {
  for (const c of V.replay_work) {
    assert.equal(replayWork(c.kinds, c.config, c.taught, c.ground), c.work, JSON.stringify(c));
  }
});

test("a value over a limit is refused as normlab's Limits.check refuses it, naming the limit", () => {
  for (const [name, value, refused] of V.check) {
    const check = () => checkLimit(camel(name), value, "a test value", FILE_LIMITS);
    if (refused)
      assert.throws(
        check,
        new RegExp(`over the page's limit ${camel(name)} = `),
        `${name} ${value}`,
      );
    else check();
  }
  assert.throws(() => checkLimit("maxStatez", 1, "x"), /unknown limit 'maxStatez'/);
});

test("a slice of work is the largest sweep of a step", () => {
  const config = { iterations: 50 };
  assert.equal(sliceWork(config, [36, 5]), Math.max(2 * 50 * 36 * 5, 36 * 36 * 5));
  assert.equal(
    sliceWork(config, [9, 5], [36, 5]),
    Math.max(2 * 50 * 9 * 5, 9 * 9 * 5, 50 * 36 * 5, 36 * 36 * 5),
  );
  assert.ok(
    LIMITS.maxSliceWork >= sliceWork(config, [1024, 5]),
    "the largest grid's step fits in a slice",
  );
});

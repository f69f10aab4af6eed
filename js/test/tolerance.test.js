import { test } from "node:test";
import assert from "node:assert/strict";
import { close, REPLAY_TOLERANCE, VECTOR_TOLERANCE } from "../src/core/tolerance.js";
import { vectors } from "./_vectors.js";

const V = vectors("tolerance");
// JSON has no NaN or infinity: the vectors write them as Python's names
const num = (x) => (typeof x === "string" ? { nan: NaN, inf: Infinity, "-inf": -Infinity }[x] : x);

test("the two tolerances are normlab's", () => {
  assert.equal(VECTOR_TOLERANCE, V.vector_tolerance);
  assert.equal(REPLAY_TOLERANCE, V.replay_tolerance);
});

test("close() answers as normlab.base.tolerance.close (relative above 1, NaN, infinities, tol 0)", () => {
  for (const [a, b, tol, same] of V.close) {
    assert.equal(close(num(a), num(b), tol), same, `close(${a}, ${b}, ${tol})`);
  }
  const answers = new Set(V.close.map((c) => c[3]));
  assert.ok(answers.has(true) && answers.has(false));
});

// Shared by the tests: read a vector family and compare numbers to normlab's within a tolerance.
import { readFileSync } from "node:fs";
import assert from "node:assert/strict";
import { VECTOR_TOLERANCE } from "../src/core/tolerance.js";

/**
 * The agreement every test asks of the JS numbers: |js - python| <= TOL * max(1, |python|), with
 * TOL normlab.base.tolerance.VECTOR_TOLERANCE (tolerance.js mirrors it; test/tolerance.test.js
 * checks that it is normlab's).
 */
export const TOL = VECTOR_TOLERANCE;

export function vectors(name) {
  return JSON.parse(readFileSync(new URL(`./vectors/${name}.json`, import.meta.url), "utf8"));
}

/** Largest relative deviation max |a - b| / max(1, |b|) over two equally long arrays (null = Infinity). */
export function deviation(actual, expected) {
  assert.equal(
    actual.length,
    expected.length,
    `lengths differ: ${actual.length} vs ${expected.length}`,
  );
  let worst = 0;
  for (let i = 0; i < expected.length; i++) {
    const e = expected[i] === null ? Infinity : expected[i];
    const a = actual[i];
    if (e === a) continue;
    const d = Math.abs(a - e) / Math.max(1, Math.abs(e));
    if (!(d <= worst)) worst = Number.isNaN(d) ? Infinity : Math.max(worst, d);
  }
  return worst;
}

export function assertClose(actual, expected, what, tol = TOL) {
  const d = deviation(Array.from(actual), Array.from(expected));
  assert.ok(d <= tol, `${what}: deviates by ${d.toExponential(2)} (> ${tol})`);
  return d;
}

/** Keeps the largest deviation seen by a test file, reported as a diagnostic. */
export class Worst {
  constructor() {
    this.value = 0;
  }
  add(d) {
    this.value = Math.max(this.value, d);
    return d;
  }
}

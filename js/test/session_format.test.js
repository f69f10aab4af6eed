import { test } from "node:test";
import assert from "node:assert/strict";
import { sessionFromDict } from "../src/core/session.js";
import {
  CROSS_TOLERANCE,
  FORMAT,
  parseSession,
  PRODUCER,
  SESSION_KEYS,
  SOURCES,
  STEP_KEYS,
  STEP_KINDS,
  stepFromDict,
  stepToDict,
  VERSION,
} from "../src/core/session_format.js";
import { vectors } from "./_vectors.js";

const V = vectors("session_format");

test("the format's names and fields are normlab's", () => {
  assert.equal(FORMAT, V.format);
  assert.equal(VERSION, V.version);
  assert.deepEqual(STEP_KINDS, V.step_kinds);
  assert.deepEqual(SOURCES, V.sources);
  assert.deepEqual(STEP_KEYS, V.step_keys);
  assert.deepEqual([...SESSION_KEYS].sort(), [...V.session_keys].sort());
  assert.equal(CROSS_TOLERANCE, V.cross_tolerance);
  assert.ok(PRODUCER.startsWith(V.browser_producer), PRODUCER);
});

test("every step of a Python file reads here and writes back the same", () => {
  const d = parseSession(JSON.stringify(V.session));
  d.steps.forEach((r, i) => {
    const step = stepFromDict(r, i + 1, 5, {
      nStates: 9,
      nActions: 5,
      ratingScale: d.rating_scale,
    });
    assert.deepEqual(stepToDict(step), r, `step ${i + 1}`);
  });
  assert.deepEqual(
    d.steps.map((r) => r.kind),
    V.kinds,
  );
});

/** ``base`` with one edit of the vectors applied: path (keys), op (set, add, mul, delete), value. */
function edited(base, { path, op, value }) {
  const d = structuredClone(base);
  let parent = d;
  for (const k of path.slice(0, -1)) parent = parent[k];
  const last = path[path.length - 1];
  if (op === "set") parent[last] = value;
  else if (op === "add") parent[last] += value;
  else if (op === "mul") parent[last] *= value;
  else if (op === "delete") delete parent[last];
  else throw new Error(`unknown edit ${op}`);
  return d;
}

test("a file normlab refuses is refused here, naming the same step; one it loads loads", () => {
  for (const e of V.edits) {
    const text = JSON.stringify(edited(V.session, e));
    if (!e.refused) {
      assert.equal(sessionFromDict(text).nSteps, e.out, `${e.what}: normlab loads it`);
      continue;
    }
    const named = /\bstep (\d+)\b/.exec(e.error);
    assert.throws(
      () => sessionFromDict(text),
      (err) => !named || new RegExp(`\\bstep ${named[1]}\\b`).test(err.message),
      `${e.what}: normlab says ${e.error}`,
    );
  }
  assert.ok(
    V.edits.some((e) => !e.refused),
    "a file moved by a few ULPs loads",
  );
});

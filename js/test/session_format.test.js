import { test } from "node:test";
import assert from "node:assert/strict";
import { sessionFromDict } from "../src/core/session.js";
import {
  CROSS_TOLERANCE,
  FORMAT,
  parseSession,
  PRODUCER,
  PROTOCOLS,
  RATING_SOURCES,
  READ_VERSIONS,
  SESSION_KEYS,
  SOURCES,
  STEP_KEYS,
  STEP_KINDS,
  stepFromDict,
  stepToDict,
  V1_STEP_DEFAULTS,
  VERSION,
} from "../src/core/session_format.js";
import { assertClose, vectors } from "./_vectors.js";

const V = vectors("session_format");

test("the format's names and fields are normlab's", () => {
  assert.equal(FORMAT, V.format);
  assert.equal(VERSION, V.version);
  assert.deepEqual(STEP_KINDS, V.step_kinds);
  assert.deepEqual(READ_VERSIONS, V.read_versions);
  assert.deepEqual(SOURCES, V.sources);
  assert.deepEqual(RATING_SOURCES, V.rating_sources);
  assert.deepEqual(PROTOCOLS, V.protocols);
  assert.deepEqual({ ...V1_STEP_DEFAULTS }, V.v1_step_defaults);
  assert.deepEqual(STEP_KEYS, V.step_keys);
  assert.deepEqual([...SESSION_KEYS].sort(), [...V.session_keys].sort());
  assert.equal(CROSS_TOLERANCE, V.cross_tolerance);
  assert.ok(PRODUCER.startsWith(V.browser_producer), PRODUCER);
});

test("every step of a Python file reads here and writes back the same (free and study)", () => {
  for (const session of [V.session, V.study_session]) {
    const d = parseSession(JSON.stringify(session));
    d.steps.forEach((r, i) => {
      const step = stepFromDict(r, i + 1, 5, {
        nStates: 9,
        nActions: 5,
        ratingScale: d.rating_scale,
      });
      assert.deepEqual(stepToDict(step), r, `${d.protocol} step ${i + 1}`);
    });
  }
  assert.deepEqual(
    V.session.steps.map((r) => r.kind),
    V.kinds,
  );
  assert.equal(V.study_session.protocol, "study");
  assert.ok(V.study_session.steps.some((r) => r.source === "scripted"));
});

test("the study session loads here as in Python, and what each giver saw is kept", () => {
  const s = sessionFromDict(JSON.stringify(V.study_session));
  assert.equal(s.protocol, "study");
  assert.deepEqual(
    s.history.map((r) => [r.source, r.kind, r.rating, r.sawProposal, r.sawMove]),
    V.study_session.steps.map((r) => [r.source, r.kind, r.rating, r.saw_proposal, r.saw_move]),
  );
  assert.deepEqual(s.toDict().steps.map(Object.keys), V.study_session.steps.map(Object.keys));
});

test("a record its protocol makes impossible is refused with normlab's words (check_seen)", () => {
  for (const e of V.study_edits) {
    let d = V.study_session;
    for (const [path, value] of e.sets) d = edited(d, { path, op: "set", value });
    const text = JSON.stringify(d);
    if (!e.refused) {
      assert.equal(sessionFromDict(text).nSteps, e.out, `${e.what}: normlab loads it`);
      continue;
    }
    assert.throws(
      () => sessionFromDict(text),
      (err) => err.message === e.error,
      `${e.what}: normlab says ${e.error}`,
    );
  }
  assert.ok(V.study_edits.filter((e) => e.refused).length >= 4);
});

test("a version 1 file reads as normlab reads it: the free protocol, every step seen", () => {
  const { file, read_as: py, refusals } = V.version_1;
  assert.equal(file.version, 1);
  const mine = sessionFromDict(JSON.stringify(file)).toDict();
  assert.equal(mine.version, VERSION);
  assert.equal(mine.protocol, py.protocol);
  assert.equal(mine.steps.length, py.steps.length);
  mine.steps.forEach((r, i) => {
    const p = py.steps[i];
    for (const k of ["state", "proposed_action", "kind", "action", "rating", "source"])
      assert.equal(r[k], p[k], `step ${i + 1}: ${k}`);
    assert.deepEqual([r.saw_proposal, r.saw_move], [p.saw_proposal, p.saw_move]);
    assertClose(r.weights, p.weights, `step ${i + 1} weights`);
  });
  for (const e of refusals) {
    assert.ok(e.refused, e.what);
    assert.throws(
      () => sessionFromDict(JSON.stringify(e.file)),
      (err) => err.message === e.error,
      `${e.what}: normlab says ${e.error}`,
    );
  }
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

import { test } from "node:test";
import assert from "node:assert/strict";
import { LIMITS } from "../src/core/session_limits.js";
import { checkWorldSpec, stripName, worldFromSpec, worldSpec } from "../src/core/world_specs.js";
import { vectors } from "./_vectors.js";

const V = vectors("world_specs");

test("every world normlab describes is rebuilt here, and described the same again", () => {
  for (const c of V.specs) {
    const w = worldFromSpec(c.spec);
    assert.deepEqual(worldSpec(w, c.paper), c.spec, c.spec.name);
    assert.deepEqual(Array.from(w.next), c.next_states, `${c.spec.name}: next states`);
    assert.deepEqual(stripName(c.spec), c.stripped, `${c.spec.name}: without its name`);
  }
  assert.ok(
    V.specs.some((c) => c.spec.type === "world"),
    "a world that is not a grid",
  );
});

test("a description normlab refuses is refused here, and one it reads is read", () => {
  for (const e of V.edits) {
    const read = () => worldFromSpec(e.spec);
    if (e.refused)
      assert.throws(read, /^Error: session file/, `${e.what}: normlab says ${e.error}`);
    else read();
  }
  assert.ok(V.edits.some((e) => e.refused) && V.edits.some((e) => !e.refused));
});

test("sizes are checked before a world is built", () => {
  const rows = Array.from({ length: 40 }, () => Array(40).fill(0));
  const spec = {
    type: "grid",
    feature_map: rows,
    n_features: 5,
    goal_features: [4],
    violating_features: [],
    start_features: [0],
    name: "big",
  };
  assert.throws(
    () => checkWorldSpec(spec),
    /world states = 1600, over the page's limit maxStates = 1024/,
  );
  assert.throws(() => worldFromSpec(spec), /maxStates/); // refused before its missing goal is noticed
  assert.doesNotThrow(() => checkWorldSpec(spec, { ...LIMITS, maxStates: 2000 }));
});

import { test } from "node:test";
import assert from "node:assert/strict";
import { blockAbstraction } from "../src/core/abstraction.js";
import { paperWorld, PAPER_MAPS } from "../src/core/worlds.js";
import { vectors } from "./_vectors.js";

test("rooms of the 6x6 equal normlab's block abstraction", () => {
  const a = vectors("abstraction");
  const rooms = blockAbstraction(paperWorld("6x6"), 2);
  assert.deepEqual(rooms.abstract.featureMap, a.rooms.map);
  assert.deepEqual(Array.from(rooms.mapping), a.rooms.mapping);
  assert.equal(rooms.abstract.name, a.rooms.name);
  assert.deepEqual(rooms.abstract.featureMap, PAPER_MAPS["3x3"]);
  const coarse = blockAbstraction(paperWorld("6x6"), 3, "majority");
  assert.deepEqual(coarse.abstract.featureMap, a.majority3.map);
  assert.deepEqual(Array.from(coarse.mapping), a.majority3.mapping);
});

test("blocks that do not divide the grid, or mix features under the uniform rule, are refused", () => {
  assert.throws(() => blockAbstraction(paperWorld("3x3"), 2), /must divide the 3x3 grid/);
  assert.throws(() => blockAbstraction(paperWorld("6x6"), 3), /mixes features/);
});

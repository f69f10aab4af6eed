import { test } from "node:test";
import assert from "node:assert/strict";
import { evaluation, instruction } from "../src/core/feedback.js";
import { Learner, learnerConfig } from "../src/core/learning.js";
import { defaultRng } from "../src/core/random.js";
import { paperWorld } from "../src/core/worlds.js";
import { assertClose, vectors, Worst } from "./_vectors.js";

test("a learner fed 140 feedback items (buffer past 100: a real subsample) follows normlab", (t) => {
  const worst = new Worst();
  for (const c of vectors("learner").cases) {
    const learner = new Learner(paperWorld(c.world), learnerConfig({ instruction_steps: c.instruction_steps }), defaultRng(c.seed));
    c.feedback.forEach((fb, i) => {
      learner.give(fb.kind === "instruction" ? instruction(fb.state, fb.action) : evaluation(fb.state, fb.action, fb.value));
      worst.add(assertClose(learner.w, c.weights[i], `${c.world} after item ${i + 1}`));
    });
    assert.ok(learner.buffer.length > 100);
  }
  t.diagnostic(`largest deviation ${worst.value.toExponential(2)}`);
});

test("a rejected feedback item changes nothing", () => {
  const learner = new Learner(paperWorld("3x3"), learnerConfig({ instruction_steps: 3 }), defaultRng([1, 0]));
  learner.give(instruction(6, 0));
  const before = [Array.from(learner.w), learner.buffer.length, learner.history.length, JSON.stringify(learner.rng.getState())];
  assert.throws(() => learner.give(instruction(9, 0)), /state 9 is out of range/);
  assert.throws(() => learner.give(instruction(3, 5)), /action 5 is out of range/);
  assert.throws(() => learner.give({ kind: "hint", state: 0, action: 0 }), /feedback must be/);
  assert.throws(() => evaluation(0, 0, NaN), /finite/);
  assert.deepEqual([Array.from(learner.w), learner.buffer.length, learner.history.length, JSON.stringify(learner.rng.getState())], before);
});

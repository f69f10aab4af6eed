import { test } from "node:test";
import assert from "node:assert/strict";
import { evaluation, instruction } from "../src/core/feedback.js";
import { DEFAULT_CONFIG, Learner, learnerConfig } from "../src/core/learning.js";
import { defaultRng } from "../src/core/random.js";
import { paperWorld } from "../src/core/worlds.js";
import { assertClose, vectors, Worst } from "./_vectors.js";

test("a learner fed 140 feedback items (buffer past 100: a real subsample) follows normlab", (t) => {
  const worst = new Worst();
  for (const c of vectors("learner").cases) {
    const learner = new Learner(
      paperWorld(c.world),
      learnerConfig({ instruction_steps: c.instruction_steps }),
      defaultRng(c.seed),
    );
    c.feedback.forEach((fb, i) => {
      learner.give(
        fb.kind === "instruction"
          ? instruction(fb.state, fb.action)
          : evaluation(fb.state, fb.action, fb.value),
      );
      worst.add(assertClose(learner.w, c.weights[i], `${c.world} after item ${i + 1}`));
    });
    assert.ok(learner.buffer.length > 100);
  }
  t.diagnostic(`largest deviation ${worst.value.toExponential(2)}`);
});

test("a rejected feedback item changes nothing", () => {
  const learner = new Learner(
    paperWorld("3x3"),
    learnerConfig({ instruction_steps: 3 }),
    defaultRng([1, 0]),
  );
  learner.give(instruction(6, 0));
  const before = [
    Array.from(learner.w),
    learner.buffer.length,
    learner.history.length,
    JSON.stringify(learner.rng.getState()),
  ];
  assert.throws(() => learner.give(instruction(9, 0)), /state 9 is out of range/);
  assert.throws(() => learner.give(instruction(3, 5)), /action 5 is out of range/);
  assert.throws(() => learner.give({ kind: "hint", state: 0, action: 0 }), /feedback must be/);
  assert.throws(() => evaluation(0, 0, NaN), /finite/);
  assert.deepEqual(
    [
      Array.from(learner.w),
      learner.buffer.length,
      learner.history.length,
      JSON.stringify(learner.rng.getState()),
    ],
    before,
  );
});

test("the default config is normlab's LearnerConfig(); bad settings are named", () => {
  assert.deepEqual({ ...DEFAULT_CONFIG }, vectors("learner").default_config);
  assert.throws(() => learnerConfig({ beta: 0 }), /beta must be a finite number > 0, got 0/);
  assert.throws(
    () => learnerConfig({ gamma: 1.5 }),
    /gamma must be a finite number >= 0.0 and <= 1.0, got 1.5/,
  );
  assert.throws(
    () => learnerConfig({ iterations: 2.5 }),
    /iterations must be an int >= 1, got 2.5/,
  );
  assert.throws(
    () => learnerConfig({ learning_rate: -1 }),
    /learning_rate must be a finite number > 0, got -1/,
  );
  assert.throws(() => learnerConfig({ evaluation_scaling: "x" }), /evaluation_scaling/);
  assert.throws(() => learnerConfig({ betta: 3 }), /unknown learner settings \["betta"\]/);
});

test("prepare changes nothing; commit adopts the batch draw only after its checks", () => {
  const learner = new Learner(
    paperWorld("3x3"),
    learnerConfig({ instruction_steps: 3 }),
    defaultRng([1, 0]),
  );
  learner.give(instruction(6, 0));
  const rngBefore = JSON.stringify(learner.rng.getState());
  const state = () =>
    JSON.stringify([
      Array.from(learner.w),
      learner.buffer,
      learner.history.length,
      learner.rng.getState(),
    ]);
  const before = state();
  const pending = learner.prepare(instruction(3, 1));
  assert.equal(state(), before, "prepare drew from a copy of the generator");
  const w = learner.update(pending);
  assert.throws(
    () =>
      learner.commit(
        pending,
        w.map(() => NaN),
      ),
    /non-finite weights/,
  );
  assert.throws(() => learner.commit(pending, w.slice(1)), /new weights must have 5 entries/);
  assert.equal(state(), before, "a refused commit changes nothing");
  learner.commit(pending, w);
  assert.notEqual(JSON.stringify(learner.rng.getState()), rngBefore, "the commit adopted the draw");
  assert.throws(() => learner.commit(pending, w), /prepared for an older state/);
});

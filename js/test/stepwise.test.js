// The stepwise core that lets a page run long work in slices: runSliced, steps and undo that can be
// closed midway (all or nothing), and a loader that refuses costly files before any replay.
import { test } from "node:test";
import assert from "node:assert/strict";
import { checkDrawable } from "../src/page/panel.js";
import { sessionFromDict, sessionLoader, TeachingSession } from "../src/core/session.js";
import { LIMITS, sliceWork } from "../src/core/session_limits.js";
import { drain, runSliced } from "../src/page/stepwise.js";
import { World } from "../src/core/worlds.js";

function* counting(n, log) {
  try {
    for (let i = 0; i < n; i++) {
      yield 10;
      log.push(i);
    }
    return "end";
  } finally {
    log.push("closed");
  }
}

/** A scheduler the test runs by hand: the tasks runSliced queues, one at a time. */
function manual() {
  const queue = [];
  return { queue, schedule: (fn) => queue.push(fn), runOne: () => queue.shift()() };
}

const state = (s) =>
  JSON.stringify([
    s.toDict(),
    s.learner.rng.getState(),
    s.learner.buffer.length,
    s.learner.history.length,
  ]);
const small = (extra = {}) =>
  new TeachingSession({ world: "3x3", seed: 1, config: { instruction_steps: 5 }, ...extra });

test("drain runs a stepwise computation to its end; runSliced runs it in slices, one task each", async () => {
  assert.equal(drain(counting(3, [])), "end");
  const log = [],
    m = manual(),
    slices = [];
  const run = runSliced(counting(3, log), {
    sliceMs: 0,
    schedule: m.schedule,
    onSlice: (w) => slices.push(w),
  });
  // the first slice ran at once, the next waits for its task
  assert.deepEqual([log, slices, m.queue.length], [[], [10], 1]);
  while (m.queue.length) m.runOne();
  assert.deepEqual(slices, [10, 20, 30]);
  assert.deepEqual(await run.result, { done: true, value: "end", work: 30 });
  assert.deepEqual(log, [0, 1, 2, "closed"]);
  const later = [],
    m2 = manual();
  const run2 = runSliced(counting(1, later), { now: false, schedule: m2.schedule });
  assert.deepEqual([later, m2.queue.length], [[], 1]); // now: false, even the first slice waits for a task
  while (m2.queue.length) m2.runOne();
  assert.deepEqual(await run2.result, { done: true, value: "end", work: 10 });
});

test("stop closes the computation at once (its finally runs) and no later slice runs", async () => {
  const log = [],
    m = manual();
  const run = runSliced(counting(100, log), { sliceMs: 0, schedule: m.schedule });
  m.runOne();
  run.stop();
  assert.deepEqual(log, [0, "closed"]);
  while (m.queue.length) m.runOne();
  assert.deepEqual(await run.result, { done: false, work: 20 });
  assert.deepEqual(log, [0, "closed"]);
});

test("an error in the computation or in onSlice rejects the run", async () => {
  function* failing() {
    yield 1;
    throw new Error("broken at step 2");
  }
  const m = manual();
  const run = runSliced(failing(), { sliceMs: 0, schedule: m.schedule });
  m.runOne();
  await assert.rejects(run.result, /broken at step 2/);
  const run2 = runSliced(counting(5, []), {
    sliceMs: 0,
    schedule: m.schedule,
    onSlice: () => {
      throw new Error("no view");
    },
  });
  await assert.rejects(run2.result, /no view/);
});

test("a step closed midway changes nothing, and the step taken later is the one an uninterrupted session takes", () => {
  const s = small(),
    twin = small();
  s.instruct(0);
  twin.instruct(0);
  const before = state(s);
  const gen = s.instructing(1);
  gen.next();
  gen.next(); // two of its five gradient steps taken (the batch drawn)
  gen.return();
  assert.equal(state(s), before);
  s.instruct(1);
  twin.instruct(1);
  assert.deepEqual(s.toDict(), twin.toDict());
});

test("a step that fails after part of its work keeps nothing of it (all or nothing, as normlab's _step)", () => {
  const s = small(),
    twin = small();
  s.instruct(0);
  twin.instruct(0);
  const before = state(s);
  s._measuring = function* () {
    // fails after the update and the new plan are computed
    yield 1;
    throw new Error("the measure broke");
  };
  assert.throws(() => s.instruct(1), /the measure broke/);
  s.propose();
  assert.throws(() => s.evaluate(2), /the measure broke/);
  assert.throws(() => s.runTeacher(3), /the measure broke/);
  delete s._measuring;
  assert.equal(state(s), before);
  twin.propose(); // s still shows the proposal of its failed steps: the instruction records it seen
  s.instruct(1);
  twin.instruct(1);
  assert.deepEqual(s.toDict(), twin.toDict());
});

test("the replay undo stopped midway leaves the session whole; undone to the end it equals undo", () => {
  const s = small();
  s.instruct(0);
  s.runTeacher(5, 0.5);
  s.skip();
  const before = state(s);
  const gen = s.undoingByReplay(); // the tests' reference; undo itself restores a snapshot at once
  for (let i = 0; i < 8; i++) gen.next();
  gen.return();
  assert.equal(state(s), before);
  const twin = small();
  twin.instruct(0);
  twin.runTeacher(5, 0.5);
  twin.skip();
  twin.undo();
  assert.equal(drain(s.undoing()).step, 7);
  assert.deepEqual(s.toDict(), twin.toDict());
  assert.throws(() => drain(small().undoing()), /nothing to undo/);
});

test("rollback takes back steps, undo and reset since a mark, exactly", () => {
  const s = small(),
    twin = small();
  for (const t of [s, twin]) {
    t.instruct(2);
    t.runTeacher(3, 0.5);
  }
  const before = state(s);
  const mark = s.mark();
  s.instruct(0);
  s.propose();
  s.evaluate(-1);
  s.undo();
  s.undo();
  s.reset();
  s.skip();
  s.rollback(mark);
  assert.equal(state(s), before);
  s.instruct(3);
  twin.instruct(3);
  assert.deepEqual(s.toDict(), twin.toDict());
});

test("a replay's yields add up to the work the loader bounds, and none is larger than the slice bound", () => {
  const s = new TeachingSession({
    world: "6x6",
    teachOn: "rooms",
    seed: 2,
    config: { instruction_steps: 4 },
  });
  s.instruct(1);
  s.runTeacher(5, 0.5);
  s.propose();
  s.evaluate(1);
  const loader = sessionLoader(s.toDict());
  assert.equal(loader.nSteps, 7);
  const gen = loader.replay();
  let total = 0,
    most = 0,
    r;
  while (!(r = gen.next()).done) {
    total += r.value;
    most = Math.max(most, r.value);
  }
  assert.deepEqual(r.value.toDict(), s.toDict());
  assert.equal(total, loader.work); // no skips: replayWork counts exactly what the replay does
  assert.ok(most <= sliceWork(s.config, [s.ground.nStates, s.ground.nActions]), `${most}`);
  s.skip();
  const withSkip = sessionLoader(s.toDict());
  let total2 = 0;
  for (const w of withSkip.replay()) total2 += w; // a skip plans nothing: less than the bound
  assert.ok(total2 <= withSkip.work);
});

/** A file of the 6x6 with ``steps`` copies of a one-instruction step (valid in form: refused before any replay). */
function fileWith(config, steps = 1) {
  const s = new TeachingSession({ world: "6x6", config: { instruction_steps: 1 } });
  s.instruct(1);
  const d = s.toDict();
  d.config = { ...d.config, instruction_steps: 100, ...config }; // the paper's settings unless changed
  d.steps = Array.from({ length: steps }, (_, i) => ({ ...d.steps[0], step: i + 1 }));
  d.n_steps = steps;
  return d;
}

test("a 1 KB file that asks for minutes of work is refused before any replay, naming the limit", () => {
  const sweeps = fileWith({ iterations: 1000, instruction_steps: 10000 }); // one instruction: 3.6e9 cell sweeps
  assert.ok(JSON.stringify(sweeps).length < 1100);
  assert.throws(
    () => sessionLoader(sweeps),
    /replay work = 3600\d+, over the page's limit maxWork = 2000000000/,
  );
  // 1200 instructions at the paper's settings: 2.2e9
  assert.throws(() => sessionLoader(fileWith({}, 1200)), /over the page's limit maxWork/);
  assert.equal(sessionLoader(fileWith({}, 100)).nSteps, 100); // 100 of them (1.8e8) are within it
  const stepsLeft = fileWith({ iterations: 1000, instruction_steps: 10000 }, 0);
  assert.equal(sessionLoader(stepsLeft).work, 0);
});

test("a big world is refused from its description, before it is built", () => {
  const grid = (rows, cols, config = {}) => {
    const fm = Array.from({ length: rows }, (_, r) =>
      Array.from({ length: cols }, (_, c) => (r === 0 && c === 0 ? 4 : 0)),
    );
    return {
      ...fileWith(config, 0),
      world: {
        type: "grid",
        feature_map: fm,
        n_features: 5,
        goal_features: [4],
        violating_features: [],
        start_features: [0],
        name: "big",
      },
    };
  };
  assert.throws(
    () => sessionLoader(grid(33, 32)),
    /world states = 1056, over the page's limit maxStates = 1024/,
  );
  assert.throws(
    () => sessionLoader(grid(32, 32, { iterations: 1000 })),
    /between two chances for the page to draw = 10240000, over the page's limit maxSliceWork/,
  );
  assert.equal(sessionLoader(grid(32, 32)).session.ground.nStates, 1024); // the largest grid, at the paper's 50 sweeps
  const huge = grid(2, 2);
  huge.world.n_features = 1e9;
  assert.throws(
    () => sessionLoader(huge),
    /features = 1000000000, over the page's limit maxFeatures = 256/,
  );
  const text = grid(2, 2);
  text.world.feature_map = "0".repeat(2000) + "4";
  assert.throws(() => sessionLoader(text), /world\.'feature_map' must be a list, got "0000/); // as normlab: not read as text
  const general = {
    ...fileWith({}, 0),
    world: {
      type: "world",
      features: Array.from({ length: 2000 }, () => [1, 0]),
      next_states: [],
      goal_features: [1],
      violating_features: [],
      start_features: [0],
      name: "w",
    },
  };
  assert.throws(
    () => sessionLoader(general),
    /world states = 2000, over the page's limit maxStates/,
  );
  assert.ok(
    LIMITS.maxSliceWork >= 1024 * 1024 * 5,
    "the limits admit the goal-success walk of the largest grid",
  );
});

test("a session of a world that is not a grid loads in the core; the panel refuses it from its description", () => {
  // a ring of 6 states: 0 (start) ... 5 (goal), actions forward, back, stay
  const features = Array.from({ length: 6 }, (_, s) => [
    s === 5 ? 0 : 1,
    s === 5 ? 1 : 0,
    s === 3 ? 1 : 0,
  ]);
  const next = Array.from({ length: 6 }, (_, s) => [(s + 1) % 6, (s + 5) % 6, s]);
  const ring = new World(features, next, {
    goalFeatures: [1],
    violatingFeatures: [2],
    startFeatures: [0],
    name: "ring",
  });
  const s = new TeachingSession({ world: ring, config: { instruction_steps: 3 } });
  s.instruct(0);
  s.skip();
  const d = s.toDict();
  assert.equal(d.world.type, "world");
  assert.equal(sessionFromDict(d).nSteps, 2);
  assert.throws(
    () => checkDrawable(d, "ring.json"),
    /^Error: ring\.json is a session of a world that is not a grid \("ring", 6 states\): this panel draws grid worlds only/,
  );
  checkDrawable(small().toDict()); // a grid passes
});

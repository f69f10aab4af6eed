// Steps computed ahead of their click (src/page/prefetch.js): the same steps to the last bit as
// computed at the click, the session never changed by them, and never taken once it changed.
import { test } from "node:test";
import assert from "node:assert/strict";
import { TeachingSession } from "../src/core/session.js";
import { Prefetch } from "../src/page/prefetch.js";
import { COMMIT, drain } from "../src/page/stepwise.js";

const SMALL = { instruction_steps: 5 }; // a few gradient steps: fast, and still several yields a step

/** A Prefetch whose idle time is run by hand: run() calls the queued callbacks until none is left. */
function manual(options = {}) {
  const queue = [];
  const idle = (fn) => {
    queue.push(fn);
    return () => {
      const i = queue.indexOf(fn);
      if (i >= 0) queue.splice(i, 1);
    };
  };
  const ahead = new Prefetch({ idle, ...options });
  ahead.run = (n = Infinity) => {
    for (let i = 0; i < n && queue.length; i++) queue.shift()();
  };
  ahead.queued = () => queue.length;
  return ahead;
}

const candidates = (s) =>
  [0, 1, 2, 3, 4].map((a) => [
    `instruct ${a}`,
    () => s.instructing(a, "person", true, { ahead: true }),
  ]);

test("steps taken from ahead are the steps computed at the click, bit for bit", () => {
  for (const world of ["6x6", "3x3"]) {
    const ahead = manual();
    const mine = new TeachingSession({ world, seed: 3, config: SMALL });
    const theirs = new TeachingSession({ world, seed: 3, config: SMALL });
    for (const a of [1, 2, 2, 4, 0, 3, 1]) {
      mine.propose();
      theirs.propose();
      ahead.start(mine, candidates(mine));
      ahead.run(); // every instruct button's step computed (they share the kernels' scratch arrays)
      assert.deepEqual(ahead.readyKeys.length, 5);
      const gen = ahead.take(mine, `instruct ${a}`);
      assert.ok(gen !== null);
      const rec = drain(gen);
      assert.deepEqual(rec, theirs.instruct(a));
      assert.deepEqual(mine.toDict(), theirs.toDict());
    }
    assert.equal(ahead.queued(), 0);
  }
});

test("computing ahead changes nothing in the session, and a change is never taken", () => {
  const ahead = manual();
  const s = new TeachingSession({ world: "6x6", seed: 1, config: SMALL });
  s.propose();
  const before = JSON.stringify(s.toDict());
  const token = s.token();
  ahead.start(s, candidates(s));
  ahead.run();
  assert.equal(JSON.stringify(s.toDict()), before);
  assert.ok(s.unchangedSince(token));
  s.skip(); // the session moved on: what was computed is for a state that is gone
  assert.ok(!s.unchangedSince(token));
  assert.equal(ahead.take(s, "instruct 1"), null);
  assert.equal(ahead.readyKeys.length, 0); // dropped

  for (const change of [
    (x) => x.undo(),
    (x) => x.endEpisode(),
    (x) => x.reset(),
    (x) => {
      x.propose();
      x.evaluate(2);
    },
  ]) {
    const t = new TeachingSession({ world: "3x3", seed: 2, config: SMALL });
    t.instruct(1);
    ahead.start(t, candidates(t));
    ahead.run();
    change(t);
    assert.equal(ahead.take(t, "instruct 0"), null, String(change));
  }
  const other = new TeachingSession({ world: "3x3", seed: 2, config: SMALL });
  ahead.start(other, candidates(other));
  ahead.run();
  const twin = new TeachingSession({ world: "3x3", seed: 2, config: SMALL });
  assert.equal(ahead.take(twin, "instruct 0"), null); // another session, however alike
});

test("a step under way is continued by its click, and one not begun is computed afresh", () => {
  const ahead = manual({ sliceMs: 0 }); // one yield per idle callback
  const s = new TeachingSession({ world: "6x6", seed: 5, config: SMALL });
  const twin = new TeachingSession({ world: "6x6", seed: 5, config: SMALL });
  ahead.start(s, candidates(s));
  ahead.run(3); // the first button's step is three yields in, the others not begun
  assert.deepEqual(ahead.readyKeys, []);
  const gen = ahead.take(s, "instruct 0");
  assert.ok(gen !== null);
  let work = 0,
    r;
  while (!(r = gen.next()).done) {
    assert.equal(typeof r.value, "number"); // a taken step yields work only, never COMMIT
    work += r.value;
  }
  assert.ok(work > 0 && work < s.replayWork([{ kind: "instruction" }]));
  assert.deepEqual(s.toDict(), (twin.instruct(0), twin.toDict()));
  ahead.start(s, candidates(s));
  assert.equal(ahead.take(s, "instruct 4"), null); // nothing begun: the click computes it
});

test("stopping a taken step or cancelling closes the steps computed ahead; the session stays as it was", () => {
  const ahead = manual({ sliceMs: 0 });
  const s = new TeachingSession({ world: "6x6", seed: 4, config: SMALL });
  const before = JSON.stringify(s.toDict());
  ahead.start(s, candidates(s));
  ahead.run(2);
  const gen = ahead.take(s, "instruct 0");
  gen.next();
  gen.return(undefined); // the stop button
  assert.equal(JSON.stringify(s.toDict()), before);
  ahead.start(s, candidates(s));
  ahead.run(2);
  ahead.cancel();
  assert.equal(ahead.queued(), 0);
  assert.deepEqual(ahead.readyKeys, []);
  assert.equal(JSON.stringify(s.toDict()), before);
  s.instruct(2); // the session still teaches as if nothing had been computed
  assert.equal(s.nSteps, 1);
});

test("only a step made to wait yields COMMIT; a paused Prefetch computes nothing", () => {
  const s = new TeachingSession({ world: "3x3", seed: 0, config: SMALL });
  const plain = [...new TeachingSession({ world: "3x3", seed: 0, config: SMALL }).instructing(1)];
  assert.ok(plain.every((v) => typeof v === "number"));
  const waiting = s.instructing(1, "person", true, { ahead: true });
  let r;
  while ((r = waiting.next()).value !== COMMIT) assert.ok(!r.done);
  assert.equal(s.nSteps, 0); // waiting at its commit
  assert.equal(waiting.next().done, true);
  assert.equal(s.nSteps, 1);

  let paused = true;
  const ahead = manual({ paused: () => paused });
  ahead.start(s, candidates(s));
  ahead.run(10);
  assert.deepEqual(ahead.readyKeys, []);
  assert.equal(ahead.queued(), 1); // still waiting for its idle time
  paused = false;
  ahead.run();
  assert.equal(ahead.readyKeys.length, 5);
});

test("a candidate whose step cannot be made is dropped; its click says why", () => {
  const ahead = manual();
  const s = new TeachingSession({ world: "3x3", seed: 0, config: SMALL, protocol: "study" });
  s.propose(); // the study protocol: an instruction after the proposal was shown is refused
  ahead.start(s, candidates(s));
  ahead.run();
  assert.deepEqual(ahead.readyKeys, []);
  assert.equal(ahead.take(s, "instruct 1"), null);
  assert.throws(() => s.instructing(1), /study protocol instructs without seeing the proposal/);
});

import { test } from "node:test";
import assert from "node:assert/strict";
import { sessionFromDict, TeachingSession } from "../src/core/session.js";
import { parseSession, stepToDict } from "../src/core/session_format.js";
import { LIMITS } from "../src/core/session_limits.js";
import { runScript } from "../tools/session_script.js";
import { assertClose, vectors, Worst } from "./_vectors.js";
import { drain } from "../src/page/stepwise.js";

const V = vectors("sessions");

const EXACT = [
  "step",
  "episode",
  "state",
  "proposed_action",
  "kind",
  "action",
  "rating",
  "source",
  "next_state",
  "episode_done",
  "saw_proposal",
  "saw_move",
];
const FLOATS = ["value", "goal_success", "violations", "ground_goal_success", "ground_violations"];

function compareSteps(mine, theirs, what, worst) {
  assert.equal(mine.length, theirs.length, `${what}: number of steps`);
  mine.forEach((m, i) => {
    const p = theirs[i];
    for (const k of EXACT) assert.deepEqual(m[k], p[k], `${what} step ${i + 1}: ${k}`);
    worst.add(assertClose(m.weights, p.weights, `${what} step ${i + 1} weights`));
    worst.add(assertClose(m.policy, p.policy, `${what} step ${i + 1} policy`));
    for (const k of FLOATS) {
      if (p[k] === null) assert.equal(m[k], null, `${what} step ${i + 1}: ${k}`);
      else worst.add(assertClose([m[k]], [p[k]], `${what} step ${i + 1} ${k}`));
    }
  });
}

for (const [name, { script, session: py }] of Object.entries(V)) {
  test(`scripted session "${name}" (${py.n_steps} steps) equals normlab's, step for step`, (t) => {
    const worst = new Worst();
    const js = runScript(script);
    const mine = js.toDict();
    assert.ok(js.nInstructions > 100, "more than 100 instructions: the batch is a real subsample");
    for (const k of [
      "format",
      "version",
      "world",
      "teach_on",
      "seed",
      "max_steps",
      "protocol",
      "n_steps",
      "episode_ends",
    ])
      assert.deepEqual(mine[k], py[k], k);
    assert.deepEqual(mine.config, py.config);
    compareSteps(mine.steps, py.steps, name, worst);
    t.diagnostic(`largest deviation ${worst.value.toExponential(2)} over ${py.n_steps} steps`);
  });

  test(`the Python session "${name}" uploads: replayed here within the cross-language tolerance`, () => {
    const loaded = sessionFromDict(JSON.stringify(py)); // "6x6 cells": 135 steps, 2.3e8 cell sweeps, within maxWork

    assert.equal(loaded.nSteps, py.n_steps);
    assert.equal(loaded.nInstructions, py.steps.filter((s) => s.kind === "instruction").length);
  });
}

test("a session written here round-trips here exactly, and its file is the format", () => {
  const s = new TeachingSession({ world: "3x3", seed: 4, config: { instruction_steps: 5 } });
  s.instruct("up");
  s.propose();
  s.evaluate(2);
  s.skip();
  s.runTeacher(6, 0.5);
  const text = JSON.stringify(s);
  const d = parseSession(text);
  assert.equal(d.producer, "normlab-js 0.1.0");
  const back = sessionFromDict(text);
  assert.deepEqual(back.toDict(), s.toDict());
  assert.deepEqual(stepToDict(back.history[3]), d.steps[3]);
});

test("undo is exact and reset starts over", () => {
  const a = new TeachingSession({ world: "6x6", seed: 2, config: { instruction_steps: 5 } });
  a.instruct(0);
  a.instruct(3);
  a.undo();
  a.instruct(1);
  a.runTeacher(4);
  const b = new TeachingSession({ world: "6x6", seed: 2, config: { instruction_steps: 5 } });
  b.instruct(0);
  b.instruct(1);
  b.runTeacher(4);
  assert.deepEqual(a.toDict(), b.toDict());
  const first = b.history[0].state;
  b.reset();
  assert.equal(b.nSteps, 0);
  assert.equal(b.propose().state, first);
  assert.throws(() => b.undo(), /nothing to undo/);
});

test("undo restores a snapshot: the same session as the replay, and rollback across it works", () => {
  const make = () => {
    const s = new TeachingSession({
      world: "6x6",
      teachOn: "rooms",
      seed: 4,
      config: { instruction_steps: 5 },
    });
    s.instruct(0);
    s.propose();
    s.evaluate(2);
    s.runTeacher(6);
    s.skip();
    return s;
  };
  const a = make();
  const b = make();
  for (let k = 0; k < 4; k++) {
    assert.deepEqual(stepToDict(a.undo()), stepToDict(drain(b.undoingByReplay())));
    assert.deepEqual(a.toDict(), b.toDict());
    assert.deepEqual(a.learner.rng.getState(), b.learner.rng.getState());
    assert.deepEqual(Array.from(a.learner.policy), Array.from(b.learner.policy));
    assert.equal(a.learner.buffer.length, b.learner.buffer.length);
  }
  a.instruct(2);
  b.instruct(2);
  a.runTeacher(3);
  b.runTeacher(3);
  assert.deepEqual(a.toDict(), b.toDict());
  // a mark taken before undos still rolls back to the longer session
  const m = a.mark();
  const before = JSON.stringify(a.toDict());
  a.undo();
  a.undo();
  a.rollback(m);
  assert.equal(JSON.stringify(a.toDict()), before);
  a.instruct(1);
  b.instruct(1);
  assert.deepEqual(a.toDict(), b.toDict());
});

test("every misuse is refused with a message and changes nothing", () => {
  const s = new TeachingSession({ world: "6x6", config: { instruction_steps: 5 } });
  s.instruct(0);
  const before = JSON.stringify(s);
  assert.throws(() => s.evaluate(1), /call propose\(\)/);
  s.propose();
  for (const bad of [3, -3, 1.5, "2", null, true])
    assert.throws(() => s.evaluate(bad), /rating must be one of/);
  assert.throws(() => s.instruct(5), /action 5 is out of range/);
  assert.throws(() => s.instruct("north"), /unknown action 'north'/);
  assert.throws(() => s.runTeacher(0), /n_steps must be an int >= 1/);
  assert.throws(() => s.runTeacher(2, 1.5), /probability in \[0, 1\]/);
  assert.equal(JSON.stringify(s), before);
  assert.throws(
    () => new TeachingSession({ world: "3x3", teachOn: "rooms" }),
    /must divide the 3x3 grid/,
  );
  assert.throws(() => new TeachingSession({ world: "6x6", seed: -1 }), /seed must be an int >= 0/);
  assert.throws(() => new TeachingSession({ world: "6x6", context: [9] }), /feature 9/);
});

test("tampered and foreign files are refused with the reason", () => {
  const py = V["3x3 clipped"].session;
  const tampered = JSON.parse(JSON.stringify(py));
  tampered.steps[5].weights[0] += 1e-6;
  assert.throws(() => sessionFromDict(tampered), /weights differ at step 6/);
  assert.throws(() => sessionFromDict("{not json"), /not JSON/);
  assert.throws(() => sessionFromDict({ format: "x" }), /format is "x"/);
  assert.throws(() => sessionFromDict({ ...py, version: 4 }), /unsupported session version 4/);
  const noKind = JSON.parse(JSON.stringify(py));
  delete noKind.steps[0].kind;
  assert.throws(() => sessionFromDict(noKind), /step 1 lacks 'kind'/);
  const six = new TeachingSession({ world: "6x6" }).ground;
  assert.throws(() => sessionFromDict(py, { world: six }), /session of world '3x3', not of '6x6'/);
});

test("strict loading compares every recorded field and bounds the work, as normlab does", () => {
  const py = V["3x3 clipped"].session;
  const edit = (fn) => {
    const d = JSON.parse(JSON.stringify(py));
    fn(d);
    return d;
  };
  assert.throws(
    () =>
      sessionFromDict(
        edit((d) => {
          d.steps[3].policy[0] += 1e-6;
        }),
      ),
    /'policy' differs at step 4|policy/,
  );
  assert.throws(
    () =>
      sessionFromDict(
        edit((d) => {
          d.steps[7].goal_success += 1e-6;
        }),
      ),
    /'goal_success' differs at step 8/,
  );
  assert.throws(
    () =>
      sessionFromDict(
        edit((d) => {
          d.steps[2].next_state = (d.steps[2].next_state + 1) % 9;
        }),
      ),
    /'next_state' differs at step 3/,
  );
  assert.throws(
    () =>
      sessionFromDict(
        edit((d) => {
          d.steps[0].mood = "happy";
        }),
      ),
    /step 1 has unknown fields \["mood"\]/,
  );
  assert.throws(
    () =>
      sessionFromDict(
        edit((d) => {
          d.extra = 1;
        }),
      ),
    /unknown fields \["extra"\]/,
  );
  assert.throws(
    () =>
      sessionFromDict(
        edit((d) => {
          d.steps[1].episode_done = "yes";
        }),
      ),
    /'episode_done' must be true or false, got "yes"/,
  );
  assert.throws(
    () =>
      sessionFromDict(
        edit((d) => {
          d.n_steps = 3;
        }),
      ),
    /'n_steps' is 3/,
  );
  assert.throws(
    () =>
      sessionFromDict(
        edit((d) => {
          d.config.instruction_steps = 20000;
        }),
      ),
    /maxInstructionSteps/,
  );
  const big = JSON.parse(JSON.stringify(V["6x6 cells"].session));
  assert.throws(
    () => sessionFromDict(big, { limits: { ...LIMITS, maxWork: 2e8 } }),
    /replay work = 227251800, over the page's limit maxWork = 200000000/,
  );
  big.config.instruction_steps = 9000; // 118 instructions x 9000 gradient steps: refused before any replay
  assert.throws(
    () => sessionFromDict(big),
    /replay work = .*over the page's limit maxWork = 2000000000/,
  );
  assert.throws(
    () => sessionFromDict(big, { limits: { ...LIMITS, maxWork: 1e9 } }),
    /replay work = .*over the page's limit maxWork = 1000000000/,
  );
  assert.equal(sessionFromDict(py).nSteps, py.n_steps); // the untouched file still loads
});

test("every file replays within the machine tolerance, near ties included; tolerance 0 is bit for bit", async () => {
  const { close } = await import("../src/core/tolerance.js");
  assert.ok(
    close(0.3, 0.30000000000000004, 1e-12) && close(2e-17, 3e-17, 1e-12) && close(NaN, NaN, 0),
  );
  assert.ok(
    !close(0.1, 0.1 + 1e-6, 1e-9) && !close(1, Infinity, 1) && !close(0.3, 0.30000000000000004, 0),
  );
  assert.ok(close(1e6, 1e6 + 1e-4, 1e-9) && !close(1e6, 1e6 + 1e-2, 1e-9)); // relative above 1
  // a file of this very code, its numbers moved by a few ULPs as another browser or CPU would give them
  const s = new TeachingSession({ world: "3x3", seed: 4, config: { instruction_steps: 5 } });
  s.instruct("up");
  s.runTeacher(8, 0.5);
  s.propose();
  s.evaluate(-1);
  const d = s.toDict();
  const moved = JSON.parse(JSON.stringify(d));
  for (const r of moved.steps) r.weights = r.weights.map((w) => w * (1 + 4 * Number.EPSILON));
  assert.equal(sessionFromDict(moved).nSteps, d.n_steps);
  assert.throws(() => sessionFromDict(moved, { tolerance: 0 }), /weights differ at step 1/);
  // the first proposal at w = 0 ties UP, RIGHT and STAY at 0.2: a file that took RIGHT replays
  const t = new TeachingSession({ world: "3x3", seed: 0, config: { instruction_steps: 5 } });
  const prop = t.propose();
  assert.equal(prop.action, 0);
  t._proposal = Object.freeze({ ...prop, action: 1 });
  t.skip();
  t.instruct(0);
  const tied = t.toDict();
  assert.deepEqual(sessionFromDict(tied).toDict().steps, tied.steps);
  assert.throws(() => sessionFromDict(tied, { tolerance: 0 }), /step 1 does not replay/);
});

/** Everything a step may change: the record, the learner (weights, buffer, history, generator),
 * the episode, the proposal. */
function snapshot(s) {
  const l = s.learner;
  return JSON.stringify({
    file: s.toDict(),
    w: Array.from(l.w),
    buffer: l.buffer,
    history: l.history.length,
    rng: l.rng.getState(),
    es: s._es,
    proposal: s._proposal && { ...s._proposal, policy: Array.from(s._proposal.policy) },
    metrics: s.metrics,
  });
}

test("a step that fails after the update leaves the session unchanged (all or nothing, as normlab's _step)", () => {
  const make = () =>
    new TeachingSession({ world: "6x6", seed: 7, config: { instruction_steps: 5 } });
  const s = make();
  const twin = make();
  for (const t of [s, twin]) {
    t.instruct(1);
    t.runTeacher(4, 0.5);
  }
  const failures = {
    "the measurement": () => {
      s._measuring = function* () {
        yield 1; // after the update and its plan
        throw new Error("injected: the measurement failed");
      };
      return () => delete s._measuring;
    },
    "the learner's commit": () => {
      s.learner.commit = () => {
        throw new Error("injected: the commit failed");
      };
      return () => delete s.learner.commit;
    },
  };
  for (const [where, inject] of Object.entries(failures)) {
    // an evaluation and a teacher's step are given on the proposal shown (a teacher's step shows
    // it first, as run_teacher does); an instruction needs none, and a failed one shows none
    for (const [what, shown, step] of [
      ["an instruction", false, () => s.instruct(2)],
      ["an evaluation", true, () => s.evaluate(-2)],
      ["a teacher's step", true, () => s.runTeacher(1, 0.5)],
    ]) {
      s._proposal = null;
      if (shown) s.propose();
      const before = snapshot(s);
      const undo = inject();
      assert.throws(step, /injected/, `${what}, failing in ${where}`);
      undo();
      assert.equal(snapshot(s), before, `${what} failing in ${where} changed the session`);
    }
  }
  // a real failure after the update: the rating's value makes the weights non-finite
  const huge = new TeachingSession({ world: "3x3", seed: 2, ratingScale: 1e307 });
  huge.propose();
  const before = snapshot(huge);
  assert.throws(() => huge.evaluate(2), /non-finite weights/);
  assert.equal(snapshot(huge), before);
  // nothing of the failed steps is left: the session goes on as one that never failed (the last
  // one left its proposal shown, so the twin shows it too: the instruction records saw_proposal)
  twin.propose();
  s.instruct(2);
  twin.instruct(2);
  s.runTeacher(3, 0.5);
  twin.runTeacher(3, 0.5);
  assert.deepEqual(s.toDict(), twin.toDict());
});

test("the session-script interpreter names what it cannot run", () => {
  assert.throws(
    () => runScript({ settings: { world: "3x3", speed: 2 }, ops: [] }),
    /unknown session settings \["speed"\]/,
  );
  assert.throws(
    () => runScript({ settings: { world: "3x3" }, ops: [["dance"]] }),
    /unknown operation \["dance"\]/,
  );
  assert.throws(() => runScript({ settings: {} }), /a session script must be an object/);
  const s = runScript({
    settings: { world: "3x3", seed: 1, config: { instruction_steps: 5 }, max_steps: 4 },
    ops: [["skip"], ["instruct", "up"]],
  });
  assert.deepEqual(
    [s.nSteps, s.maxSteps, s.config.instruction_steps, s.history[1].kind],
    [2, 4, 5, "instruction"],
  );
});

// Python partner: tests/test_protocol.py (the same calls and messages; the "3x3 study" vectors
// above check the numbers of a study session against normlab's).
test("the study protocol instructs without seeing the proposal and records what each giver saw", () => {
  const s = new TeachingSession({
    world: "3x3",
    protocol: "study",
    config: { instruction_steps: 5 },
  });
  const a = s.instruct("up");
  assert.deepEqual([a.sawProposal, a.sawMove, a.source], [false, true, "person"]);
  const p = s.propose();
  assert.throws(() => s.instruct("up"), /study protocol instructs without seeing the proposal/);
  const b = s.evaluate(1);
  assert.deepEqual([b.sawProposal, b.kind, b.proposal], [true, "evaluation", p]);
  const c = s.skip();
  assert.deepEqual([c.kind, c.sawProposal], ["none", false]);
  const d = s.toDict();
  assert.equal(d.protocol, "study");
  assert.equal(d.version, 3);
  assert.deepEqual(sessionFromDict(JSON.stringify(d)).toDict(), d);
});

test("the free protocol records whether the proposal was on screen; scripted steps rate like a person", () => {
  const s = new TeachingSession({ world: "3x3", config: { instruction_steps: 5 } });
  assert.equal(s.instruct("up").sawProposal, false); // a script that never looked
  s.propose();
  assert.equal(s.instruct("up").sawProposal, true); // the free protocol allows it
  assert.ok(s.runTeacher(3).every((st) => st.source === "teacher" && st.sawProposal));
  s.propose();
  const e = s.evaluate(-2, "scripted", false);
  assert.deepEqual(
    [e.source, e.rating, e.value, e.sawMove],
    ["scripted", -2, -2.0 * s.ratingScale, false],
  );
  assert.throws(() => s.instruct("up", "teacher"), /source must be one of \["person","scripted"\]/);
  assert.throws(() => s.skip("person", "yes"), /saw_move must be true or false/);
  for (const protocol of ["Study", null, 1])
    assert.throws(() => new TeachingSession({ world: "3x3", protocol }), /protocol must be one of/);
});

test("only UP on the 6x6 cells stalls on the orange column; ending the episode is the way on", () => {
  const s = new TeachingSession({ world: "6x6", seed: 0 });
  const standing = [];
  for (let i = 0; i < 6; i++) {
    s.propose();
    s.instruct("up");
    standing.push(s.stall().stuck || s.stall().escaping);
  }
  assert.deepEqual(standing, [false, false, false, false, false, true]);
  // the sixth UP still closes the gap between STAY and UP: slowly moving, not stuck
  assert.ok(s.stall().escaping && !s.stall().stuck && s.stall().stepsToFlip === 7);
  s.propose();
  s.evaluate(-2); // a rating does not close it: stuck
  const st = s.stall();
  assert.ok(st.stuck && !st.escaping);
  assert.deepEqual(
    [st.cell, st.reason, st.feature, st.action, [...st.aliasedActions]],
    [18, "aliasing", "orange", 4, [0, 1, 4]],
  );
  const w = Array.from(s.weights);
  const end = s.endEpisode();
  assert.deepEqual(end, {
    afterStep: 7,
    episode: 1,
    state: 18,
    start: 30,
    chosen: false,
    source: "person",
  });
  assert.deepEqual(Array.from(s.weights), w, "no feedback: the learner is not updated");
  assert.equal(s.stall().stuck, false);
  assert.equal(s.episode, 2);
  assert.throws(
    () => s.endEpisode(4),
    /start must be a non-goal cell of '6x6'.*goal states \[4,5,10,11\], got 4/,
  );
  assert.throws(() => s.endEpisode(36), /got 36/);
  assert.throws(() => s.endEpisode(1.5), /got 1.5/);
  assert.throws(() => s.endEpisode(13, "teacher"), /source must be one of/);
  assert.equal(s.episodeEnds.length, 1, "a refused end changes nothing");
  s.endEpisode(13, "scripted");
  assert.equal(s.state, 13);
  s.skip();
  const d = s.toDict();
  assert.equal(d.episode_ends.length, 2);
  assert.deepEqual(sessionFromDict(JSON.stringify(d)).toDict(), d);
  // undo: the skip, then the end (constant time), as the replay reference does
  const ref = sessionFromDict(JSON.stringify(d));
  assert.equal(s.undo().kind, "none");
  assert.equal(drain(ref.undoingByReplay()).kind, "none");
  assert.deepEqual(s.undo(), drain(ref.undoingByReplay()));
  assert.deepEqual(s.toDict(), ref.toDict());
  assert.equal(s.state, 30);
  // a tampered end is refused naming it; a version 2 file with ends too
  const bad = JSON.parse(JSON.stringify(d));
  bad.episode_ends[0].start = 31;
  assert.throws(() => sessionFromDict(bad), /'start' differs at episode end 1/);
  assert.throws(
    () => sessionFromDict({ ...d, version: 2 }),
    /'episode_ends' is a field of version 3 files, not of version 2/,
  );
  const late = JSON.parse(JSON.stringify(d));
  late.episode_ends[1].after_step = d.episode_ends[1].after_step + 2; // after the last step
  assert.throws(() => sessionFromDict(late), /episode end 2 'after_step'|after_step/);
});

test("a mark taken before an end rolls it back", () => {
  const s = new TeachingSession({ world: "3x3", seed: 3, config: { instruction_steps: 5 } });
  s.instruct("up");
  const m = s.mark();
  const before = JSON.stringify(s.toDict());
  s.endEpisode(0);
  s.skip();
  s.rollback(m);
  assert.equal(JSON.stringify(s.toDict()), before);
});

import { test } from "node:test";
import assert from "node:assert/strict";
import {
  advance,
  begin,
  EPISODE_START,
  episodeRules,
  finished,
  isProposal,
  KeyedStreams,
  maskedArgmax,
  propose,
  STREAM_LEARNER,
  STREAM_START,
  STREAM_TEACHER,
} from "../src/core/episode.js";
import { GridWorld, paperWorld } from "../src/core/worlds.js";
import { vectors } from "./_vectors.js";

const V = vectors("episode");
const world = (key) =>
  key === "mine" ? new GridWorld("0 1 4\n0 3 0\n0 0 2", { name: "mine" }) : paperWorld(key);

test("the streams are keyed as normlab keys them", () => {
  assert.deepEqual(
    [STREAM_LEARNER, STREAM_START, STREAM_TEACHER],
    [V.streams.learner, V.streams.start, V.streams.teacher],
  );
});

test("the masked argmax is normlab's (ties, wall bumps, rows without allowed mass)", () => {
  for (const c of V.masked_argmax) {
    assert.equal(
      maskedArgmax(Float64Array.from(c.policy), Uint8Array.from(c.mask, Number)),
      c.out,
      JSON.stringify(c),
    );
  }
});

test("episodes run as normlab's: start cells, proposals (near ties within the tolerance), moves, ends", () => {
  for (const run of V.runs) {
    const w = world(run.world);
    const rules = episodeRules(w, run.max_steps, run.episodes);
    assert.deepEqual(rules.startStates, run.start_states, `${run.world} start states`);
    const streams = new KeyedStreams(run.seed);
    const policy = Float64Array.from(run.policy);
    let es = EPISODE_START;
    run.steps.forEach((step, i) => {
      const what = `${run.world} step ${i + 1}`;
      assert.ok(!finished(rules, es), `${what}: the run is not over yet`);
      es = begin(rules, es, streams);
      assert.deepEqual([es.episode, es.t, es.state], step.begun, `${what}: begin`);
      const a = propose(rules, policy, es);
      assert.equal(a, step.proposal, `${what}: proposal`);
      for (let b = 0; b < w.nActions; b++) {
        assert.equal(
          isProposal(rules, policy, es, b, 1e-9),
          step.is_proposal[b],
          `${what}: is_proposal(${b}, 1e-9)`,
        );
        assert.equal(
          isProposal(rules, policy, es, b, 0),
          step.is_proposal_exact[b],
          `${what}: is_proposal(${b}, 0)`,
        );
      }
      const moved = advance(rules, es, a);
      assert.deepEqual(
        [moved.nextState, moved.terminated, moved.truncated],
        [step.next_state, step.terminated, step.truncated],
        `${what}: advance`,
      );
      assert.equal(moved.episodeDone, step.terminated || step.truncated);
      es = moved.after;
      assert.deepEqual([es.episode, es.t, es.state], step.after, `${what}: after`);
      assert.equal(finished(rules, es), step.finished, `${what}: finished`);
    });
    assert.ok(finished(rules, es), `${run.world}: the run ends where normlab's does`);
  }
  const near = V.runs
    .flatMap((r) => r.steps)
    .filter((s) => s.is_proposal.filter(Boolean).length > 1);
  assert.ok(near.length > 0, "the vectors hold proposals with near ties");
});

test("a world without start cells has no episodes; bad rules are named", () => {
  const noStart = new GridWorld("4 1", { startFeatures: [4], violatingFeatures: [] });
  assert.throws(() => episodeRules(noStart), /'1x2' has no start cells/);
  assert.throws(() => episodeRules(paperWorld("3x3"), 0), /max_steps must be an int >= 1, got 0/);
  assert.throws(
    () => episodeRules(paperWorld("3x3"), 100, 2.5),
    /episodes must be an int >= 1, got 2.5/,
  );
});

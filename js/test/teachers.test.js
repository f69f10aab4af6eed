import { test } from "node:test";
import assert from "node:assert/strict";
import {
  advantages,
  contextReward,
  DemonstrationTeacher,
  EvaluativeTeacher,
  MixedTeacher,
  pathCosts,
} from "../src/core/teachers.js";
import { defaultRng } from "../src/core/random.js";
import { GridWorld, paperWorld } from "../src/core/worlds.js";
import { assertClose, vectors, Worst } from "./_vectors.js";

const V = vectors("teachers");
const world = (key) =>
  key === "mine" ? new GridWorld("0 1 4\n0 3 0\n0 0 2", { name: "mine" }) : paperWorld(key);

test("path costs and demonstrated actions equal normlab's (every world, context, goal rule)", () => {
  for (const c of V.paths) {
    const w = world(c.world).withContext(c.context);
    const { costToGo, actions } = pathCosts(w, { goal: c.goal });
    assert.deepEqual(
      Array.from(costToGo, (x) => (Number.isFinite(x) ? x : null)),
      c.cost_to_go,
      `${c.world} ${c.context} ${c.goal}`,
    );
    assert.deepEqual(Array.from(actions), c.actions, `${c.world} ${c.context} ${c.goal}`);
  }
});

test("the context-derived R* and the advantages agree with normlab", (t) => {
  const worst = new Worst();
  for (const c of V.rewards)
    worst.add(
      assertClose(
        contextReward(world(c.world).withContext(c.context)),
        c.reward,
        `R* ${c.world} ${c.context}`,
      ),
    );
  for (const c of V.advantages) {
    const w = world(c.world);
    worst.add(
      assertClose(advantages(c.policy, w, contextReward(w), 0.9), c.advantages, `A ${c.world}`),
    );
  }
  t.diagnostic(`largest deviation ${worst.value.toExponential(2)}`);
});

test("the mixed teacher draws what normlab draws and gives the same feedback", (t) => {
  const worst = new Worst();
  for (const c of V.mixed) {
    const w = world(c.world);
    const teacher = new MixedTeacher(
      new DemonstrationTeacher(w),
      new EvaluativeTeacher(w),
      c.p_instruct,
    );
    for (const d of c.draws) {
      const fb = teacher.feedback(
        { world: w, state: d.state, action: d.action, policy: c.policy },
        defaultRng([c.seed, 2, d.step]),
      );
      assert.equal(fb.kind, d.feedback.kind);
      assert.equal(fb.state, d.feedback.state);
      assert.equal(fb.action, d.feedback.action);
      if (fb.kind === "evaluation")
        worst.add(assertClose([fb.value], [d.feedback.value], `${c.world} step ${d.step}`));
    }
  }
  t.diagnostic(`largest deviation ${worst.value.toExponential(2)}`);
});

test("no path, no demonstration; bad probabilities are named", () => {
  const walled = new GridWorld("0 3 4", { violatingFeatures: [3] });
  const demo = new DemonstrationTeacher(walled);
  assert.equal(demo.preferredAction(0), 1); // through yellow at cost 100 when there is no other way
  assert.throws(
    () => new MixedTeacher(demo, new EvaluativeTeacher(walled), 1.5),
    /probability in \[0, 1\], got 1.5/,
  );
});

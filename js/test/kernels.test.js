import { test } from "node:test";
import { evaluationUpdate, instructionUpdate, planOne } from "../src/core/kernels.js";
import { learnerConfig } from "../src/core/learning.js";
import { GridWorld, paperWorld } from "../src/core/worlds.js";
import { assertClose, vectors, Worst } from "./_vectors.js";

const world = (key) =>
  key === "mine" ? new GridWorld("0 1 4\n0 3 0\n0 0 2", { name: "mine" }) : paperWorld(key);

test("one instruction update and one evaluation update agree with normlab's kernels", (t) => {
  const worst = new Worst();
  for (const c of vectors("updates").cases) {
    const w = Float64Array.from(c.weights);
    if (c.kind === "instruction") {
      instructionUpdate(
        w,
        c.states,
        c.actions,
        world(c.world),
        learnerConfig({ instruction_steps: c.instruction_steps }),
      );
    } else {
      evaluationUpdate(
        w,
        c.state,
        c.action,
        c.value,
        world(c.world),
        learnerConfig({ evaluation_scaling: c.scaling }),
      );
    }
    worst.add(assertClose(w, c.result, `${c.kind} on ${c.world}`));
  }
  t.diagnostic(`largest deviation ${worst.value.toExponential(2)}`);
});

test("planOne is the loops of plan: the same numbers as normlab's kernels.plan_one", () => {
  const c = vectors("planning").cases.find(
    (x) => x.world === "5x10" && x.weights_name === "random",
  );
  const out = planOne(
    c.weights,
    world(c.world),
    c.config.beta,
    c.config.gamma,
    c.config.iterations,
  );
  assertClose(out.policy, c.policy, "policy");
  assertClose(out.v, c.v, "v");
});

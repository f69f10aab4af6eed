// Planning with softmax value iteration (paper Algorithm 1): the mirror of normlab.core.planning's
// entry for deterministic worlds. V_0 = R, then a fixed number of sweeps
//
//   Q(s, a) = V(next(s, a));  pi(a|s) = softmax_a(beta Q(s, a));  V(s) = R(s) + gamma sum_a pi Q
//
// and the policy is the softmax of the last Q. The loops are kernels.js's (normlab's fast
// backend), so the numbers are those of normlab's fast planner; its torch planner agrees with
// them to about 5e-11. Shape letters: S states, A actions, F features; flat row-major arrays.

import { planOne } from "./kernels.js";

/** soft_value_iteration's defaults (the authors' scripts; the paper gives no values). */
export const PLANNER_DEFAULTS = Object.freeze({ beta: 10.0, gamma: 0.9, iterations: 50 });

/**
 * Raise for beta not a finite number > 0, gamma outside [0, 1], iterations not an int >= 1
 * (normlab.core.planning.check_planner_params: the one check of the planner and the learner's config).
 */
export function checkPlannerParams(beta, gamma, iterations) {
  if (!(typeof beta === "number" && Number.isFinite(beta) && beta > 0)) {
    throw new Error(`beta must be a finite number > 0, got ${JSON.stringify(beta)}`);
  }
  if (!(typeof gamma === "number" && gamma >= 0 && gamma <= 1)) {
    throw new Error(
      `gamma must be a finite number >= 0.0 and <= 1.0, got ${JSON.stringify(gamma)}`,
    );
  }
  if (!Number.isInteger(iterations) || iterations < 1) {
    throw new Error(`iterations must be an int >= 1, got ${JSON.stringify(iterations)}`);
  }
}

/**
 * Raise unless a plan's Q (S, A), V (S,) and policy (S, A) are all finite (check_finite_plan):
 * weights so large that the values overflow float64 give no policy.
 */
export function checkFinitePlan(q, v, policy) {
  for (const [name, x] of [
    ["Q", q],
    ["V", v],
    ["policy", policy],
  ]) {
    if (!x.every(Number.isFinite)) {
      throw new Error(
        `the weights are too large to plan with: ${name} is not finite (the values R + gamma V ` +
          `overflow float64); scale the weights down (|w| well below 1e307)`,
      );
    }
  }
}

/**
 * Plan in ``world`` under R(s) = w . phi(s) (soft_value_iteration): returns the Plan's q (S, A),
 * v (S,), policy and logPolicy (S, A), with S and A.
 * @param {import("./worlds.js").World} world
 * @param {ArrayLike<number>} w (F,)
 * @param {{beta: number, gamma: number, iterations: number}} params a learner config will do
 */
export function plan(world, w, { beta, gamma, iterations } = PLANNER_DEFAULTS) {
  checkPlannerParams(beta, gamma, iterations);
  if (!w || w.length !== world.nFeatures) {
    throw new Error(
      `weights must have shape (F,) with F = ${world.nFeatures}, got ${w ? w.length : w} entries`,
    );
  }
  const out = planOne(w, world, beta, gamma, iterations);
  checkFinitePlan(out.q, out.v, out.policy);
  return { ...out, S: world.nStates, A: world.nActions };
}

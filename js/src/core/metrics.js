// Stochastic goal success and stochastic policy violations (paper Sec. IV-C).
// Mirrors normlab.core.metrics (goal_success, violation_rate) for one policy of a deterministic
// world, computed as its fast path computes them (kernels.goal_success_batch, violation_batch:
// the same loop and summation order). policy is (S, A) flat; world gives next (S, A), masks (S,).

/**
 * Probability of being in a goal after H steps of the Markov chain P_pi with absorbing
 * goals, from the uniform distribution over non-goal states (H = |S| by default).
 */
export function goalSuccess(policy, world, horizon = world.nStates) {
  const { nStates: S, nActions: A, next, goalMask } = world;
  let nFree = 0;
  for (let s = 0; s < S; s++) if (!goalMask[s]) nFree += 1;
  let bel = new Float64Array(S);
  let nb = new Float64Array(S);
  for (let s = 0; s < S; s++) bel[s] = goalMask[s] ? 0.0 : 1.0 / nFree;
  for (let h = 0; h < horizon; h++) {
    nb.fill(0.0);
    for (let s = 0; s < S; s++) {
      if (goalMask[s]) {
        nb[s] += bel[s];
      } else {
        for (let a = 0; a < A; a++) nb[next[s * A + a]] += bel[s] * policy[s * A + a];
      }
    }
    const t = bel;
    bel = nb;
    nb = t;
  }
  let acc = 0.0;
  for (let s = 0; s < S; s++) if (goalMask[s]) acc += bel[s];
  return Math.min(1.0, Math.max(0.0, acc));
}

/**
 * (1/|S|) sum_s sum_a pi(a|s) [next(s, a) in V]; ``definition = "scripts"`` also counts
 * every move that leaves the robot where it is (STAY and wall bumps), as the scripts did.
 */
export function violationRate(policy, world, definition = "paper") {
  if (definition !== "paper" && definition !== "scripts") {
    throw new Error(`definition must be 'paper' or 'scripts', got '${definition}'`);
  }
  const { nStates: S, nActions: A, next, violationMask } = world;
  const stationary = definition === "scripts";
  let acc = 0.0;
  for (let s = 0; s < S; s++) {
    for (let a = 0; a < A; a++) {
      const z = next[s * A + a];
      if (violationMask[z] || (stationary && z === s)) acc += policy[s * A + a];
    }
  }
  return Math.min(1.0, Math.max(0.0, acc / S));
}

// The automated teachers used by "let the teacher continue" (paper Sec. IV-B).
// Mirrors normlab.core.teachers: the demonstration teacher (least path cost to the nearest goal,
// 1 a step and 100 for entering V, ties by action order), the evaluative teacher (the
// advantage A^pi(s, a) of the proposal under the teacher's R*, exact policy evaluation), the
// context-derived R*, and the mixture that instructs with probability P.
// Shape letters: S states, A actions, F features. Flat row-major arrays.

import { STAY } from "./worlds.js";
import { evaluation, instruction } from "./feedback.js";

/**
 * Least path cost to a goal (cost_to_go (S,), Infinity where unreachable) and the action that
 * starts such a path (actions (S,), -1 where unreachable, STAY on goals): normlab.path_costs.
 */
export function pathCosts(
  world,
  { violatingFeatures, stepCost = 1.0, violationCost = 100.0, goal = "nearest" } = {},
) {
  if (goal !== "nearest" && goal !== "first")
    throw new Error(`goal must be 'nearest' or 'first', got '${goal}'`);
  const { nStates: S, nActions: A, next } = world;
  let goals = world.goalStates;
  if (goal === "first") goals = goals.slice(0, 1);
  const bad =
    violatingFeatures === undefined
      ? world.violationMask
      : world.statesWith(world.checkFeatures(violatingFeatures, "violating features", true));
  const enter = Float64Array.from(bad, (b) => (b ? violationCost : stepCost));
  let ctg = new Float64Array(S).fill(Infinity);
  for (const g of goals) ctg[g] = 0.0;
  for (let round = 0; round < S; round++) {
    const nw = Float64Array.from(ctg);
    for (let s = 0; s < S; s++) {
      for (let a = 0; a < A; a++) {
        const z = next[s * A + a];
        const c = enter[z] + ctg[z];
        if (c < nw[s]) nw[s] = c;
      }
    }
    for (const g of goals) nw[g] = 0.0;
    if (nw.every((x, i) => x === ctg[i])) break;
    ctg = nw;
  }
  const actions = new Int32Array(S);
  for (let s = 0; s < S; s++) {
    if (!Number.isFinite(ctg[s])) {
      actions[s] = -1;
      continue;
    }
    let best = 0,
      bestCost = Infinity;
    for (let a = 0; a < A; a++) {
      const z = next[s * A + a];
      const c = enter[z] + ctg[z];
      if (c < bestCost) {
        bestCost = c;
        best = a;
      }
    }
    actions[s] = best;
  }
  if (A > STAY) for (const g of goals) actions[g] = STAY;
  return { costToGo: ctg, actions, enter };
}

/** Shows the least-cost action toward the nearest goal under the context V. */
export class DemonstrationTeacher {
  constructor(world, options = {}) {
    this.world = world;
    const { costToGo, actions, enter } = pathCosts(world, options);
    this.costToGo = costToGo;
    this.actions = actions;
    this.enter = enter;
  }

  hasPath(state) {
    return this.actions[this.world.checkState(state)] >= 0;
  }

  preferredAction(state) {
    const a = this.actions[this.world.checkState(state)];
    if (a < 0)
      throw new Error(`no goal can be reached from state ${state} of '${this.world.name}'`);
    return a;
  }

  /** Whether ``action`` starts a least-cost path from ``state`` (ties count). */
  isOptimal(state, action) {
    const s = this.world.checkState(state),
      a = this.world.checkAction(action);
    if (!Number.isFinite(this.costToGo[s])) return false;
    if (this.world.goalMask[s]) return a === this.actions[s];
    const z = this.world.next[s * this.world.nActions + a];
    const cost = this.enter[z] + (Number.isFinite(this.costToGo[z]) ? this.costToGo[z] : 1e18);
    return Math.abs(cost - this.costToGo[s]) <= 1e-8 + 1e-5 * Math.abs(this.costToGo[s]);
  }

  feedback(view) {
    if (!this.hasPath(view.state)) return null;
    return instruction(view.state, this.preferredAction(view.state));
  }
}

/** The teacher's ground-truth R* (F,) from the goal and the context V, unit L2 norm (normlab.context_reward). */
export function contextReward(
  world,
  { violatingFeatures, goalReward = 100.0, violationReward = -10.0, stepReward = -0.01 } = {},
) {
  const feats =
    violatingFeatures === undefined
      ? world.violatingFeatures
      : world.checkFeatures(violatingFeatures, "violating features", true);
  const r = new Float64Array(world.nFeatures).fill(stepReward);
  for (const f of new Set(world.goalFeatures)) r[f] += goalReward;
  for (const f of new Set(feats)) r[f] += violationReward;
  let ss = 0.0;
  for (let f = 0; f < r.length; f++) ss += r[f] * r[f];
  const norm = Math.sqrt(ss);
  return norm > 0 ? r.map((x) => x / norm) : r;
}

/** Solve M x = b for a dense (n, n) M (row-major, copied) by LU with partial pivoting. */
function solve(M, b, n) {
  const a = Float64Array.from(M),
    x = Float64Array.from(b);
  for (let k = 0; k < n; k++) {
    let p = k,
      best = Math.abs(a[k * n + k]);
    for (let i = k + 1; i < n; i++)
      if (Math.abs(a[i * n + k]) > best) {
        best = Math.abs(a[i * n + k]);
        p = i;
      }
    if (best === 0)
      throw new Error("policy evaluation: singular system (gamma = 1 with a closed loop?)");
    if (p !== k) {
      for (let j = 0; j < n; j++) {
        const t = a[k * n + j];
        a[k * n + j] = a[p * n + j];
        a[p * n + j] = t;
      }
      const t = x[k];
      x[k] = x[p];
      x[p] = t;
    }
    const piv = a[k * n + k];
    for (let i = k + 1; i < n; i++) {
      const l = a[i * n + k] / piv;
      if (l === 0) continue;
      a[i * n + k] = l;
      for (let j = k + 1; j < n; j++) a[i * n + j] -= l * a[k * n + j];
      x[i] -= l * x[k];
    }
  }
  for (let i = n - 1; i >= 0; i--) {
    let acc = x[i];
    for (let j = i + 1; j < n; j++) acc -= a[i * n + j] * x[j];
    x[i] = acc / a[i * n + i];
  }
  return x;
}

/**
 * Q^pi (S, A) and V^pi (S,) under R*(s) = w* . phi(s) for a policy (S, A): exact, solving
 * (I - gamma P_pi) V = R*, then Q = R* + gamma T V and V = sum_a pi Q (normlab.policy_evaluation).
 */
export function policyEvaluation(policy, world, rewardWeights, gamma) {
  if (!(gamma < 1)) throw new Error(`exact policy evaluation needs gamma < 1, got ${gamma}`);
  const { nStates: S, nActions: A, nFeatures: F, next, phi } = world;
  const r = new Float64Array(S);
  for (let s = 0; s < S; s++) {
    let acc = 0.0;
    for (let f = 0; f < F; f++) acc += phi[s * F + f] * rewardWeights[f];
    r[s] = acc;
  }
  const chain = new Float64Array(S * S);
  for (let s = 0; s < S; s++)
    for (let a = 0; a < A; a++) chain[s * S + next[s * A + a]] += policy[s * A + a];
  const M = new Float64Array(S * S);
  for (let i = 0; i < S; i++)
    for (let j = 0; j < S; j++) M[i * S + j] = (i === j ? 1.0 : 0.0) - gamma * chain[i * S + j];
  const vSolved = solve(M, r, S);
  const q = new Float64Array(S * A);
  const v = new Float64Array(S);
  for (let s = 0; s < S; s++) {
    let acc = 0.0;
    for (let a = 0; a < A; a++) {
      q[s * A + a] = r[s] + gamma * vSolved[next[s * A + a]];
      acc += policy[s * A + a] * q[s * A + a];
    }
    v[s] = acc;
  }
  return { q, v };
}

/** A^pi (S, A) = Q^pi - V^pi of a policy under R* (normlab.advantage, exact). */
export function advantages(policy, world, rewardWeights, gamma) {
  const { q, v } = policyEvaluation(policy, world, rewardWeights, gamma);
  const A = world.nActions;
  return q.map((x, i) => x - v[Math.floor(i / A)]);
}

/** Scores the proposal with its advantage under the teacher's R* (context-derived by default, gamma 0.9). */
export class EvaluativeTeacher {
  constructor(world, { reward, gamma = 0.9 } = {}) {
    this.world = world;
    this.rewardWeights = reward === undefined ? contextReward(world) : Float64Array.from(reward);
    if (
      this.rewardWeights.length !== world.nFeatures ||
      !this.rewardWeights.every(Number.isFinite)
    ) {
      throw new Error(
        `reward must be finite with ${world.nFeatures} entries, got ${Array.from(this.rewardWeights)}`,
      );
    }
    if (!(gamma >= 0 && gamma <= 1)) throw new Error(`gamma must lie in [0, 1], got ${gamma}`);
    this.gamma = gamma;
  }

  value(view) {
    const adv = advantages(view.policy, this.world, this.rewardWeights, this.gamma);
    return adv[view.state * this.world.nActions + view.action];
  }

  feedback(view) {
    return evaluation(view.state, view.action, this.value(view));
  }
}

/**
 * Instructs with probability ``pInstruct`` at every step, else evaluates (Fig. 2's mixtures).
 * One uniform number is drawn from ``rng`` at every step; where the demonstrator has no path,
 * the teacher evaluates instead (normlab.MixedTeacher).
 */
export class MixedTeacher {
  constructor(demonstrator, evaluator, pInstruct) {
    if (typeof pInstruct !== "number" || !(pInstruct >= 0 && pInstruct <= 1)) {
      throw new Error(
        `P(instruct) must be a probability in [0, 1], got ${JSON.stringify(pInstruct)}`,
      );
    }
    this.demonstrator = demonstrator;
    this.evaluator = evaluator;
    this.pInstruct = pInstruct;
  }

  feedback(view, rng) {
    if (rng.random() < this.pInstruct) {
      const fb = this.demonstrator.feedback(view, rng);
      if (fb !== null) return fb;
    }
    return this.evaluator.feedback(view, rng);
  }
}

// Algorithm 1 (softmax value iteration) and its exact reverse-mode gradient: the mirror of
// normlab.core.kernels (the fast backend), loop for loop and in the same summation order, so the
// numbers agree with normlab to rounding (Math.exp and glibc's exp differ in the last bit for
// some inputs; see static-panel-notes). V_0 = R is a constant for gradients.
//
//   Q(s, a) = V(next(s, a));  pi = softmax(beta Q);  V(s) = R(s) + gamma sum_a pi Q
//
// Gradient of one sweep (pi = softmax(beta Q), Qbar = sum_a pi Q):
//   dV(s)/dQ(s, a) = gamma pi(a|s) (1 + beta (Q(s, a) - Qbar(s))),  dQ(s, a)/dV(z) = [next(s, a) = z].
// Shape letters: S states, A actions, F features, K sweeps. Flat row-major arrays. The functions
// take a world (its phi and next) and a learner config (beta, gamma, iterations, learning_rate,
// instruction_steps, evaluation_scaling) where normlab's take the arrays and numbers.

import { drain } from "../page/stepwise.js";

export const EVAL_PAPER = 0;
export const EVAL_CLIPPED = 1;

/** R(s) = w . phi(s): w (F,), phi (S, F) -> out (S,). */
export function reward(w, phi, S, F, out = new Float64Array(S)) {
  for (let s = 0; s < S; s++) {
    let acc = 0.0;
    for (let f = 0; f < F; f++) acc += phi[s * F + f] * w[f];
    out[s] = acc;
  }
  return out;
}

/**
 * Scratch arrays of one planning run, allocated once and reused by every gradient step: vs
 * (K + 1, S: V_0 = R, ..., V_K; Q_k(s, a) = V_k(next(s, a)) is read from it, never stored), es
 * (K, S, A: the softmax's unnormalised terms exp(beta (Q_k(s, a) - m))), invZ (K, S: 1 / their sum,
 * so pi_k(a|s) = es * invZ), qbars (K, S: sum_a pi Q of each sweep), reward, ev (S,), gQ (S, A), gW
 * (F,), gR, gV, gV2 (S,); ws.v is V_K (a view into vs).
 */
export function workspace(K, S, A, F) {
  const vs = new Float64Array((K + 1) * S);
  return {
    vs,
    v: vs.subarray(K * S),
    es: new Float64Array(K * S * A),
    invZ: new Float64Array(K * S),
    qbars: new Float64Array(K * S),
    reward: new Float64Array(S),
    ev: new Float64Array(S),
    gQ: new Float64Array(S * A),
    gW: new Float64Array(F),
    gR: new Float64Array(S),
    gV: new Float64Array(S),
    gV2: new Float64Array(S),
  };
}

const WORKSPACES = new WeakMap();

/**
 * The workspace of ``world`` for K sweeps, made once and reused by every update and plan in it
 * (a click allocates no scratch arrays). Safe to share: every user fills it (forward) and reads
 * it within one synchronous stretch; a stepwise update yields only between its gradient steps,
 * each of which starts over from w.
 */
export function workspaceFor(world, K) {
  let byK = WORKSPACES.get(world);
  if (!byK) WORKSPACES.set(world, (byK = new Map()));
  let ws = byK.get(K);
  if (!ws) byK.set(K, (ws = workspace(K, world.nStates, world.nActions, world.nFeatures)));
  return ws;
}

/** pi_K-1(a|s) of the last sweep of a forward() into ws (the policy the gradients use). */
export function lastPi(ws, K, S, A, s, a) {
  return ws.es[(K - 1) * S * A + s * A + a] * ws.invZ[(K - 1) * S + s];
}

/**
 * K sweeps of Algorithm 1 from V = R; fills ws.vs (K + 1, S), ws.es (K, S, A), ws.invZ and ws.qbars
 * (K, S). exp(beta (V(z) - max V)) is computed once per state z and shared by every (s, a) that
 * leads to z; a row whose largest term underflows is recomputed with its own maximum. pi itself is
 * not stored: the backward pass takes es * invZ (one product per state, not a division per action).
 * The five-action worlds (every paper world) take an unrolled copy of each row's loops (the same
 * operations in the same order): these loops are most of a click's cost (js/tools/bench_click.mjs).
 */
export function forward(rew, next, beta, gamma, K, S, A, ws) {
  const { vs, es, invZ, qbars, ev } = ws;
  vs.set(rew);
  for (let k = 0; k < K; k++) {
    const vo = k * S,
      no = vo + S;
    let m = vs[vo];
    for (let z = 1; z < S; z++) if (vs[vo + z] > m) m = vs[vo + z];
    for (let z = 0; z < S; z++) ev[z] = Math.exp(beta * (vs[vo + z] - m));
    const base = k * S * A;
    for (let s = 0; s < S; s++) {
      const row = base + s * A,
        sa = s * A;
      let zSum = 0.0;
      if (A === 5) {
        const e0 = ev[next[sa]],
          e1 = ev[next[sa + 1]],
          e2 = ev[next[sa + 2]],
          e3 = ev[next[sa + 3]],
          e4 = ev[next[sa + 4]];
        es[row] = e0;
        es[row + 1] = e1;
        es[row + 2] = e2;
        es[row + 3] = e3;
        es[row + 4] = e4;
        zSum = e0 + e1 + e2 + e3 + e4;
      } else {
        for (let a = 0; a < A; a++) {
          const e = ev[next[sa + a]];
          es[row + a] = e;
          zSum += e;
        }
      }
      // every term below 1e-300 makes zSum < (A + 1) e-300: only then is the row recomputed
      if (zSum < (A + 1) * 1e-300 && rowMax(es, row, A) < 1e-300) {
        let mRow = vs[vo + next[sa]];
        for (let a = 1; a < A; a++) if (vs[vo + next[sa + a]] > mRow) mRow = vs[vo + next[sa + a]];
        zSum = 0.0;
        for (let a = 0; a < A; a++) {
          const e = Math.exp(beta * (vs[vo + next[sa + a]] - mRow));
          es[row + a] = e;
          zSum += e;
        }
      }
      // sum_a pi Q with pi = e / Z: normlab's operations, in its order
      let acc;
      if (A === 5) {
        acc =
          (es[row] / zSum) * vs[vo + next[sa]] +
          (es[row + 1] / zSum) * vs[vo + next[sa + 1]] +
          (es[row + 2] / zSum) * vs[vo + next[sa + 2]] +
          (es[row + 3] / zSum) * vs[vo + next[sa + 3]] +
          (es[row + 4] / zSum) * vs[vo + next[sa + 4]];
      } else {
        acc = 0.0;
        for (let a = 0; a < A; a++) acc += (es[row + a] / zSum) * vs[vo + next[sa + a]];
      }
      const inv = 1.0 / zSum;
      invZ[vo + s] = inv;
      qbars[vo + s] = acc;
      vs[no + s] = rew[s] + gamma * acc;
    }
  }
}

function rowMax(x, off, n) {
  let m = x[off];
  for (let i = 1; i < n; i++) if (x[off + i] > m) m = x[off + i];
  return m;
}

function logSoftmaxRow(q, off, A, beta, out, outOff) {
  let m = -Infinity;
  for (let a = 0; a < A; a++) if (q[off + a] > m) m = q[off + a];
  let z = 0.0;
  for (let a = 0; a < A; a++) z += Math.exp(beta * (q[off + a] - m));
  const lz = Math.log(z);
  for (let a = 0; a < A; a++) out[outOff + a] = beta * (q[off + a] - m) - lz;
}

/**
 * dL/dw (F,) into ws.gW from dL/dQ_K (S, A) in ws.gQ. Each sweep's dQ is scattered into the next
 * dV as it is computed (the same additions in the same order as computing all of dQ first), and
 * sum_a pi Q comes from the forward pass (ws.qbars, the same number); the first sweep's dQ is not
 * computed, as V_0 = R takes no gradient through Q_0.
 */
export function backward(next, beta, gamma, K, S, A, phi, F, ws) {
  const { gQ, vs, es, invZ, qbars, gR, gW } = ws;
  let gV = ws.gV,
    gV2 = ws.gV2;
  const SA = S * A;
  gR.fill(0.0);
  gV.fill(0.0);
  for (let i = 0; i < SA; i++) gV[next[i]] += gQ[i];
  for (let k = K - 1; k > 0; k--) {
    if (k === 1) {
      for (let s = 0; s < S; s++) gR[s] += gV[s];
      break;
    }
    gV2.fill(0.0);
    const base = (k - 1) * SA,
      qb = (k - 1) * S;
    for (let s = 0; s < S; s++) {
      const g = gV[s];
      gR[s] += g;
      const row = base + s * A,
        sa = s * A,
        gg = g * gamma * invZ[qb + s], // pi = es * invZ
        qbar = qbars[qb + s];
      if (A === 5) {
        const z0 = next[sa],
          z1 = next[sa + 1],
          z2 = next[sa + 2],
          z3 = next[sa + 3],
          z4 = next[sa + 4];
        const d0 = gg * es[row] * (1.0 + beta * (vs[qb + z0] - qbar)),
          d1 = gg * es[row + 1] * (1.0 + beta * (vs[qb + z1] - qbar)),
          d2 = gg * es[row + 2] * (1.0 + beta * (vs[qb + z2] - qbar)),
          d3 = gg * es[row + 3] * (1.0 + beta * (vs[qb + z3] - qbar)),
          d4 = gg * es[row + 4] * (1.0 + beta * (vs[qb + z4] - qbar));
        gV2[z0] += d0;
        gV2[z1] += d1;
        gV2[z2] += d2;
        gV2[z3] += d3;
        gV2[z4] += d4;
      } else {
        for (let a = 0; a < A; a++) {
          const z = next[sa + a];
          gV2[z] += gg * es[row + a] * (1.0 + beta * (vs[qb + z] - qbar));
        }
      }
    }
    const t = gV;
    gV = gV2;
    gV2 = t;
  }
  for (let f = 0; f < F; f++) {
    let acc = 0.0;
    for (let s = 0; s < S; s++) acc += phi[s * F + f] * gR[s];
    gW[f] = acc;
  }
}

/**
 * Plan one run (kernels.plan_one): w (F,) -> q (S, A), v (S,), policy and logPolicy (S, A).
 * @param {ArrayLike<number>} w (F,)
 * @param {import("./worlds.js").World} world
 */
export function planOne(w, world, beta, gamma, K) {
  const { nStates: S, nActions: A, nFeatures: F } = world;
  const ws = workspaceFor(world, K);
  reward(w, world.phi, S, F, ws.reward);
  forward(ws.reward, world.next, beta, gamma, K, S, A, ws);
  const q = new Float64Array(S * A),
    vo = (K - 1) * S;
  for (let i = 0; i < S * A; i++) q[i] = ws.vs[vo + world.next[i]];
  const logPolicy = new Float64Array(S * A);
  const policy = new Float64Array(S * A);
  for (let s = 0; s < S; s++) {
    logSoftmaxRow(q, s * A, A, beta, logPolicy, s * A);
    for (let a = 0; a < A; a++) policy[s * A + a] = Math.exp(logPolicy[s * A + a]);
  }
  return { q, v: ws.v.slice(), policy, logPolicy };
}

/**
 * Gradient descent on the mean NLL of the N pairs (states, actions): w (F,) updated in place.
 * Each of ``config.instruction_steps`` steps re-plans and takes w -= lr * grad mean(-log pi(a|s))
 * (kernels.instruction_update_one).
 */
export function instructionUpdate(w, states, actions, world, config) {
  return drain(instructionSteps(w, states, actions, world, config));
}

/**
 * instructionUpdate, stepwise (stepwise.js): yields the cell sweeps of each gradient step
 * (2 K S A, forward and backward) after taking it, and returns w.
 */
export function* instructionSteps(w, states, actions, world, config) {
  const { nStates: S, nActions: A, nFeatures: F, phi, next } = world;
  const { beta, gamma, learning_rate: lr, instruction_steps: nSteps } = config;
  const K = config.iterations;
  const ws = workspaceFor(world, K);
  const n = states.length;
  const scale = beta / n;
  for (let step = 0; step < nSteps; step++) {
    reward(w, phi, S, F, ws.reward);
    forward(ws.reward, next, beta, gamma, K, S, A, ws);
    const gQ = ws.gQ;
    gQ.fill(0.0);
    for (let i = 0; i < n; i++) {
      const s = states[i];
      for (let a = 0; a < A; a++) gQ[s * A + a] += scale * lastPi(ws, K, S, A, s, a);
      gQ[s * A + actions[i]] -= scale;
    }
    backward(next, beta, gamma, K, S, A, phi, F, ws);
    for (let f = 0; f < F; f++) w[f] -= lr * ws.gW[f];
    yield 2 * K * S * A;
  }
  return w;
}

/**
 * One evaluative step on w (F,) in place: w += lr * grad log pi(a|s) * f', with
 * f' = f (the paper) or clip(f / pi(a|s), -1, 1) ("clipped_ratio", the scripts), pi held constant
 * (kernels.evaluation_update_one).
 */
export function evaluationUpdate(w, s, act, f, world, config) {
  const { nStates: S, nActions: A, nFeatures: F, phi, next } = world;
  const { beta, gamma, learning_rate: lr } = config;
  const K = config.iterations;
  const ws = workspaceFor(world, K);
  ws.gQ.fill(0.0);
  reward(w, phi, S, F, ws.reward);
  forward(ws.reward, next, beta, gamma, K, S, A, ws);
  if (config.evaluation_scaling === "clipped_ratio")
    f = Math.min(1.0, Math.max(-1.0, f / lastPi(ws, K, S, A, s, act)));
  // loss = -f log pi(a|s): dloss/dQ(s, c) = -f beta ([c = a] - pi(c|s))
  for (let c = 0; c < A; c++) ws.gQ[s * A + c] = f * beta * lastPi(ws, K, S, A, s, c);
  ws.gQ[s * A + act] -= f * beta;
  backward(next, beta, gamma, K, S, A, phi, F, ws);
  for (let k = 0; k < F; k++) w[k] -= lr * ws.gW[k];
  return w;
}

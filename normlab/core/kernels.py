"""Fast kernels: Algorithm 1 and its exact reverse-mode gradient, compiled with numba.

The torch functions in :mod:`normlab.core.planning` are the reference. These kernels
compute the same quantities for worlds with deterministic transitions, where
``Q(s, a) = V(next(s, a))`` is a gather instead of a dense (S, A, S) product,
and they back-propagate through the sweeps analytically instead of building an
autograd graph. Each kernel runs a batch of independent runs ``B`` in parallel
(``numba.prange`` over runs), so results do not depend on the batch they are in. Each batch
kernel has a serial twin (``*_serial``: the same per-run code in a plain loop, so the same numbers
bit for bit) for batches too small to pay for waking the threads: on two shared cores a parallel
call of a 3x3 world's two runs cost ~8 ms of thread start-up against ~0.1 ms of arithmetic, and
compiling a ``parallel=True`` kernel takes several times as long as its serial twin. The serial
kernels release the GIL (``nogil=True``), so that threads that each train part of a batch
(:func:`normlab.run.training.train_batch`) run them side by side.
:func:`normlab.core.backend` picks one by the work of the call.

Gradient of one sweep (with pi = softmax(beta Q), Qbar = sum_a pi Q):
``dV(s)/dQ(s, a) = gamma pi(a|s) (1 + beta (Q(s, a) - Qbar(s)))``, and
``dQ(s, a)/dV(z) = [next(s, a) = z]``. V_0 = R is a constant (as in the scripts).

Shape letters: ``B`` runs, ``S`` states, ``A`` actions, ``F`` features,
``K`` sweeps, ``N`` feedback items.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

__all__ = [
    "plan_one",
    "instruction_update_one",
    "evaluation_update_one",
    "plan_batch",
    "instruction_update_batch",
    "evaluation_update_batch",
    "goal_success_batch",
    "violation_batch",
    "plan_batch_serial",
    "instruction_update_batch_serial",
    "evaluation_update_batch_serial",
    "goal_success_batch_serial",
]

EVAL_PAPER = 0
EVAL_CLIPPED = 1


@njit(cache=True, nogil=True)
def _forward(reward, nxt, beta, gamma, vs, pis, qbars):
    """Sweeps of Algorithm 1 for one run; fills vs (K + 1, S), pis (K, S, A) and qbars (K, S).

    vs[k] is V_k (vs[0] = R, vs[K] the planned V); sweep k's Q is Q_k(s, a) = vs[k, next(s, a)],
    read from vs and never stored; pis[k] = softmax(beta Q_k) and qbars[k] = sum_a pi_k Q_k (the
    backward pass reuses it). Since Q(s, a) = V(next(s, a)), exp(beta (V(z) - max V)) is computed
    once per state z and shared by every (s, a) leading to z: S exponentials a sweep instead of
    S * A. A row whose largest term would underflow is recomputed with its own maximum, so the
    softmax is exact for any beta and |w|.
    """
    n_sweeps, n_states, n_actions = pis.shape
    for s in range(n_states):
        vs[0, s] = reward[s]
    ev = np.empty(n_states)
    for k in range(n_sweeps):
        m = vs[k, 0]
        for z in range(1, n_states):
            if vs[k, z] > m:
                m = vs[k, z]
        for z in range(n_states):
            ev[z] = math.exp(beta * (vs[k, z] - m))
        for s in range(n_states):
            z_sum = 0.0
            e_max = 0.0
            for a in range(n_actions):
                e = ev[nxt[s, a]]
                pis[k, s, a] = e
                z_sum += e
                if e > e_max:
                    e_max = e
            if e_max < 1e-300:
                m_row = vs[k, nxt[s, 0]]
                for a in range(1, n_actions):
                    if vs[k, nxt[s, a]] > m_row:
                        m_row = vs[k, nxt[s, a]]
                z_sum = 0.0
                for a in range(n_actions):
                    e = math.exp(beta * (vs[k, nxt[s, a]] - m_row))
                    pis[k, s, a] = e
                    z_sum += e
            acc = 0.0
            for a in range(n_actions):
                p = pis[k, s, a] / z_sum
                pis[k, s, a] = p
                acc += p * vs[k, nxt[s, a]]
            qbars[k, s] = acc
            vs[k + 1, s] = reward[s] + gamma * acc


@njit(cache=True, nogil=True)
def _zero(g_q):
    """g_q (S, A) = 0. Explicit loops here and elsewhere instead of ``x[:] = ...`` or ``.copy()``:
    numba's generic slice assignment alone took ~2 s of a cold (uncached) compile."""
    for s in range(g_q.shape[0]):
        for a in range(g_q.shape[1]):
            g_q[s, a] = 0.0


@njit(cache=True, nogil=True)
def _log_softmax_row(q_row, beta, out):
    m = -np.inf
    for a in range(q_row.shape[0]):
        if q_row[a] > m:
            m = q_row[a]
    z = 0.0
    for a in range(q_row.shape[0]):
        z += math.exp(beta * (q_row[a] - m))
    lz = math.log(z)
    for a in range(q_row.shape[0]):
        out[a] = beta * (q_row[a] - m) - lz


@njit(cache=True, nogil=True)
def _backward(g_q, nxt, beta, gamma, vs, pis, qbars, phi, g_w, g_r, g_v):
    """dL/dw (F,) into g_w from dL/dQ_K (S, A) in g_q, after a :func:`_forward` into vs, pis, qbars.

    g_q, g_r and g_v (S,) are scratch. Each sweep's dQ is scattered into the next dV right after it
    is computed, and sum_a pi Q comes from the forward pass (the same number: the same products in
    the same order); the first sweep's dQ is not computed, as V_0 = R takes no gradient through Q_0.
    """
    n_sweeps, n_states, n_actions = pis.shape
    for s in range(n_states):
        g_r[s] = 0.0
        g_v[s] = 0.0
    for s in range(n_states):
        for a in range(n_actions):
            g_v[nxt[s, a]] += g_q[s, a]
    for k in range(n_sweeps - 1, 0, -1):
        for s in range(n_states):
            g_r[s] += g_v[s]
        if k == 1:
            break
        for s in range(n_states):
            qbar = qbars[k - 1, s]
            g = g_v[s] * gamma
            for a in range(n_actions):
                g_q[s, a] = g * pis[k - 1, s, a] * (1.0 + beta * (vs[k - 1, nxt[s, a]] - qbar))
        for z in range(n_states):
            g_v[z] = 0.0
        for s in range(n_states):
            for a in range(n_actions):
                g_v[nxt[s, a]] += g_q[s, a]
    for f in range(phi.shape[1]):
        acc = 0.0
        for s in range(n_states):
            acc += phi[s, f] * g_r[s]
        g_w[f] = acc


@njit(cache=True, nogil=True)
def _reward(w, phi, out):
    for s in range(phi.shape[0]):
        acc = 0.0
        for f in range(phi.shape[1]):
            acc += phi[s, f] * w[f]
        out[s] = acc


@njit(cache=True, nogil=True)
def plan_one(w, phi, nxt, beta, gamma, n_sweeps, q_out, v_out, pi_out, logpi_out):
    """Plan one run: w (F,) -> q (S, A), v (S,), policy and log policy (S, A)."""
    n_states, n_actions = nxt.shape
    vs, pis, qbars, reward, _, _, _, _ = _workspace(n_sweeps, n_states, n_actions, phi.shape[1])
    _reward(w, phi, reward)
    _forward(reward, nxt, beta, gamma, vs, pis, qbars)
    for s in range(n_states):
        v_out[s] = vs[n_sweeps, s]
        for a in range(n_actions):
            q_out[s, a] = vs[n_sweeps - 1, nxt[s, a]]
    for s in range(n_states):
        _log_softmax_row(q_out[s], beta, logpi_out[s])
        for a in range(n_actions):
            pi_out[s, a] = math.exp(logpi_out[s, a])


@njit(cache=True, parallel=True)
def plan_batch(weights, phi, nxt, beta, gamma, n_sweeps, q_out, v_out, pi_out, logpi_out):
    """Plan B runs: weights (B, F) -> q (B, S, A), v (B, S), policy and log policy (B, S, A)."""
    for b in prange(weights.shape[0]):
        plan_one(weights[b], phi, nxt, beta, gamma, n_sweeps, q_out[b], v_out[b], pi_out[b], logpi_out[b])


@njit(cache=True, nogil=True)
def plan_batch_serial(weights, phi, nxt, beta, gamma, n_sweeps, q_out, v_out, pi_out, logpi_out):
    """:func:`plan_batch` run after run on one thread (same numbers)."""
    for b in range(weights.shape[0]):
        plan_one(weights[b], phi, nxt, beta, gamma, n_sweeps, q_out[b], v_out[b], pi_out[b], logpi_out[b])


@njit(cache=True, nogil=True)
def _workspace(n_sweeps, n_states, n_actions, n_features):
    """Scratch arrays of one run: vs (K + 1, S), pis (K, S, A), qbars (K, S), reward (S,), g_q (S, A),
    g_w (F,), g_r, g_v (S,)."""
    return (
        np.empty((n_sweeps + 1, n_states)),
        np.empty((n_sweeps, n_states, n_actions)),
        np.empty((n_sweeps, n_states)),
        np.empty(n_states),
        np.empty((n_states, n_actions)),
        np.empty(n_features),
        np.empty(n_states),
        np.empty(n_states),
    )


@njit(cache=True, nogil=True)
def instruction_update_one(w, states, actions, phi, nxt, beta, gamma, n_sweeps, lr, n_steps):
    """Gradient descent on the mean NLL of the N pairs (states, actions), w (F,) in place.

    Each of ``n_steps`` steps re-plans and takes ``w -= lr * grad mean(-log pi(a|s))``.
    """
    _instruction_steps(w, states, actions, states.shape[0], phi, nxt, beta, gamma, n_sweeps, lr, n_steps)


@njit(cache=True, nogil=True)
def _instruction_steps(w, states, actions, n, phi, nxt, beta, gamma, n_sweeps, lr, n_steps):
    """:func:`instruction_update_one` on the first n pairs of states, actions (taking no slices:
    numba's slicing costs a cold compile more than this whole loop)."""
    n_features = w.shape[0]
    n_actions = nxt.shape[1]
    vs, pis, qbars, reward, g_q, g_w, g_r, g_v = _workspace(n_sweeps, nxt.shape[0], n_actions, n_features)
    scale = beta / n
    last = n_sweeps - 1
    for _ in range(n_steps):
        _reward(w, phi, reward)
        _forward(reward, nxt, beta, gamma, vs, pis, qbars)
        _zero(g_q)
        for i in range(n):
            s = states[i]
            for a in range(n_actions):
                g_q[s, a] += scale * pis[last, s, a]
            g_q[s, actions[i]] -= scale
        _backward(g_q, nxt, beta, gamma, vs, pis, qbars, phi, g_w, g_r, g_v)
        for f in range(n_features):
            w[f] -= lr * g_w[f]


@njit(cache=True, nogil=True)
def _active_runs(active):
    """The indices b of the active runs, in order (B,) bool -> (n_active,) int64.

    The parallel kernels loop over these, not over all B runs: the threads take equal shares of
    the loop, and in Figure 2's batch the runs that instruct sit together (the demonstration-heavy
    teachers come first), so a loop over all runs gave one thread most of the updates.
    """
    n = 0
    for b in range(active.shape[0]):
        if active[b]:
            n += 1
    runs = np.empty(n, dtype=np.int64)
    n = 0
    for b in range(active.shape[0]):
        if active[b]:
            runs[n] = b
            n += 1
    return runs


@njit(cache=True, parallel=True)
def instruction_update_batch(weights, active, states, actions, counts, phi, nxt, beta, gamma, n_sweeps, lr, n_steps):
    """:func:`instruction_update_one` for every active run, in parallel.

    weights (B, F) updated in place; active (B,) bool; states, actions (B, N)
    with the first counts[b] entries of run b forming its fixed batch.
    """
    runs = _active_runs(active)
    for j in prange(runs.shape[0]):
        b = runs[j]
        _instruction_steps(weights[b], states[b], actions[b], counts[b], phi, nxt, beta, gamma, n_sweeps, lr, n_steps)


@njit(cache=True, nogil=True)
def instruction_update_batch_serial(
    weights, active, states, actions, counts, phi, nxt, beta, gamma, n_sweeps, lr, n_steps
):
    """:func:`instruction_update_batch` run after run on one thread (same numbers)."""
    for b in range(weights.shape[0]):
        if active[b]:
            _instruction_steps(
                weights[b], states[b], actions[b], counts[b], phi, nxt, beta, gamma, n_sweeps, lr, n_steps
            )


@njit(cache=True, nogil=True)
def _clipped_ratio(f, p):
    """clip(f / p, -1, 1); for p = 0 (an underflowed probability) its limit sign(f), as the torch path."""
    if p > 0.0:
        return min(1.0, max(-1.0, f / p))
    if f > 0.0:
        return 1.0
    if f < 0.0:
        return -1.0
    return 0.0


@njit(cache=True, nogil=True)
def evaluation_update_one(w, s, act, f, phi, nxt, beta, gamma, n_sweeps, lr, mode):
    """One evaluative step on w (F,) in place: ``w += lr * grad log pi(a|s) * f'``.

    f' = f (``mode=0``, the paper) or clip(f / pi(a|s), -1, 1) (``mode=1``, the
    scripts), with pi(a|s) held constant (f / 0 clips to sign(f): :func:`_clipped_ratio`).
    """
    n_features = w.shape[0]
    n_actions = nxt.shape[1]
    vs, pis, qbars, reward, g_q, g_w, g_r, g_v = _workspace(n_sweeps, nxt.shape[0], n_actions, n_features)
    _zero(g_q)
    _reward(w, phi, reward)
    _forward(reward, nxt, beta, gamma, vs, pis, qbars)
    last = n_sweeps - 1
    if mode == EVAL_CLIPPED:
        f = _clipped_ratio(f, pis[last, s, act])
    # loss = -f log pi(a|s): dloss/dQ(s, c) = -f beta ([c = a] - pi(c|s))
    for c in range(n_actions):
        g_q[s, c] = f * beta * pis[last, s, c]
    g_q[s, act] -= f * beta
    _backward(g_q, nxt, beta, gamma, vs, pis, qbars, phi, g_w, g_r, g_v)
    for k in range(n_features):
        w[k] -= lr * g_w[k]


@njit(cache=True, parallel=True)
def evaluation_update_batch(weights, active, states, actions, values, phi, nxt, beta, gamma, n_sweeps, lr, mode):
    """:func:`evaluation_update_one` for every active run, in parallel; weights (B, F)."""
    runs = _active_runs(active)
    for j in prange(runs.shape[0]):
        b = runs[j]
        evaluation_update_one(weights[b], states[b], actions[b], values[b], phi, nxt, beta, gamma, n_sweeps, lr, mode)


@njit(cache=True, nogil=True)
def evaluation_update_batch_serial(weights, active, states, actions, values, phi, nxt, beta, gamma, n_sweeps, lr, mode):
    """:func:`evaluation_update_batch` run after run on one thread (same numbers)."""
    for b in range(weights.shape[0]):
        if active[b]:
            evaluation_update_one(
                weights[b], states[b], actions[b], values[b], phi, nxt, beta, gamma, n_sweeps, lr, mode
            )


@njit(cache=True, nogil=True)
def _goal_success_one(policy, nxt, goal_mask, horizon, n_free):
    """Stochastic goal success of one policy (S, A): the mass in the goal after ``horizon`` steps
    from the uniform start over the n_free non-goal states."""
    n_states, n_actions = nxt.shape
    bel = np.empty(n_states)
    nb = np.empty(n_states)
    for s in range(n_states):
        bel[s] = 0.0 if goal_mask[s] else 1.0 / n_free
    for _ in range(horizon):
        for s in range(n_states):
            nb[s] = 0.0
        for s in range(n_states):
            if goal_mask[s]:
                nb[s] += bel[s]
            else:
                for a in range(n_actions):
                    nb[nxt[s, a]] += bel[s] * policy[s, a]
        bel, nb = nb, bel
    acc = 0.0
    for s in range(n_states):
        if goal_mask[s]:
            acc += bel[s]
    return min(1.0, max(0.0, acc))


@njit(cache=True, nogil=True)
def _n_free(goal_mask):
    n = 0
    for s in range(goal_mask.shape[0]):
        if not goal_mask[s]:
            n += 1
    return n


@njit(cache=True, parallel=True)
def goal_success_batch(policy, nxt, goal_mask, horizon, out):
    """Stochastic goal success for policies (B, S, A) in a deterministic world -> out (B,)."""
    n_free = _n_free(goal_mask)
    for b in prange(policy.shape[0]):
        out[b] = _goal_success_one(policy[b], nxt, goal_mask, horizon, n_free)


@njit(cache=True, nogil=True)
def goal_success_batch_serial(policy, nxt, goal_mask, horizon, out):
    """:func:`goal_success_batch` run after run on one thread (same numbers)."""
    n_free = _n_free(goal_mask)
    for b in range(policy.shape[0]):
        out[b] = _goal_success_one(policy[b], nxt, goal_mask, horizon, n_free)


@njit(cache=True, nogil=True)
def violation_batch(policy, nxt, bad, count_stationary, out):
    """Stochastic violations for policies (B, S, A) -> out (B,); bad (S,) marks V."""
    n_runs = policy.shape[0]
    n_states, n_actions = nxt.shape
    for b in range(n_runs):
        acc = 0.0
        for s in range(n_states):
            for a in range(n_actions):
                z = nxt[s, a]
                if bad[z] or (count_stationary and z == s):
                    acc += policy[b, s, a]
        out[b] = min(1.0, max(0.0, acc / n_states))

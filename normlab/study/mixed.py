"""Random-intercept logistic regression by maximum likelihood (adaptive Gauss-Hermite quadrature).

The model, for row i of cluster (session) j::

    y_ij ~ Bernoulli(sigmoid(x_ij . beta + b_j)),   b_j ~ N(0, sigma^2) independent,

so beta are *subject-specific* log-odds ratios (one person's odds, their own b_j held fixed) and
sigma is the spread of people's baseline log-odds. The marginal log-likelihood integrates every
b_j out; each cluster's integral is taken by adaptive Gauss-Hermite quadrature
(:func:`marginal_loglik`): Newton finds the mode b_hat_j of the integrand in b, its curvature
gives the scale tau_j, and the Q nodes are placed at b_hat_j + sqrt(2) tau_j x_k (Q = 20 by
default; exact for a Gaussian integrand; against brute-force integration with scipy's quad, on 6
sessions of 8 rows, it agrees to 1e-6 or better, see ``tests/test_study_mixed.py``). The gradient
(:func:`marginal_loglik_grad`) is the exact derivative of that quadrature value, the nodes'
movement with the parameters included. :func:`fit_random_intercept` maximises over
(beta, log sigma) with BFGS from the ML logistic regression (sigma = 1), polishes with Newton
steps on the numerical Hessian of the analytic gradient, and takes standard errors from that
Hessian's inverse: z = coef / se, p from the normal (the Wald test of ML theory, as lme4's glmer).

sigma at the boundary: when the likelihood is largest at sigma = 0 (the optimum falls below
``SIGMA_FLOOR``) the model is the ordinary logistic regression; the table then reports sigma = 0,
the ML logistic regression's beta with its model-based errors, and says so. The likelihood-ratio
test of sigma = 0 (2 (loglik - loglik at sigma = 0)) refers to the 50:50 mixture of chi2(0) and
chi2(1), because sigma = 0 is on the edge of the parameter space (Self & Liang 1987).

Libraries compared: statsmodels (0.15) has no maximum-likelihood GLMM: ``MixedLM`` is linear,
``BinomialBayesMixedGLM`` is variational Bayes or a posterior mode under a prior (no likelihood,
no p), GEE is population-averaged. No well-kept Python package fits a logistic GLMM by ML without
R (pymer4 wraps R's lme4). The reference is R's lme4: ``glmer(y ~ x + (1 | session), family =
binomial, nAGQ = 20)`` (lme4 1.1-31, R 4.2, Debian's r-cran-lme4), the same adaptive quadrature.
On the six models of the shipped class (``book/data/class_study``, 514 to 1122 rows, 22 sessions)
it agreed with this module to 4e-6 in every coefficient and sigma, 1.2e-6 (relative) in every
standard error and 3e-6 in the log-likelihood (ours the higher where they differ);
``tests/test_study_mixed.py`` repeats the comparison on a small data set when ``Rscript`` with
lme4 is installed (R is no dependency of normlab). Where AGHQ is weak: a short session whose
outcomes are all alike, under a large sigma, has a skewed integrand; :func:`fit_random_intercept`
recomputes the likelihood with twice the nodes at the optimum and says when it moves.

Shape letters: ``N`` rows, ``K`` regression terms (the intercept and K - 1 predictors), ``J``
clusters, ``Q`` quadrature nodes. Pure numpy and scipy (scipy imported when a model is fitted).
"""

from __future__ import annotations

import numpy as np

from .estimable import not_estimable

__all__ = [
    "DEFAULT_NODES",
    "SIGMA_FLOOR",
    "Clusters",
    "clusters",
    "marginal_loglik",
    "marginal_loglik_grad",
    "logit_ml",
    "fit_random_intercept",
]

#: Quadrature nodes per cluster unless told otherwise.
DEFAULT_NODES = 20
#: An optimum of sigma below this is the boundary sigma = 0 (its effect on any log-odds is < 0.003).
SIGMA_FLOOR = 1e-3
#: Above this sigma (or a |coefficient| above _MAX_COEF) the likelihood has no finite maximum in sight.
_MAX_SIGMA = 20.0
_MAX_COEF = 30.0
_LOG_2PI = float(np.log(2 * np.pi))


class Clusters:
    """Rows sorted by cluster: ``order`` (N,) sorts them, ``starts`` (J,) is where each cluster begins,
    ``codes`` (N,) the cluster of each sorted row, ``labels`` (J,) the cluster labels (sorted)."""

    def __init__(self, groups: np.ndarray):
        labels, codes = np.unique(np.asarray(groups), return_inverse=True)
        self.order = np.argsort(codes, kind="stable")
        self.codes = codes[self.order]
        self.starts = np.flatnonzero(np.r_[True, self.codes[1:] != self.codes[:-1]])
        self.labels = labels
        self.J = len(labels)

    def sum(self, a: np.ndarray) -> np.ndarray:
        """Per-cluster sums of ``a`` (N, ...) in sorted row order: (J, ...)."""
        return np.add.reduceat(a, self.starts, axis=0)


def clusters(groups) -> Clusters:
    """The :class:`Clusters` of ``groups`` (N,): sort y and the design by ``.order`` before the functions below."""
    return Clusters(np.asarray(groups))


def _loglik_rows(y: np.ndarray, z: np.ndarray) -> np.ndarray:
    """log P(y | logit z), elementwise: y (N, 1) or (N,), z (N, Q) or (N,)."""
    return y * z - np.logaddexp(0.0, z)


def _modes(y: np.ndarray, eta: np.ndarray, sigma: float, cl: Clusters) -> tuple[np.ndarray, np.ndarray]:
    """Each cluster's mode b_hat (J,) of log[prod_i P(y_i | eta_i + b) N(b; 0, sigma^2)] and the
    curvature there, -d2/db2 (J,) > 0: damped Newton on a strictly concave function of b."""
    inv_s2 = 1.0 / sigma**2
    b = np.zeros(cl.J)

    def h(b):
        return cl.sum(_loglik_rows(y, eta + b[cl.codes])) - 0.5 * b**2 * inv_s2

    hb = h(b)
    for _ in range(100):
        p = 1.0 / (1.0 + np.exp(-(eta + b[cl.codes])))
        g = cl.sum(y - p) - b * inv_s2
        curv = cl.sum(p * (1.0 - p)) + inv_s2
        step = g / curv
        if np.max(np.abs(step)) < 1e-12 * (1.0 + np.max(np.abs(b))):
            break
        t = np.ones(cl.J)
        for _ in range(60):  # halve the step where it would lower h (rare: far from the mode)
            new = b + t * step
            hn = h(new)
            worse = hn < hb - 1e-12 * np.abs(hb)
            if not worse.any():
                break
            t = np.where(worse, t / 2, t)
        b, hb = new, hn
    p = 1.0 / (1.0 + np.exp(-(eta + b[cl.codes])))
    return b, cl.sum(p * (1.0 - p)) + inv_s2


def _quadrature(theta, y, D, cl, n_nodes):
    """The adapted rule: a dict of eta (N,), sigma, mode (J,), curvature C (J,), tau (J,), nodes x (Q,),
    b (J, Q), P(y=1) at the nodes p (N, Q), log L_j (J,) and the posterior weights post (J, Q)."""
    K = D.shape[1]
    beta, sigma = theta[:K], float(np.exp(theta[K]))
    eta = D @ beta
    x, w = np.polynomial.hermite.hermgauss(n_nodes)
    mode, curv = _modes(y, eta, sigma, cl)
    tau = 1.0 / np.sqrt(curv)
    b = mode[:, None] + np.sqrt(2.0) * tau[:, None] * x[None, :]  # (J, Q)
    z = eta[:, None] + b[cl.codes]  # (N, Q)
    h = cl.sum(_loglik_rows(y[:, None], z)) - 0.5 * (b / sigma) ** 2 - np.log(sigma) - 0.5 * _LOG_2PI
    a = np.log(w)[None, :] + x[None, :] ** 2 + h  # (J, Q)
    top = a.max(axis=1, keepdims=True)
    s = np.exp(a - top)
    total = s.sum(axis=1, keepdims=True)
    logL = np.log(np.sqrt(2.0) * tau) + top[:, 0] + np.log(total[:, 0])
    p = 1.0 / (1.0 + np.exp(-z))
    return dict(eta=eta, sigma=sigma, mode=mode, C=curv, tau=tau, x=x, b=b, p=p, logL=logL, post=s / total)


def marginal_loglik(theta, y, D, cl: Clusters, n_nodes: int = DEFAULT_NODES) -> float:
    """The marginal log-likelihood sum_j log int prod_i P(y_ij | x_ij . beta + b) N(b; 0, sigma^2) db.

    Args:
        theta: (K + 1,) beta (K,) then log sigma.
        y: (N,) 0/1 outcomes, rows sorted by cluster (``cl.order``).
        D: (N, K) design (a column of ones first for the intercept), rows sorted alike.
        cl: the rows' :class:`Clusters`.
        n_nodes: Q, adaptive Gauss-Hermite nodes per cluster.
    """
    return float(_quadrature(np.asarray(theta, dtype=float), y, D, cl, n_nodes)["logL"].sum())


def marginal_loglik_grad(theta, y, D, cl: Clusters, n_nodes: int = DEFAULT_NODES) -> tuple[float, np.ndarray]:
    """(:func:`marginal_loglik`, its exact gradient (K + 1,) in (beta, log sigma)).

    The derivative of the quadrature value itself, nodes included: with the nodes held fixed it is
    the quadrature of the score (for beta, sum_i x_i E_j[y_i - P(y_i = 1 | b)]; for log sigma,
    sum_j E_j[b^2 / sigma^2 - 1], E_j the cluster's quadrature posterior), plus the nodes' own
    movement: the mode's (implicit function theorem on h'(b_hat) = 0) and the scale's
    (tau = C^(-1/2), C = sum_i p_i (1 - p_i) + 1 / sigma^2 at the mode). Arguments as
    :func:`marginal_loglik`.
    """
    theta = np.asarray(theta, dtype=float)
    q = _quadrature(theta, y, D, cl, n_nodes)
    sigma, post, b, p, C, tau = q["sigma"], q["post"], q["b"], q["p"], q["C"], q["tau"]
    inv_s2 = 1.0 / sigma**2
    # with the nodes held fixed
    resid = np.sum(post[cl.codes] * (y[:, None] - p), axis=1)  # (N,)
    g_beta = D.T @ resid
    g_ls = np.sum(post * (b**2 * inv_s2 - 1.0))
    # the nodes' movement: d b_jk = d mode_j + sqrt(2) x_k d tau_j, weighted by h'(b_jk)
    p0 = 1.0 / (1.0 + np.exp(-(q["eta"] + q["mode"][cl.codes])))
    v0 = p0 * (1.0 - p0)
    v1 = v0 * (1.0 - 2.0 * p0)
    dmode_beta = -cl.sum(v0[:, None] * D) / C[:, None]  # (J, K)
    dmode_ls = 2.0 * q["mode"] * inv_s2 / C  # (J,)
    sv1 = cl.sum(v1)
    dlogtau_beta = -0.5 * (cl.sum(v1[:, None] * D) + sv1[:, None] * dmode_beta) / C[:, None]  # (J, K)
    dlogtau_ls = -0.5 * (sv1 * dmode_ls - 2.0 * inv_s2) / C  # (J,)
    hprime = cl.sum(y[:, None] - p) - b * inv_s2  # (J, Q)
    A = np.sum(post * hprime, axis=1)  # (J,)
    B = np.sqrt(2.0) * tau * np.sum(post * hprime * q["x"][None, :], axis=1)  # (J,)
    g_beta = g_beta + np.sum(dlogtau_beta * (1.0 + B[:, None]) + A[:, None] * dmode_beta, axis=0)
    g_ls = g_ls + np.sum(dlogtau_ls * (1.0 + B) + A * dmode_ls)
    return float(q["logL"].sum()), np.r_[g_beta, g_ls]


def logit_ml(y: np.ndarray, D: np.ndarray, max_iter: int = 100) -> tuple[np.ndarray, np.ndarray, float, bool]:
    """The ML logistic regression (sigma = 0) by Newton: (beta (K,), its inverse information (K, K),
    log-likelihood, converged). y (N,) 0/1, D (N, K)."""
    beta = np.zeros(D.shape[1])
    ll = float(np.sum(_loglik_rows(y, D @ beta)))
    converged = False
    for _ in range(max_iter):
        p = 1.0 / (1.0 + np.exp(-(D @ beta)))
        info = D.T @ (D * (p * (1 - p))[:, None])
        step = np.linalg.solve(info, D.T @ (y - p))
        t = 1.0
        while True:
            new = beta + t * step
            ll_new = float(np.sum(_loglik_rows(y, D @ new)))
            if ll_new >= ll - 1e-12 * abs(ll) or t < 1e-8:
                break
            t /= 2
        beta, ll = new, ll_new
        if np.max(np.abs(t * step)) < 1e-10:
            converged = True
            break
    p = 1.0 / (1.0 + np.exp(-(D @ beta)))
    info = D.T @ (D * (p * (1 - p))[:, None])
    return beta, np.linalg.inv(info), ll, converged


def _hessian(theta, y, D, cl, n_nodes) -> np.ndarray:
    """The Hessian (K + 1, K + 1) of the log-likelihood: central differences of the analytic gradient."""
    n = len(theta)
    H = np.empty((n, n))
    for i in range(n):
        e = np.zeros(n)
        e[i] = 1e-4 * max(1.0, abs(theta[i]))
        H[:, i] = (
            marginal_loglik_grad(theta + e, y, D, cl, n_nodes)[1]
            - marginal_loglik_grad(theta - e, y, D, cl, n_nodes)[1]
        ) / (2 * e[i])
    return (H + H.T) / 2


def _check_inputs(y, X, groups, names, n_nodes):
    """y (N,) 0/1, X (N, K-1) finite, groups (N,), names (K-1,), n_nodes in 1..100, or a ValueError naming the bad value."""
    if isinstance(n_nodes, bool) or not isinstance(n_nodes, (int, np.integer)) or not 1 <= n_nodes <= 100:
        raise ValueError(f"n_nodes must be an int from 1 to 100, got {n_nodes!r}")
    y = np.asarray(y, dtype=float)
    if y.ndim != 1:
        raise ValueError(f"y must be 1-D (N,), got shape {y.shape}")
    bad = np.flatnonzero(~np.isin(y, (0.0, 1.0)))
    if len(bad):
        raise ValueError(f"y must be 0/1, got {float(y[bad[0]])!r} at row {int(bad[0])}")
    X = np.asarray(X, dtype=float)
    if X.ndim != 2 or X.shape[0] != len(y):
        raise ValueError(f"X must be 2-D (N, K-1) with N = {len(y)} rows like y, got shape {X.shape}")
    if not np.all(np.isfinite(X)):
        i, j = np.argwhere(~np.isfinite(X))[0]
        raise ValueError(f"X must be finite, got {float(X[i, j])!r} at row {int(i)}, column {int(j)}")
    groups = np.asarray(groups)
    if groups.shape != (len(y),):
        raise ValueError(f"groups must be 1-D (N,) with N = {len(y)} like y, got shape {groups.shape}")
    names = tuple(names)
    if len(names) != X.shape[1] or not all(isinstance(n, str) for n in names):
        raise ValueError(f"names must be {X.shape[1]} strings (one per column of X), got {names!r}")
    return y, X, groups, names


def _why_not(y, X, names, cl: Clusters) -> str | None:
    """Why the model cannot be fitted (too few rows or clusters, a constant, separation), or None."""
    n_clusters = cl.J if len(y) else 0
    if len(y) == 0:
        return "no rows"
    if n_clusters < 2:
        return f"only {n_clusters} session(s): sigma needs at least 2"
    why = not_estimable(y, X, names)
    if why is not None:
        return why.reason
    ys = y[cl.order]
    if np.all(np.maximum.reduceat(ys, cl.starts) == np.minimum.reduceat(ys, cl.starts)):
        return "separation by session: every session's outcome is constant (sigma has no finite maximum)"
    return None


def fit_random_intercept(y, X, groups, names=(), n_nodes: int = DEFAULT_NODES) -> dict:
    """The random-intercept logistic regression of y (N,) on [1, X] (N, K-1), clusters ``groups`` (N,), by ML.

    Returns a table (never raises for the data, only for malformed input): ``terms`` (term, coef,
    se, z, p: subject-specific log-odds, Wald z, p from the normal), ``sigma`` with ``sigma_se``
    (delta method) and ``sigma_ci`` (95%, from log sigma's se), ``loglik``, ``loglik_sigma0`` (the
    ML logistic regression's), ``lr_sigma0`` (statistic and p of the test of sigma = 0, from the
    50:50 chi2(0) and chi2(1) mixture), ``boundary``, ``n_nodes``, ``converged``, ``n``,
    ``clusters``, ``quadrature_check`` (the log-likelihood's change with 2Q nodes at the optimum;
    a note when it exceeds 1e-4), ``estimable`` and ``note``. See the module docstring.
    """
    y, X, groups, names = _check_inputs(y, X, groups, names, n_nodes)
    cl = clusters(groups)
    reg = {
        "method": "random-intercept logistic regression, maximum likelihood (adaptive Gauss-Hermite quadrature)",
        "n": int(len(y)),
        "clusters": int(cl.J if len(y) else 0),
        "n_nodes": int(n_nodes),
        "estimable": True,
        "converged": False,
        "boundary": False,
        "terms": [],
        "sigma": None,
        "sigma_se": None,
        "sigma_ci": None,
        "loglik": None,
        "loglik_sigma0": None,
        "lr_sigma0": None,
        "quadrature_check": None,
        "p_reference": "normal",
        "note": "",
    }
    why = _why_not(y, X, names, cl)
    if why is not None:
        reg.update(estimable=False, note=why)
        return reg
    y, D = y[cl.order], np.column_stack([np.ones(len(y)), X])[cl.order]
    try:
        out = _maximise(y, D, cl, n_nodes)
    except (np.linalg.LinAlgError, FloatingPointError, ValueError, OverflowError) as e:
        out = f"the fit failed ({type(e).__name__}: {str(e)[:100]})"
    if isinstance(out, str):
        reg.update(estimable=False, note=out)
        return reg
    reg = _table(reg, names, *out)
    if reg["estimable"] and not reg["boundary"]:  # the same likelihood with twice the nodes: is Q enough?
        diff = marginal_loglik(out[0], y, D, cl, 2 * n_nodes) - reg["loglik"]
        reg["quadrature_check"] = {"n_nodes": 2 * n_nodes, "loglik_change": float(diff)}
        if abs(diff) > 1e-4:
            reg["note"] = (
                f"with {2 * n_nodes} nodes the log-likelihood changes by {diff:.2g}: the quadrature is not accurate "
                "enough (short sessions, or ones whose outcomes are all alike); raise n_nodes"
            )
    return reg


def _maximise(y, D, cl, n_nodes):
    """(theta (K + 1,), covariance (K + 1, K + 1) or that of beta at the boundary, loglik,
    loglik at sigma = 0, boundary) or why there is no finite maximum."""
    from scipy import optimize

    K = D.shape[1]
    b0, cov0, ll0, ok0 = _logit_or_none(y, D)
    if b0 is None or not ok0 or np.max(np.abs(b0)) > _MAX_COEF:
        return "no finite maximum: the logistic regression (sigma = 0) does not converge (separation?)"

    def neg(theta):
        ll, g = marginal_loglik_grad(theta, y, D, cl, n_nodes)
        return -ll, -g

    with np.errstate(over="ignore", under="ignore"):
        res = optimize.minimize(neg, np.r_[b0, 0.0], jac=True, method="BFGS", options={"gtol": 1e-7, "maxiter": 500})
        theta = res.x
        ll, g = marginal_loglik_grad(theta, y, D, cl, n_nodes)
        if np.exp(theta[K]) < SIGMA_FLOOR:
            return np.r_[b0, -np.inf], cov0, ll0, ll0, True
        if np.exp(theta[K]) > _MAX_SIGMA or np.max(np.abs(theta[:K])) > _MAX_COEF:
            return (
                f"no finite maximum in sight (sigma {np.exp(theta[K]):.3g}, largest |coef| "
                f"{np.max(np.abs(theta[:K])):.3g}): sessions or predictors separate the outcome"
            )
        for _ in range(8):  # Newton polish: BFGS stops at gtol, the errors need the optimum itself
            H = _hessian(theta, y, D, cl, n_nodes)
            try:
                step = np.linalg.solve(H, -g)
            except np.linalg.LinAlgError:
                break
            new = theta + step
            ll_new, g_new = marginal_loglik_grad(new, y, D, cl, n_nodes)
            if not (ll_new >= ll - 1e-10 and np.max(np.abs(g_new)) <= np.max(np.abs(g))):
                break
            theta, ll, g = new, ll_new, g_new
            if np.max(np.abs(step)) < 1e-12:
                break
        H = _hessian(theta, y, D, cl, n_nodes)
    if np.exp(theta[K]) > _MAX_SIGMA or np.max(np.abs(theta[:K])) > _MAX_COEF:
        return f"no finite maximum in sight (sigma {np.exp(theta[K]):.3g}): sessions or predictors separate the outcome"
    if np.exp(theta[K]) < SIGMA_FLOOR or ll <= ll0:
        return np.r_[b0, -np.inf], cov0, ll0, ll0, True
    eig = np.linalg.eigvalsh(-H)
    if not (np.all(eig > 0) and np.max(np.abs(g)) < 1e-4):
        return f"did not converge (BFGS: {res.message}; largest |gradient| {np.max(np.abs(g)):.2g})"
    return theta, np.linalg.inv(-H), ll, ll0, False


def _logit_or_none(y, D):
    try:
        with np.errstate(over="ignore"):
            return logit_ml(y, D)
    except np.linalg.LinAlgError:
        return None, None, None, False


def _table(reg, names, theta, cov, ll, ll0, boundary):
    """Fill ``reg`` from the optimum (theta, its covariance, log-likelihoods, boundary)."""
    from scipy import stats

    K = len(names) + 1
    se = np.sqrt(np.diag(cov)[:K])
    if not (np.all(np.isfinite(se)) and np.all(se > 0)):
        reg.update(estimable=False, note="the information matrix is singular at the optimum")
        return reg
    z = theta[:K] / se
    p = 2 * stats.norm.sf(np.abs(z))
    for j, term in enumerate(("Intercept",) + tuple(names)):
        reg["terms"].append(
            {"term": term, "coef": float(theta[j]), "se": float(se[j]), "z": float(z[j]), "p": float(p[j])}
        )
    lr = max(0.0, 2 * (ll - ll0))
    reg.update(
        converged=True,
        boundary=bool(boundary),
        loglik=float(ll),
        loglik_sigma0=float(ll0),
        lr_sigma0={
            "statistic": float(lr),
            "p": float(0.5 * stats.chi2.sf(lr, 1)) if lr > 0 else 1.0,
            "reference": "0.5 chi2(0) + 0.5 chi2(1)",
        },
    )
    if boundary:
        reg.update(
            sigma=0.0,
            note=(
                "sigma = 0 (the boundary): the likelihood is largest without a random intercept, so the model is "
                "the logistic regression (its ML coefficients, model-based errors given sigma = 0)"
            ),
        )
        return reg
    s, se_log = float(np.exp(theta[K])), float(np.sqrt(cov[K, K]))
    reg.update(
        sigma=s,
        sigma_se=s * se_log,
        sigma_ci=[s * float(np.exp(-1.959964 * se_log)), s * float(np.exp(1.959964 * se_log))],
    )
    return reg

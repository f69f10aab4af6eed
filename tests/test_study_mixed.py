"""normlab.study.mixed: the random-intercept logistic regression by ML, checked against brute-force integration."""

import json
from types import SimpleNamespace

import numpy as np
import pytest
from scipy import integrate, optimize, stats

import normlab as nl
from normlab.study import MODELS, StudyConfig, StudySession, analyse, mixed
from normlab.study.mixed import fit_random_intercept, marginal_loglik, marginal_loglik_grad
from normlab.study.models import disagreements, fit_models
from normlab.study.rows import step_rows
from normlab.teach.scripted import StudyLikePerson
from normlab.teach.session import TeachingSession


def simulate(rng, J, n, beta, sigma):
    """J clusters of n rows: x ~ N(0, 1), y ~ Bernoulli(sigmoid(beta0 + beta1 x + b_j)), b_j ~ N(0, sigma^2)."""
    g = np.repeat(np.arange(J), n)
    x = rng.normal(size=J * n)
    b = rng.normal(0, sigma, J)
    eta = beta[0] + beta[1] * x + b[g]
    y = (rng.random(J * n) < 1 / (1 + np.exp(-eta))).astype(float)
    return y, x[:, None], g


@pytest.fixture(scope="module")
def small():
    """6 clusters x 8 rows, seeded, with clusters that differ (sigma = 1; every cluster has both outcomes)."""
    return simulate(np.random.default_rng(1), 6, 8, (-0.3, 0.9), 1.0)


def brute_loglik(theta, y, X, g):
    """The marginal log-likelihood by scipy.integrate.quad per cluster over b in [-12 sigma, 12 sigma]."""
    beta, sigma = np.asarray(theta[:-1]), float(np.exp(theta[-1]))
    eta = beta[0] + X @ beta[1:]
    total = 0.0
    for j in np.unique(g):
        yj, ej = y[g == j], eta[g == j]

        def f(b, yj=yj, ej=ej):
            z = ej + b
            return np.exp(np.sum(yj * z - np.logaddexp(0, z))) * stats.norm.pdf(b, 0, sigma)

        val, _ = integrate.quad(f, -12 * sigma, 12 * sigma, points=[0.0], epsabs=0, epsrel=1e-13, limit=400)
        total += np.log(val)
    return total


def grid_loglik(theta, y, X, g, points=4001):
    """The same integral on a dense grid of b (Simpson's rule on [-12 sigma, 12 sigma]): fast enough to optimise."""
    beta, sigma = np.asarray(theta[:-1]), float(np.exp(theta[-1]))
    eta = beta[0] + X @ beta[1:]
    b = np.linspace(-12 * sigma, 12 * sigma, points)
    total = 0.0
    for j in np.unique(g):
        z = eta[g == j][:, None] + b[None, :]
        logf = np.sum(y[g == j][:, None] * z - np.logaddexp(0, z), axis=0) + stats.norm.logpdf(b, 0, sigma)
        top = logf.max()
        total += top + np.log(integrate.simpson(np.exp(logf - top), x=b))
    return total


def sorted_design(y, X, g):
    cl = mixed.clusters(g)
    return y[cl.order], np.column_stack([np.ones(len(y)), X])[cl.order], cl


def test_quadrature_matches_brute_force_integration(small):
    y, X, g = small
    ys, D, cl = sorted_design(y, X, g)
    worst = grid_worst = 0.0
    for theta in ([-0.3, 0.9, np.log(2.0)], [0.5, -1.0, np.log(0.05)], [0.0, 0.0, np.log(1.5)], [1.0, 2.0, 0.0]):
        brute = brute_loglik(np.array(theta), y, X, g)
        worst = max(worst, abs(marginal_loglik(np.array(theta), ys, D, cl) - brute))
        grid_worst = max(grid_worst, abs(grid_loglik(np.array(theta), y, X, g) - brute))
    assert worst < 1e-6, worst
    assert grid_worst < 1e-9, grid_worst  # the grid (used to optimise below) is the same integral


def test_gradient_is_the_derivative_of_the_likelihood(small):
    ys, D, cl = sorted_design(*small)
    theta = np.array([-0.2, 0.7, np.log(1.5)])
    h = 1e-6
    for q in (2, 20):  # exact, nodes' movement included: even a poor rule's value has this gradient
        _, grad = marginal_loglik_grad(theta, ys, D, cl, q)
        fd = [
            (marginal_loglik(theta + e, ys, D, cl, q) - marginal_loglik(theta - e, ys, D, cl, q)) / (2 * h)
            for e in np.eye(3) * h
        ]
        np.testing.assert_allclose(grad, fd, atol=1e-7)


def test_the_maximum_is_the_brute_force_maximum(small):
    y, X, g = small
    fit = fit_random_intercept(y, X, g, ("x",))
    assert fit["estimable"] and fit["converged"] and not fit["boundary"], fit["note"]
    ours = np.r_[[t["coef"] for t in fit["terms"]], np.log(fit["sigma"])]
    start = np.r_[np.zeros(2), 0.0]  # not our optimum: Nelder-Mead on the brute-force likelihood from scratch
    brute = optimize.minimize(
        lambda th: -grid_loglik(th, y, X, g),
        start,
        method="Nelder-Mead",
        options={"xatol": 1e-8, "fatol": 1e-12, "maxiter": 4000, "maxfev": 8000},
    )
    assert brute.success, brute.message
    np.testing.assert_allclose(ours, brute.x, atol=1e-4)
    assert fit["loglik"] == pytest.approx(-brute.fun, abs=1e-6)
    assert fit["loglik"] == pytest.approx(brute_loglik(brute.x, y, X, g), abs=1e-6)
    # the standard errors: the inverse of a finite-difference Hessian of the brute-force likelihood
    h = 1e-3
    H = np.empty((3, 3))
    for i, ei in enumerate(np.eye(3) * h):
        for j, ej in enumerate(np.eye(3) * h):
            H[i, j] = (
                grid_loglik(brute.x + ei + ej, y, X, g)
                - grid_loglik(brute.x + ei - ej, y, X, g)
                - grid_loglik(brute.x - ei + ej, y, X, g)
                + grid_loglik(brute.x - ei - ej, y, X, g)
            ) / (4 * h * h)
    se = np.sqrt(np.diag(np.linalg.inv(-H)))
    np.testing.assert_allclose([t["se"] for t in fit["terms"]], se[:2], rtol=1e-3)
    assert fit["sigma_se"] == pytest.approx(fit["sigma"] * se[2], rel=1e-3)


def test_more_nodes_do_not_move_the_optimum(small):
    y, X, g = small
    fits = [fit_random_intercept(y, X, g, ("x",), n_nodes=q) for q in (15, 20, 30, 50)]
    thetas = np.array([[t["coef"] for t in f["terms"]] + [f["sigma"]] for f in fits])
    assert np.max(np.abs(thetas - thetas[-1])) < 1e-6, thetas
    assert [f["n_nodes"] for f in fits] == [15, 20, 30, 50]


def test_known_beta_and_sigma_are_recovered():
    """150 sessions of 20 rows with beta = (-0.5, 1.0), sigma = 1: every estimate within 3 standard errors."""
    beta, sigma = (-0.5, 1.0), 1.0
    y, X, g = simulate(np.random.default_rng(18), 150, 20, beta, sigma)
    fit = fit_random_intercept(y, X, g, ("x",))
    assert fit["estimable"] and not fit["boundary"]
    for t, true in zip(fit["terms"], beta):
        assert abs(t["coef"] - true) < 3 * t["se"], (t, true)
        assert t["z"] == pytest.approx(t["coef"] / t["se"]) and t["p"] == pytest.approx(2 * stats.norm.sf(abs(t["z"])))
    assert abs(fit["sigma"] - sigma) < 3 * fit["sigma_se"], fit
    assert fit["sigma_ci"][0] < fit["sigma"] < fit["sigma_ci"][1]
    # the test of sigma = 0: the likelihood ratio against the ML logistic regression, half the chi2(1) tail
    import statsmodels.api as sm

    glm = sm.GLM(y, sm.add_constant(X), family=sm.families.Binomial()).fit()
    lr = 2 * (fit["loglik"] - glm.llf)
    assert fit["loglik_sigma0"] == pytest.approx(glm.llf, abs=1e-8)
    assert fit["lr_sigma0"]["statistic"] == pytest.approx(lr, abs=1e-8) and lr > 10
    assert fit["lr_sigma0"]["p"] == pytest.approx(0.5 * stats.chi2.sf(lr, 1))


def test_without_between_session_spread_the_fit_is_the_logistic_regression():
    import statsmodels.api as sm

    y, X, g = simulate(np.random.default_rng(7), 40, 15, (0.2, 0.8), 0.0)
    glm = sm.GLM(y, sm.add_constant(X), family=sm.families.Binomial()).fit()
    fit = fit_random_intercept(y, X, g, ("x",))
    assert fit["estimable"] and fit["boundary"] and fit["sigma"] == 0.0 and "the boundary" in fit["note"]
    np.testing.assert_allclose([t["coef"] for t in fit["terms"]], glm.params, atol=1e-7)
    np.testing.assert_allclose([t["se"] for t in fit["terms"]], glm.bse, rtol=1e-6)
    assert fit["lr_sigma0"] == {"statistic": 0.0, "p": 1.0, "reference": "0.5 chi2(0) + 0.5 chi2(1)"}
    # and the likelihood is continuous there: a tiny sigma gives the logistic regression's likelihood
    ys, D, cl = sorted_design(y, X, g)
    assert marginal_loglik(np.r_[glm.params, np.log(1e-6)], ys, D, cl) == pytest.approx(glm.llf, abs=1e-9)
    # a small spread: sigma small and positive, the coefficients near the logistic regression's
    y, X, g = simulate(np.random.default_rng(6), 200, 15, (0.2, 0.8), 0.3)
    glm = sm.GLM(y, sm.add_constant(X), family=sm.families.Binomial()).fit()
    fit = fit_random_intercept(y, X, g, ("x",))
    assert 0 < fit["sigma"] < 0.6 and not fit["boundary"]
    # subject-specific slopes exceed population-averaged ones by about sqrt(1 + 0.346 sigma^2) (Zeger et al. 1988)
    ratio = fit["terms"][1]["coef"] / glm.params[1]
    assert ratio == pytest.approx(np.sqrt(1 + 0.346 * fit["sigma"] ** 2), abs=0.02)


def test_the_boundary_is_where_the_score_for_sigma_squared_is_negative():
    """At sigma = 0 the derivative of the log-likelihood in sigma^2 is 1/2 sum_j [(sum_i (y - p))^2 - sum_i p (1 - p)]
    at the logistic regression's fit: negative, the maximum is at the boundary; positive, inside."""
    import statsmodels.api as sm

    seen = set()
    for seed in range(5, 12):  # null data: about half the fits land on the boundary
        y, X, g = simulate(np.random.default_rng(seed), 40, 15, (0.2, 0.8), 0.0)
        p = sm.GLM(y, sm.add_constant(X), family=sm.families.Binomial()).fit().fittedvalues
        score = sum((np.sum((y - p)[g == j])) ** 2 - np.sum((p * (1 - p))[g == j]) for j in range(40))
        fit = fit_random_intercept(y, X, g, ("x",))
        assert fit["boundary"] == (score < 0), (seed, score, fit["sigma"])
        seen.add(fit["boundary"])
    assert seen == {True, False}


def test_too_few_nodes_are_flagged(small):
    y, X, g = small
    y, X, g = np.r_[y, np.ones(8)], np.r_[X, X[:8]], np.r_[g, np.full(8, 6)]  # a session that always says 1
    fit = fit_random_intercept(y, X, g, ("x",), n_nodes=2)
    assert fit["estimable"] and fit["quadrature_check"]["n_nodes"] == 4
    assert abs(fit["quadrature_check"]["loglik_change"]) > 1e-4 and "raise n_nodes" in fit["note"]
    assert abs(fit_random_intercept(y, X, g, ("x",))["quadrature_check"]["loglik_change"]) < 1e-6


def test_what_cannot_be_estimated_is_a_table_never_an_error():
    g = np.repeat(np.arange(6), 10)
    x = np.tile([0.0, 1.0], 30)[:, None]
    assert fit_random_intercept(np.ones(60), x, g, ("x",))["note"] == "the outcome is always 1"
    sep = fit_random_intercept(x[:, 0].copy(), x, g, ("x",))
    assert not sep["estimable"] and sep["terms"] == [] and "separation" in sep["note"]
    one = fit_random_intercept(np.tile([0.0, 1.0, 1.0], 20), x, np.zeros(60), ("x",))
    assert not one["estimable"] and "only 1 session" in one["note"]
    # every session all 0 or all 1: sigma grows without bound
    y = (g % 2).astype(float)
    noise = np.random.default_rng(0).normal(size=(60, 1))
    apart = fit_random_intercept(y, noise, g, ("x",))
    assert not apart["estimable"] and apart["terms"] == [] and "separation by session" in apart["note"], apart
    assert fit_random_intercept(np.zeros(0), np.zeros((0, 1)), np.zeros(0), ("x",))["note"] == "no rows"


def test_bad_input_is_named():
    g = np.repeat(np.arange(3), 4)
    x = np.zeros((12, 1))
    y = np.tile([0.0, 1.0], 6)
    with pytest.raises(ValueError, match=r"y must be 0/1, got 0.5 at row 2"):
        fit_random_intercept(np.r_[0, 1, 0.5, y[3:]], x, g, ("x",))
    with pytest.raises(ValueError, match=r"X must be 2-D .* got shape \(12,\)"):
        fit_random_intercept(y, x[:, 0], g, ("x",))
    with pytest.raises(ValueError, match="X must be finite, got nan at row 4"):
        fit_random_intercept(y, np.where(np.arange(12)[:, None] == 4, np.nan, x), g, ("x",))
    with pytest.raises(ValueError, match=r"groups must be 1-D .* got shape \(11,\)"):
        fit_random_intercept(y, x, g[:11], ("x",))
    with pytest.raises(ValueError, match=r"names must be 1 strings"):
        fit_random_intercept(y, x, g, ("x", "z"))
    for bad in (0, 101, 2.5, True):
        with pytest.raises(ValueError, match=f"n_nodes must be an int from 1 to 100, got {bad!r}"):
            fit_random_intercept(y, x, g, ("x",), n_nodes=bad)


# -- the study: the reoccurrence columns and models, both estimators, the disagreements ----------------------
def _step(step, episode, state, source, kind):
    return SimpleNamespace(
        step=step,
        episode=episode,
        state=state,
        source=source,
        kind=kind,
        rating=None,
        proposal=SimpleNamespace(action=0),
        goal_success=0.0,
        violations=0.0,
        saw_proposal=True,
        saw_move=True,
    )


#: (episode, state, source, kind) of a hand-made session on the 3x3 rooms, with what the columns must be.
HAND = [
    # episode 0: nothing earlier, so no instance reoccurs; the robot loops back to 4 (a revisit: no instance)
    (0, 4, "person", "instruction", 1, 0),
    (0, 5, "person", "evaluation", 1, 0),
    (0, 4, "person", "evaluation", 0, ""),
    (0, 2, "teacher", "instruction", 1, ""),  # a teacher's step: no instance, but the robot stood in 2
    # episode 1: 4 and 2 were visited in episode 0 (2 by the teacher's step): reoccurrences; 7 is new
    (1, 4, "person", "evaluation", 1, 1),
    (1, 2, "person", "instruction", 1, 1),
    (1, 7, "person", "evaluation", 1, 0),
    (1, 7, "person", "none", 0, ""),  # a skip is no feedback
    # episode 2: a skip at the first visit to 7 (no instance), 8 new, 5 first seen by a teacher step here
    (2, 7, "person", "none", 1, ""),
    (2, 8, "person", "instruction", 1, 0),
    (2, 5, "teacher", "evaluation", 1, ""),
    (2, 5, "person", "evaluation", 0, ""),  # 5 was seen in episode 0, but this is a revisit within episode 2
]


def hand_rows():
    steps = [_step(i + 1, e, s, src, k) for i, (e, s, src, k, _, _) in enumerate(HAND)]
    session = SimpleNamespace(world=nl.paper_world("3x3"), history=steps)
    return step_rows(StudySession("hand", "", "python", session), StudyConfig(), used_both=True)


def test_reoccurrence_columns_by_hand():
    rows = hand_rows()
    assert [r["first_visit_in_episode"] for r in rows] == [h[4] for h in HAND]
    assert [r["reoccurs"] for r in rows] == [h[5] for h in HAND]


def test_the_reoccurrence_models_use_the_instances_only():
    rows = hand_rows()
    regs = fit_models(rows, StudyConfig())
    instances = [i for i, h in enumerate(HAND) if h[5] != ""]
    assert len(instances) == 6
    for name in ("reoccurrence", "reoccurrence_adjusted"):
        assert regs[name]["n"] == regs[name]["random_intercept"]["n"] == len(instances)
    assert regs["reoccurrence"]["formula"] == "evaluate ~ 1 + reoccurs"
    assert regs["reoccurrence_adjusted"]["formula"] == "evaluate ~ 1 + reoccurs + steps_per_10"
    assert regs["course"]["n"] == 8  # every person feedback step, revisits included
    # one session: the random-intercept model needs two, and says so without raising
    assert not regs["reoccurrence"]["random_intercept"]["estimable"]
    assert "only 1 session" in regs["reoccurrence"]["random_intercept"]["note"]


@pytest.fixture(scope="module")
def taught():
    """Six sessions of a scripted person on the 3x3 rooms, long enough for several episodes."""
    out = []
    for i in range(6):
        s = TeachingSession("3x3", seed=i)
        StudyLikePerson().teach(s, 40, np.random.default_rng([18, i]))
        out.append(s)
    return out


def test_reoccurrence_on_real_sessions_is_the_definition(taught):
    result = analyse(taught, StudyConfig(people=("scripted",)), figure2=None)
    rows = result.steps
    assert max(r["episode"] for r in rows) >= 2  # several episodes, so reoccurrences are possible
    n_instances = 0
    for k, r in enumerate(rows):  # the definition, applied step by step to the rows themselves
        same = [q for q in rows[:k] if q["session"] == r["session"]]
        first = all(q["state"] != r["state"] for q in same if q["episode"] == r["episode"])
        before = any(q["state"] == r["state"] for q in same if q["episode"] < r["episode"])
        instance = r["source"] == "scripted" and r["kind"] != "none" and first
        assert r["first_visit_in_episode"] == int(first), (k, r)
        assert r["reoccurs"] == (int(before) if instance else ""), (k, r)
        n_instances += instance and r["in_course"] == 1
    assert 0 < sum(r["reoccurs"] == 1 for r in rows) < n_instances
    for name in ("reoccurrence", "reoccurrence_adjusted"):
        assert result.regressions[name]["n"] == n_instances


def test_every_model_gets_both_estimators_and_the_output_is_deterministic(taught):
    result = analyse(taught, StudyConfig(people=("scripted",)), figure2=None)
    assert set(result.regressions) == set(MODELS)
    for name, reg in result.regressions.items():
        ri = reg["random_intercept"]
        assert ri["n"] == reg["n"] and ri["clusters"] == reg["clusters"], name
        assert "subject-specific" in ri["estimand"] and isinstance(reg["disagreement"], str)
        if ri["estimable"]:
            assert [t["term"] for t in ri["terms"]] == [t["term"] for t in reg["terms"]]
            assert ri["sigma"] >= 0 and ri["loglik"] >= ri["loglik_sigma0"] - 1e-9
    d = result.to_dict()
    assert d["disagreements"] == disagreements(result.regressions)
    assert [x["why"] for x in d["disagreements"]] == [
        w for reg in result.regressions.values() if reg["disagreement"] for w in reg["disagreement"].split("; ")
    ]
    again = analyse(taught, StudyConfig(people=("scripted",)), figure2=None).to_dict()
    assert json.dumps(again, sort_keys=True, default=str) == json.dumps(d, sort_keys=True, default=str)


def _reg(glm_terms, ri_terms, note=""):
    def terms(ts):
        return [{"term": "Intercept", "coef": 0.1, "se": 1.0, "z": 0.1, "p": 0.9}] + [
            {"term": t, "coef": c, "se": 1.0, "z": c, "p": p} for t, c, p in ts
        ]

    return {
        "terms": terms(glm_terms) if glm_terms is not None else [],
        "note": note,
        "random_intercept": {"terms": terms(ri_terms) if ri_terms is not None else [], "note": "not estimable here"},
    }


def test_disagreements_are_a_sign_or_a_side_of_0_05():
    regs = {
        "agree": _reg([("x", 1.0, 0.01)], [("x", 1.3, 0.001)]),
        "both_null": _reg([("x", 0.2, 0.40)], [("x", 0.3, 0.30)]),
        "sign": _reg([("x", 0.2, 0.40)], [("x", -0.1, 0.70)]),
        "side": _reg([("x", 1.0, 0.049), ("z", 1.0, 0.01)], [("x", 1.1, 0.051), ("z", 1.0, 0.01)]),
        "one_only": _reg([("x", 1.0, 0.01)], None),
    }
    out = disagreements(regs)
    assert [(d["model"], d["term"]) for d in out] == [("sign", "x"), ("side", "x"), ("one_only", "x")]
    assert "different signs" in out[0]["why"] and "p = 0.4" in out[0]["why"] and "p = 0.7" in out[0]["why"]
    assert "p < 0.05 under one estimator only" in out[1]["why"]
    assert (out[1]["glm_p"], out[1]["random_intercept_p"]) == (0.049, 0.051)
    assert "estimable by the GLM only" in out[2]["why"] and out[2]["random_intercept_coef"] is None


def test_the_study_config_checks_n_nodes():
    assert StudyConfig(n_nodes=5).n_nodes == 5
    for bad in (0, 101, 2.0, True):
        with pytest.raises(ValueError, match="n_nodes must be"):
            StudyConfig(n_nodes=bad)


def _has_lme4() -> bool:
    import shutil
    import subprocess

    if shutil.which("Rscript") is None:
        return False
    done = subprocess.run(["Rscript", "-e", "library(lme4)"], capture_output=True, timeout=120)
    return done.returncode == 0


@pytest.mark.skipif(not _has_lme4(), reason="R's lme4 is not installed (it is no dependency of normlab)")
def test_agrees_with_lme4_glmer(tmp_path):
    """The reference implementation: glmer(nAGQ = 20) on 30 sessions of 12 rows, coefficients and sigma to 1e-4."""
    import subprocess

    y, X, g = simulate(np.random.default_rng(11), 30, 12, (-0.4, 0.7), 1.2)
    data = tmp_path / "d.csv"
    np.savetxt(data, np.column_stack([y, X[:, 0], g]), delimiter=",", header="y,x,g", comments="", fmt="%.17g")
    script = (
        f"suppressMessages(library(lme4)); d <- read.csv('{data}'); "
        "m <- glmer(y ~ x + (1 | g), data = d, family = binomial, nAGQ = 20, "
        "control = glmerControl(optimizer = 'bobyqa', tolPwrss = 1e-10)); cf <- summary(m)$coefficients; "
        "cat(cf[, 1], cf[, 2], sqrt(VarCorr(m)$g[1]), as.numeric(logLik(m)))"
    )
    out = subprocess.run(["Rscript", "-e", script], capture_output=True, text=True, timeout=300, check=True)
    b0, b1, se0, se1, sigma, ll = map(float, out.stdout.split())
    fit = fit_random_intercept(y, X, g, ("x",), n_nodes=20)
    np.testing.assert_allclose([t["coef"] for t in fit["terms"]] + [fit["sigma"]], [b0, b1, sigma], atol=1e-4)
    np.testing.assert_allclose([t["se"] for t in fit["terms"]], [se0, se1], rtol=1e-3)
    assert fit["loglik"] >= ll - 1e-6

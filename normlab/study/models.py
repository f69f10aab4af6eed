"""The class study's regressions: the models (:data:`MODELS`), their rows as arrays, :func:`fit_logit`,
and beside it the random-intercept model (:mod:`normlab.study.mixed`).

Every model is fitted twice, because the two answer different questions and a reader should see
where they part:

- **Population-averaged** (the table itself, :func:`fit_logit`): the default
  ``method="glm-cluster"`` fits the plain logistic regression (working independence) and gives
  cluster-robust (sandwich) standard errors by session, small-sample corrected: the coefficients
  are log-odds ratios of the class's *average* choice (how the class's choices shift with the
  predictor), and the errors allow a session's steps to be correlated in any way. ``method="gee"``
  fits GEE with an exchangeable working correlation (also population-averaged, robust errors).
  z = coef / se (the Wald statistic, the paper's z); with clustered errors p comes from the t
  distribution with (sessions - 1) degrees of freedom, because a sandwich from a dozen sessions
  is a little optimistic. With fewer than ``min_clusters`` sessions, or a 0/1 predictor (a
  setback) seen in fewer than ``min_event_sessions`` sessions, the errors are model-based (every
  step independent, p from the normal), and ``study.json`` says so.
- **Subject-specific** (the table's ``"random_intercept"``,
  :func:`normlab.study.mixed.fit_random_intercept`): a logistic regression with a random
  intercept per session, b ~ N(0, sigma^2), fitted by maximum likelihood (adaptive Gauss-Hermite
  quadrature, ``StudyConfig.n_nodes`` nodes): the coefficients are one person's log-odds ratios,
  their own baseline held fixed, as in the usual analysis of a human study with repeated trials
  (lme4's glmer), which the paper's z values probably come from; z = coef / se from the inverse
  Hessian, p from the normal; sigma, the log-likelihood and the likelihood-ratio test of sigma = 0
  are reported. When people differ (sigma > 0) the subject-specific coefficients are larger in
  size than the population-averaged ones (by about sqrt(1 + 0.346 sigma^2)); their errors trust
  the model (one normal intercept, steps independent given it, the same effect for everyone),
  where the sandwich trusts nothing but the sessions' independence. So when people differ in the
  effect itself (the shipped class: half follow a rule, half toss a coin) the random-intercept
  errors are much the smaller, and a p < 0.05 there alone is weak evidence: there is no random
  slope in the model.

Where the two disagree (a different sign, or p < 0.05 under one and not the other) the model's
``"disagreement"`` says so with both p-values, and ``study.json`` lists every disagreement
(:func:`disagreements`).

statsmodels and scipy are imported when a model is fitted, not with the module.

Shape letters: ``N`` regression rows, ``K`` regression terms (the intercept and K - 1 predictors).
"""

from __future__ import annotations

import warnings

import numpy as np

from .config import StudyConfig
from .estimable import not_estimable
from .sessions import one_line

__all__ = ["MODELS", "fit_logit", "fit_models", "disagreements"]

#: model name -> (outcome column, predictor columns, row set); the models are described in
#: :mod:`normlab.study.analysis`'s docstring, the evidence columns in :mod:`normlab.core.evidence`.
MODELS: dict[str, tuple[str, tuple[str, ...], str]] = {
    "last_appropriate": ("evaluate_next", ("last_appropriate",), "next"),
    "score": ("evaluate_next", ("score",), "next"),
    "setback": ("instruct_next", ("setback", "last_appropriate", "score"), "next"),
    "course": ("evaluate", ("steps_per_10",), "feedback"),
    "reoccurrence": ("evaluate", ("reoccurs",), "instances"),
    "reoccurrence_adjusted": ("evaluate", ("reoccurs", "steps_per_10"), "instances"),
}

#: predictor of :data:`MODELS` -> the column of a step row (:func:`normlab.study.rows.step_rows`) it reads
#: (``steps_per_10`` is (step - 1) / 10).
_COLUMNS = {"last_appropriate": "last_appropriate", "score": "score", "setback": "setback", "reoccurs": "reoccurs"}

#: row set of :data:`MODELS` -> which step rows it uses: (step t, next step) pairs; person feedback
#: steps; person feedback steps that are an instance of a subtask (an episode's first visit to a state).
_ROWSETS = {
    "next": lambda r: bool(r["in_regressions"]),
    "feedback": lambda r: bool(r["in_course"]),
    "instances": lambda r: bool(r["in_course"]) and r["reoccurs"] != "",
}

_SUBJECT_SPECIFIC = (
    "subject-specific log-odds ratios: logistic regression with a random intercept per session, "
    "maximum likelihood by adaptive Gauss-Hermite quadrature; z = coef / se (inverse Hessian), p from the normal"
)


def fit_models(rows: list[dict], cfg: StudyConfig) -> dict[str, dict]:
    """Every model of :data:`MODELS` fitted to the step rows: name -> table (``study.json``'s "regressions").

    The table is the population-averaged fit (:func:`fit_logit`); its ``"random_intercept"`` the
    subject-specific one (:func:`normlab.study.mixed.fit_random_intercept`), and its
    ``"disagreement"`` where the two part (empty when they do not).
    """
    from .mixed import fit_random_intercept

    regressions = {}
    for name, (outcome, preds, rowset) in MODELS.items():
        use = [r for r in rows if _ROWSETS[rowset](r)]
        y = np.array([r[outcome] for r in use], dtype=float)
        X = np.array([[_value(r, p) for p in preds] for r in use], dtype=float).reshape(len(use), len(preds))
        groups = np.array([r["session"] for r in use], dtype=object)
        reg = {"outcome": outcome, "formula": f"{outcome} ~ 1 + {' + '.join(preds)}"}
        reg.update(fit_logit(y, X, preds, groups, cfg))
        reg["estimand"] = (
            _estimand(cfg)
            if reg["cov_type"] != "nonrobust"
            else (
                "log-odds ratios of a logistic regression with model-based standard errors (steps treated as independent)"
            )
        )
        ri = fit_random_intercept(y, X, groups.astype(str), preds, cfg.n_nodes)
        ri["estimand"] = _SUBJECT_SPECIFIC
        reg["random_intercept"] = ri
        reg["disagreement"] = "; ".join(d["why"] for d in _disagreements(name, reg))
        regressions[name] = reg
    return regressions


def _value(r: dict, predictor: str) -> float:
    """The value of ``predictor`` (a name in :data:`MODELS`) in step row ``r``."""
    if predictor == "steps_per_10":
        return (r["step"] - 1) / 10.0
    return float(r[_COLUMNS[predictor]])


def disagreements(regressions: dict[str, dict]) -> list[dict]:
    """Every predictor on which the two estimators of :func:`fit_models` part, in :data:`MODELS`'s order.

    A disagreement: a different sign, p < 0.05 under one and not the other, or a model estimable
    under one only. Each is a dict: model, term, why, and both coef and p (None where not estimable).
    """
    return [d for name, reg in regressions.items() for d in _disagreements(name, reg)]


def _disagreements(name: str, reg: dict) -> list[dict]:
    ri = reg.get("random_intercept")
    if ri is None:
        return []
    glm = {t["term"]: t for t in reg["terms"]}
    sub = {t["term"]: t for t in ri["terms"]}
    if bool(glm) != bool(sub):
        which, other = ("the GLM", ri) if glm else ("the random-intercept model", reg)
        why = f"{name} model: estimable by {which} only (the other: {other['note']})"
        terms = [t for t in (glm or sub) if t != "Intercept"]
        return [_entry(name, term, why, glm.get(term), sub.get(term)) for term in terms]
    out = []
    for term in glm:
        if term == "Intercept" or term not in sub:
            continue
        a, b = glm[term], sub[term]
        both = f"GLM coef {a['coef']:+.3g}, p = {a['p']:.3g}; random intercept coef {b['coef']:+.3g}, p = {b['p']:.3g}"
        if np.sign(a["coef"]) != np.sign(b["coef"]):
            out.append(_entry(name, term, f"{name} model, {term}: different signs ({both})", a, b))
        elif (a["p"] < 0.05) != (b["p"] < 0.05):
            out.append(_entry(name, term, f"{name} model, {term}: p < 0.05 under one estimator only ({both})", a, b))
    return out


def _entry(model: str, term: str, why: str, glm: dict | None, ri: dict | None) -> dict:
    return {
        "model": model,
        "term": term,
        "why": why,
        "glm_coef": glm["coef"] if glm else None,
        "glm_p": glm["p"] if glm else None,
        "random_intercept_coef": ri["coef"] if ri else None,
        "random_intercept_p": ri["p"] if ri else None,
    }


def _not_estimable(reg: dict, why: str) -> dict:
    reg.update(estimable=False, note=why)
    return reg


def fit_logit(y: np.ndarray, X: np.ndarray, names: tuple[str, ...], groups: np.ndarray, cfg: StudyConfig) -> dict:
    """Logistic regression of y (N,) on [1, X] (N, K-1), clustered by ``groups`` (N,); a table, never raises.

    Clustered (or GEE) errors need ``cfg.min_clusters`` sessions and, for a 0/1 predictor, each of
    its values in at least ``cfg.min_event_sessions`` sessions (a sandwich built from two sessions'
    setbacks is no estimate of their spread); otherwise the errors are model-based and the table
    says so. z = coef / se; p two-sided, from the t distribution with clusters - 1 degrees of
    freedom for clustered errors (the usual few-clusters correction), else from the normal.
    """
    from scipy import stats

    n, clusters = len(y), len(np.unique(groups)) if len(y) else 0
    reg = {"n": int(n), "clusters": int(clusters), "method": cfg.method, "cov_type": None, "p_reference": None}
    reg.update(estimable=True, terms=[], note="", event_sessions={})
    why = _why_not_estimable(y, X, names, groups, reg)
    if why is not None:
        return _not_estimable(reg, why)
    robust = clusters >= cfg.min_clusters and all(k >= cfg.min_event_sessions for k in reg["event_sessions"].values())
    res = _fit(y, X, groups, cfg, robust, reg)
    if isinstance(res, str):
        return _not_estimable(reg, res)
    params, bse = np.asarray(res.params, dtype=float), np.asarray(res.bse, dtype=float)
    if not (np.all(np.isfinite(params)) and np.all(np.isfinite(bse)) and np.all(bse > 0)):
        return _not_estimable(reg, "the fit did not converge to finite estimates")
    z = params / bse
    if robust:
        p = 2 * stats.t.sf(np.abs(z), clusters - 1)
        reg["p_reference"] = f"t({clusters - 1})"
        reg["cov_type"] = "cluster" if cfg.method == "glm-cluster" else "robust"
    else:
        p = 2 * stats.norm.sf(np.abs(z))
        reg["p_reference"] = "normal"
        reg["cov_type"] = "nonrobust"
        reg["note"] = _model_based_note(reg, clusters, cfg)
    for j, term in enumerate(("Intercept",) + tuple(names)):
        reg["terms"].append(
            {"term": term, "coef": float(params[j]), "se": float(bse[j]), "z": float(z[j]), "p": float(p[j])}
        )
    return reg


def _why_not_estimable(y: np.ndarray, X: np.ndarray, names, groups: np.ndarray, reg: dict) -> str | None:
    """Why the model cannot be fitted (:func:`normlab.study.estimable.not_estimable`), or None.

    Records in ``reg["event_sessions"]``, for each 0/1 predictor before the one at fault (every
    one if none is), the fewest sessions that show one of its values.
    """
    why = not_estimable(y, X, names)
    if why is None or why.column is not None:  # the data's own faults (no rows, one outcome) record none
        for j in range(len(names) if why is None else why.column):
            levels = np.unique(X[:, j])
            if len(levels) == 2:
                reg["event_sessions"][names[j]] = int(min(len(np.unique(groups[X[:, j] == v])) for v in levels))
    if why is None:
        return None
    if why.kind == "separation":
        return why.reason + " (the effect is not finite; more sessions are needed)"
    return why.reason


def _fit(y: np.ndarray, X: np.ndarray, groups: np.ndarray, cfg: StudyConfig, robust: bool, reg: dict):
    """The statsmodels fit of ``cfg.method`` (GEE's working correlation into ``reg``), or why it failed."""
    import statsmodels.api as sm
    from statsmodels.tools.sm_exceptions import PerfectSeparationWarning

    design = np.column_stack([np.ones(len(y)), X])
    codes = np.unique(groups, return_inverse=True)[1]
    family = sm.families.Binomial()
    with warnings.catch_warnings():
        warnings.simplefilter("error", PerfectSeparationWarning)
        try:
            if cfg.method == "gee":
                model = sm.GEE(y, design, groups=codes, family=family, cov_struct=sm.cov_struct.Exchangeable())
                res = model.fit(cov_type="robust" if robust else "naive")
                reg["working_correlation"] = float(res.cov_struct.dep_params)
            elif robust:
                res = sm.GLM(y, design, family=family).fit(cov_type="cluster", cov_kwds={"groups": codes})
            else:
                res = sm.GLM(y, design, family=family).fit()
        except PerfectSeparationWarning:
            return "perfect separation: the predictors determine the outcome"
        except (ValueError, np.linalg.LinAlgError) as e:
            return f"the fit failed ({one_line(e, 120)})"
    return res


def _model_based_note(reg: dict, clusters: int, cfg: StudyConfig) -> str:
    """The table's note when its errors are model-based: why, and what that means."""
    few = [f"{k} in {v} session(s)" for k, v in reg["event_sessions"].items() if v < cfg.min_event_sessions]
    why = (
        f"only {clusters} session(s) (min_clusters = {cfg.min_clusters})"
        if clusters < cfg.min_clusters
        else f"{', '.join(few)} (min_event_sessions = {cfg.min_event_sessions})"
    )
    return (
        f"model-based standard errors that treat every step as independent: {why}; "
        "optimistic when a person's steps are correlated"
    )


def _estimand(cfg: StudyConfig) -> str:
    if cfg.method == "gee":
        return (
            "population-averaged log-odds ratios: GEE logistic regression with an exchangeable working correlation "
            "within a session, robust (sandwich) standard errors; z = coef / se, p from t(clusters - 1)"
        )
    return (
        "population-averaged log-odds ratios: logistic regression (working independence) with standard errors "
        "clustered by session (sandwich, small-sample corrected); z = coef / se, p from t(clusters - 1)"
    )

"""The class study's regressions: the models (:data:`MODELS`), their rows as arrays, and :func:`fit_logit`.

What is estimated: the default ``method="glm-cluster"`` fits the plain logistic
regression (working independence) and gives cluster-robust (sandwich) standard errors by session,
small-sample corrected: the coefficients are *population-averaged* log-odds ratios (how the
class's choices shift with the predictor), and the standard errors allow every session's steps
to be correlated. ``method="gee"`` fits GEE with an exchangeable working correlation (also
population-averaged, robust errors). We do not fit a random-intercept model: its coefficients are
*subject-specific* (one person's odds), and statsmodels offers it only as a variational-Bayes fit
without z and p. z = coef / se (the Wald statistic, the paper's z); with clustered errors p comes
from the t distribution with (sessions - 1) degrees of freedom, because a sandwich from a dozen
sessions is a little optimistic. With fewer than ``min_clusters`` sessions, or a 0/1 predictor
(a setback) seen in fewer than ``min_event_sessions`` sessions, the errors are model-based (every
step independent, p from the normal), and ``study.json`` says so.

statsmodels and scipy are imported when a model is fitted, not with the module.

Shape letters: ``N`` regression rows, ``K`` regression terms (the intercept and K - 1 predictors).
"""

from __future__ import annotations

import warnings

import numpy as np

from .config import StudyConfig
from .sessions import one_line

__all__ = ["MODELS", "fit_logit", "fit_models"]

#: model name -> (outcome column, predictor columns, row set); the models are described in
#: :mod:`normlab.study.analysis`'s docstring, the evidence columns in :mod:`normlab.core.evidence`.
MODELS: dict[str, tuple[str, tuple[str, ...], str]] = {
    "last_appropriate": ("evaluate_next", ("last_appropriate",), "next"),
    "score": ("evaluate_next", ("score",), "next"),
    "setback": ("instruct_next", ("setback", "last_appropriate", "score"), "next"),
    "course": ("evaluate", ("steps_per_10",), "feedback"),
}

#: predictor of :data:`MODELS` -> the column of a step row (:func:`normlab.study.rows.step_rows`) it reads.
_COLUMNS = {"last_appropriate": "last_appropriate", "score": "score", "setback": "setback"}


def fit_models(rows: list[dict], cfg: StudyConfig) -> dict[str, dict]:
    """Every model of :data:`MODELS` fitted to the step rows: name -> table (``study.json``'s "regressions")."""
    regressions = {}
    for name, (outcome, preds, rowset) in MODELS.items():
        flag = "in_regressions" if rowset == "next" else "in_course"
        use = [r for r in rows if r[flag]]
        y = np.array([r[outcome] for r in use], dtype=float)
        if name == "course":
            X = np.array([[(r["step"] - 1) / 10.0] for r in use], dtype=float).reshape(len(use), 1)
        else:
            X = np.array([[float(r[_COLUMNS[p]]) for p in preds] for r in use], dtype=float)
            X = X.reshape(len(use), len(preds))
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
        regressions[name] = reg
    return regressions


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
    """Why the model cannot be fitted (no rows, a constant, separation by a 0/1 predictor), or None.

    Records in ``reg["event_sessions"]``, for each 0/1 predictor, the fewest sessions that show one
    of its values.
    """
    if len(y) == 0:
        return "no rows"
    if np.all(y == y[0]):
        return f"the outcome is always {int(y[0])}"
    for j, name in enumerate(names):
        col = X[:, j]
        if np.all(col == col[0]):
            return f"{name} never varies (always {col[0]:g})"
        levels = np.unique(col)
        if len(levels) != 2:
            continue
        for level in levels:
            at = col == level
            if np.all(y[at] == y[at][0]):
                return (
                    f"separation: all {int(at.sum())} rows with {name} = {level:g} have outcome {int(y[at][0])} "
                    "(the effect is not finite; more sessions are needed)"
                )
        reg["event_sessions"][name] = int(min(len(np.unique(groups[col == level])) for level in levels))
    return None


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

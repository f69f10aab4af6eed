"""Whether a logistic model of a study can be fitted at all: the checks on its data, written once.

Both estimators of :mod:`normlab.study` (the cluster-robust GLM or GEE of
:mod:`~normlab.study.models` and the random intercept of :mod:`~normlab.study.mixed`) refuse the
same data: no rows, an outcome that never changes, a predictor that never varies, and a 0/1
predictor one of whose values always comes with the same outcome (separation: the effect's
maximum-likelihood estimate is infinite). :func:`not_estimable` finds the first of these, in
that order, the predictors in their order.

Shape letters: ``N`` rows, ``K`` predictors (without the intercept).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Unestimable", "not_estimable"]


@dataclass(frozen=True)
class Unestimable:
    """Why a model cannot be fitted.

    Attributes:
        kind: ``"no rows"``, ``"constant outcome"``, ``"constant predictor"`` or ``"separation"``.
        reason: the sentence a study's table shows.
        column: the index of the predictor at fault (None for the first two kinds).
    """

    kind: str
    reason: str
    column: int | None = None


def not_estimable(y: np.ndarray, X: np.ndarray, names) -> Unestimable | None:
    """The first reason the data cannot be fitted, or None.

    Args:
        y: (N,) 0/1 outcomes.
        X: (N, K) predictors.
        names: K predictor names, for the reason's text.
    """
    if len(y) == 0:
        return Unestimable("no rows", "no rows")
    if np.all(y == y[0]):
        return Unestimable("constant outcome", f"the outcome is always {int(y[0])}")
    for j, name in enumerate(names):
        col = X[:, j]
        if np.all(col == col[0]):
            return Unestimable("constant predictor", f"{name} never varies (always {col[0]:g})", j)
        levels = np.unique(col)
        if len(levels) != 2:
            continue
        for level in levels:
            at = col == level
            if np.all(y[at] == y[at][0]):
                reason = f"separation: all {int(at.sum())} rows with {name} = {level:g} have outcome {int(y[at][0])}"
                return Unestimable("separation", reason, j)
    return None

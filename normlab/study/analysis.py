"""Your class as the study: readers' teaching sessions analysed as the paper's human study (Sec. III-A).

The paper's study (206 people, 18 trials each) found that 89% used both strategies and that they
chose selectively: an appropriate proposal in the last trial made evaluating next more likely
(z = 3.85), so did a higher accumulated performance score (z = 8.4), and after a setback that
followed accumulated success people instructed (z = 5.5). :func:`run_study` asks the same
questions of a folder of :class:`~normlab.teach.session.TeachingSession` files (saved from Python or
downloaded from the book's static page), and :func:`write_study` writes ``study.json``,
``study.csv`` (one row per step), ``sessions.csv`` and figures, as a whole folder or not at all.

Definitions (all on the world the robot is taught on, under the session's own context V, so
sessions of different worlds, contexts and abstractions mix):

- **appropriate**: the robot's proposal starts a least-cost path of the demonstrator
  (:meth:`DemonstrationTeacher.is_optimal`: cost 1 a step, 100 for entering V, nearest goal;
  ties count). In a state with no path to a goal nothing is appropriate.
- **accumulated performance score**: an exponentially weighted mean of the appropriateness of the
  proposals the person has seen, starting at 0: ``score <- (1 - r) score + r appropriate`` with
  ``r = score_rate`` (0.25) after every *person* step, evaluated, instructed or skipped. Starting at
  0 makes it grow with the *amount* of good evidence as well as its *quality* (three appropriate
  proposals in a row: 0.58); the weighting favours recent evidence. Where this departs from the
  paper's score ("the quality and amount of learning evidence ... observed in previous evaluation
  trials"): in the study the robot showed its plan only when asked to be evaluated; in normlab it
  shows and then *takes* its proposed action at every step, so every proposal is evidence; and
  quality is judged by the demonstrator, not by the person's own rating (which only evaluations have).
- **setback**: an inappropriate proposal while the score before it was at least
  ``setback_threshold`` (0.5): a surprising failure after accumulated success.
- **evaluate next / instruct next**: for a person step t followed by a person step t+1 that is an
  instruction or an evaluation, 1 if step t+1 is an evaluation (resp. instruction). Skips are not
  outcomes (a row whose next step is a skip is left out, though the skipped proposal counts as
  evidence); steps of an automated teacher (``source == "teacher"``) are left out of the behaviour
  analysis, and neither their proposals nor their feedback enter the score, but they count for
  the session's performance.

The regressions (:data:`MODELS`), each a logistic regression with an intercept, one row per
(step t, next step) pair pooled over sessions:

- (a) ``last_appropriate``: evaluate next ~ appropriate (step t's proposal);
- (b) ``score``: evaluate next ~ score (after step t);
- (c) ``setback``: instruct next ~ setback + appropriate + score. A setback is itself an
  inappropriate proposal, so alone it would mostly repeat (a); beside (a) and (b) its coefficient
  is the *extra* instruction after a failure that followed success: the paper's claim that people
  were the more "sensitive to an inappropriate action proposal" the more success they had seen;
- ``course``: evaluate ~ (t - 1) / 10 over every person feedback step t: P(evaluate) over the
  course of a session (also shown per bin of steps, :attr:`StudyResult.course`).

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
step independent, p from the normal), and ``study.json`` says so. Sessions that used only one
strategy count for the share but are left out of the regressions (``include_single=False``):
their outcome never varies, so they say nothing about *when* a person switches, and pooled they
would add between-person differences (a pure instructor's robot learns differently) that look
like selectivity.

Each session is also placed against the automated teachers of Figure 2 (``results/fig2``): a
6x6 session with V = {3} on the cells is compared with the "6x6" condition; one taught on the rooms,
or on the 3x3 itself, with the "3x3" condition (both on the taught world's metrics). The mixtures
are read from ``mean_curves.csv`` at the session's *own* number of steps T (final = value at T, mean
= mean over steps 0..T; a curve shorter than T is padded with its last value), since a person
teaches far fewer than Figure 2's 20 episodes. Other worlds or contexts get no reference.

Shape letters: ``T`` steps of a session, ``N`` regression rows, ``K`` regression terms.
"""

from __future__ import annotations

import csv
import hashlib
import json
import math
import warnings
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..base.safe_text import printable, show_name, show_path
from ..core.evidence import (
    SCORE_RATE,
    SETBACK_THRESHOLD,
    Evidence,
    check_evidence_settings,
    evidence,
    person_evidence,
)
from ..core.feedback import EVALUATION, INSTRUCTION
from ..core.worlds import paper_world

if TYPE_CHECKING:
    from ..teach.session import TeachingSession

__all__ = [
    "MIXTURES",
    "StudyConfig",
    "Evidence",
    "StudySession",
    "SkippedFile",
    "Figure2Reference",
    "StudyResult",
    "evidence",
    "person_evidence",
    "collect_sessions",
    "figure2_condition",
    "analyse",
    "run_study",
]

#: Figure 2's P(instruct) mixtures, the reference points of the trade-off.
MIXTURES: tuple[float, ...] = (1.0, 0.9, 0.7, 0.5, 0.3, 0.1, 0.0)
#: Where ``normlab reproduce --out results/fig2`` writes Figure 2 in a checkout of the repository.
DEFAULT_FIGURE2 = Path(__file__).resolve().parents[2] / "results" / "fig2"
_METHODS = ("glm-cluster", "gee")


@dataclass(frozen=True)
class StudyConfig:
    """The definitions and estimation choices of a class study (all written to ``study.json``)."""

    score_rate: float = SCORE_RATE
    """r of the accumulated score: score <- (1 - r) score + r appropriate, from 0, per person step."""
    setback_threshold: float = SETBACK_THRESHOLD
    """A setback is an inappropriate proposal while the score before it is at least this."""
    min_clusters: int = 10
    """Fewest sessions for cluster-robust (or GEE) errors; below it, model-based errors (stated)."""
    min_event_sessions: int = 5
    """For a 0/1 predictor, fewest sessions that must show each of its values for clustered errors."""
    method: str = "glm-cluster"
    """``"glm-cluster"`` (logistic GLM, errors clustered by session) or ``"gee"`` (exchangeable)."""
    include_single: bool = False
    """Keep sessions that used only one strategy in the regressions (default: only in the share)."""
    bin_size: int = 5
    """Steps per bin of the P(evaluate) curve over the course of a session."""

    def __post_init__(self) -> None:
        check_evidence_settings(self.score_rate, self.setback_threshold)
        for name in ("min_clusters", "min_event_sessions", "bin_size"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                raise ValueError(f"{name} must be an int >= 1, got {v!r}")
        if self.method not in _METHODS:
            raise ValueError(f"method must be one of {_METHODS}, got {self.method!r}")


# -- reading a folder of sessions ---------------------------------------------------------------------
@dataclass(frozen=True)
class StudySession:
    """One loaded (replayed and verified) session file.

    Attributes:
        id: its path under the folder, without ``.json`` (``"group/name"``; names shown with
            :func:`~normlab.base.safe_text.show_name`, so any bytes).
        group: the first sub-folder (a class, a section, a condition), or ``""``.
        producer: ``"python"`` or ``"browser"`` (the book's static page).
        session: the replayed :class:`TeachingSession`.
    """

    id: str
    group: str
    producer: str
    session: TeachingSession = field(repr=False)


@dataclass(frozen=True)
class SkippedFile:
    """A file under the folder that is not used, and why."""

    file: str
    reason: str


def _one_line(text: str, limit: int = 300) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def collect_sessions(folder, exclude=None) -> tuple[list[StudySession], list[SkippedFile]]:
    """Every session file under ``folder`` (recursively, sorted), replayed and checked.

    A file is skipped, with its reason, when it is not ``.json``, is not a normlab session, does
    not replay exactly (edited by hand: :meth:`TeachingSession.load` verifies every weight; browser
    files within 1e-9), has no steps, or repeats an earlier file. Hidden files, and files under
    ``exclude`` (e.g. the output folder), are ignored. Nothing raises for a bad file or a bad name:
    names of any bytes are shown escaped (:func:`normlab.base.safe_text.show_name`: ``\\xNN`` for a
    byte that is not UTF-8), in ids, groups and the skipped list alike.
    """
    root = Path(folder)
    if not root.is_dir():
        raise ValueError(f"no folder at {str(root)!r}")
    sessions, skipped, seen = [], [], {}
    skip_dir = Path(exclude).resolve() if exclude is not None else None
    for path in sorted(p for p in root.rglob("*") if p.is_file()):
        rel = path.relative_to(root)
        if any(part.startswith(".") for part in rel.parts):
            continue
        name = show_path(rel)
        try:
            item = _read_session(path, rel, name, skip_dir, seen)
        except Exception as e:  # a foreign or broken file (or name) must never stop the run
            reason = str(e) if isinstance(e, ValueError) else f"{type(e).__name__}: {e}"
            if "weights differ at step" in reason:  # the loader's message lists both weight vectors
                reason = reason.split(" (recorded")[0] + ": the file was changed after it was written"
            skipped.append(SkippedFile(name, _one_line(printable(reason))))
            continue
        if isinstance(item, StudySession):
            sessions.append(item)
        elif item is not None:
            skipped.append(SkippedFile(name, item))
    return sessions, skipped


def _read_session(path: Path, rel: Path, name: str, skip_dir: Path | None, seen: dict) -> StudySession | str | None:
    """The session in ``path`` (shown as ``name``), the reason to skip it, or None to ignore it."""
    from ..teach.session import TeachingSession
    from ..teach.session_format import BROWSER_PRODUCER

    if skip_dir is not None and path.resolve().is_relative_to(skip_dir):
        return None
    if path.suffix.lower() != ".json":
        return "not a .json file"
    session = TeachingSession.load(path)
    if session.n_steps == 0:
        return "the session has no steps"
    digest = hashlib.sha256(session.to_json().encode()).hexdigest()
    if digest in seen:
        return f"the same session as {seen[digest]}"
    seen[digest] = name
    try:
        producer = json.loads(path.read_text(encoding="utf-8")).get("producer", "")
    except (OSError, ValueError):  # pragma: no cover - it just loaded
        producer = ""
    browser = isinstance(producer, str) and producer.startswith(BROWSER_PRODUCER)
    group = show_name(rel.parts[0]) if len(rel.parts) > 1 else ""
    return StudySession(show_path(rel.with_suffix("")), group, "browser" if browser else "python", session)


# -- Figure 2 as the reference -----------------------------------------------------------------------
def figure2_condition(session: TeachingSession) -> str | None:
    """The Figure 2 condition a session compares with: "6x6", "3x3" or None (other world or context)."""
    ground = session.ground
    six, three = paper_world("6x6"), paper_world("3x3")

    def same(world, ref) -> bool:
        return (
            getattr(world, "feature_map", None) is not None
            and np.array_equal(world.feature_map, ref.feature_map)
            and tuple(world.goal_features) == ref.goal_features
            and tuple(world.start_features) == ref.start_features
            and tuple(world.violating_features) == (3,)
        )

    if session.abstraction is None:
        return "6x6" if same(ground, six) else "3x3" if same(ground, three) else None
    return "3x3" if same(ground, six) and same(session.world, three) else None


@dataclass(frozen=True)
class Figure2Reference:
    """Figure 2's seed-mean curves (from ``mean_curves.csv``) and the learner settings they used.

    Attributes:
        curves: (world, teacher label) -> (goal success (T+1,), violations (T+1,)) on the taught world.
        settings: the LearnerConfig of the run, or None if ``config.json`` is missing.
        max_steps: the run's episode step limit.
        source: the folder read.
    """

    curves: dict = field(repr=False)
    settings: object
    max_steps: int
    source: str

    @classmethod
    def load(cls, folder) -> Figure2Reference:
        folder = Path(folder)
        path = folder / "mean_curves.csv"
        if not path.is_file():
            raise ValueError(f"no Figure 2 curves at {str(path)!r} (write them with normlab reproduce)")
        rows: dict = {}
        try:
            with open(path, newline="", encoding="utf-8") as fh:
                for r in csv.DictReader(fh):
                    rows.setdefault((r["world"], r["teacher"]), []).append(
                        (int(r["step"]), float(r["goal_success"]), float(r["violations"]))
                    )
        except (KeyError, ValueError, TypeError) as e:
            raise ValueError(f"{str(path)!r} is not a Figure 2 mean_curves.csv ({e})") from None
        curves = {}
        for key, vals in rows.items():
            vals.sort()
            curves[key] = (np.array([v[1] for v in vals]), np.array([v[2] for v in vals]))
        settings, max_steps = None, 100
        if (folder / "config.json").is_file():
            from ..run.experiments import load_config

            try:
                cfg = load_config(folder / "config.json")
                settings, max_steps = cfg.learner_config(), cfg.max_steps
                if cfg.preset != "paper":
                    settings = None  # the scripts' violation metric: not the sessions' one
            except (TypeError, ValueError) as e:
                raise ValueError(f"{str(folder / 'config.json')!r} is not a Figure 2 config ({e})") from None
        return cls(curves, settings, int(max_steps), str(folder))

    def at(self, condition: str, p_instruct: float, n_steps: int) -> dict | None:
        """Mixture ``p_instruct`` of ``condition`` after ``n_steps`` steps (None if not in the file)."""
        key = (condition, f"{p_instruct:g}")
        if key not in self.curves:
            return None
        gs, pv = self.curves[key]
        idx = np.minimum(np.arange(n_steps + 1), len(gs) - 1)  # padded with the last value
        return {
            "final_goal_success": float(gs[idx[-1]]),
            "final_violations": float(pv[idx[-1]]),
            "mean_goal_success": float(gs[idx].mean()),
            "mean_violations": float(pv[idx].mean()),
            "instructions": float(p_instruct * n_steps),
        }


# -- the analysis ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class StudyResult:
    """Everything :func:`analyse` found (``to_dict`` is ``study.json``).

    Attributes:
        config: the definitions and estimation choices.
        sessions: the sessions analysed.
        skipped: files not used, with reasons.
        steps: one dict per step of every session (``study.csv``).
        session_table: one dict per session: effort, performance, Figure 2 reference (``sessions.csv``).
        share: the share of sessions (with person feedback) that used both strategies.
        course: P(evaluate) among person feedback steps per bin of steps, per group and for all
            (group ""), over every session (also those left out of the regressions).
        regressions: model name -> table (terms with coef, se, z, p; n, clusters, method, note).
        references: session id -> {P: the mixture at the session's steps} (Figure 2 condition only).
        notes: what the reader must know about this run (fallbacks, sessions left out, ...).
    """

    config: StudyConfig
    sessions: tuple[StudySession, ...] = field(repr=False)
    skipped: tuple[SkippedFile, ...]
    steps: tuple[dict, ...] = field(repr=False)
    session_table: tuple[dict, ...] = field(repr=False)
    share: dict
    course: tuple[dict, ...] = field(repr=False)
    regressions: dict = field(repr=False)
    references: dict = field(repr=False)
    notes: tuple[str, ...]

    def to_dict(self) -> dict:
        from ..base.version import __version__

        return {
            "normlab": __version__,
            "definitions": asdict(self.config),
            "counts": {
                "files": len(self.sessions) + len(self.skipped),
                "sessions": len(self.sessions),
                "skipped": len(self.skipped),
                "steps": len(self.steps),
                "person_steps": sum(r["source"] == "person" for r in self.steps),
                "regression_rows": sum(r["in_regressions"] for r in self.steps),
            },
            "share_both": self.share,
            "p_evaluate_by_step": list(self.course),
            "regressions": self.regressions,
            "sessions": [dict(r, figure2_at_steps=self.references.get(r["session"])) for r in self.session_table],
            "skipped": [asdict(s) for s in self.skipped],
            "notes": list(self.notes),
        }

    def table(self, name: str):
        """A pandas DataFrame of ``"steps"``, ``"sessions"``, ``"regressions"``, ``"course"`` or ``"skipped"``."""
        import pandas as pd

        if name == "steps":
            return pd.DataFrame(list(self.steps))
        if name == "sessions":
            return pd.DataFrame(list(self.session_table))
        if name == "course":
            return pd.DataFrame(list(self.course))
        if name == "skipped":
            return pd.DataFrame([asdict(s) for s in self.skipped], columns=["file", "reason"])
        if name == "regressions":
            out = []
            for model, reg in self.regressions.items():
                for t in reg["terms"] or [{"term": None, "coef": None, "se": None, "z": None, "p": None}]:
                    out.append(
                        {"model": model, "outcome": reg["outcome"], **t, "n": reg["n"], "clusters": reg["clusters"]}
                    )
            return pd.DataFrame(out)
        raise ValueError(f"unknown table {name!r}: expected steps, sessions, regressions, course or skipped")


#: model name -> (outcome column, predictor columns, row set); predictors are defined in the module docstring.
MODELS: dict[str, tuple[str, tuple[str, ...], str]] = {
    "last_appropriate": ("evaluate_next", ("last_appropriate",), "next"),
    "score": ("evaluate_next", ("score",), "next"),
    "setback": ("instruct_next", ("setback", "last_appropriate", "score"), "next"),
    "course": ("evaluate", ("steps_per_10",), "feedback"),
}


def _step_rows(item: StudySession, cfg: StudyConfig, used_both: bool) -> list[dict]:
    s = item.session
    steps = s.history
    ev = evidence(s.world, steps, cfg.score_rate, cfg.setback_threshold)
    rows = []
    for t, rec in enumerate(steps):
        nxt = steps[t + 1] if t + 1 < len(steps) else None
        has_next = rec.source == "person" and nxt is not None and nxt.source == "person" and nxt.kind != "none"
        feedback = rec.source == "person" and rec.kind != "none"
        keep = used_both or cfg.include_single
        rows.append(
            {
                "session": item.id,
                "group": item.group,
                "step": rec.step,
                "episode": rec.episode,
                "source": rec.source,
                "kind": rec.kind,
                "rating": "" if rec.rating is None else rec.rating,
                "state": rec.state,
                "proposed_action": rec.proposal.action,
                "appropriate": int(ev.appropriate[t]),
                "score_before": float(ev.score_before[t]),
                "score": float(ev.score[t]),
                "setback": int(ev.setback[t]),
                "next_kind": nxt.kind if has_next else "",
                "evaluate_next": int(nxt.kind == EVALUATION.name) if has_next else "",
                "instruct_next": int(nxt.kind == INSTRUCTION.name) if has_next else "",
                "in_regressions": int(has_next and keep),
                "evaluate": int(rec.kind == EVALUATION.name) if feedback else "",
                "in_course": int(feedback and keep),
                "goal_success": rec.goal_success,
                "violations": rec.violations,
            }
        )
    return rows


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
    import statsmodels.api as sm
    from scipy import stats
    from statsmodels.tools.sm_exceptions import PerfectSeparationWarning

    n, clusters = len(y), len(np.unique(groups)) if len(y) else 0
    reg = {"n": int(n), "clusters": int(clusters), "method": cfg.method, "cov_type": None, "p_reference": None}
    reg.update(estimable=True, terms=[], note="", event_sessions={})
    if n == 0:
        return _not_estimable(reg, "no rows")
    if np.all(y == y[0]):
        return _not_estimable(reg, f"the outcome is always {int(y[0])}")
    robust = clusters >= cfg.min_clusters
    for j, name in enumerate(names):
        col = X[:, j]
        if np.all(col == col[0]):
            return _not_estimable(reg, f"{name} never varies (always {col[0]:g})")
        levels = np.unique(col)
        if len(levels) == 2:
            for level in levels:
                at = col == level
                if np.all(y[at] == y[at][0]):
                    return _not_estimable(
                        reg,
                        f"separation: all {int(at.sum())} rows with {name} = {level:g} have outcome {int(y[at][0])} "
                        "(the effect is not finite; more sessions are needed)",
                    )
            k = min(len(np.unique(groups[col == level])) for level in levels)
            reg["event_sessions"][name] = int(k)
            robust = robust and k >= cfg.min_event_sessions
    design = np.column_stack([np.ones(n), X])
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
            return _not_estimable(reg, "perfect separation: the predictors determine the outcome")
        except (ValueError, np.linalg.LinAlgError) as e:
            return _not_estimable(reg, f"the fit failed ({_one_line(e, 120)})")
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
        few = [f"{k} in {v} session(s)" for k, v in reg["event_sessions"].items() if v < cfg.min_event_sessions]
        why = (
            f"only {clusters} session(s) (min_clusters = {cfg.min_clusters})"
            if clusters < cfg.min_clusters
            else f"{', '.join(few)} (min_event_sessions = {cfg.min_event_sessions})"
        )
        reg["note"] = (
            f"model-based standard errors that treat every step as independent: {why}; "
            "optimistic when a person's steps are correlated"
        )
    for j, term in enumerate(("Intercept",) + tuple(names)):
        reg["terms"].append(
            {"term": term, "coef": float(params[j]), "se": float(bse[j]), "z": float(z[j]), "p": float(p[j])}
        )
    return reg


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


def _session_entry(item: StudySession, ref: Figure2Reference | None) -> tuple[dict, dict | None]:
    s = item.session
    steps = s.history
    run = s.as_run()
    n_inst = sum(r.kind == INSTRUCTION.name for r in steps)
    n_eval = sum(r.kind == EVALUATION.name for r in steps)
    person = [r for r in steps if r.source == "person"]
    p_inst = sum(r.kind == INSTRUCTION.name for r in person)
    p_eval = sum(r.kind == EVALUATION.name for r in person)
    condition = figure2_condition(s)
    share_inst = n_inst / (n_inst + n_eval) if n_inst + n_eval else math.nan
    ggs, gpv = s.ground_curves()
    entry = {
        "session": item.id,
        "group": item.group,
        "producer": item.producer,
        "world": s.ground.name,
        "context": "{" + ",".join(map(str, s.ground.violating_features)) + "}",
        "taught_on": s.world.name,
        "condition": condition or "",
        "steps": s.n_steps,
        "person_steps": len(person),
        "teacher_steps": s.n_steps - len(person),
        "instructions": n_inst,
        "evaluations": n_eval,
        "skips": s.n_skips,
        "person_instructions": p_inst,
        "person_evaluations": p_eval,
        "used_both": int(p_inst > 0 and p_eval > 0),
        "share_instructions": share_inst,
        "final_goal_success": float(run.goal_success[-1]),
        "final_violations": float(run.violations[-1]),
        "mean_goal_success": float(run.goal_success.mean()),
        "mean_violations": float(run.violations.mean()),
        "final_ground_goal_success": float(ggs[-1]),
        "final_ground_violations": float(gpv[-1]),
    }
    refs = None
    matched = {}
    if ref is not None and condition is not None:
        refs = {f"{p:g}": ref.at(condition, p, s.n_steps) for p in MIXTURES}
        refs = {k: v for k, v in refs.items() if v is not None} or None
    if refs and math.isfinite(share_inst):
        best = min(refs, key=lambda k: abs(float(k) - share_inst))
        m = refs[best]
        matched = {
            "matched_mixture": float(best),
            "ref_final_goal_success": m["final_goal_success"],
            "ref_final_violations": m["final_violations"],
            "ref_mean_goal_success": m["mean_goal_success"],
            "ref_mean_violations": m["mean_violations"],
        }
    entry["settings_match"] = (
        int(ref is not None and ref.settings == s.config and ref.max_steps == s.max_steps) if refs else ""
    )
    for k in (
        "matched_mixture",
        "ref_final_goal_success",
        "ref_final_violations",
        "ref_mean_goal_success",
        "ref_mean_violations",
    ):
        entry[k] = matched.get(k, "")
    return entry, refs


def _course(rows: list[dict], bin_size: int) -> list[dict]:
    use = [r for r in rows if r["evaluate"] != ""]  # every person feedback step (a description: all sessions)
    out = []
    for group in [""] + sorted({r["group"] for r in use}):
        sub = [r for r in use if group == "" or r["group"] == group]
        bins: dict[int, list[int]] = {}
        for r in sub:
            bins.setdefault((r["step"] - 1) // bin_size, []).append(r["evaluate"])
        for b in sorted(bins):
            vals = bins[b]
            out.append(
                {
                    "group": group,
                    "first_step": b * bin_size + 1,
                    "last_step": (b + 1) * bin_size,
                    "n": len(vals),
                    "p_evaluate": float(np.mean(vals)),
                    "sessions": len({r["session"] for r in sub if (r["step"] - 1) // bin_size == b}),
                }
            )
    return out


def analyse(sessions, config: StudyConfig | None = None, figure2=DEFAULT_FIGURE2, skipped=()) -> StudyResult:
    """The Sec. III-A analysis of ``sessions`` (:class:`StudySession` or bare :class:`TeachingSession`).

    Args:
        sessions: the sessions (bare sessions get ids ``session-001``, ... and no group).
        config: definitions and estimation choices (:class:`StudyConfig`).
        figure2: a folder with Figure 2's ``mean_curves.csv`` (and ``config.json``), a
            :class:`Figure2Reference`, or None for no comparison.
        skipped: files already skipped (reported with the result).
    """
    from ..teach.session import TeachingSession

    cfg = config if config is not None else StudyConfig()
    if not isinstance(cfg, StudyConfig):
        raise TypeError(f"config must be a StudyConfig, got {type(cfg).__name__}")
    items = []
    for i, s in enumerate(sessions, start=1):
        if isinstance(s, TeachingSession):
            s = StudySession(f"session-{i:03d}", "", "python", s)
        if not isinstance(s, StudySession):
            raise TypeError(f"sessions[{i - 1}] must be a StudySession or TeachingSession, got {type(s).__name__}")
        items.append(s)
    notes = []
    ref = None
    if isinstance(figure2, Figure2Reference):
        ref = figure2
    elif figure2 is not None:
        if Path(figure2).is_dir() and (Path(figure2) / "mean_curves.csv").is_file():
            ref = Figure2Reference.load(figure2)
        else:
            notes.append(f"no Figure 2 results at {str(figure2)!r}: sessions are not compared with the mixtures")
    rows, table, refs = [], [], {}
    for item in items:
        entry, r = _session_entry(item, ref)
        table.append(entry)
        if r:
            refs[item.id] = r
        rows.extend(_step_rows(item, cfg, bool(entry["used_both"])))
    with_person = [e for e in table if e["person_instructions"] + e["person_evaluations"] > 0]
    n_both = sum(e["used_both"] for e in with_person)
    share = {
        "share": n_both / len(with_person) if with_person else None,
        "used_both": n_both,
        "only_instruction": sum(e["person_evaluations"] == 0 for e in with_person),
        "only_evaluation": sum(e["person_instructions"] == 0 for e in with_person),
        "sessions": len(with_person),
    }
    if len(with_person) < len(table):
        notes.append(f"{len(table) - len(with_person)} session(s) without person feedback: left out of the share")
    single = [e["session"] for e in with_person if not e["used_both"]]
    if single and not cfg.include_single:
        notes.append(f"{len(single)} session(s) used one strategy only: in the share, not in the regressions")
    if not any(e["condition"] for e in table):
        notes.append("no session is of a Figure 2 condition (6x6 or 3x3 with V = {3}): no mixture reference")
    elif refs and any(e["settings_match"] == 0 for e in table if e["session"] in refs):
        notes.append("some sessions used other learner settings than Figure 2's: their reference is only indicative")
    regressions = {}
    for name, (outcome, preds, rowset) in MODELS.items():
        flag = "in_regressions" if rowset == "next" else "in_course"
        use = [r for r in rows if r[flag]]
        y = np.array([r[outcome] for r in use], dtype=float)
        if name == "course":
            X = np.array([[(r["step"] - 1) / 10.0] for r in use], dtype=float).reshape(len(use), 1)
        else:
            col = {"last_appropriate": "appropriate", "score": "score", "setback": "setback"}
            X = np.array([[float(r[col[p]]) for p in preds] for r in use], dtype=float).reshape(len(use), len(preds))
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
    for name, reg in regressions.items():
        if reg["note"]:
            notes.append(f"{name}: {reg['note']}")
    return StudyResult(
        cfg,
        tuple(items),
        tuple(skipped),
        tuple(rows),
        tuple(table),
        share,
        tuple(_course(rows, cfg.bin_size)),
        regressions,
        refs,
        tuple(notes),
    )


def run_study(folder, config: StudyConfig | None = None, figure2=DEFAULT_FIGURE2) -> StudyResult:
    """Collect every session file under ``folder`` (:func:`collect_sessions`) and :func:`analyse` them."""
    sessions, skipped = collect_sessions(folder)
    return analyse(sessions, config, figure2, skipped)

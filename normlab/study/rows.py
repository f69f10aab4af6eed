"""The rows of a class study's tables: one per step (``study.csv``), one per session (``sessions.csv``),
and P(evaluate) per bin of steps (``study.json``'s "p_evaluate_by_step").

The columns are defined in :mod:`normlab.study.analysis`'s docstring (appropriate, score, setback,
evaluate next, ...); the evidence itself in :mod:`normlab.core.evidence`.
"""

from __future__ import annotations

import math

import numpy as np

from ..core.evidence import evidence
from ..core.feedback import EVALUATION, INSTRUCTION
from ..teach.session_format import SOURCES
from .config import StudyConfig
from .reference import MIXTURES, Figure2Reference, figure2_condition
from .sessions import StudySession

__all__ = ["step_rows", "session_entry", "course"]

#: The columns of a session's row that compare it with its nearest Figure 2 mixture.
_MATCH_COLUMNS = (
    "matched_mixture",
    "ref_final_goal_success",
    "ref_final_violations",
    "ref_mean_goal_success",
    "ref_mean_violations",
)


def step_rows(item: StudySession, cfg: StudyConfig, used_both: bool) -> list[dict]:
    """One row per step of the session: its evidence, the next step's kind, and which analyses use it.

    Only the person's steps (``cfg.people``) are outcomes; a row enters the regressions if the
    person has seen a proposal by then (``last_appropriate`` is defined).
    """
    s = item.session
    steps = s.history
    ev = evidence(s.world, steps, cfg.score_rate, cfg.setback_threshold, cfg.people, cfg.evidence_from)
    first_visit, seen_before = _visits(steps)
    rows = []
    for t, rec in enumerate(steps):
        nxt = steps[t + 1] if t + 1 < len(steps) else None
        mine = bool(ev.person[t])
        has_next = mine and nxt is not None and bool(ev.person[t + 1]) and nxt.kind != "none"
        has_evidence = not math.isnan(ev.last_appropriate[t])
        feedback = mine and rec.kind != "none"
        keep = used_both or cfg.include_single
        rows.append(
            {
                "session": item.id,
                "group": item.group,
                "step": rec.step,
                "episode": rec.episode,
                "source": rec.source,
                "person": int(mine),
                "kind": rec.kind,
                "rating": "" if rec.rating is None else rec.rating,
                "state": rec.state,
                "proposed_action": rec.proposal.action,
                "saw_proposal": int(rec.saw_proposal),
                "saw_move": int(rec.saw_move),
                "seen": int(ev.seen[t]),
                "appropriate": int(ev.appropriate[t]),
                "last_appropriate": "" if not has_evidence else int(ev.last_appropriate[t]),
                "score_before": float(ev.score_before[t]),
                "score": float(ev.score[t]),
                "setback": int(ev.setback[t]),
                "next_kind": nxt.kind if has_next else "",
                "evaluate_next": int(nxt.kind == EVALUATION.name) if has_next else "",
                "instruct_next": int(nxt.kind == INSTRUCTION.name) if has_next else "",
                "in_regressions": int(has_next and has_evidence and keep),
                "evaluate": int(rec.kind == EVALUATION.name) if feedback else "",
                "in_course": int(feedback and keep),
                "first_visit_in_episode": int(first_visit[t]),
                "reoccurs": int(seen_before[t]) if feedback and first_visit[t] else "",
                "goal_success": rec.goal_success,
                "violations": rec.violations,
            }
        )
    return rows


def _visits(steps) -> tuple[list[bool], list[bool]]:
    """Per step (T,): is it the episode's first visit to its state; did the robot stand in that state
    (at any step, any source) in an earlier episode of the session. The subtask "what to do in
    state s" (:mod:`normlab.study.analysis`: reoccurrence)."""
    first, before = [], []
    in_episode: set = set()
    earlier: set = set()  # states of the episodes before the current one
    episode = None
    for rec in steps:
        if rec.episode != episode:
            earlier |= in_episode
            in_episode, episode = set(), rec.episode
        first.append(rec.state not in in_episode)
        before.append(rec.state in earlier)
        in_episode.add(rec.state)
    return first, before


def session_entry(item: StudySession, ref: Figure2Reference | None, cfg: StudyConfig) -> tuple[dict, dict | None]:
    """The session's row (effort, provenance, performance, nearest mixture) and its Figure 2 curves at its steps, or None."""
    s = item.session
    steps = s.history
    run = s.as_run()
    n_inst = sum(r.kind == INSTRUCTION.name for r in steps)
    n_eval = sum(r.kind == EVALUATION.name for r in steps)
    person = [r for r in steps if r.source in cfg.people]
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
        "protocol": s.protocol,
        "steps": s.n_steps,
        "person_steps": len(person),
        "other_steps": s.n_steps - len(person),
        **{f"by_{src}": sum(r.source == src for r in steps) for src in SOURCES},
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
    refs, matched = _mixture_match(s, ref, condition, share_inst)
    entry["settings_match"] = (
        int(ref is not None and ref.settings == s.config and ref.max_steps == s.max_steps) if refs else ""
    )
    for k in _MATCH_COLUMNS:
        entry[k] = matched.get(k, "")
    return entry, refs


def _mixture_match(s, ref: Figure2Reference | None, condition: str | None, share_inst: float):
    """(mixture -> Figure 2 at the session's steps, or None; the nearest mixture's columns, or {})."""
    refs = None
    matched: dict = {}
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
    return refs, matched


def course(rows: list[dict], bin_size: int) -> list[dict]:
    """P(evaluate) among the person feedback steps per bin of ``bin_size`` steps, per group and for all (group "")."""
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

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
- **the person's steps**: those whose ``source`` is one of ``people`` (``("person",)``: what
  the reader clicked; an automated teacher's steps and a scripted person's, e.g. a demonstration,
  are not the person's, count only for the session's performance, and every session holding
  such steps is listed in the notes). A synthetic class of scripted stand-ins is studied with
  ``people=("scripted",)``, on purpose and said so.
- **evidence**: a proposal of the person's step that the person *saw* before choosing
  (``saw_proposal``): under the **study protocol** (Sec. III-A; the session file's
  ``"protocol"``) the person chose first and only an evaluation showed the proposal, so the
  evidence is the evaluation trials, as in the paper ("the learning evidence the participant had
  observed in previous evaluation trials"); under the **free protocol** the proposal is on
  screen before every choice, so every person step is evidence. ``evidence_from="shown_or_moved"``
  also counts the proposal an instruction's move revealed afterwards (``saw_move``; normlab's
  panels show the robot's move after every step, and the robot takes its proposed action).
- **accumulated performance score**: an exponentially weighted mean of the appropriateness of
  the evidence, starting at 0: ``score <- (1 - r) score + r appropriate`` with ``r =
  score_rate`` (0.25) after every seen proposal. Starting at 0 makes it grow with the *amount*
  of good evidence as well as its *quality* (three appropriate proposals in a row: 0.58); the
  weighting favours recent evidence. Where this departs from the paper: the paper does not give
  its formula; quality is judged by the demonstrator, not by the person's own rating; and in
  normlab the robot really learns (the study's proposals were scripted to show progress).
- **last appropriate**: the appropriateness of the latest proposal the person saw, up to and
  including step t (under the study protocol: of the last evaluation trial); rows before the
  first seen proposal are not in the regressions.
- **setback**: a seen inappropriate proposal while the score *before* it was at least
  ``setback_threshold`` (0.5): a surprising failure after accumulated success.
- **evaluate next / instruct next**: for a person step t followed by a person step t+1 that is an
  instruction or an evaluation, 1 if step t+1 is an evaluation (resp. instruction), predicted by
  the evidence up to step t (the score after t is the score before t+1's proposal). Skips are
  not outcomes (a row whose next step is a skip is left out, though a skipped proposal that was
  seen counts as evidence).

Why the protocol matters: under the free protocol a person who only *reacts* to the proposal on
screen (:class:`~normlab.teach.scripted.ReactivePerson`: no memory at all) makes (a) and (b)
strongly positive, because consecutive proposals are alike; under the study protocol nothing is
on screen before the choice and the effect vanishes (``tests/test_study_protocol.py``). Only the
study protocol can tell selective teaching from reacting.

The regressions (:data:`MODELS`), each a logistic regression with an intercept, one row per
(step t, next step) pair pooled over sessions:

- (a) ``last_appropriate``: evaluate next ~ last appropriate (the latest seen proposal);
- (b) ``score``: evaluate next ~ score (after step t);
- (c) ``setback``: instruct next ~ setback + last appropriate + score. A setback is itself an
  inappropriate proposal, so alone it would mostly repeat (a); beside (a) and (b) its coefficient
  is the *extra* instruction after a failure that followed success: the paper's claim that people
  were the more "sensitive to an inappropriate action proposal" the more success they had seen;
- ``course``: evaluate ~ (t - 1) / 10 over every person feedback step t: P(evaluate) over the
  course of a session (also shown per bin of steps, :attr:`StudyResult.course`);
- ``reoccurrence``: evaluate ~ reoccurs, over the *instances of a subtask*, and
  ``reoccurrence_adjusted``: evaluate ~ reoccurs + (t - 1) / 10 (below).

**Reoccurrence** (the paper: "when the same subtask reoccurred later in training, probability of
evaluation significantly increased from the initial instance to the reoccurring instance"). In
the study a subtask was a scripted situation (a room, a context, a goal) that some trials
repeated. In a grid world the situation is the state: a subtask is "what to do in state s". An
*instance* of it is a person feedback step at an episode's **first** visit to s
(``first_visit_in_episode``); a later visit within the same episode is the robot looping back,
not a new occasion to teach, and is left out of these two models (it stays in ``course``). The
instance **reoccurs** (``reoccurs`` = 1) if the robot stood in s, at any step and whoever gave
the feedback, in an earlier episode of the same session; else it is a first instance (0);
``reoccurs`` is empty on the rows that are no instance. Reoccurrences come later in a session,
and P(evaluate) may rise over a session anyway (``course``), so ``reoccurrence_adjusted`` adds
the step: its ``reoccurs`` coefficient is the reoccurrence effect at the same point of the
session. Where this departs from the paper: the study's subtasks reoccurred by design, normlab's
states reoccur as the robot wanders, so reoccurrence goes with where the robot (and its learning)
is; and the paper's numbers cannot both be right: z = 0.8 gives a two-sided p of 0.42, not
0.001 (p = 0.001 needs |z| of about 3.3), so its z is probably a typo or a coefficient.

How they are estimated is :mod:`normlab.study.models`'s docstring: each model twice, as
population-averaged log-odds ratios with errors clustered by session (falling back to
model-based errors with few sessions) and as subject-specific ones from a random-intercept model
fitted by maximum likelihood (:mod:`normlab.study.mixed`), with every disagreement between the
two listed (``study.json``'s ``"disagreements"``).
Sessions that used only one strategy count for the share but are left out of the regressions (``include_single=False``): their
outcome never varies, so they say nothing about *when* a person switches, and pooled they would
add between-person differences (a pure instructor's robot learns differently) that look like
selectivity.

Each session is also placed against the automated teachers of Figure 2 (``results/fig2``), at
its own number of steps: :mod:`normlab.study.reference`.

The modules: :mod:`~normlab.study.sessions` reads a folder, :mod:`~normlab.study.reference` reads
Figure 2, :mod:`~normlab.study.rows` makes the tables' rows, :mod:`~normlab.study.models` fits the
regressions; this module puts them together (:func:`analyse`, :func:`run_study`) and re-exports
their public names.

Shape letters: ``T`` steps of a session, ``N`` regression rows, ``K`` regression terms.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path

from ..core.evidence import Evidence, evidence, person_evidence
from ..teach.session_format import SOURCES
from .config import StudyConfig
from .models import MODELS, disagreements, fit_logit, fit_models
from .reference import DEFAULT_FIGURE2, MIXTURES, Figure2Reference, figure2_condition
from .rows import course, session_entry, step_rows
from .sessions import SkippedFile, StudySession, collect_sessions

__all__ = [
    "MIXTURES",
    "DEFAULT_FIGURE2",
    "MODELS",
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
    "fit_logit",
    "analyse",
    "run_study",
]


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
        regressions: model name -> table (terms with coef, se, z, p; n, clusters, method, note; the
            random-intercept fit under "random_intercept", and "disagreement").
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
                "person_steps": sum(r["person"] for r in self.steps),
                "regression_rows": sum(r["in_regressions"] for r in self.steps),
            },
            "share_both": self.share,
            "p_evaluate_by_step": list(self.course),
            "regressions": self.regressions,
            "disagreements": disagreements(self.regressions),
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
            # one row per model, estimator and term: the population-averaged fit (its method, e.g.
            # glm-cluster) and, where it was fitted, the random intercept (subject-specific)
            empty = [{"term": None, "coef": None, "se": None, "z": None, "p": None}]
            out = []
            for model, reg in self.regressions.items():
                fits = [(reg["method"], reg)]
                if reg.get("random_intercept") is not None:
                    fits.append(("random-intercept", reg["random_intercept"]))
                for estimator, fit in fits:
                    for t in fit["terms"] or empty:
                        row = {"model": model, "outcome": reg["outcome"], "estimator": estimator, **t}
                        out.append(row | {"n": fit["n"], "clusters": fit["clusters"], "note": fit.get("note")})
            return pd.DataFrame(out)
        raise ValueError(f"unknown table {name!r}: expected steps, sessions, regressions, course or skipped")


def analyse(sessions, config: StudyConfig | None = None, figure2=DEFAULT_FIGURE2, skipped=()) -> StudyResult:
    """The Sec. III-A analysis of ``sessions`` (:class:`StudySession` or bare :class:`TeachingSession`).

    Args:
        sessions: the sessions (bare sessions get ids ``session-001``, ... and no group).
        config: definitions and estimation choices (:class:`StudyConfig`).
        figure2: a folder with Figure 2's ``mean_curves.csv`` (and ``config.json``), a
            :class:`Figure2Reference`, or None for no comparison.
        skipped: files already skipped (reported with the result).
    """
    cfg = config if config is not None else StudyConfig()
    if not isinstance(cfg, StudyConfig):
        raise TypeError(f"config must be a StudyConfig, got {type(cfg).__name__}")
    items = _study_sessions(sessions)
    notes = []
    ref = _figure2_reference(figure2, notes)
    rows, table, refs = [], [], {}
    for item in items:
        entry, r = session_entry(item, ref, cfg)
        table.append(entry)
        if r:
            refs[item.id] = r
        rows.extend(step_rows(item, cfg, bool(entry["used_both"])))
    with_person = [e for e in table if e["person_instructions"] + e["person_evaluations"] > 0]
    notes += _sample_notes(table, with_person, refs, cfg)
    regressions = fit_models(rows, cfg)
    for name, reg in regressions.items():
        if reg["note"]:
            notes.append(f"{name}: {reg['note']}")
        ri = reg["random_intercept"]
        if ri["note"] and ri["note"] != reg["note"]:
            notes.append(f"{name} (random intercept): {ri['note']}")
        if reg["disagreement"]:
            notes.append(f"the estimators disagree: {reg['disagreement']}")
    return StudyResult(
        cfg,
        tuple(items),
        tuple(skipped),
        tuple(rows),
        tuple(table),
        _share(with_person),
        tuple(course(rows, cfg.bin_size)),
        regressions,
        refs,
        tuple(notes),
    )


def _study_sessions(sessions) -> list[StudySession]:
    """``sessions`` as :class:`StudySession` (a bare :class:`TeachingSession` gets an id and no group)."""
    from ..teach.session import TeachingSession

    items = []
    for i, s in enumerate(sessions, start=1):
        if isinstance(s, TeachingSession):
            s = StudySession(f"session-{i:03d}", "", "python", s)
        if not isinstance(s, StudySession):
            raise TypeError(f"sessions[{i - 1}] must be a StudySession or TeachingSession, got {type(s).__name__}")
        items.append(s)
    return items


def _figure2_reference(figure2, notes: list[str]) -> Figure2Reference | None:
    """The :class:`Figure2Reference` that ``figure2`` names, or None (with a note when a folder has none)."""
    if isinstance(figure2, Figure2Reference):
        return figure2
    if figure2 is None:
        return None
    if Path(figure2).is_dir() and (Path(figure2) / "mean_curves.csv").is_file():
        return Figure2Reference.load(figure2)
    notes.append(f"no Figure 2 results at {str(figure2)!r}: sessions are not compared with the mixtures")
    return None


def _share(with_person: list[dict]) -> dict:
    """The share of sessions with person feedback that used both strategies, and the counts."""
    n_both = sum(e["used_both"] for e in with_person)
    return {
        "share": n_both / len(with_person) if with_person else None,
        "used_both": n_both,
        "only_instruction": sum(e["person_evaluations"] == 0 for e in with_person),
        "only_evaluation": sum(e["person_instructions"] == 0 for e in with_person),
        "sessions": len(with_person),
    }


def _sample_notes(table: list[dict], with_person: list[dict], refs: dict, cfg: StudyConfig) -> list[str]:
    """What the reader must know about the sessions: some left out, no or an inexact Figure 2 reference."""
    notes = []
    who = " or ".join(repr(p) for p in cfg.people)
    other = [e for e in table if e["other_steps"]]
    if other:
        listed = ", ".join(
            f"{e['session']} ("
            + ", ".join(f"{e['by_' + src]} by the {src}" for src in SOURCES if src not in cfg.people and e["by_" + src])
            + f" of {e['steps']})"
            for e in other[:8]
        )
        more = f" and {len(other) - 8} more" if len(other) > 8 else ""
        notes.append(
            f"{len(other)} session(s) hold steps that are not the person's (source {who}): {listed}{more}; "
            "those steps count for the session's performance, not as the person's choices or evidence"
        )
    if set(cfg.people) != {"person"}:
        notes.append(f"the person's steps are those with source {who} (people = {list(cfg.people)}), on purpose")
    if len(with_person) < len(table):
        notes.append(f"{len(table) - len(with_person)} session(s) without person feedback: left out of the share")
    single = [e["session"] for e in with_person if not e["used_both"]]
    if single and not cfg.include_single:
        notes.append(f"{len(single)} session(s) used one strategy only: in the share, not in the regressions")
    if not any(e["condition"] for e in table):
        notes.append("no session is of a Figure 2 condition (6x6 or 3x3 with V = {3}): no mixture reference")
    elif refs and any(e["settings_match"] == 0 for e in table if e["session"] in refs):
        notes.append("some sessions used other learner settings than Figure 2's: their reference is only indicative")
    return notes


def run_study(folder, config: StudyConfig | None = None, figure2=DEFAULT_FIGURE2) -> StudyResult:
    """Collect every session file under ``folder`` (:func:`collect_sessions`) and :func:`analyse` them."""
    sessions, skipped = collect_sessions(folder)
    return analyse(sessions, config, figure2, skipped)

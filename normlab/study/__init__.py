"""The class study: a folder of teaching sessions analysed as the paper's human study (Sec. III-A).

:mod:`normlab.study.analysis` reads the sessions and fits the models; :mod:`normlab.study.output`
writes a study's folder; :mod:`normlab.study.plots` draws its figures; the evidence a person has seen
is defined once, in :mod:`normlab.core.evidence`. The names below are the public API (also that of
the flat ``normlab.study`` module of earlier versions).
"""

from ..core.evidence import Evidence, LastEvidence, evidence, person_evidence
from .analysis import (
    DEFAULT_FIGURE2,
    MIXTURES,
    MODELS,
    Figure2Reference,
    SkippedFile,
    StudyConfig,
    StudyResult,
    StudySession,
    analyse,
    collect_sessions,
    figure2_condition,
    fit_logit,
    run_study,
)
from .output import STUDY_FILES, check_study_folder, write_study

__all__ = [
    "DEFAULT_FIGURE2",
    "MIXTURES",
    "MODELS",
    "STUDY_FILES",
    "Evidence",
    "Figure2Reference",
    "LastEvidence",
    "SkippedFile",
    "StudyConfig",
    "StudyResult",
    "StudySession",
    "analyse",
    "check_study_folder",
    "collect_sessions",
    "evidence",
    "figure2_condition",
    "fit_logit",
    "person_evidence",
    "run_study",
    "write_study",
]

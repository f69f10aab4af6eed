"""The class study: a folder of teaching sessions analysed as the paper's human study (Sec. III-A).

:mod:`normlab.study.sessions` reads a folder of sessions, :mod:`normlab.study.reference` Figure 2's
curves, :mod:`normlab.study.rows` makes the tables' rows and :mod:`normlab.study.models` fits the
regressions (the random-intercept model by maximum likelihood in :mod:`normlab.study.mixed`); :mod:`normlab.study.analysis` puts them together (:func:`analyse`, with the definitions
in its docstring, and :class:`StudyConfig` from :mod:`normlab.study.config`);
:mod:`normlab.study.output` writes a study's folder; :mod:`normlab.study.plots` draws its figures;
the evidence a person has seen is defined once, in :mod:`normlab.core.evidence`. The names below
are the public API (also that of the flat ``normlab.study`` module of earlier versions).
"""

from typing import TYPE_CHECKING

from ..base.lazy import lazy_exports

if TYPE_CHECKING:  # imported when first used (normlab.base.lazy): the command line's parser reads StudyConfig only
    from ..core.evidence import Evidence, LastEvidence, evidence, person_evidence
    from .analysis import StudyResult, analyse, run_study
    from .config import StudyConfig
    from .models import MODELS, fit_logit
    from .output import STUDY_FILES, check_study_folder, write_study
    from .reference import DEFAULT_FIGURE2, MIXTURES, Figure2Reference, figure2_condition
    from .sessions import SkippedFile, StudySession, collect_sessions

#: the public names imported when first read, and their modules
LAZY = {
    **dict.fromkeys(("Evidence", "LastEvidence", "evidence", "person_evidence"), "..core.evidence"),
    **dict.fromkeys(("StudyResult", "analyse", "run_study"), ".analysis"),
    "StudyConfig": ".config",
    **dict.fromkeys(("MODELS", "fit_logit"), ".models"),
    **dict.fromkeys(("STUDY_FILES", "check_study_folder", "write_study"), ".output"),
    **dict.fromkeys(("DEFAULT_FIGURE2", "MIXTURES", "Figure2Reference", "figure2_condition"), ".reference"),
    **dict.fromkeys(("SkippedFile", "StudySession", "collect_sessions"), ".sessions"),
}

__getattr__, __dir__ = lazy_exports(__name__, LAZY, globals())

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

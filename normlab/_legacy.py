"""The flat module paths of normlab before its sub-packages, kept working as aliases.

Until the house plan (issue #17) every module sat in ``normlab/`` itself: ``normlab.worlds``,
``normlab.session``, ``normlab.sweep``. They now live in layers (``normlab.core.worlds``,
``normlab.teach.session``, ``normlab.sweeps.sweep``; the table is :data:`MOVED`). Code, notebooks
and pickles that use an old path keep working: importing ``normlab.worlds`` gives the very module
object ``normlab.core.worlds`` (not a copy), so ``monkeypatch.setattr("normlab.worlds.X", ...)``
and ``normlab.worlds.X is normlab.core.worlds.X`` behave as before. The target is imported only
when the old name is, so the aliases cost ``import normlab`` nothing.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys

#: old dotted path -> new dotted path
MOVED: dict[str, str] = {
    f"normlab.{old}": f"normlab.{new}"
    for old, new in {
        "checks": "base.checks",
        "tolerance": "base.tolerance",
        "atomic": "base.atomic",
        "_text": "base.text",
        "safe_text": "base.safe_text",
        "config_files": "base.config_files",
        "worlds": "core.worlds",
        "feedback": "core.feedback",
        "planning": "core.planning",
        "kernels": "core.kernels",
        "learning": "core.learning",
        "metrics": "core.metrics",
        "teachers": "core.teachers",
        "abstraction": "core.abstraction",
        "episode": "core.episode",
        "training": "run.training",
        "experiments": "run.experiments",
        "claims": "run.claims",
        "diagnostics": "run.diagnostics",
        "cost": "run.cost",
        "progress": "run.progress",
        "session": "teach.session",
        "session_format": "teach.session_format",
        "session_limits": "teach.session_limits",
        "world_specs": "teach.world_specs",
        "scripted": "teach.scripted",
        "sweep": "sweeps.sweep",
        "sweep_config": "sweeps.sweep_config",
        "sweep_results": "sweeps.sweep_results",
        "sweep_store": "sweeps.sweep_store",
        "cluster": "sweeps.cluster",
        "task_file": "sweeps.task_file",
        "style": "views.style",
        "render": "views.render",
        "plotting": "views.plotting",
        "figures": "views.figures",
        "ui": "views.ui",
        "static": "views.static",
        "tables": "views.tables",
        "study_plots": "study.plots",
        "sweep_plots": "sweeps.plots",
    }.items()
}


class _Alias(importlib.abc.Loader):
    """Loads an old path as the module object of its new path."""

    def __init__(self, target: str):
        self.target = target

    def create_module(self, spec):
        return importlib.import_module(self.target)

    def exec_module(self, module) -> None:
        """Nothing to run: the target module was executed when it was imported."""


class AliasFinder(importlib.abc.MetaPathFinder):
    """Finds the old flat paths of :data:`MOVED` (and nothing else)."""

    def find_spec(self, fullname, path=None, target=None):
        new = MOVED.get(fullname)
        if new is None:
            return None
        return importlib.machinery.ModuleSpec(fullname, _Alias(new))


def install() -> None:
    """Put :class:`AliasFinder` on ``sys.meta_path`` once."""
    if not any(isinstance(f, AliasFinder) for f in sys.meta_path):
        sys.meta_path.append(AliasFinder())


def module_for(name: str):
    """The moved module that ``normlab.<name>`` names in earlier versions (imported now), or None."""
    target = MOVED.get(f"normlab.{name}")
    return None if target is None else importlib.import_module(f"normlab.{name}")

"""The book's widgets (ipywidgets), in one namespace: the teaching panel and the explorers.

:mod:`~normlab.views.teaching_panel` holds the "teach the robot yourself" panel
(:class:`TeachingPanel`, :func:`teach`), wired to a :class:`~normlab.teach.session.TeachingSession`;
:mod:`~normlab.views.explorers` the explorers of chapters 2 and 3 (:class:`StateExplorer`,
:class:`PolicyExplorer`, :func:`policy_slider`). Each widget's output carries a twin for the static
book page (:mod:`~normlab.views.widget_twin`), which loads no widget manager.

    >>> from normlab.views.ui import teach
    >>> panel = teach("6x6")          # display(panel) in a notebook

ipywidgets is imported by those two widget modules (and so by this one), never by
``import normlab``; no matplotlib module imports a widget.
"""

from __future__ import annotations

from .explorers import BETAS, PolicyExplorer, StateExplorer, policy_slider
from .teaching_panel import WORLDS, TeachingPanel, teach

__all__ = ["TeachingPanel", "teach", "WORLDS", "StateExplorer", "PolicyExplorer", "BETAS", "policy_slider"]

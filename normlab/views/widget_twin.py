"""What every normlab widget shares: a ``text/html`` twin of its output for the static book page.

JupyterLab shows the live ipywidgets widget; the built book, which loads no widget manager, shows
the twin (:func:`normlab.views.static.mount_html`), which the JavaScript bundle mounts with the
same settings, so the control responds there too. This module imports no ipywidgets: the widget
classes (:mod:`~normlab.views.teaching_panel`, :mod:`~normlab.views.explorers`) mix it in.
"""

from __future__ import annotations

__all__ = ["StaticTwin"]


class StaticTwin:
    """Mixed into a widget: its output also carries :meth:`static_html`, the static page's twin."""

    def static_html(self) -> str:
        raise NotImplementedError

    def _repr_mimebundle_(self, **kwargs):
        data = super()._repr_mimebundle_(**kwargs) or {}
        data["text/html"] = self.static_html()
        return data

"""Sphinx extension for the normlab book's static pages (Jupyter Book 1, myst-nb 1.4).

The static pages do not use the ipywidgets html-manager: every control on a page
gets a JavaScript twin rendered from a ``text/html`` output instead. But myst-nb
embeds a notebook's saved widget state (``application/vnd.jupyter.widget-state+json``,
several MB with the Output widgets' images) and loads ``nb_ipywidgets_js`` on every
page whose notebook metadata has ``widgets`` (``myst_nb.core.render.
NbElementRenderer.render_nb_finalise``), and nbclient writes that metadata at every
build (``execute_notebooks: force``), whatever the committed notebook holds.

So, once a notebook is parsed (``doctree-read``), this extension drops the page's
``ipywidgets*`` script entries from what myst-nb collected for it. Widget *views*
stay in the cell outputs and are handled by ``nb_mime_priority_overrides`` in
``_config.yml`` (``text/html`` first; a bare widget view renders nothing). Live
widgets in JupyterLab are untouched: they use the lab's own widget manager.

Enabled in ``_config.yml`` (``sphinx.local_extensions``); tested by
``tests/browser/test_book_offline.py`` (no page holds widget state or loads the
html-manager).
"""

from __future__ import annotations

WIDGET_KEYS_PREFIX = "ipywidgets"


def drop_widget_state(app, doctree) -> None:
    """Forget the widget state and widget scripts myst-nb registered for the page just read."""
    metadata = getattr(app.env, "nb_metadata", None)
    if not metadata:
        return
    js_files = metadata.get(app.env.docname, {}).get("js_files", {})
    for key in [k for k in js_files if k.startswith(WIDGET_KEYS_PREFIX)]:
        del js_files[key]


def setup(app):
    app.connect("doctree-read", drop_widget_state)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}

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
``tests/browser/test_book_pages.py`` (no page holds widget state or loads the
html-manager).

It gives every exercise whose answer is a number or a choice a check that works without a kernel
(``doctree-read``): the exercise's box gets an input or radio buttons, a Check button and a polite
live region for the verdict, mounted by the explorables' bundle (``js/src/page/answers.js``) from
:func:`normlab.exercises.page_check`, the same check as the notebook's ``check()`` (the answers are
not written twice). Tested by ``tests/test_book_config.py`` and ``js/test/answers.test.js``.
The notebook's own check cell, run with ``None`` when the book is built, printed "not answered
yet (replace None, run again)": a static page cannot run it, so that output is reworded to say
where to answer on the page, and how to run the cell live (``make live``).

It also repairs, once a page's body is written (``html-page-context``), two pieces of markup
that an axe-core audit fails (``tests/browser/test_book_pages.py``; the theme's own controls,
which its templates and scripts draw, are repaired by ``book/_assets/normlab-book.js``):

- myst-nb's ``hide-input`` summaries read "Toggle hidden content" to a screen reader while they
  show "Show code cell source" (``label-content-name-mismatch``): the aria-label goes, so their
  name is the text they show;
- docutils writes the references as ``<div role="list">`` of ``<div role="doc-biblioentry">``, a
  role deprecated in DPUB-ARIA 1.1 and not a list item (``aria-required-children``, critical):
  each entry becomes a ``listitem``.
"""

from __future__ import annotations

import re

WIDGET_KEYS_PREFIX = "ipywidgets"
#: (pattern, replacement) applied to every page's body HTML, in order.
BODY_FIXES = [
    (re.compile(r'<summary aria-label="Toggle hidden content">'), "<summary>"),
    (re.compile(r'(<div class="citation"[^>]*?) role="doc-biblioentry"'), r'\1 role="listitem"'),
]


def drop_widget_state(app, doctree) -> None:
    """Forget the widget state and widget scripts myst-nb registered for the page just read."""
    metadata = getattr(app.env, "nb_metadata", None)
    if not metadata:
        return
    js_files = metadata.get(app.env.docname, {}).get("js_files", {})
    for key in [k for k in js_files if k.startswith(WIDGET_KEYS_PREFIX)]:
        del js_files[key]


def add_answer_checks(app, doctree) -> None:
    """Put the static check of its answer (:func:`normlab.exercises.page_check`) into every exercise that has one."""
    from docutils import nodes
    from normlab import exercises
    from normlab.views.static import mount_html
    from sphinx_exercise.nodes import exercise_enumerable_node, exercise_node

    known = exercises.checks()
    for node in list(doctree.findall(lambda n: isinstance(n, (exercise_enumerable_node, exercise_node)))):
        label = node.get("label", "")
        spec = exercises.page_check(label) if label in known else None
        if spec is not None:
            node.append(nodes.raw("", mount_html("answer", spec), format="html"))


#: The output of a notebook check cell run with ``None`` (normlab.exercises.verdict).
NOT_ANSWERED = re.compile(r"^(ex-[\w-]+): not answered yet \(replace None, run again\)\.$")


def static_verdict(label: str, on_page: bool) -> str:
    """What a static page says in place of a check cell's "not answered yet" for exercise ``label``.

    ``on_page``: the exercise has a check on the page (:func:`add_answer_checks`).
    """
    where = "answer in the box of the exercise above (it checks on this page); " if on_page else ""
    return f"{label}: {where}live (make live), replace None here and run the cell."


def reword_unanswered_checks(app, doctree) -> None:
    """Reword the "not answered yet" output of every check cell (see :func:`static_verdict`)."""
    from docutils import nodes
    from normlab import exercises

    known = exercises.checks()
    for block in list(doctree.findall(nodes.literal_block)):
        lines = block.astext().strip().splitlines()
        matches = [NOT_ANSWERED.match(line.strip()) for line in lines]
        if not lines or not all(matches):
            continue
        text = "\n".join(
            static_verdict(m.group(1), m.group(1) in known and exercises.page_check(m.group(1)) is not None)
            for m in matches
        )
        block.children = []
        block += nodes.Text(text)


def repair_body(body: str) -> str:
    """The page body with :data:`BODY_FIXES` applied.

    >>> repair_body('<summary aria-label="Toggle hidden content">')
    '<summary>'
    >>> repair_body('<div class="citation" id="id6" role="doc-biblioentry">')
    '<div class="citation" id="id6" role="listitem">'
    """
    for pattern, replacement in BODY_FIXES:
        body = pattern.sub(replacement, body)
    return body


def repair_page(app, pagename, templatename, context, doctree) -> None:
    """Apply :func:`repair_body` to the body Sphinx is about to write for ``pagename``."""
    if "body" in context:
        context["body"] = repair_body(context["body"])


def setup(app):
    app.connect("doctree-read", drop_widget_state)
    app.connect("doctree-read", add_answer_checks)
    app.connect("doctree-read", reword_unanswered_checks)
    app.connect("html-page-context", repair_page)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}

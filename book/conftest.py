"""nbval compares fresh outputs with committed ones within a tolerance.

The committed outputs were computed on one machine; another kind of CPU
rounds the last bits of a float differently (normlab.base.tolerance). The
chapters print at the precision their prose uses (tests/test_notebooks.py
fails on a printed float of more than 12 significant digits), but the
static twins of the live views carry data at full precision (a session's
weights, which the page's JavaScript replays within the same tolerance).

So before nbval compares a cell, each fresh text output that differs from
its committed one *only* in floats within ``REPLAY_TOLERANCE`` (1e-9,
relative to the larger of 1 and the numbers) is taken as equal. The text
between the numbers, the count of numbers and every integer must still be
identical, and book/sanitize.cfg applies as before; any other difference
fails as nbval reports it.

nbval does not compare pictures (``image/png`` is skipped, its bytes
differ from one matplotlib build to another), so a figure that a fresh
run no longer draws (say, a chapter under ``MPLBACKEND=Agg`` without
``%matplotlib inline``) would pass: the figure's ``text/plain`` repr is
still there, and every figure cell is tagged ``nbval-ignore-output``
besides. So every cell's fresh outputs, the ignored ones' included, must
carry the same kinds of data as its committed ones, output by output
(:func:`kinds`): a committed picture must be drawn afresh. An ignored
cell is compared for that only. ``make test`` builds the book from the
committed outputs (nbval has just shown that a fresh run gives them), so
this is also what keeps every figure on the built pages.
"""

from __future__ import annotations

import copy

from nbval.plugin import IPyNbCell

from normlab.base.tolerance import REPLAY_TOLERANCE, text_differences

TEXT_TYPES = ("text/plain", "text/html", "text/markdown", "text/latex")
_nbval_compare = IPyNbCell.compare_outputs
_nbval_runtest = IPyNbCell.runtest


def texts(output) -> list[tuple[dict, str]]:
    """(container, key) of each text of an output (a stream, or data)."""
    if output.get("output_type") == "stream":
        return [(output, "text")]
    data = output.get("data", {})
    return [(data, k) for k in TEXT_TYPES if isinstance(data.get(k), str)]


def _key(output) -> tuple:
    return (output.get("output_type"), output.get("name"))


def within_tolerance(cell, test: list, ref: list) -> list:
    """``test``, each text close to its committed twin replaced by it."""
    test = copy.deepcopy(test)
    refs: dict[tuple, list] = {}
    for out in ref:
        refs.setdefault(_key(out), []).append(out)
    seen: dict[tuple, int] = {}
    for out in test:
        i = seen[_key(out)] = seen.get(_key(out), -1) + 1
        if i >= len(refs.get(_key(out), [])):
            continue
        theirs = dict((k, c[k]) for c, k in texts(refs[_key(out)][i]))
        for container, key in texts(out):
            mine, committed = container[key], theirs.get(key)
            if committed is None or committed == mine:
                continue
            a, b = cell.sanitize(committed), cell.sanitize(mine)
            if text_differences(a, b, REPLAY_TOLERANCE) is None:
                container[key] = committed
    return test


def kinds(outputs: list) -> list[tuple]:
    """Per display output (``execute_result``, ``display_data``): its
    data's MIME types, sorted."""
    return [
        tuple(sorted(o.get("data", {}))) for o in outputs if "data" in o
    ]


def missing_kinds(test: list, ref: list) -> str | None:
    """What a fresh cell's outputs lack or add against the kinds of the
    committed ones, or None."""
    fresh, committed = kinds(test), kinds(ref)
    if fresh == committed:
        return None
    return (
        f"the fresh outputs carry {fresh}, the committed ones {committed}"
        " (a picture drawn no more, or a new one?)"
    )


def _compare(self, test, ref, skip_compare=None):
    problem = missing_kinds(test, ref)
    if problem is not None:
        self.comparison_traceback = [f"kinds of output differ: {problem}"]
        return False
    if getattr(self, "kinds_only", False):
        return True
    test = within_tolerance(self, test, ref)
    return _nbval_compare(self, test, ref, skip_compare)


def _runtest(self):
    """nbval's run of a cell; an ``nbval-ignore-output`` cell's kinds of
    output are compared (only)."""
    self.kinds_only = not self.options["check"]
    if self.kinds_only:
        # a copy of nbval's defaultdict(bool) of this cell's options
        self.options = copy.copy(self.options)
        self.options["check"] = True
    return _nbval_runtest(self)


IPyNbCell.compare_outputs = _compare
IPyNbCell.runtest = _runtest

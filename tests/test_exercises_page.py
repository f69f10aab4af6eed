"""The static page's exercise checks: normlab.exercises.page_check is the notebook's check, and the page's
JavaScript (js/src/page/answers.js) judges what a reader types as normlab.exercises.verdict does.

So the answers are written once, in the chapter's check module, and mirrored: the page's choices
are judged here by verdict(), its numbers compared in JavaScript by the rule of verdict(), which
the node run below holds to, case by case, against Python.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from normlab import exercises

ROOT = Path(__file__).resolve().parents[1]
ANSWERS_JS = ROOT / "js" / "src" / "page" / "answers.js"
NODE = shutil.which("node")


@pytest.fixture(scope="module")
def specs() -> dict[str, dict | None]:
    return {label: exercises.page_check(label) for label in exercises.checks()}


def test_numbers_and_choices_get_a_page_check_and_other_answers_none(specs):
    kinds = {label: (spec or {}).get("kind") for label, spec in specs.items()}
    assert kinds["ex-worlds-count"] == "number" and specs["ex-worlds-count"]["answer"] == 8
    assert kinds["ex-svi-typo"] == kinds["ex-norms-second"] == kinds["ex-learn-sign"] == "choice"
    assert kinds["ex-learn-three-sweeps"] == "numbers" and kinds["ex-metric-hard-states"] == "set"
    assert kinds["ex-live-undo-kind"] == "choice"  # a word, offered with its choices: the step kinds
    assert [c["text"] for c in specs["ex-live-undo-kind"]["choices"] if c["correct"]] == ["evaluation"]
    assert all(k is not None for k in kinds.values()), [label for label, k in kinds.items() if k is None]
    json.dumps(specs, allow_nan=False)  # what the page embeds


def test_each_choice_is_judged_by_verdict(specs):
    choice = specs["ex-svi-typo"]
    assert [c["text"] for c in choice["choices"]] == ["UP", "RIGHT", "DOWN", "LEFT", "STAY"]
    assert [c["text"] for c in choice["choices"] if c["correct"]] == ["LEFT"]  # the chapter's solution
    assert [c["text"] for c in specs["ex-learn-sign"]["choices"] if c["correct"]] == ["down"]
    with pytest.raises(ValueError, match="no exercise"):
        exercises.page_check("ex-nope")


def test_the_page_answer_is_the_one_verdict_accepts(specs):
    for label, spec in specs.items():
        if spec is None or spec["kind"] == "choice":
            continue
        answer = set(spec["answer"]) if spec["kind"] == "set" else spec["answer"]
        assert exercises.verdict(label, answer) == f"{label}: correct.", label
        off = (spec["tolerance"] + 1e-3) * (1 if spec["kind"] == "number" else np.ones(len(spec["answer"])))
        if spec["kind"] != "set":
            assert exercises.verdict(label, np.asarray(spec["answer"]) + off) != f"{label}: correct.", label


def _typed(spec) -> list[tuple[str, object]]:
    """What a reader might type for ``spec``, with the Python value the notebook's check would get."""
    if spec["kind"] == "number":
        a, t = spec["answer"], spec["tolerance"]
        values = [a, a + 0.5 * t, a - 0.5 * t, a + t + 1e-3, a - 2 * t - 1e-2, round(a, 3)]
        return [(repr(v), v) for v in values]
    if spec["kind"] == "numbers":
        a = list(spec["answer"])
        cases = [a, [x + 0.5 * spec["tolerance"] for x in a], [x + 1e-2 for x in a], a[:-1], a + [0.0]]
        return [(", ".join(repr(x) for x in v), v) for v in cases]
    a = list(spec["answer"])
    cases = [a, a[::-1], a[:-1], a + [max(a) + 1], a + a[:1]]
    return [(", ".join(str(x) for x in v), set(v)) for v in cases]


@pytest.mark.skipif(NODE is None, reason="node is not installed")  # CI installs it
def test_the_page_judges_as_verdict_does(specs):
    cases = [
        (label, spec, text, exercises.verdict(label, value) == f"{label}: correct.")
        for label, spec in sorted(specs.items())
        if spec is not None and spec["kind"] != "choice"
        for text, value in _typed(spec)
    ]
    script = (
        f"import {{ judge }} from {json.dumps(ANSWERS_JS.as_uri())};\n"
        "let input = ''; process.stdin.on('data', (d) => (input += d));\n"
        "process.stdin.on('end', () => { const cases = JSON.parse(input);\n"
        "  console.log(JSON.stringify(cases.map(([spec, text]) => judge(spec, text).state))); });\n"
    )
    payload = json.dumps([[spec, text] for _, spec, text, _ in cases])
    out = subprocess.run(
        [NODE, "--input-type=module", "-e", script], input=payload, capture_output=True, text=True, timeout=60
    )
    assert out.returncode == 0, out.stderr
    states = json.loads(out.stdout)
    differ = [
        (label, text, ok, state) for (label, _, text, ok), state in zip(cases, states) if ok != (state == "correct")
    ]
    assert not differ, f"the page and verdict() disagree (label, typed, python correct, page state): {differ}"
    assert any(ok for *_, ok in cases) and not all(ok for *_, ok in cases)


def _with_a_word_answer(monkeypatch, label="ex-a-word"):
    """The checks and one more, ``label``, whose answer is a word with no choices: an answer the page
    cannot take (a label of its own: answers are cached by label)."""
    table = exercises.checks()
    table[label] = exercises.Check(label, answer=lambda: "evaluation")
    monkeypatch.setattr(exercises, "checks", lambda: table)


def test_a_word_without_choices_gets_no_page_check(monkeypatch):
    _with_a_word_answer(monkeypatch)
    assert exercises.page_check("ex-a-word") is None
    assert exercises.page_check("ex-worlds-count")["kind"] == "number"


def test_the_book_extension_puts_the_check_into_the_exercise(monkeypatch):
    _with_a_word_answer(monkeypatch)
    from docutils import nodes
    from docutils.frontend import get_default_settings
    from docutils.parsers.rst import Parser
    from docutils.utils import new_document
    from sphinx_exercise.nodes import exercise_enumerable_node, solution_node

    sys.path.insert(0, str(ROOT / "book" / "_ext"))
    try:
        import book_static
    finally:
        sys.path.remove(str(ROOT / "book" / "_ext"))
    doc = new_document("page", get_default_settings(Parser))
    for label in ("ex-worlds-count", "ex-a-word", "ex-worlds-tour"):
        ex = exercise_enumerable_node()
        ex["label"] = label
        ex += nodes.paragraph(text="How many?")
        doc += ex
    solution = solution_node()
    solution["label"] = "ex-worlds-count"  # a solution's label is not an exercise's
    doc += solution
    book_static.add_answer_checks(None, doc)
    raws = [(n.parent["label"], n.astext()) for n in doc.findall(nodes.raw)]
    assert [label for label, _ in raws] == ["ex-worlds-count"]  # no check for a word, none without a check
    html = raws[0][1]
    assert 'data-kind="answer"' in html and "normlab.js" in html
    assert "&quot;answer&quot;:8" in html and "&quot;label&quot;:&quot;ex-worlds-count&quot;" in html

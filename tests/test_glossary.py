"""The glossary covers every bold term of the book (issue: "the glossary covers every bold term").

A phrase in bold in a chapter's text is a term the reader should be able to look up: it must be a
glossary entry (book/glossary.md), up to case, a plural "s" and trailing punctuation. Emphasis that
is not a term is set in italics instead. Pseudo-code keywords in an algorithm box are the one
exception (KEYWORDS).
"""

import json
import re
from pathlib import Path

import pytest

BOOK = Path(__file__).resolve().parents[1] / "book"
KEYWORDS = {"while", "do", "end while", "return", "for", "if", "then", "end for", "end if"}


def glossary_terms() -> set[str]:
    text = (BOOK / "glossary.md").read_text()
    body = text.split("```{glossary}", 1)[1].rsplit("```", 1)[0]
    return {line.strip().lower() for line in body.splitlines() if line and not line.startswith(" ")}


def normal(phrase: str) -> str:
    p = " ".join(phrase.split()).strip().lower().rstrip(".:,;")
    return p


def bold_phrases(path: Path) -> list[str]:
    if path.suffix == ".ipynb":
        cells = json.loads(path.read_text())["cells"]
        texts = ["".join(c["source"]) for c in cells if c["cell_type"] == "markdown"]
    else:
        texts = [path.read_text()]
    return [m for t in texts for m in re.findall(r"\*\*([^*]+)\*\*", t)]


PAGES = sorted(BOOK.glob("[0-9][0-9]_*.ipynb")) + [BOOK / "intro.md"]


def test_the_glossary_parses():
    terms = glossary_terms()
    assert {"norm", "advantage", "feature aliasing", "violation floors", "step", "episode"} <= terms


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_every_bold_term_is_in_the_glossary(page):
    terms = glossary_terms()
    missing = []
    for phrase in bold_phrases(page):
        p = normal(phrase)
        if p in terms or p.rstrip("s") in terms or p in KEYWORDS:
            continue
        missing.append(phrase)
    assert not missing, f"{page.name}: bold phrases that are not glossary terms (add them, or use italics): {missing}"

"""normlab.base.safe_text: names of any bytes shown (never fatal), CSV cells that a spreadsheet never runs."""

import os

import pytest

from normlab.base.safe_text import FORMULA_START, printable, show_name, show_path, spreadsheet_text

TRICKY = [
    "plain.json",
    os.fsdecode(b"caf\xe9"),  # Latin-1 bytes: not UTF-8
    "caf\\xe9",  # the same letters, written out
    "café",
    "a\nb",
    "a\\u000ab",
    "\u202eevil.json",  # a right-to-left override
    "\t=tab",
    "\\",
    "\\\\",
    "x\udcff",
    "x\\xff",
]


def test_show_name_is_printable_utf8_and_tells_every_name_apart():
    shown = [show_name(n) for n in TRICKY]
    assert len(set(shown)) == len(TRICKY)
    for s in shown:
        s.encode("utf-8")  # no lone surrogate left
        assert s.isprintable(), s
    assert show_name(os.fsencode(TRICKY[1])) == "caf\\xe9" == shown[1]
    assert shown[2] == "caf\\\\xe9" and shown[3] == "café" and shown[4] == "a\\u000ab" and shown[0] == "plain.json"
    with pytest.raises(TypeError, match="str or bytes"):
        show_name(3)


def test_show_path_and_printable():
    assert show_path(os.path.join("gr\\p", os.fsdecode(b"\xff.json"))) == "gr\\\\p/\\xff.json"
    assert printable("cannot read 'a\\b" + os.fsdecode(b"\xe9") + "'\n") == "cannot read 'a\\b\\xe9'\\u000a"


@pytest.mark.parametrize("start", sorted(FORMULA_START))
def test_text_that_starts_like_a_formula_gets_a_quote(start):
    assert spreadsheet_text(start + "HYPERLINK(1)") == "'" + start + "HYPERLINK(1)"


def test_other_text_is_unchanged_and_numbers_are_not_text():
    for text in ("", "a=b", "'=quoted", " =1", "{3}", "6x6"):
        assert spreadsheet_text(text) == text
    with pytest.raises(TypeError, match="must be a str"):
        spreadsheet_text(-1)

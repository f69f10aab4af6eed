"""Text from outside as normlab writes it: names of any bytes shown, CSV cells that never run.

- :func:`show_name`: a file or folder name, whatever its bytes (a zip made on Windows gives names
  that are not UTF-8), as printable text: a backslash is written ``\\\\``, a byte that is not UTF-8
  ``\\xNN``, a control or format character (a line break, a tab, a right-to-left override)
  ``\\uNNNN``. Two different names are always shown differently, so a shown name can serve as an id.
- :func:`printable`: the same for a message (a backslash stays as it is), so that a message that
  quotes such a name can be printed and written to any file.
- :func:`spreadsheet_text`: a text cell of a CSV file that a spreadsheet shows and never runs as a
  formula (the OWASP guard against CSV injection): text that starts with ``=``, ``+``, ``-``, ``@``,
  a tab, a carriage return or a line feed gets a leading ``'``. Only text is guarded: a number is
  written as a number (a negative number is not text).
"""

from __future__ import annotations

import os
import unicodedata
from pathlib import PurePath

__all__ = ["FORMULA_START", "show_name", "show_path", "printable", "spreadsheet_text"]

#: First characters that make a spreadsheet read a cell as a formula (or strip to one that does).
FORMULA_START = frozenset("=+-@\t\r\n")
_HIDDEN = frozenset(("Cc", "Cf", "Zl", "Zp"))  # controls, format characters, line and paragraph separators


def _escaped(text: str, backslash: bool) -> str:
    out = []
    for ch in text:
        code = ord(ch)
        if ch == "\\" and backslash:
            out.append("\\\\")
        elif 0xDC80 <= code <= 0xDCFF:  # a byte that is not UTF-8, as os.fsdecode keeps it (surrogateescape)
            out.append(f"\\x{code - 0xDC00:02x}")
        elif 0xD800 <= code <= 0xDFFF or unicodedata.category(ch) in _HIDDEN:
            out.append(f"\\u{code:04x}")
        else:
            out.append(ch)
    return "".join(out)


def show_name(name: str | bytes) -> str:
    """``name`` (one file or folder name, str as ``os.listdir`` gives it, or bytes) as printable text.

    The escapes are those of the module docstring; the result never holds a byte that UTF-8 cannot
    write, and distinct names give distinct results.
    """
    text = os.fsdecode(name) if isinstance(name, bytes) else name
    if not isinstance(text, str):
        raise TypeError(f"name must be str or bytes, got {type(name).__name__}")
    return _escaped(text, backslash=True)


def show_path(path: PurePath) -> str:
    """A relative ``path`` as its :func:`show_name` parts joined by ``/``."""
    return "/".join(show_name(part) for part in PurePath(path).parts)


def printable(text: str) -> str:
    """``text`` with undecodable bytes, lone surrogates and control or format characters escaped."""
    return _escaped(str(text), backslash=False)


def spreadsheet_text(text: str) -> str:
    """``text`` as a CSV cell that no spreadsheet runs: a leading ``'`` if it starts like a formula."""
    if not isinstance(text, str):
        raise TypeError(f"text must be a str, got {type(text).__name__}")
    return "'" + text if text[:1] in FORMULA_START else text

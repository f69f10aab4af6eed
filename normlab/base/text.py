"""Printing for the book's column: a one-line ``Name(field=value, ...)`` repr wrapped to fit.

The book prints at most :data:`PRINT_WIDTH` characters a line (book/ruff.toml, and the CSS of
book/_assets/normlab-book.css wraps longer lines, which breaks a table's columns). ``repr`` stays
one line, as Python expects; ``str`` wraps at the fields:

    >>> print(wrap_fields("Run(steps=2000, episodes=20, instructions=2000)", width=30))
    Run(steps=2000, episodes=20,
        instructions=2000)
"""

from __future__ import annotations

#: Characters a printed line may have in the book's column at a laptop's width.
PRINT_WIDTH = 76


def wrap_fields(text: str, width: int = PRINT_WIDTH) -> str:
    """``text``, a ``Name(a, b, ...)`` repr, broken after ", " so no line exceeds ``width`` where it can."""
    if len(text) <= width or "(" not in text:
        return text
    head, _, rest = text.partition("(")
    indent = " " * (len(head) + 1)
    parts = rest.split(", ")
    lines, line = [], head + "("
    for i, part in enumerate(parts):
        piece = part + ("," if i < len(parts) - 1 else "")
        fresh = line.endswith("(") or line == indent
        candidate = line + piece if fresh else f"{line} {piece}"
        if len(candidate) > width and not fresh:
            lines.append(line)
            line = indent + piece
        else:
            line = candidate
    lines.append(line)
    return "\n".join(lines)


def short(value, n: int = 60) -> str:
    """``repr(value)`` cut to ``n`` characters (a value read from a file can be huge)."""
    text = repr(value)
    return text if len(text) <= n else text[: n - 3] + "..."

"""A package's public names imported when first used (PEP 562), so that importing it stays cheap.

``normlab`` exports the sweep and teaching-session API, and ``normlab.study`` its analysis, but
``normlab reproduce`` needs neither: importing them with the package cost every command ~0.17 s
(the sweep store, the session format, the study's models). :func:`lazy_exports` gives a package a
module ``__getattr__`` and ``__dir__`` that import a name's module the first time the name is
read (``normlab.TeachingSession``, ``from normlab import run_sweep``, ``from normlab.study import
*``) and keep it in the package, so the next read is a plain attribute. Each package also lists
the same imports under ``if TYPE_CHECKING:`` for type checkers and for ``tests/test_layers.py``
(which reads import statements); ``tests/test_imports.py`` checks that the two lists agree.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping

__all__ = ["lazy_exports"]


def lazy_exports(
    package: str, table: Mapping[str, str], namespace: dict, fallback: Callable[[str], object] | None = None
) -> tuple[Callable[[str], object], Callable[[], list[str]]]:
    """``__getattr__`` and ``__dir__`` for ``package`` (its ``__name__``) whose ``table`` maps a
    public name to the module that defines it (absolute, or relative to ``package`` with a leading
    dot). ``namespace``: the package's ``globals()``, where a loaded name is kept. ``fallback``:
    called with a name that is not in ``table`` (its result is returned; it raises AttributeError
    for an unknown name); without it, a submodule of ``package`` of that name is imported, else
    AttributeError names the package and the name.
    """

    def __getattr__(name: str):
        where = table.get(name)
        if where is not None:
            value = getattr(importlib.import_module(where, package), name)
            namespace[name] = value
            return value
        if fallback is not None:
            return fallback(name)
        if not name.startswith("__"):
            try:
                return importlib.import_module(f"{package}.{name}")
            except ModuleNotFoundError as e:
                if e.name != f"{package}.{name}":
                    raise
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__() -> list[str]:
        return sorted(set(namespace) | set(table))

    return __getattr__, __dir__

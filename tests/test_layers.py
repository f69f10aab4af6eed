"""normlab's house plan: imports go one way, from the command line down to the core, with no cycles.

Layers, bottom to top (``normlab/__init__.py`` describes them): ``base`` < ``core`` < ``run`` <
``teach`` < ``views`` < ``sweeps`` and ``study`` < the top (``cli`` and its ``commands``,
``exercises``, the package itself). Views sit below sweeps and the study because those write figures of their results;
views draw what ``run`` and ``teach`` make. A module may import its own layer or lower ones, never a higher one or a sibling of its
rank, and never a private name (``_x``) of another module. Every import counts, also one inside a
function: an import deferred to dodge a cycle is still a cycle.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "normlab"
RANK = {"base": 0, "core": 1, "run": 2, "teach": 3, "views": 4, "sweeps": 5, "study": 5}
TOP = 6


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules() -> dict[str, Path]:
    return {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def layer(module: str) -> tuple[str, int]:
    """(layer name, rank) of a dotted normlab module name."""
    parts = module.split(".")
    if len(parts) > 1 and parts[1] in RANK:
        return parts[1], RANK[parts[1]]
    return "top", TOP


def imports(module: str, path: Path, known: dict[str, Path]) -> list[tuple[int, str, tuple[str, ...]]]:
    """Every normlab import of one module: (line, imported module, names taken from it)."""
    is_pkg = path.name == "__init__.py"
    package = module if is_pkg else module.rpartition(".")[0]
    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if not target.startswith("normlab"):
                continue
            names = tuple(a.name for a in node.names)
            subs = [f"{target}.{n}" for n in names if f"{target}.{n}" in known]
            if subs:  # `from . import style`: the module imported is the submodule
                found += [(node.lineno, s, ()) for s in subs]
            else:
                found.append((node.lineno, target, names))
        elif isinstance(node, ast.Import):
            found += [(node.lineno, a.name, ()) for a in node.names if a.name.startswith("normlab")]
    return found


def graph() -> dict[str, list[tuple[int, str, tuple[str, ...]]]]:
    known = modules()
    return {m: imports(m, p, known) for m, p in known.items()}


def test_the_layers_are_the_documented_sub_packages():
    found = {p.name for p in PACKAGE.iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    assert found == set(RANK) | {"exercises", "commands"}, found
    flat = sorted(p.stem for p in PACKAGE.glob("*.py"))
    assert flat == ["__init__", "__main__", "_legacy", "cli"], f"modules outside the layers: {flat}"


def test_imports_go_down_only():
    known = modules()
    bad = []
    for module, found in graph().items():
        name, rank = layer(module)
        for line, target, _ in found:
            if target == "normlab" and name != "top":
                bad.append(f"{module}:{line} imports the package normlab itself (import from its layer)")
                continue
            if target not in known and target != "normlab":
                bad.append(f"{module}:{line} imports {target}, which is not a normlab module (an old flat path?)")
                continue
            tname, trank = layer(target)
            if trank > rank or (trank == rank and tname != name):
                bad.append(f"{module}:{line} ({name}) imports {target} ({tname})")
    assert not bad, "imports that go up or sideways:\n" + "\n".join(bad)


def test_no_private_name_crosses_a_module():
    bad = [
        f"{module}:{line} takes {n} from {target}"
        for module, found in graph().items()
        for line, target, names in found
        for n in names
        if n.startswith("_") and not n.startswith("__") and target != module
    ]
    assert not bad, "private names imported across modules:\n" + "\n".join(bad)


def test_no_cycles():
    edges = {m: {t for _, t, _ in found if t != m and t in modules()} for m, found in graph().items()}
    # a package's __init__ importing its own modules is not a cycle of the design; drop those edges
    edges = {m: {t for t in ts if not t.startswith(m + ".")} for m, ts in edges.items()}
    cycles, state = [], {}

    def visit(m, stack):
        state[m] = "open"
        for t in sorted(edges.get(m, ())):
            if state.get(t) == "open":
                cycles.append(" -> ".join(stack[stack.index(t) :] + [t]))
            elif t not in state:
                visit(t, stack + [t])
        state[m] = "done"

    for m in sorted(edges):
        if m not in state:
            visit(m, [m])
    assert not cycles, "import cycles:\n" + "\n".join(cycles)


def _moved():
    from normlab._legacy import MOVED

    return sorted(MOVED.items())


@pytest.mark.parametrize(("old", "new"), _moved())
def test_every_old_flat_path_still_imports_the_same_module(old, new):
    import importlib

    import normlab

    legacy = importlib.import_module(old)
    moved = importlib.import_module(new)
    assert legacy is moved and moved.__name__ == new
    assert getattr(normlab, old.split(".")[1]) is moved  # `nl.worlds.X` as before


def test_an_unknown_attribute_of_normlab_is_still_an_attribute_error():
    import normlab

    with pytest.raises(AttributeError, match="no attribute 'wrolds'"):
        normlab.wrolds  # noqa: B018

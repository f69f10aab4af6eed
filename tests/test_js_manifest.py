"""The JavaScript twin mirrors normlab one module per module: js/manifest.json, checked.

Every JS core module (js/src/core/*.js) is listed once with its Python partner, the vector family
that tools/generate/make_js_vectors.py writes for it from Python, and the JS test that checks it against
that family. A partner is named by its dotted path in the package's new layout
(``normlab.core.learning``); its file may be at that path or, until the move into sub-packages
lands, at the old flat one (``normlab/learning.py``). The page (js/src/page/) has no partner.
"""

import importlib
import importlib.util
import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
JS = ROOT / "js"
MANIFEST = JS / "manifest.json"
#: The sub-packages of the layout (issue #17), bottom to top.
PACKAGES = ("base", "core", "run", "teach", "sweeps", "study", "views")


def _entries() -> list[dict]:
    return json.loads(MANIFEST.read_text(encoding="utf-8"))["modules"]


def _families() -> set[str]:
    spec = importlib.util.spec_from_file_location("make_js_vectors", ROOT / "tools" / "generate" / "make_js_vectors.py")
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    return set(tool.FAMILIES)


ENTRIES = _entries()
FAMILIES = _families()


def _name(entry: dict) -> str:
    return entry.get("js", "?")


def test_every_core_module_is_in_the_manifest_once():
    listed = [e.get("js") for e in ENTRIES]
    for path in sorted((JS / "src" / "core").glob("*.js")):
        rel = path.relative_to(JS).as_posix()
        n = listed.count(rel)
        assert n == 1, f"{rel} is listed {n} times in js/manifest.json (a JS core module is listed exactly once)"
    for rel in listed:
        assert rel and (JS / rel).is_file(), f"js/manifest.json lists {rel!r}, which is not a file under js/"
        assert rel.startswith("src/core/"), f"js/manifest.json lists {rel!r}: only the core (src/core/) has partners"


def test_every_vector_family_belongs_to_one_module():
    named = [e.get("vectors") for e in ENTRIES]
    for rel in named:
        assert named.count(rel) == 1, (
            f"the vector family {rel} is named by {named.count(rel)} modules of js/manifest.json"
        )
    for path in sorted((JS / "test" / "vectors").glob("*.json")):
        rel = path.relative_to(JS).as_posix()
        assert rel in named, f"{rel} is a vector family that no module of js/manifest.json names"


@pytest.mark.parametrize("entry", ENTRIES, ids=_name)
def test_the_entry_is_complete(entry):
    missing = {"python", "js", "vectors", "test"} - set(entry)
    assert not missing, f"js/manifest.json: {_name(entry)} lacks {sorted(missing)}"


@pytest.mark.parametrize("entry", ENTRIES, ids=_name)
def test_the_python_partner_exists(entry):
    js, python = entry["js"], entry["python"]
    parts = python.split(".")
    if parts[0] != "normlab":  # a library's class, such as numpy.random.Generator
        module, attr = python.rsplit(".", 1)
        assert hasattr(importlib.import_module(module), attr), f"{js}: its partner {python} does not exist"
        return
    assert len(parts) == 3 and parts[1] in PACKAGES, (
        f"{js}: its partner {python!r} is not named by its path in the layout (normlab.<package>.<module>, "
        f"package one of {', '.join(PACKAGES)})"
    )
    new, flat = ROOT.joinpath(*parts).with_suffix(".py"), ROOT / "normlab" / f"{parts[2]}.py"
    assert new.is_file() or flat.is_file(), (
        f"{js}: its partner {python} is neither {new.relative_to(ROOT)} nor {flat.relative_to(ROOT)}"
    )
    assert Path(js).stem == parts[2], f"{js}: a JS core module is named as its partner, {parts[2]}.js"


@pytest.mark.parametrize("entry", ENTRIES, ids=_name)
def test_the_vectors_are_generated_and_read_by_the_modules_test(entry):
    js, vectors, test = entry["js"], entry["vectors"], entry["test"]
    family = Path(vectors).stem
    assert vectors.startswith("test/vectors/") and (JS / vectors).is_file(), (
        f"{js}: its vector file {vectors} is missing"
    )
    assert family in FAMILIES, (
        f"{js}: {vectors} is not a family of tools/generate/make_js_vectors.py (vectors are generated)"
    )
    assert (JS / test).is_file(), f"{js}: its test {test} is missing"
    source = (JS / test).read_text(encoding="utf-8")
    assert re.search(rf"""vectors\(\s*["']{re.escape(family)}["']\s*\)""", source), (
        f'{js}: its test {test} does not read the vector family {family!r} (vectors("{family}"))'
    )
    module = Path(js).name
    assert f"../src/core/{module}" in source, f"{js}: its test {test} does not import it"


def test_the_manifest_is_what_the_page_is_not():
    """The page's modules have no Python partner and are not in the manifest."""
    page = {p.relative_to(JS).as_posix() for p in (JS / "src" / "page").glob("*.js")}
    assert page, "js/src/page/ holds the page's modules"
    assert not page & {e["js"] for e in ENTRIES}

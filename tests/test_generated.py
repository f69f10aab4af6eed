"""tools/generate/check_generated.py (make check-generated): each check fails on a stale copy and names the file.

Every test works on a copy of the committed files in a temporary folder (``--root``), made stale
there; the checkout is never changed. The checks on the whole checkout are ``make check-generated``
(about 2 minutes: it regenerates every vector file and the whole class).
"""

from __future__ import annotations

import copy
import importlib.util
import io
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

ROOT = Path(__file__).resolve().parents[1]


def _load():
    spec = importlib.util.spec_from_file_location("check_generated", ROOT / "tools" / "generate" / "check_generated.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclass looks its module up
    spec.loader.exec_module(module)
    return module


check = _load()


def _copy(rel: str, root: Path) -> Path:
    src, dst = ROOT / rel, root / rel
    dst.parent.mkdir(parents=True, exist_ok=True)
    (shutil.copytree if src.is_dir() else shutil.copy)(src, dst)
    return dst


def _paths(stale) -> list[str]:
    return sorted(s.path for s in stale)


# -- vectors ----------------------------------------------------------------------------------------------
def test_a_stale_vector_file_is_named_with_its_command(tmp_path):
    path = _copy("js/test/vectors/metrics.json", tmp_path)
    assert check.check_vectors(tmp_path, ["metrics"]) == []
    data = json.loads(path.read_text())
    data["cases"][0]["goal_success_H7"] *= 1 + 1e-12 / 2  # within VECTOR_TOLERANCE: another CPU's bits
    path.write_text(json.dumps(data))
    assert check.check_vectors(tmp_path, ["metrics"]) == []
    data["cases"][0]["goal_success_H7"] *= 1 + 1e-9
    path.write_text(json.dumps(data))
    abstraction, metrics = check.check_vectors(tmp_path, ["abstraction", "metrics"])
    assert abstraction.path == "js/test/vectors/abstraction.json" and "missing" in abstraction.why  # not copied
    assert metrics.path == "js/test/vectors/metrics.json" and "/cases[0]/goal_success_H7" in metrics.why
    assert "make generate-vectors" in metrics.rebuild and "make_js_vectors.py metrics" in metrics.rebuild


# -- the synthetic class ----------------------------------------------------------------------------------
def test_a_stale_class_file_is_named(tmp_path):
    folder = _copy("book/data/class_study", tmp_path)
    only = {"no_rule/person-04.json", "bad/truncated.json"}
    assert check.check_class(tmp_path, only=only, node=None) == []
    person = folder / "no_rule" / "person-04.json"
    d = json.loads(person.read_text())
    d["steps"][5]["weights"][2] *= 1 + 1e-13  # within the tolerance
    person.write_text(json.dumps(d, indent=1))
    assert check.check_class(tmp_path, only=only, node=None) == []
    d["steps"][5]["weights"][2] += 1e-6
    person.write_text(json.dumps(d, indent=1))
    truncated = folder / "bad" / "truncated.json"  # not JSON: compared as text
    truncated.write_text(truncated.read_text().replace('"seed": 999', '"seed": 998'))
    (folder / "no_rule" / "person-10.json").unlink()
    (folder / "no_rule" / "person-99.json").write_text("{}")
    stale = check.check_class(tmp_path, only=only, node=None)
    assert _paths(stale) == [
        "book/data/class_study/bad/truncated.json",
        "book/data/class_study/no_rule/person-04.json",
        "book/data/class_study/no_rule/person-10.json",
        "book/data/class_study/no_rule/person-99.json",
    ]
    why = {s.path.rsplit("/", 1)[1]: s.why for s in stale}
    assert "/steps[5]/weights[2]" in why["person-04.json"]
    assert "998 != 999" in why["truncated.json"]  # committed != fresh
    assert why["person-10.json"] == "missing" and "not a file the generator writes" in why["person-99.json"]
    assert all("make generate-class" in s.rebuild for s in stale)


def test_file_differences():
    assert check.file_differences('{"a": 0.1, "n": 3}', '{"a": 0.10000000000000002, "n": 3}') is None
    assert "/n" in check.file_differences('{"a": 0.1, "n": 3}', '{"a": 0.1, "n": 4}')
    assert check.file_differences('{"a": 0.1', '{"a": 0.10000000000000002') is None  # cut JSON: as text
    assert check.file_differences('{"a": 0.1', '{"a": 0.2') is not None
    assert check.file_differences("see you Monday\n", "see you Tuesday\n") is not None


# -- results/ ---------------------------------------------------------------------------------------------
def _results_copy(root: Path, pictures: bool = False) -> Path:
    names = ["config.json", "summary.json", "mean_curves.csv"] + (list(check.PICTURES) if pictures else [])
    for name in names:
        _copy(f"results/fig2/{name}", root)
    return root / "results" / "fig2"


def test_results_config_must_be_what_reproduce_runs(tmp_path):
    folder = _results_copy(tmp_path)
    assert check.check_results(tmp_path, ["results/fig2"], parts=["config"]) == []
    cfg = json.loads((folder / "config.json").read_text())
    cfg["episodes"] = 19
    (folder / "config.json").write_text(json.dumps(cfg, indent=2))
    (stale,) = check.check_results(tmp_path, ["results/fig2"], parts=["config"])
    assert stale.path == "results/fig2/config.json" and "/episodes" in stale.why
    assert "make generate-results" in stale.rebuild and "normlab reproduce --out results/fig2" in stale.rebuild


def test_results_rerun_finds_stale_numbers(tmp_path):
    """The 3x3 pure-evaluation condition is rerun: summary.json and mean_curves.csv must agree with it."""
    folder = _results_copy(tmp_path)
    summary = json.loads((folder / "summary.json").read_text())
    summary["conditions"]["3x3/0"]["mean_goal_success"] += 1e-9
    (folder / "summary.json").write_text(json.dumps(summary, indent=2))
    lines = (folder / "mean_curves.csv").read_text().splitlines(keepends=True)
    i = next(i for i, line in enumerate(lines) if line.startswith("3x3,0,5,"))
    cells = lines[i].split(",")
    cells[3] = format(float(cells[3]) + 1e-4, ".6g")  # goal success at step 5
    lines[i] = ",".join(cells)
    (folder / "mean_curves.csv").write_text("".join(lines))
    stale = check.check_results(tmp_path, ["results/fig2"], parts=["runs"])
    assert _paths(stale) == ["results/fig2/mean_curves.csv", "results/fig2/summary.json"]
    why = {s.path: s.why for s in stale}
    assert "/conditions/3x3/0/mean_goal_success" in why["results/fig2/summary.json"]
    assert "3x3, teacher 0, step 5, goal_success" in why["results/fig2/mean_curves.csv"]


def test_printed_close():
    assert check.printed_close("0.385898", 0.3858984) and not check.printed_close("0.385899", 0.3858984)
    assert check.printed_close("0.385899", 0.3858985 + 1e-13)  # either print of a number on the edge
    assert check.printed_close("0.385898", 0.3858985 - 1e-13)
    assert check.printed_close("", None) and check.printed_close("", float("nan"))
    assert not check.printed_close("", 0.5) and not check.printed_close("0.5", None)
    assert check.printed_close("-0.0326608", -0.03266080000001) and not check.printed_close("-0.0326609", -0.0326608)


def _png(pixels: np.ndarray) -> bytes:
    out = io.BytesIO()
    Image.fromarray(pixels.astype(np.uint8)).save(out, format="PNG")
    return out.getvalue()


def test_png_and_pdf_differences():
    base = np.full((20, 30, 3), 200)
    assert check.png_differences(_png(base), _png(base)) is None
    nudged = base.copy()
    nudged[3, 4, 0] += 1  # one rounding step of an edge's coverage
    assert check.png_differences(_png(base), _png(nudged)) is None
    moved = base.copy()
    moved[3:6, 4:9] = 0
    assert "15 pixels differ by up to 200" in check.png_differences(_png(base), _png(moved))
    assert "size 30x20 != 30x21" in check.png_differences(_png(base), _png(np.full((21, 30, 3), 200)))
    import zlib

    def pdf(box: str, content: bytes) -> bytes:
        body = zlib.compress(content)
        return (
            b"%PDF-1.4\n<< /MediaBox [ 0 0 "
            + box.encode()
            + b" 624 ] /Length %d >>\nstream\n" % len(body)
            + (body + b"\nendstream\n%%EOF\n")
        )

    line = b"0 0 m 482.2437098911 1.5 l S"
    assert check.pdf_differences(pdf("482.2437098911", line), pdf("482.2437098911", line)) is None
    a = pdf("482.2437098911", line)
    assert check.pdf_differences(a, pdf("482.2437098912", line.replace(b"8911", b"8912"))) is None  # last bits
    assert check.pdf_differences(a, pdf("483.7944299879", line)) is not None
    assert check.pdf_differences(a, pdf("482.2437098911", line.replace(b"1.5", b"2.5"))) is not None


def test_results_pictures_are_redrawn_and_compared(tmp_path):
    folder = _results_copy(tmp_path, pictures=True)
    png = np.asarray(Image.open(folder / "abstraction.png").convert("RGB")).copy()
    png[10:14, 10:14] = 255 - png[10:14, 10:14]
    Image.fromarray(png).save(folder / "abstraction.png")
    pdf = (folder / "figure2.pdf").read_bytes()
    box = re.search(rb"/MediaBox \[ 0 0 ([\d.]+)", pdf).group(1)
    (folder / "figure2.pdf").write_bytes(pdf.replace(box, b"%.4f" % (float(box) + 2)))
    stale = check.check_results(tmp_path, ["results/fig2"], parts=["pictures"])
    assert _paths(stale) == ["results/fig2/abstraction.png", "results/fig2/figure2.pdf"]
    assert all(s.rebuild.startswith("normlab figure results/fig2") for s in stale)


# -- notebooks --------------------------------------------------------------------------------------------
CHAPTER = "book/04_learning_from_feedback.ipynb"


def test_a_notebook_not_saved_as_a_run_is_named(tmp_path, capsys):
    path = _copy(CHAPTER, tmp_path)
    assert check.check_notebooks(tmp_path) == []
    nb = json.loads(path.read_text())
    good = copy.deepcopy(nb)
    code = [c for c in nb["cells"] if c["cell_type"] == "code"]
    code[2]["execution_count"] = 7  # a cell run again by hand
    nb["metadata"]["widgets"] = {"application/vnd.jupyter.widget-state+json": {"state": {}}}
    path.write_text(json.dumps(nb))
    (stale,) = check.check_notebooks(tmp_path)
    assert stale.path == CHAPTER and "execution counts" in stale.why and "widget state" in stale.why
    assert "make generate-notebooks" in stale.rebuild and CHAPTER in stale.rebuild
    assert check.main(["--only", "notebooks", "--root", str(tmp_path)]) == 1
    assert f"stale: {CHAPTER}: " in capsys.readouterr().err
    last = [c for c in good["cells"] if c["cell_type"] == "code"][-1]
    last["execution_count"] = None  # a cell not run
    last["metadata"]["execution"] = {"iopub.status.busy": "2026-12-24T10:00:00.000000Z"}
    path.write_text(json.dumps(good))
    (stale,) = check.check_notebooks(tmp_path)
    assert "not 1.." in stale.why and "timings" in stale.why
    path.write_text(json.dumps(json.loads((ROOT / CHAPTER).read_text())))
    assert check.main(["--only", "notebooks", "--root", str(tmp_path)]) == 0


# -- the targets ------------------------------------------------------------------------------------------
@pytest.mark.skipif(shutil.which("make") is None, reason="no make")
def test_make_generate_runs_every_generator_then_the_notebooks():
    env = {k: v for k, v in os.environ.items() if k not in ("MAKEFLAGS", "MFLAGS", "MAKELEVEL")}

    def dry_run(target: str) -> list[str]:
        """The commands ``make -n target`` would run that generate or check (not the set-up's pip lines)."""
        cmd = ["make", "-n", "-s", "BIN=.venv/bin", target]
        out = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, check=True).stdout
        return [line for line in out.splitlines() if "tools/" in line or "normlab reproduce" in line]

    commands = dry_run("generate")
    assert commands == [
        ".venv/bin/python tools/generate/make_js_vectors.py",
        ".venv/bin/python tools/generate/make_synthetic_sessions.py",
        ".venv/bin/normlab reproduce --out results/fig2",
        ".venv/bin/normlab reproduce --preset reference --out results/reference",
        ".venv/bin/python tools/book/execute_notebooks.py",
    ]
    assert dry_run("check-generated") == [".venv/bin/python tools/generate/check_generated.py"]


def test_tools_readme_names_every_tool():
    readme = (ROOT / "tools" / "README.md").read_text()
    tools = sorted(p.relative_to(ROOT).as_posix() for p in (ROOT / "tools").rglob("*") if p.suffix in (".py", ".sh"))
    assert tools and [t for t in tools if f"`{t}`" not in readme] == []
    assert "`book/_ext/book_static.py`" in readme

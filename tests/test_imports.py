"""Start-up stays light: ``import normlab``, ``normlab --help`` and the fast path load neither torch
nor matplotlib (issue 20, item 1); torch comes in when a torch-typed API is used.

Each check runs in a fresh interpreter, since this test session has imported both long ago.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("torch", "matplotlib")


def run_python(args: list[str]) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    return subprocess.run([sys.executable, *args], env=env, capture_output=True, text=True, timeout=180, cwd=ROOT)


def loaded_after(code: str) -> dict:
    """Which heavy packages are in ``sys.modules`` after running ``code`` in a fresh interpreter."""
    report = f"import json, sys; print(json.dumps({{m: m in sys.modules for m in {HEAVY!r}}}))"
    p = run_python(["-c", code + "\n" + report])
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout.strip().splitlines()[-1])


def test_import_normlab_loads_neither_torch_nor_matplotlib():
    assert loaded_after("import normlab") == {"torch": False, "matplotlib": False}


def test_help_loads_neither_torch_nor_matplotlib():
    # -X importtime lists every module the real command imports, one line each, on stderr
    p = run_python(["-X", "importtime", "-m", "normlab", "--help"])
    assert p.returncode == 0 and "usage" in p.stdout, p.stderr[-2000:]
    names = [line.rsplit("|", 1)[-1].strip() for line in p.stderr.splitlines() if line.startswith("import time:")]
    assert "normlab.cli" in names  # the listing is the command's
    assert [n for n in names if n.split(".")[0] in HEAVY] == []


FAST_PATH = """
import numpy as np
import normlab as nl

s = nl.TeachingSession("6x6", seed=1)
s.propose()
s.instruct(nl.Action.UP)
s.propose()
s.evaluate(1)
s.run_teacher(3)
s.to_json()
r = nl.TeachingSession("6x6", teach_on="rooms", seed=2)
r.instruct(nl.Action.RIGHT)
r.ground_policy()
w = nl.paper_world("3x3")
teacher = nl.MixedTeacher(nl.DemonstrationTeacher(w), nl.EvaluativeTeacher(w), 0.5)
nl.train(w, teacher, np.random.default_rng(0), nl.LearnerConfig(instruction_steps=5), nl.TrainingConfig(episodes=2, max_steps=5))
"""


def test_the_fast_path_never_loads_torch():
    assert loaded_after(FAST_PATH) == {"torch": False, "matplotlib": False}


def test_a_torch_typed_api_loads_torch_and_returns_tensors():
    code = """
import normlab as nl
plan = nl.soft_value_iteration(nl.paper_world("3x3"), [0.0, -1.0, -1.0, -5.0, 10.0])
assert type(plan.policy).__module__.startswith("torch"), type(plan.policy)
"""
    assert loaded_after(code) == {"torch": True, "matplotlib": False}


def _in_modules_after(code: str, names: tuple[str, ...]) -> dict:
    report = f"import json, sys; print(json.dumps({{m: m in sys.modules for m in {names!r}}}))"
    p = run_python(["-c", code + "\n" + report])
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout.strip().splitlines()[-1])


def test_numba_and_scipy_load_at_the_first_fast_call_not_at_import():
    """The kernels (numba, ~0.6 s) are imported by normlab.core.backend when a fast plan or update
    first runs, so ``import normlab`` and ``normlab --help`` do without them."""
    assert _in_modules_after("import normlab", ("numba", "scipy")) == {"numba": False, "scipy": False}
    p = run_python(["-X", "importtime", "-m", "normlab", "--help"])
    names = {line.rsplit("|", 1)[-1].strip().split(".")[0] for line in p.stderr.splitlines() if "import time:" in line}
    assert p.returncode == 0 and not names & {"numba", "scipy"}, sorted(names & {"numba", "scipy"})
    assert _in_modules_after(FAST_PATH, ("numba",)) == {"numba": True}  # the fast path does use them


def test_redrawing_a_folder_loads_neither_torch_nor_the_kernels(tmp_path):
    """``normlab figure DIR`` draws the violation floors in numpy: no torch, no numba (issue 20, item 2)."""
    code = f"""
from normlab.views.figures import redraw
redraw({str(ROOT / "results" / "fig2")!r}, {str(tmp_path)!r})
"""
    assert _in_modules_after(code, ("torch", "numba", "matplotlib")) == {
        "torch": False,
        "numba": False,
        "matplotlib": True,
    }
    assert sorted(p.name for p in tmp_path.iterdir()) == ["abstraction.png", "figure2.pdf", "figure2.png"]


def test_drawing_outside_ipython_does_not_import_ipython():
    """The notebook display hook is installed only inside an IPython kernel, which has imported
    IPython long before; elsewhere (``normlab reproduce``, ``normlab figure``) importing it cost 0.3 s."""
    code = "import matplotlib; matplotlib.use('Agg'); import normlab.views.figures"
    assert _in_modules_after(code, ("IPython", "matplotlib")) == {"IPython": False, "matplotlib": True}


def test_a_small_batch_trains_without_starting_numba_threads():
    """Two 3x3 runs (the small reproduce) go through the serial twins of the batch kernels: starting
    the thread pool cost ~8 ms a call on two shared cores, more than the arithmetic (issue 20, item 3)."""
    code = """
import numpy as np
import normlab as nl
from numba.np.ufunc import parallel
w = nl.paper_world("3x3")
teachers = [nl.DemonstrationTeacher(w), nl.DemonstrationTeacher(w)]
rngs = [np.random.default_rng(0), np.random.default_rng(1)]
nl.train_batch(w, teachers, rngs, nl.LearnerConfig(), nl.TrainingConfig(episodes=2, max_steps=10))
assert parallel._is_initialized is False, "the thread pool was started"
"""
    p = run_python(["-c", code])
    assert p.returncode == 0, p.stderr[-2000:]


def test_numba_threads_wait_passively_unless_the_environment_says_otherwise():
    code = """
import os
import normlab as nl
from normlab.core.learning import fast_plan
fast_plan(nl.paper_world("3x3"), [[0.0, -1.0, -1.0, -5.0, 10.0]], 10.0, 0.9, 50)
print(os.environ.get("OMP_WAIT_POLICY"))
"""
    env = {k: v for k, v in os.environ.items() if k != "OMP_WAIT_POLICY"}
    for given, expected in ((None, "PASSIVE"), ("ACTIVE", "ACTIVE")):
        run_env = dict(env, PYTHONPATH=str(ROOT), MPLBACKEND="Agg", **({"OMP_WAIT_POLICY": given} if given else {}))
        p = subprocess.run([sys.executable, "-c", code], env=run_env, capture_output=True, text=True, timeout=180)
        assert p.returncode == 0, p.stderr[-2000:]
        assert p.stdout.strip().splitlines()[-1] == expected


#: what `normlab reproduce` needs none of: the sweep store, the session format, the study's models
UNUSED_BY_REPRODUCE = ("normlab.sweeps.sweep", "normlab.teach.session", "normlab.study.analysis")


def test_import_normlab_and_the_parser_leave_sweeps_sessions_and_the_study_unloaded():
    """Their public names (normlab.run_sweep, normlab.TeachingSession, normlab.study.*) are imported
    when first read (normlab.base.lazy): importing them with the package cost every command ~0.17 s."""
    code = "import normlab\nfrom normlab.commands.parser import build_parser\nbuild_parser()"
    assert _in_modules_after(code, UNUSED_BY_REPRODUCE) == dict.fromkeys(UNUSED_BY_REPRODUCE, False)
    code = "import normlab\nnormlab.TeachingSession\nfrom normlab.study import analyse"
    assert _in_modules_after(code, UNUSED_BY_REPRODUCE) == {
        "normlab.sweeps.sweep": False,
        "normlab.teach.session": True,
        "normlab.study.analysis": True,
    }


def _type_checking_imports(init: Path, package: str) -> dict[str, str]:
    """name -> absolute module of the imports under ``if TYPE_CHECKING:`` in a package's __init__."""
    import ast
    import importlib.util

    found = {}
    for node in ast.parse(init.read_text()).body:
        if isinstance(node, ast.If) and getattr(node.test, "id", None) == "TYPE_CHECKING":
            for imp in node.body:
                module = importlib.util.resolve_name("." * imp.level + imp.module, package)
                found.update({a.name: module for a in imp.names})
    return found


def test_every_lazy_name_is_listed_for_type_checkers_and_is_the_defining_modules_object():
    import importlib
    import importlib.util

    for package in ("normlab", "normlab.study"):
        pkg = importlib.import_module(package)
        listed = _type_checking_imports(Path(pkg.__file__), package)
        table = {name: importlib.util.resolve_name(where, package) for name, where in pkg.LAZY.items()}
        assert table == listed, package
        assert set(table) <= set(pkg.__all__) and set(table) <= set(dir(pkg)), package
        for name, module in table.items():
            assert getattr(pkg, name) is getattr(importlib.import_module(module), name), (package, name)


def test_a_name_a_lazy_package_lacks_is_an_attribute_error_naming_it():
    from importlib import import_module

    import normlab
    import normlab.study

    for pkg, name in ((normlab, "no_such_name"), (normlab.study, "no_such_name")):
        try:
            getattr(pkg, name)
        except AttributeError as e:
            assert str(e) == f"module {pkg.__name__!r} has no attribute {name!r}"
        else:
            raise AssertionError(f"{pkg.__name__}.{name} did not raise")
    assert normlab.worlds is import_module("normlab.core.worlds")  # the old flat paths still resolve
    assert normlab.study.plots is import_module("normlab.study.plots")  # and submodules, as attributes

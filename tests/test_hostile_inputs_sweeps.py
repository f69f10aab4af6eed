"""Issue 19, sweeps and the cluster, as an attacker or a clumsy user: configs bounded before any work
(bytes, YAML aliases, every count; --dry-run builds no plan), duplicate keys refused, stored tasks
verified before they are trusted, everything on 127.0.0.1, a scheduler that is not one refused in
time, SIGTERM handled as Ctrl-C, and a damaged folder for `normlab figure` refused in one line."""

import json
import os
import resource
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from normlab.base.config_files import ConfigLimits
from normlab.cli import EXIT_TERMINATED, EXIT_USAGE, main
from normlab.sweeps.sweep_config import load_sweep, sweep_from_dict

ROOT = Path(__file__).resolve().parents[1]
ENV = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
BASE = {"worlds": ["3x3"], "episodes": 1, "max_steps": 4, "seeds": 2}
SMALL = {"base": BASE, "grid": {"teacher": [0.5, 1]}, "runs_per_task": 1}  # 4 tasks of one run


def one_line(capsys, prefix="normlab sweep: ") -> str:
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err and lines[0].startswith(prefix), err
    return lines[0]


def cli(*args, timeout=120, memory=2 * 2**30):
    """``python -m normlab ARGS`` in a subprocess with at most ``memory`` bytes and ``timeout`` seconds."""

    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (memory, memory))

    cmd = [sys.executable, "-m", "normlab", *map(str, args)]
    return subprocess.run(cmd, env=ENV, capture_output=True, text=True, timeout=timeout, preexec_fn=limit)


@pytest.fixture
def no_work(monkeypatch):
    """Fail if a task is computed or the plan is built: a bad config must be refused first."""

    def boom(*a, **k):
        raise AssertionError("computed or planned before checking the config")

    for name in ("run_task", "plan_tasks", "iter_tasks"):
        monkeypatch.setattr(f"normlab.sweeps.sweep.{name}", boom)


# --- 1. configs bounded before work starts ---------------------------------------------------


def laughs(levels=9) -> str:
    lines = [
        "base: {worlds: [3x3], episodes: 1, max_steps: 2, seeds: 1}",
        "grid:",
        "  beta:",
        "    a: &a [1,1,1,1,1,1,1,1,1]",
    ]
    prev = "a"
    for n in "bcdefghijk"[: levels - 1]:
        lines.append(f"    {n}: &{n} [" + ",".join([f"*{prev}"] * 9) + "]")
        prev = n
    return "\n".join(lines) + "\n"


def test_billion_laughs_is_one_line_quickly_and_in_little_memory(tmp_path):
    config = tmp_path / "laughs.yaml"
    config.write_text(laughs())
    assert config.stat().st_size < 500  # 9**9 values once expanded
    for extra in ([], ["--dry-run"]):
        p = cli("sweep", config, "--out", tmp_path / "out", *extra, timeout=60)
        assert p.returncode == EXIT_USAGE and len(p.stderr.strip().splitlines()) == 1, p.stderr
        assert "max_yaml_nodes = 100,000" in p.stderr and "Traceback" not in p.stderr
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    "text, match",
    [
        ("a: &a [*a]\n", "recursive YAML alias"),
        ("base: &b {worlds: [3x3], seeds: 1, beta: [*b]}\n", "recursive YAML alias"),
        ("base: {worlds: [3x3]}\ngrid: {beta: [1]}\nruns_per_task: 1\ngrid: {beta: [2]}\n", "'grid' is given twice"),
        ("base:\n  worlds: [3x3]\n  seeds: 1\n  seeds: 2\n", "'seeds' is given twice in one mapping, at lines 3 and 4"),
        ("[" * 5000 + "]" * 5000, "not YAML"),
    ],
)
def test_yaml_aliases_and_repeated_keys_are_refused_naming_them(tmp_path, capsys, no_work, text, match):
    config = tmp_path / "s.yaml"
    config.write_text(text)
    assert main(["sweep", str(config), "--out", str(tmp_path / "out")]) == EXIT_USAGE
    assert match in one_line(capsys)


def test_repeated_keys_in_json_are_refused_naming_the_key(tmp_path, capsys, no_work):
    config = tmp_path / "s.json"
    config.write_text('{"base": {"seeds": 1}, "grid": {"beta": [1]}, "base": {"seeds": 2}}')
    assert main(["sweep", str(config), "--out", str(tmp_path / "out")]) == EXIT_USAGE
    assert "key 'base' is given twice" in one_line(capsys)
    cfg = tmp_path / "config.json"
    cfg.write_text('{"seeds": 1, "worlds": ["3x3"], "seeds": 1000}')
    assert main(["reproduce", "--config", str(cfg), "--out", str(tmp_path / "o")]) == EXIT_USAGE
    assert "key 'seeds' is given twice" in one_line(capsys, "normlab reproduce: ")


def test_config_files_are_bounded_in_size(tmp_path, capsys, no_work):
    big = tmp_path / "big.json"
    big.write_text(json.dumps({"base": BASE}) + " " * 2**20)
    assert main(["sweep", str(big), "--out", str(tmp_path / "out")]) == EXIT_USAGE
    assert "larger than the limit ConfigLimits.max_bytes = 1,048,576 bytes" in one_line(capsys)
    assert main(["reproduce", "--config", str(big), "--out", str(tmp_path / "o")]) == EXIT_USAGE
    assert "max_bytes" in one_line(capsys, "normlab reproduce: ")
    assert main(["sweep", "/dev/zero", "--out", str(tmp_path / "out")]) == EXIT_USAGE  # endless: read no further
    assert "max_bytes" in one_line(capsys)
    assert load_sweep(big, limits=ConfigLimits(max_bytes=2**21)).n_runs == 8 * 2  # raised on purpose


COUNTS = [
    ({"base": {**BASE, "seeds": 10**9}, "runs_per_task": 10**9}, "runs_per_task is 1,000,000,000"),
    ({"base": {**BASE, "seeds": 10**11}, "runs_per_task": 10}, "seeds is 100,000,000,000, over the limit max_seeds"),
    ({"base": {**BASE, "episodes": 10**9}}, "episodes is 1,000,000,000, over the limit max_episodes"),
    ({"base": {**BASE, "max_steps": 10**9}}, "max_steps is 1,000,000,000, over the limit max_episode_steps"),
    ({"base": {**BASE, "episodes": 10**4, "max_steps": 10**4}}, "episodes x max_steps (steps of one run)"),
    ({"base": {**BASE, "iterations": 10**9}}, "iterations is 1,000,000,000, over the limit max_iterations"),
    ({"base": {**BASE, "instruction_steps": 10**9}}, "over the limit max_instruction_steps"),
    ({"base": BASE, "grid": {"beta": list(range(1, 102)), "gamma": [i / 200 for i in range(101)]}}, "max_points"),
    ({"base": {**BASE, "seeds": 10**6}, "runs_per_task": 1}, "number of tasks is 8,000,000, over the limit max_tasks"),
    ({"base": {**BASE, "seeds": 10**6}, "grid": {"seed": [1, 2]}, "runs_per_task": 1000}, "max_runs = 10,000,000"),
    ({"base": {**BASE, "seeds": 10**5, "episodes": 1000, "max_steps": 1000}}, "over the limit max_experiment_steps"),
]


@pytest.mark.parametrize("spec, match", COUNTS, ids=[m for _, m in COUNTS])
@pytest.mark.parametrize("dry", [False, True], ids=["run", "dry-run"])
def test_counts_no_machine_could_run_are_one_line_naming_the_setting_and_limit(
    tmp_path, capsys, no_work, spec, match, dry
):
    config = tmp_path / "s.json"
    config.write_text(json.dumps(spec))
    out = tmp_path / "out"
    assert main(["sweep", str(config), "--out", str(out), *(["--dry-run"] if dry else [])]) == EXIT_USAGE
    line = one_line(capsys)
    assert match in line and "ConfigLimits(" in line
    assert not out.exists()


def test_a_huge_count_in_a_subprocess_is_refused_without_memory(tmp_path):
    config = tmp_path / "s.json"
    config.write_text(json.dumps({"base": {**BASE, "seeds": 10**11}, "runs_per_task": 10**11}))
    p = cli("sweep", config, "--out", tmp_path / "out", "--dry-run", timeout=60)
    assert p.returncode == EXIT_USAGE and "MemoryError" not in p.stderr and "max_runs_per_task" in p.stderr


@pytest.mark.parametrize(
    "flags, match",
    [
        (["--seeds", "1000000000"], "--seeds is 1,000,000,000, over the limit max_seeds"),
        (["--seeds", "100000000000000000000"], "--seeds"),
        (["--episodes", "100000"], "--episodes x --max-steps (steps of one run)"),
        (["--max-steps", "1000000"], "--max-steps is 1,000,000"),
        (["--iterations", "100000"], "--iterations"),
        (["--seeds", "1000000", "--episodes", "100", "--max-steps", "100"], "max_runs"),
    ],
)
def test_reproduce_bounds_its_counts(tmp_path, capsys, monkeypatch, flags, match):
    monkeypatch.setattr("normlab.cli.run_figure2", lambda *a, **k: pytest.fail("computed"))
    assert main(["reproduce", *flags, "--quiet", "--out", str(tmp_path / "out")]) == EXIT_USAGE
    assert match in one_line(capsys, "normlab reproduce: ")
    assert list(tmp_path.iterdir()) == []


def test_reproduce_config_counts_are_bounded_too(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr("normlab.cli.run_figure2", lambda *a, **k: pytest.fail("computed"))
    cfg = tmp_path / "config.json"
    cfg.write_text(json.dumps({"seeds": 10**9}))
    assert main(["reproduce", "--config", str(cfg), "--out", str(tmp_path / "out")]) == EXIT_USAGE
    assert "seeds is 1,000,000,000, over the limit max_seeds" in one_line(capsys, "normlab reproduce: ")


def test_dry_run_counts_a_large_plan_without_building_it(tmp_path, capsys, monkeypatch):
    def boom(*a, **k):
        raise AssertionError("the plan was built")

    for name in ("plan_tasks", "iter_tasks"):
        monkeypatch.setattr(f"normlab.sweeps.sweep.{name}", boom)
    config = tmp_path / "s.json"  # a million tasks: at the limit, allowed
    config.write_text(
        json.dumps({"base": {**BASE, "seeds": 500_000}, "grid": {"teacher": [0.5, 1]}, "runs_per_task": 1})
    )
    out = tmp_path / "out"
    assert main(["sweep", str(config), "--out", str(out), "--dry-run", "--calibration-steps", "2"]) == 0
    plan = json.loads(capsys.readouterr().out)
    assert (plan["points"], plan["tasks"], plan["to_compute"], plan["runs"]) == (2, 10**6, 10**6, 10**6)
    assert plan["run_steps_at_most"] == 10**6 * 4
    assert not out.exists()


def test_task_at_is_the_plan_by_arithmetic():
    from normlab.sweeps.sweep import plan_tasks, task_at

    base = {**BASE, "worlds": ["3x3", "6x6"], "seeds": 5}
    sweep = sweep_from_dict(
        {"base": base, "grid": {"teacher": [0.5, "sensitive"], "beta": [5, 10]}, "runs_per_task": 2}
    )
    tasks = plan_tasks(sweep)
    assert [task_at(sweep, i) for i in range(len(tasks))] == tasks and sweep.n_tasks == len(tasks) == 24
    assert task_at(sweep, len(tasks)) is None and task_at(sweep, -1) is None


# --- 2. stored tasks verified before they are trusted ----------------------------------------


def _rewrite(path, edit, digest=True):
    """Rewrite a task file after ``edit(arrays)``; with its digest recomputed (an edit that knows the format)."""
    from normlab.sweeps.task_file import task_digest

    with np.load(path) as z:
        arrays = {k: z[k].copy() for k in z.files}
    meta, old = str(arrays.pop("meta")), arrays.pop("sha256")
    edit(arrays)
    np.savez(path, meta=np.array(meta), sha256=np.array(task_digest(meta, arrays)) if digest else old, **arrays)


def _flip(path):
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0xFF
    path.write_bytes(bytes(data))


DAMAGE = {
    "flipped byte": (_flip, "cannot be read"),
    "truncated": (lambda p: p.write_bytes(p.read_bytes()[:500]), "cannot be read"),
    "missing array": (lambda p: _rewrite(p, lambda a: a.pop("0.weights")), "lacks the array 0.weights"),
    "edited, digest kept": (
        lambda p: _rewrite(p, lambda a: a["0.weights"].__setitem__((-1, 0), 0.5), digest=False),
        "does not match its sha256 digest",
    ),
    "wrong shape": (
        lambda p: _rewrite(p, lambda a: a.__setitem__("0.weights", a["0.weights"][:, :3])),
        ", 3), expected (",
    ),
    "impossible goal success": (
        lambda p: _rewrite(p, lambda a: a["0.goal_success"].__setitem__(-1, 1.5)),
        "0.goal_success holding 1.5, outside [0, 1]",
    ),
    "negative violations": (
        lambda p: _rewrite(p, lambda a: a["0.violations"].__setitem__(-1, -0.25)),
        "0.violations holding -0.25, outside [0, 1]",
    ),
    "infinite weight": (
        lambda p: _rewrite(p, lambda a: a["0.weights"].__setitem__((-1, 1), np.inf)),
        "0.weights holding inf, not finite",
    ),
    "kind not a code": (
        lambda p: _rewrite(p, lambda a: a["0.kind"].__setitem__(-1, 7)),
        "0.kind holding 7, outside 0..2",
    ),
    "wrong dtype": (
        lambda p: _rewrite(p, lambda a: a.__setitem__("0.kind", a["0.kind"].astype(np.float64))),
        "0.kind of dtype float64, expected integers",
    ),
    "another task's file": (lambda p: shutil.copy(p.with_name("t000000.npz"), p), 'metadata task = "t000000"'),
    "not a zip": (lambda p: p.write_bytes(b"not a task"), "cannot be read"),
}


@pytest.fixture(scope="module")
def stored_sweep(tmp_path_factory):
    """A small sweep computed once: its config and the bytes of its folder."""
    folder = tmp_path_factory.mktemp("sweep")
    config = folder / "s.json"
    config.write_text(json.dumps(SMALL))
    out = folder / "out"
    assert main(["sweep", str(config), "--out", str(out), "--quiet", "--no-figure"]) == 0
    return config, out


def _snapshot(out) -> dict:
    files = {}
    for path in sorted(out.rglob("*")):
        if path.is_file() and path.name != "timing.json" and "tasks" not in path.parts:
            files[str(path.relative_to(out))] = path.read_bytes()
    return files


@pytest.mark.parametrize("kind", list(DAMAGE))
def test_a_damaged_or_edited_task_is_reported_in_one_line_and_recomputed(tmp_path, capsys, stored_sweep, kind):
    config, original = stored_sweep
    out = tmp_path / "out"
    shutil.copytree(original, out)
    before = _snapshot(out)
    damage, match = DAMAGE[kind]
    damage(out / "tasks" / "t000001.npz")
    capsys.readouterr()
    assert main(["sweep", str(config), "--out", str(out), "--quiet", "--no-figure"]) == 0
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in captured.err, captured.err
    assert lines[0].startswith("normlab sweep: task t000001: ") and lines[0].endswith("; recomputing")
    assert match in lines[0], lines[0]
    report = json.loads(captured.out)
    assert (report["computed"], report["skipped"]) == (1, 3)
    assert _snapshot(out) == before  # grid.csv and every point as before the damage
    assert main(["sweep", str(config), "--out", str(out), "--quiet", "--no-figure"]) == 0  # a rerun trusts it
    captured = capsys.readouterr()
    assert captured.err == "" and json.loads(captured.out)["computed"] == 0


def test_dry_run_reports_a_damaged_task_and_does_not_count_it_stored(tmp_path, capsys, stored_sweep):
    config, original = stored_sweep
    out = tmp_path / "out"
    shutil.copytree(original, out)
    DAMAGE["impossible goal success"][0](out / "tasks" / "t000002.npz")
    (out / "tasks" / "t999999.npz").write_bytes(b"junk beyond the plan")  # not a task of this sweep: ignored
    assert main(["sweep", str(config), "--out", str(out), "--dry-run", "--calibration-steps", "2"]) == 0
    captured = capsys.readouterr()
    assert captured.err.strip() == (
        "normlab sweep: task t000002: has 0.goal_success holding 1.5, outside [0, 1]; it would be recomputed"
    )
    plan = json.loads(captured.out)
    assert (plan["tasks"], plan["stored"], plan["to_compute"], plan["runs"]) == (4, 3, 1, 1)


def test_loading_a_task_that_changed_after_the_check_is_a_one_line_error(tmp_path, stored_sweep):
    from normlab.sweeps.sweep import TaskStore, plan_tasks

    config, original = stored_sweep
    sweep = load_sweep(config)
    out = tmp_path / "out"
    shutil.copytree(original, out)
    store = TaskStore(out / "tasks", sweep.digest)
    task = plan_tasks(sweep)[3]
    assert store.stored(task)
    _flip(store.path(task))
    with pytest.raises(ValueError, match="^task t000003: cannot be read"):
        store.load(task)


# --- 3. the network: loopback only, and a scheduler that is not one refused in time ----------


def _fake_server(mode: str):
    """A TCP server on 127.0.0.1 that says nothing, sends garbage, or closes at once."""
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(8)
    held = []

    def serve():
        while True:
            try:
                conn, _ = srv.accept()
            except OSError:
                return
            if mode == "garbage":
                conn.sendall(b"HTTP/1.1 400 Bad Request\r\n\r\n" + b"\xff" * 64)
            if mode == "closes":
                conn.close()
            else:
                held.append(conn)

    threading.Thread(target=serve, daemon=True).start()
    return srv, f"tcp://127.0.0.1:{srv.getsockname()[1]}", held


@pytest.mark.parametrize(
    "mode, match",
    [
        ("silent", "accepted the connection but said nothing within 1 s: not a Dask scheduler"),
        ("garbage", "answered, but not as a Dask scheduler (it sent b'HTTP/1.1 400 Bad Request"),
        ("closes", "closed the connection at once: not a Dask scheduler"),
    ],
)
def test_a_scheduler_address_where_something_else_answers_is_refused_in_time(
    tmp_path, capsys, monkeypatch, mode, match
):
    monkeypatch.setattr("normlab.sweeps.cluster.CONNECT_TIMEOUT", 1)
    srv, address, held = _fake_server(mode)
    config = tmp_path / "s.json"
    config.write_text(json.dumps(SMALL))
    result = {}
    worker = threading.Thread(
        target=lambda: result.setdefault(
            "code", main(["sweep", str(config), "--out", str(tmp_path / "o"), "--scheduler", address])
        ),
        daemon=True,
    )
    try:
        t0 = time.monotonic()
        worker.start()
        worker.join(30)
        assert not worker.is_alive(), "still waiting for the fake scheduler"
        assert time.monotonic() - t0 < 30
    finally:
        srv.close()
        for c in held:
            c.close()
    assert result["code"] == EXIT_USAGE
    line = one_line(capsys)
    assert match in line and address in line
    assert not (tmp_path / "o").exists()


def test_nothing_listening_is_said_so(monkeypatch):
    from normlab.sweeps.cluster import open_executor

    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    port = sock.getsockname()[1]
    sock.close()  # a port where nothing listens
    with pytest.raises(OSError, match="nothing listens at tcp://127.0.0.1:.* \\(connection refused\\)"):
        open_executor(f"tcp://127.0.0.1:{port}")


def _listening() -> set:
    import psutil

    me = psutil.Process()
    found = set()
    for proc in [me, *me.children(recursive=True)]:
        try:
            found |= {(proc.pid, c.laddr) for c in proc.net_connections(kind="inet") if c.status == psutil.CONN_LISTEN}
        except psutil.Error:  # a child that just ended
            pass
    return found


def test_a_local_cluster_listens_on_loopback_only():
    from normlab.sweeps.cluster import open_executor

    before = _listening()  # other tests' servers, if any, are not the cluster's
    executor = open_executor("local:1")
    try:
        assert executor.client.scheduler.address.startswith("tcp://127.0.0.1:")
        assert "127.0.0.1" in executor.client.dashboard_link
        opened = _listening() - before
        assert len(opened) >= 3, opened  # the scheduler, its dashboard, the worker (and its nanny)
        assert {addr.ip for _, addr in opened} <= {"127.0.0.1", "::1"}, opened
    finally:
        executor.close()


# --- 4. SIGTERM is handled as Ctrl-C ---------------------------------------------------------


def _terminate_when(p, ready, deadline=90):
    t_end = time.monotonic() + deadline
    while not ready():
        assert p.poll() is None and time.monotonic() < t_end, p.communicate()
        time.sleep(0.05)
    time.sleep(0.3)
    p.send_signal(signal.SIGTERM)
    return p.communicate(timeout=60)


def test_sigterm_during_reproduce_leaves_the_previous_out_and_no_staging_folder(tmp_path):
    out = tmp_path / "fig"
    tiny = ["--worlds", "3x3", "--mixtures", "1", "--no-sensitive", "--seeds", "1", "--episodes", "1"]
    assert cli("reproduce", *tiny, "--max-steps", "3", "--quiet", "--no-figure", "--out", out).returncode == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    cmd = [sys.executable, "-m", "normlab", "reproduce", "--worlds", "3x3", "--seeds", "2", "--episodes", "50"]
    p = subprocess.Popen(
        [*cmd, "--quiet", "--out", str(out)], env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    try:
        _, stderr = _terminate_when(p, lambda: any(x.name.endswith(".tmp") for x in tmp_path.iterdir()))
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == EXIT_TERMINATED, stderr
    assert stderr.strip().splitlines() == [f"normlab reproduce: terminated; {str(out)!r} is left as it was"]
    assert sorted(x.name for x in tmp_path.iterdir()) == ["fig"]  # no hidden staging folder
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


# A stop raised inside a ctypes callback (numba's compile cache calls one) is dropped by Python
# with an "Exception ignored" notice; this calls one on the run's fifth step and signals there.
_DROPPED = """
import ctypes, os, signal, sys
import normlab.run.training as training
from normlab.cli import main

real, calls, CB = training.deferred_interrupts, [0], ctypes.CFUNCTYPE(None)

def inside_a_callback():
    os.kill(os.getpid(), getattr(signal, sys.argv[1]))
    for _ in range(1000):  # the handler runs here, inside the callback: its raise is dropped
        pass

callback = CB(inside_a_callback)

def block():
    calls[0] += 1
    if calls[0] == 5:
        callback()
    return real()

training.deferred_interrupts = block
sys.exit(main(sys.argv[2:]))
"""


@pytest.mark.parametrize(("name", "word", "code"), [("SIGTERM", "terminated", 143), ("SIGINT", "interrupted", 130)])
def test_a_stop_that_python_drops_in_a_ctypes_callback_still_stops_the_run(tmp_path, name, word, code):
    """CI saw a SIGTERM during numba's compile exit 0 with the new results in place; it must stop the run."""
    out = tmp_path / "fig"
    tiny = ["--worlds", "3x3", "--mixtures", "1", "--no-sensitive", "--seeds", "1", "--quiet", "--no-figure"]
    assert cli("reproduce", *tiny, "--episodes", "1", "--max-steps", "3", "--out", out).returncode == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    argv = ["reproduce", *tiny, "--episodes", "3", "--max-steps", "10", "--out", str(out)]
    p = subprocess.run(
        [sys.executable, "-c", _DROPPED, name, *argv], env=ENV, capture_output=True, text=True, timeout=120
    )
    assert p.returncode == code, p.stderr
    # one line: the dropped raise's "Exception ignored" notice is kept off stderr
    assert p.stderr.strip().splitlines() == [f"normlab reproduce: {word}; {str(out)!r} is left as it was"]
    assert sorted(x.name for x in tmp_path.iterdir()) == ["fig"]  # no hidden staging folder
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


def test_sigterm_during_a_sweep_keeps_the_stored_tasks(tmp_path):
    config = tmp_path / "slow.json"
    slow = {"base": {"worlds": ["6x6"], "episodes": 2, "max_steps": 40, "seeds": 8}, "grid": {"teacher": [0.5, 1]}}
    config.write_text(json.dumps({**slow, "runs_per_task": 1}))
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "normlab", "sweep", str(config), "--out", str(out), "--quiet"]
    p = subprocess.Popen(cmd, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    tasks = out / "tasks"
    try:
        _, stderr = _terminate_when(p, lambda: tasks.is_dir() and any(x.suffix == ".npz" for x in tasks.iterdir()))
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == EXIT_TERMINATED, stderr
    (line,) = stderr.strip().splitlines()
    assert line.startswith("normlab sweep: terminated; ") and "of 16 tasks are stored" in line
    names = os.listdir(tasks)
    assert names and all(n.endswith(".npz") and not n.startswith(".") for n in names)  # no temporary file
    assert sorted(os.listdir(out)) == ["sweep.json", "tasks"]


@pytest.mark.parametrize("command", ["figure", "study"])
def test_sigterm_in_figure_and_study_is_one_line_and_exit_143(tmp_path, capsys, monkeypatch, command):
    def terminate(*a, **k):
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(5)  # the handler raises here
        pytest.fail("SIGTERM was not handled")

    original = signal.signal(signal.SIGTERM, lambda *a: None)  # if main installed nothing: no kill, a failure
    previous = signal.getsignal(signal.SIGTERM)
    if command == "figure":
        monkeypatch.setattr("normlab.cli._redraw", terminate)
        argv = ["figure", str(ROOT / "results" / "fig2"), "--out", str(tmp_path / "pics")]
    else:
        monkeypatch.setattr("normlab.study.analyse", terminate)
        (tmp_path / "sessions").mkdir()
        argv = ["study", str(tmp_path / "sessions"), "--out", str(tmp_path / "st"), "--figure2", "none"]
    try:
        assert main(argv) == EXIT_TERMINATED
        assert signal.getsignal(signal.SIGTERM) is previous  # main gives the handler back
    finally:
        signal.signal(signal.SIGTERM, original)
    assert "terminated" in one_line(capsys, f"normlab {command}: ")


# --- 5. `normlab figure DIR` checks its folder -----------------------------------------------


@pytest.fixture(scope="module")
def fig_folder(tmp_path_factory):
    folder = tmp_path_factory.mktemp("fig")
    for name in ("mean_curves.csv", "config.json"):
        shutil.copy(ROOT / "results" / "fig2" / name, folder / name)
    return folder


def _edit_csv(text: str, kind: str) -> str:
    lines = text.splitlines(keepends=True)
    if kind == "truncated mid-line":
        return "".join(lines[:40]) + lines[40][: len(lines[40]) // 3]
    if kind == "a cell not a number":
        cells = lines[5].split(",")
        cells[3] = "zero"
        return "".join(lines[:5]) + ",".join(cells) + "".join(lines[6:])
    if kind == "a step missing":
        return "".join(lines[:5] + lines[6:])
    if kind == "a condition missing":
        world, teacher = lines[1].split(",")[:2]
        return "".join(line for line in lines if not line.startswith(f"{world},{teacher},"))
    if kind == "only a header":
        return lines[0]
    if kind == "a NUL byte":
        return "".join(lines[:3]) + lines[3].replace(",", ",\0", 1) + "".join(lines[4:])
    if kind == "a huge cell":
        return "".join(lines[:3]) + '"' + "x" * 200_000 + '"' + lines[3] + "".join(lines[4:])
    raise AssertionError(kind)


@pytest.mark.parametrize(
    "kind, match",
    [
        ("truncated mid-line", "line 41: "),
        ("a cell not a number", "line 6: goal_success must be a number, got 'zero'"),
        ("a step missing", "are not 0, 1, 2"),
        ("a condition missing", "has no rows of"),
        ("only a header", "has no rows"),
        (
            "a NUL byte",
            "line 4: teacher must be a probability of instructing in [0, 1] (a mixture) or one of 'sensitive', got '\\x00",
        ),
        ("a huge cell", "not a CSV file that normlab wrote (field larger than field limit"),
    ],
)
def test_figure_refuses_a_damaged_mean_curves_csv_in_one_line(tmp_path, capsys, fig_folder, kind, match):
    folder = tmp_path / "run"
    shutil.copytree(fig_folder, folder)
    csv_path = folder / "mean_curves.csv"
    csv_path.write_text(_edit_csv(csv_path.read_text(), kind))
    assert main(["figure", str(folder)]) == EXIT_USAGE
    line = one_line(capsys, "normlab figure: ")
    assert match in line and "mean_curves.csv" in line
    assert sorted(p.name for p in folder.iterdir()) == ["config.json", "mean_curves.csv"]  # nothing drawn


@pytest.mark.parametrize(
    "text, match",
    [
        ("[1, 2]", "must hold a JSON object, got list"),
        ('{"seeds": "ten"}', "seeds"),
        ('{"preset": 3}', "preset"),
        ('{"seeds": 10, "seeds": 20}', "key 'seeds' is given twice"),
        ("{not json", "is not JSON"),
    ],
)
def test_figure_refuses_a_config_json_of_the_wrong_shape_in_one_line(tmp_path, capsys, fig_folder, text, match):
    folder = tmp_path / "run"
    shutil.copytree(fig_folder, folder)
    (folder / "config.json").write_text(text)
    assert main(["figure", str(folder)]) == EXIT_USAGE
    line = one_line(capsys, "normlab figure: ")
    assert match in line and "config.json" in line

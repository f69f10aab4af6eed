"""Sweeps give the same bytes wherever their tasks run: in-process, on a LocalCluster of two worker
processes, with a worker killed mid-task, or stopped and resumed; and a sweep's point is what
`normlab reproduce` writes for it."""

import functools
import json
import os
import signal
import sys

import cloudpickle
import pytest
from distributed import Client, LocalCluster

from normlab import experiments as ex
from normlab.cli import EXIT_INTERRUPTED, EXIT_USAGE, main
from normlab.sweeps.cluster import DaskExecutor
from normlab.sweeps.sweep import plan_tasks, run_sweep
from normlab.sweeps.sweep_config import sweep_from_dict

cloudpickle.register_pickle_by_value(sys.modules[__name__])  # the workers need not import this file

BASE = {"worlds": ["3x3"], "episodes": 2, "max_steps": 8, "seeds": 3}
SWEEP = {"base": BASE, "grid": {"teacher": [0.5, "sensitive"], "beta": [5, 10]}, "runs_per_task": 2}
# longer tasks (6x6, about a second each) so that a worker is surely killed while it computes
SLOW = {"base": {"worlds": ["6x6"], "episodes": 1, "max_steps": 40, "seeds": 4}, "grid": {"teacher": [0.5, 1]}}
SLOW["runs_per_task"] = 1
TIMEOUT = 240  # seconds: generous, for a loaded 2-core machine


def files(folder) -> dict:
    """Every result file of a sweep folder (tasks/ and timing.json aside) as bytes."""
    out = {}
    for root, dirs, names in os.walk(folder):
        dirs[:] = [d for d in dirs if d != "tasks"]
        for n in names:
            path = os.path.join(root, n)
            rel = os.path.relpath(path, folder)
            if rel != "timing.json":
                out[rel] = open(path, "rb").read()
    return out


@pytest.fixture(scope="module")
def client():
    cluster = LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address="127.0.0.1:0",
        silence_logs=40,
    )
    c = Client(cluster, timeout=TIMEOUT)
    c.wait_for_workers(2, timeout=TIMEOUT)
    yield c
    c.close()
    cluster.close()


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The in-process sweeps, undisturbed."""
    out = {}
    for name, spec in (("small", SWEEP), ("slow", SLOW)):
        folder = tmp_path_factory.mktemp(name)
        run_sweep(sweep_from_dict(spec), folder)
        out[name] = files(folder)
    return out


def test_in_process_sweep_writes_points_as_reproduce_does(tmp_path, reference):
    sweep = sweep_from_dict(SWEEP)
    got = reference["small"]
    assert {"sweep.json", "grid.csv", "grid.png"} <= set(got)
    for p, cfg in enumerate(sweep.points):
        alone = tmp_path / f"p{p}"
        alone.mkdir()
        ex.write_files(ex.run_figure2(cfg), alone)
        for name in ("curves.csv", "mean_curves.csv", "config.json"):
            assert got[f"points/p{p:04d}/{name}"] == (alone / name).read_bytes()
        summary = json.loads(got[f"points/p{p:04d}/summary.json"])
        assert summary["seconds"] is None
        assert summary["conditions"] == json.loads((alone / "summary.json").read_text())["conditions"]
    rows = got["grid.csv"].decode().splitlines()
    assert len(rows) == 1 + 4 and rows[0].startswith("point,world,teacher,beta,runs,")
    assert "final_goal_success_ci_low" in rows[0]


def test_two_worker_local_cluster_equals_in_process_byte_for_byte(tmp_path, client, reference):
    workers = set()
    report = run_sweep(
        sweep_from_dict(SWEEP), tmp_path, client, on_task=lambda task, meta, done, total: workers.add(meta["worker"])
    )
    assert report["computed"] == report["tasks"] == 8
    assert len(workers) == 2  # both worker processes computed tasks
    assert files(tmp_path) == reference["small"]


def _die_once(marker, task, *args):
    """The first task to start, in whichever worker, kills its own process mid-run."""
    from normlab.sweeps.sweep import run_task

    try:
        os.rename(marker, marker + ".used")  # succeeds once, in one process
    except FileNotFoundError:
        return run_task(task, *args)
    os._exit(1)


class DyingExecutor(DaskExecutor):
    def __init__(self, client, marker):
        super().__init__(client, retries=0)
        self.marker = marker

    def map(self, fn, tasks, *args):
        return super().map(functools.partial(_die_once, self.marker), tasks, *args)


def test_a_worker_killed_mid_task_loses_only_its_task(tmp_path, client, reference):
    marker = tmp_path / "kill-me"
    marker.write_text("")
    out = tmp_path / "out"
    report = run_sweep(sweep_from_dict(SLOW), out, DyingExecutor(client, str(marker)))
    assert not marker.exists() and (tmp_path / "kill-me.used").exists()  # a worker did die
    assert report["computed"] == report["tasks"]
    assert files(out) == reference["slow"]
    client.wait_for_workers(2, timeout=TIMEOUT)  # the nanny restarted it


def test_a_worker_killed_from_outside_mid_sweep(tmp_path, client, reference):
    killed = []

    def kill_a_busy_worker(task, meta, done, total):
        if killed:
            return
        busy = client.run(lambda dask_worker: (os.getpid(), len(dask_worker.state.executing)))
        pid = next((pid for pid, n in busy.values() if n), None)
        if pid is not None:
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

    out = tmp_path / "out"
    run_sweep(sweep_from_dict(SLOW), out, DaskExecutor(client), on_task=kill_a_busy_worker)
    assert killed
    assert files(out) == reference["slow"]
    client.wait_for_workers(2, timeout=TIMEOUT)


def test_a_rerun_after_an_interrupt_computes_only_what_is_missing(tmp_path, capsys, monkeypatch, reference):
    import normlab.sweeps.sweep as sw

    config = tmp_path / "sweep.json"
    config.write_text(json.dumps(SWEEP))
    out = tmp_path / "out"
    calls = []
    real = sw.run_task

    def stop_after_three(task, *args):
        if len(calls) == 3:
            raise KeyboardInterrupt
        calls.append(task.key)
        return real(task, *args)

    monkeypatch.setattr(sw, "run_task", stop_after_three)
    assert main(["sweep", str(config), "--out", str(out), "--quiet"]) == EXIT_INTERRUPTED
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "3 of 8 tasks are stored" in err[0]
    assert sorted(os.listdir(out / "tasks")) == [f"{k}.npz" for k in calls]
    assert not (out / "grid.csv").exists()

    calls.clear()
    monkeypatch.setattr(sw, "run_task", lambda task, *a: calls.append(task.key) or real(task, *a))
    assert main(["sweep", str(config), "--out", str(out), "--quiet"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert (report["computed"], report["skipped"]) == (5, 3)
    assert calls == [t.key for t in plan_tasks(sweep_from_dict(SWEEP))][3:]
    assert files(out) == reference["small"]

    calls.clear()  # a third run finds everything stored
    assert main(["sweep", str(config), "--out", str(out), "--quiet"]) == 0
    assert json.loads(capsys.readouterr().out)["computed"] == 0 and calls == []
    assert files(out) == reference["small"]


def test_another_sweep_or_foreign_files_in_the_folder_are_refused(tmp_path, capsys):
    first = tmp_path / "a.json"
    first.write_text(json.dumps({"base": {**BASE, "seeds": 1}}))
    out = tmp_path / "out"
    assert main(["sweep", str(first), "--out", str(out), "--quiet", "--no-figure"]) == 0
    capsys.readouterr()
    other = tmp_path / "b.json"
    other.write_text(json.dumps({"base": {**BASE, "seeds": 1, "beta": 5}}))
    before = sorted(os.listdir(out))
    assert main(["sweep", str(other), "--out", str(out)]) == EXIT_USAGE
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "another sweep (points[0].beta: 10.0 there, 5.0 here)" in err
    assert sorted(os.listdir(out)) == before
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine")
    assert main(["sweep", str(first), "--out", str(foreign)]) == EXIT_USAGE
    assert "did not write (notes.txt)" in capsys.readouterr().err
    assert os.listdir(foreign) == ["notes.txt"]


def test_dry_run_counts_tasks_and_estimates_cpu_time_and_writes_nothing(tmp_path, capsys):
    config = tmp_path / "s.json"
    config.write_text(json.dumps(SWEEP))
    out = tmp_path / "out"
    assert main(["sweep", str(config), "--out", str(out), "--dry-run", "--calibration-steps", "3"]) == 0
    plan = json.loads(capsys.readouterr().out)
    assert (plan["points"], plan["tasks"], plan["to_compute"], plan["runs"]) == (4, 8, 8, 12)
    assert plan["run_steps_at_most"] == 12 * 2 * 8
    (cal,) = plan["calibration"]
    assert cal["world"] == "3x3" and cal["instruction_step_ms"] > 0 and cal["evaluation_step_ms"] > 0
    assert plan["cpu_seconds_estimate"] > 0
    assert not out.exists()


def test_reproduce_on_a_cluster_writes_the_same_files(tmp_path, client, capsys):
    tiny = ["--worlds", "6x6,3x3", "--mixtures", "0.5", "--seeds", "3", "--episodes", "1", "--max-steps", "6"]
    tiny += ["--quiet", "--no-figure"]
    here, there = tmp_path / "here", tmp_path / "there"
    assert main(["reproduce", *tiny, "--out", str(here)]) == 0
    assert main(["reproduce", *tiny, "--out", str(there), "--scheduler", client.scheduler.address]) == 0
    capsys.readouterr()
    for name in ("curves.csv", "mean_curves.csv", "config.json"):
        assert (here / name).read_bytes() == (there / name).read_bytes()
    a, b = (json.loads((d / "summary.json").read_text()) for d in (here, there))
    assert a["conditions"] == b["conditions"]


def test_reproduce_refuses_a_bad_or_silent_scheduler_before_computing(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr("normlab.sweeps.cluster.CONNECT_TIMEOUT", 2)
    out = tmp_path / "out"
    for address, match in (
        ("ftp://x:1", "scheduler must be"),
        ("local:0", "1..1024"),
        ("tcp://127.0.0.1:9", "no Dask"),
    ):
        assert main(["reproduce", "--seeds", "1", "--out", str(out), "--scheduler", address]) == EXIT_USAGE
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and match in err, err
        assert not out.exists()

"""normlab reproduce draws its pictures in a helper process that warms up while the runs train:
the same files as a redraw in this process, and every way it can go wrong ends as before."""

import multiprocessing
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from normlab.cli import EXIT_FAILED, EXIT_INTERRUPTED, main
from normlab.commands import figure_process
from normlab.views.figures import redraw

ROOT = Path(__file__).resolve().parents[1]
TINY = ["--worlds", "3x3", "--mixtures", "1", "--no-sensitive", "--seeds", "1", "--episodes", "1", "--max-steps", "3"]
TINY += ["--quiet"]
PICTURES = ("figure2.png", "figure2.pdf", "abstraction.png")


def pictures(folder):
    return {name: (folder / name).read_bytes() for name in PICTURES if (folder / name).exists()}


# Each case runs as a fresh ``normlab reproduce`` process (as a user's would: one thread when the
# helper forks; pytest's process may hold other tests' threads), with one function patched first.
_DRIVER = """
import os, sys, time
from normlab.commands import figure_process as fp
from normlab.cli import main

mode, marker = sys.argv[1], sys.argv[2]

def not_here(folder):
    raise AssertionError("drawn in this process, not by the helper")

def bad(folder):
    raise ValueError("no picture today")

def slow(folder):
    open(marker, "w").close()
    time.sleep(60)

if mode == "helper":
    fp.draw_here = not_here
elif mode == "dies":
    fp._draw = lambda folder: os._exit(3)  # forked: the child has it too
elif mode == "fork-dies":  # the abstraction picture's fork exits at once: the helper draws it
    fp.draw_here = not_here
    fp._die_with_parent = lambda: os._exit(7)
elif mode == "no-fork":  # the helper cannot fork: it draws both pictures itself
    fp.draw_here = not_here
    start = fp._child_start
    def no_fork():
        raise OSError("no processes left")
    def child_start():  # in the helper only: the parent must still fork the helper
        start()
        os.fork = no_fork
    fp._child_start = child_start
elif mode == "bad":
    fp._draw = bad
elif mode == "slow":
    fp._draw = slow
elif mode == "child-ignores-ctrl-c":
    import signal
    with fp.FigureProcess() as drawer:
        (child,) = drawer._pool._processes.values()
        assert drawer._ready.result(timeout=60) == 0  # started and warmed up
        os.kill(child.pid, signal.SIGINT)
        time.sleep(0.5)
        print("alive" if child.is_alive() else "dead")
    print("alive" if child.is_alive() else "dead")
    sys.exit(0)
code = main(sys.argv[3:])
import multiprocessing
print(len(multiprocessing.active_children()))  # helpers left behind
sys.exit(code)
"""


def reproduce_with(mode, tmp_path, out, *, wait=True):
    argv = [sys.executable, "-c", _DRIVER, mode, str(tmp_path / "drawing"), "reproduce", *TINY, "--out", str(out)]
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    p = subprocess.Popen(argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if wait:
        stdout, stderr = p.communicate(timeout=120)
        return p.returncode, stdout, stderr
    return p


def earlier_run(out):
    assert main(["reproduce", *TINY, "--no-figure", "--out", str(out)]) == 0
    return {p.name: p.read_bytes() for p in out.iterdir()}


@pytest.mark.parametrize(
    "mode",
    [
        "helper",  # drawing in this process fails the run: the helper drew them
        "dies",  # the helper exits at once: this process draws them
        "fork-dies",  # the helper's fork for the abstraction picture exits at once: the helper draws it
        "no-fork",  # the helper cannot fork: it draws both
    ],
)
def test_the_pictures_are_a_redraw_here_byte_for_byte_whoever_draws_them(tmp_path, mode):
    out = tmp_path / "fig"
    code, stdout, stderr = reproduce_with(mode, tmp_path, out)
    assert code == 0 and stderr == "" and stdout.splitlines()[-1] == "0", stderr  # no helper left behind
    here = tmp_path / "here"
    redraw(out, here)
    assert set(pictures(out)) == set(PICTURES) and pictures(out) == pictures(here)


def test_an_error_while_drawing_is_the_commands_failure_and_out_is_left_as_it_was(tmp_path):
    out = tmp_path / "fig"
    before = earlier_run(out)
    code, stdout, stderr = reproduce_with("bad", tmp_path, out)
    assert code == EXIT_FAILED and stdout.splitlines()[-1] == "0"
    assert stderr.strip().splitlines() == [
        f"normlab reproduce: failed (ValueError): no picture today; {str(out)!r} is left as it was"
    ]
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig"]


def test_ctrl_c_while_the_helper_draws_stops_it_and_leaves_out_as_it_was(tmp_path):
    out = tmp_path / "fig"
    before = earlier_run(out)
    p = reproduce_with("slow", tmp_path, out, wait=False)
    try:
        deadline = time.monotonic() + 60
        while not (tmp_path / "drawing").exists():
            assert p.poll() is None and time.monotonic() < deadline, p.communicate()
            time.sleep(0.05)
        t0 = time.monotonic()
        p.send_signal(signal.SIGINT)  # to the parent only; the helper is asleep in its drawing
        stdout, stderr = p.communicate(timeout=30)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == EXIT_INTERRUPTED and time.monotonic() - t0 < 20  # stopped, not waited for
    assert stdout.splitlines()[-1] == "0"  # no helper left behind
    assert stderr.strip().splitlines() == [f"normlab reproduce: interrupted; {str(out)!r} is left as it was"]
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert sorted(x.name for x in tmp_path.iterdir()) == ["drawing", "fig"]


def test_the_helper_leaves_ctrl_c_to_its_parent(tmp_path):
    """A terminal's Ctrl-C reaches the whole process group; the child ignores it, the parent stops it."""
    code, stdout, stderr = reproduce_with("child-ignores-ctrl-c", tmp_path, tmp_path / "fig")
    assert code == 0 and stdout.split() == ["alive", "dead"], stderr


@pytest.mark.parametrize("flags", [["--no-figure"], []])
def test_no_helper_without_pictures_and_none_left_after(tmp_path, monkeypatch, flags):
    made = []
    real = figure_process.FigureProcess

    def counted():
        made.append(1)
        return real()

    monkeypatch.setattr(figure_process, "FigureProcess", counted)
    assert main(["reproduce", *TINY, *flags, "--out", str(tmp_path / "fig")]) == 0
    assert made == ([] if flags else [1])
    assert multiprocessing.active_children() == []


def test_a_process_with_other_threads_draws_its_own_pictures(tmp_path):
    """Forking beside running threads (a notebook kernel's) is not safe: no helper, the pictures drawn here."""
    release = threading.Event()
    other = threading.Thread(target=release.wait)
    other.start()
    try:
        drawer = figure_process.FigureProcess()
        assert drawer._pool is None and multiprocessing.active_children() == []
    finally:
        release.set()
        other.join()
    out = tmp_path / "fig"
    assert main(["reproduce", *TINY, "--no-figure", "--out", str(out)]) == 0
    assert set(drawer.draw(out)) == {"figure2_png", "figure2_pdf", "abstraction_png"}
    drawer.close()


def test_a_spawned_helper_draws_the_same_pictures_and_the_main_module_does_not_rerun(tmp_path, monkeypatch):
    """macOS and Windows spawn the helper: a fresh interpreter that imports normlab.__main__ as __mp_main__."""
    import runpy

    import normlab.cli

    monkeypatch.setattr(normlab.cli, "main", lambda *a: pytest.fail("normlab.__main__ ran the command on import"))
    runpy.run_module("normlab.__main__", run_name="__mp_main__")
    monkeypatch.undo()
    out = tmp_path / "fig"
    assert main(["reproduce", *TINY, "--no-figure", "--out", str(out)]) == 0
    monkeypatch.setattr(figure_process, "draw_here", lambda folder: pytest.fail("drawn here, not by the helper"))
    with figure_process.FigureProcess("spawn") as drawer:
        assert drawer._pool is not None  # spawning is safe beside threads: it was started
        drawn = drawer.draw(out)
    here = tmp_path / "here"
    redraw(out, here)
    assert set(drawn) == {"figure2_png", "figure2_pdf", "abstraction_png"} and pictures(out) == pictures(here)
    assert multiprocessing.active_children() == []


_ORPHAN = """
import os, sys, time
from normlab.commands import figure_process as fp
from normlab.views import figures

def slow(folder, pictures):
    open(os.path.join(folder, "started"), "w").close()
    time.sleep(60)
    open(os.path.join(folder, "abstraction.png"), "w").close()  # what a stopped fork must never do
    return {"abstraction_png": None}

figures.redraw = slow
helper = os.fork()
if helper == 0:  # the helper: fork the picture's drawer, say its pid, wait for it to start, die
    pid = fp._fork_drawing(sys.argv[1])
    print(pid, flush=True)
    while not os.path.exists(os.path.join(sys.argv[1], "started")):
        time.sleep(0.01)
    os._exit(0)
os.waitpid(helper, 0)
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the helper forks only on Linux")
def test_the_helpers_fork_dies_with_the_helper(tmp_path):
    """reproduce stops a helper by killing it: its fork for the abstraction picture must not live on
    and write into the staging folder being discarded."""
    argv = [sys.executable, "-c", _ORPHAN, str(tmp_path)]
    done = subprocess.run(argv, env=dict(os.environ, PYTHONPATH=str(ROOT)), capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    pid = int(done.stdout.split()[0])
    deadline = time.monotonic() + 10
    while _alive(pid):
        assert time.monotonic() < deadline, f"the fork {pid} outlived its helper"
        time.sleep(0.05)
    assert (tmp_path / "started").exists() and not (tmp_path / "abstraction.png").exists()


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    stat = Path(f"/proc/{pid}/stat")  # a zombie (not yet reaped by init) is dead too
    return not (stat.exists() and stat.read_text().split(")")[-1].split()[0] == "Z")

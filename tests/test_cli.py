"""normlab reproduce as a careful user and a clumsy one: every bad input is one line, exit 2,
nothing computed; the output folder appears whole or not at all; Ctrl-C is one line, exit 130."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from normlab import experiments as ex
from normlab.base.atomic import clear_stop, note_stop
from normlab.cli import EXIT_FAILED, EXIT_INTERRUPTED, EXIT_USAGE, main
from normlab.commands.exit_status import quiet_dropped_stop
from normlab.commands.figure_process import FigureProcess

ROOT = Path(__file__).resolve().parents[1]
TINY = ["--worlds", "3x3", "--mixtures", "1", "--no-sensitive", "--seeds", "1", "--episodes", "1", "--max-steps", "3"]
TINY += ["--quiet", "--no-figure"]


@pytest.fixture
def no_compute(monkeypatch):
    """Fail the test if anything is computed: bad input must be refused first."""

    def boom(*a, **k):
        raise AssertionError("computed before checking the input")

    monkeypatch.setattr("normlab.cli.run_figure2", boom)


def one_line(capsys) -> str:
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


BAD_FLAGS = [
    (["--seeds", "abc"], "--seeds"),
    (["--seeds", "0"], "seeds"),
    (["--seed", "-1"], "seed"),
    (["--episodes", "0"], "episodes"),
    (["--max-steps", "-3"], "max_steps"),
    (["--learning-rate", "inf"], "learning_rate"),
    (["--learning-rate", "nan"], "learning_rate"),
    (["--beta", "0"], "beta"),
    (["--beta", "inf"], "beta"),
    (["--gamma", "nan"], "gamma"),
    (["--gamma", "1.5"], "gamma"),
    (["--iterations", "0"], "iterations"),
    (["--instruction-batch", "0"], "instruction_batch"),
    (["--instruction-steps", "-1"], "instruction_steps"),
    (["--worlds", "9x9"], "9x9"),
    (["--worlds", ","], "worlds"),
    (["--worlds", "3x3,3x3"], "repeat"),
    (["--mixtures", "a,b"], "--mixtures"),
    (["--mixtures", "2"], "mixtures"),
    (["--mixtures", "nan"], "mixtures"),
    (["--mixtures", "0.5,0.50"], "repeat"),
    (["--violating-features", "9"], "feature 9"),
    (["--violating-features", "x"], "--violating-features"),
    (["--preset", "authors"], "--preset"),
    (["--bogus"], "unrecognized"),
]


@pytest.mark.parametrize("flags, match", BAD_FLAGS, ids=[" ".join(f) for f, _ in BAD_FLAGS])
def test_bad_flags_are_one_line_and_nothing_is_computed(tmp_path, capsys, no_compute, flags, match):
    out = tmp_path / "out"
    assert main(["reproduce", *TINY, "--out", str(out), *flags]) == EXIT_USAGE
    assert match in one_line(capsys)
    assert list(tmp_path.iterdir()) == []  # not even the output folder


BAD_CONFIGS = [
    ("{not json", "not JSON"),
    ("[1, 2]", "JSON object"),
    ('{"worlds": "6x6"}', "'worlds' must be a list"),
    ('{"seeds": 2.5}', "seeds"),
    ('{"seeds": "3"}', "seeds"),
    ('{"seed": -1}', "seed"),
    ('{"mixtures": ["a"]}', "mixtures"),
    ('{"mixtures": [1e999]}', "mixtures"),
    ('{"ground": "7x7"}', "7x7"),
    ('{"ground": 5}', "ground"),
    ('{"sensitive": "yes"}', "sensitive"),
    ('{"violating_features": [3.5]}', "violating_features"),
    ('{"learning_rate": 1e999}', "learning_rate"),
    ('{"unknown": 1}', "unknown settings"),
    ("[" * 100_000, "not JSON"),
]


@pytest.mark.parametrize("text, match", BAD_CONFIGS, ids=[t[:30] for t, _ in BAD_CONFIGS])
def test_bad_config_files_are_one_line(tmp_path, capsys, no_compute, text, match):
    cfg = tmp_path / "config.json"
    cfg.write_text(text)
    assert main(["reproduce", "--config", str(cfg), "--out", str(tmp_path / "out"), "--quiet"]) == EXIT_USAGE
    assert match in one_line(capsys)
    assert not (tmp_path / "out").exists()


def test_missing_and_unreadable_config(tmp_path, capsys, no_compute):
    assert main(["reproduce", "--config", str(tmp_path / "none.json"), "--out", str(tmp_path / "o")]) == EXIT_USAGE
    assert "none.json" in one_line(capsys)
    assert main(["reproduce", "--config", str(tmp_path), "--out", str(tmp_path / "o")]) == EXIT_USAGE
    assert "config file" in one_line(capsys)
    (tmp_path / "bin.json").write_bytes(b"\xff\xfe")
    assert main(["reproduce", "--config", str(tmp_path / "bin.json"), "--out", str(tmp_path / "o")]) == EXIT_USAGE
    assert "UTF-8" in one_line(capsys)


def test_bad_output_folders_are_refused_before_computing(tmp_path, capsys, no_compute):
    a_file = tmp_path / "file.txt"
    a_file.write_text("mine")
    theirs = tmp_path / "theirs"
    theirs.mkdir()
    (theirs / "notes.txt").write_text("my notes")
    locked = tmp_path / "locked"
    locked.mkdir()
    cases = [(a_file, "not a folder"), (a_file / "sub", "not a folder"), (theirs, "notes.txt")]
    if os.geteuid() != 0:  # root may write anywhere
        locked.chmod(0o500)
        cases.append((locked / "out", "not writable"))
    for out, match in cases:
        assert main(["reproduce", *TINY, "--out", str(out)]) == EXIT_USAGE
        assert match in one_line(capsys)
    assert a_file.read_text() == "mine" and sorted(p.name for p in theirs.iterdir()) == ["notes.txt"]
    locked.chmod(0o700)


def test_results_appear_whole_and_a_rerun_leaves_nothing_stale(tmp_path, capsys):
    out = tmp_path / "fig"
    assert main(["reproduce", *TINY[:-1], "--out", str(out)]) == 0  # with the figures
    first = sorted(p.name for p in out.iterdir())
    assert {"curves.csv", "figure2.png", "figure2.pdf", "config.json"} <= set(first)
    assert main(["reproduce", *TINY, "--out", str(out)]) == 0  # no figures this time
    assert sorted(p.name for p in out.iterdir()) == ["config.json", "curves.csv", "mean_curves.csv", "summary.json"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig"]  # no temporary folders left


def test_a_failed_write_leaves_the_old_folder(tmp_path, capsys, monkeypatch):
    out = tmp_path / "fig"
    assert main(["reproduce", *TINY, "--out", str(out)]) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    capsys.readouterr()

    def half_written(result, folder):
        (folder / "curves.csv").write_text("world,teacher\n3x3,")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("normlab.cli.write_files", half_written)
    assert main(["reproduce", *TINY, "--seeds", "2", "--out", str(out)]) == EXIT_FAILED
    assert "No space left" in one_line(capsys)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig"]


@pytest.mark.parametrize("where", ["compute", "write", "figures"])
def test_an_interrupt_is_one_line_and_leaves_the_old_folder(tmp_path, capsys, monkeypatch, where):
    out = tmp_path / "fig"
    assert main(["reproduce", *TINY, "--out", str(out)]) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    capsys.readouterr()

    def interrupt(*a, **k):
        if where != "compute":
            (a[-1] / "curves.csv").write_text("truncated")
        raise KeyboardInterrupt

    target = {"compute": "run_figure2", "write": "write_files"}.get(where)
    if where == "figures":  # drawn by the helper process (normlab.commands.figure_process)
        monkeypatch.setattr(FigureProcess, "draw", lambda self, folder: interrupt(folder))
        flags = TINY[:-1]
    else:
        monkeypatch.setattr(f"normlab.cli.{target}", interrupt)
        flags = TINY
    assert main(["reproduce", *flags, "--out", str(out)]) == EXIT_INTERRUPTED
    assert "interrupted" in one_line(capsys)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig"]


def test_a_failure_while_computing_is_one_line(tmp_path, capsys, monkeypatch):
    def overflow(*a, **k):
        raise FloatingPointError("update produced non-finite weights [nan]")

    monkeypatch.setattr("normlab.cli.run_figure2", overflow)
    assert main(["reproduce", *TINY, "--out", str(tmp_path / "o")]) == EXIT_FAILED
    assert "non-finite" in one_line(capsys)
    assert list(tmp_path.iterdir()) == []


def test_output_through_a_symlink_replaces_the_target(tmp_path, capsys):
    real = tmp_path / "real"
    link = tmp_path / "link"
    assert main(["reproduce", *TINY, "--out", str(real)]) == 0
    link.symlink_to(real)
    (real / "figure2.png").write_bytes(b"stale")
    assert main(["reproduce", *TINY, "--out", str(link)]) == 0
    assert link.is_symlink() and not (real / "figure2.png").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link", "real"]


def test_ctrl_c_in_a_real_process(tmp_path):
    """SIGINT to a running ``python -m normlab reproduce``: one line, exit 130, no temporary folder."""
    out = tmp_path / "fig"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    cmd = [sys.executable, "-m", "normlab", "reproduce", "--worlds", "3x3", "--seeds", "2", "--episodes", "50"]
    cmd += ["--quiet", "--no-figure", "--out", str(out)]
    p = subprocess.Popen(
        cmd,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),  # a CI runner may ignore SIGINT
    )
    try:
        # wait until the temporary folder exists: the input is checked and computing has begun
        deadline = time.monotonic() + 60
        while not any(x.name.endswith(".tmp") for x in tmp_path.iterdir()):
            assert p.poll() is None and time.monotonic() < deadline, p.communicate()
            time.sleep(0.05)
        time.sleep(0.5)
        # One Ctrl-C ends it, even one that lands inside a weakref callback of an import made while
        # computing (CPython drops that raise: "Exception ignored in: ..._get_module_lock...", as
        # seen under load): the stop is noted and raised again at the next step
        p.send_signal(signal.SIGINT)
        stdout, stderr = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == EXIT_INTERRUPTED, stderr
    assert stderr.strip().splitlines() == [f"normlab reproduce: interrupted; {str(out)!r} is left as it was"]
    assert list(tmp_path.iterdir()) == []


def test_only_a_dropped_stop_is_kept_off_stderr(monkeypatch):
    """quiet_dropped_stop hides a KeyboardInterrupt Python drops after a noted stop, and nothing else."""
    seen = []
    monkeypatch.setattr(sys, "unraisablehook", lambda u: seen.append(u.exc_type))

    class Unraisable:
        def __init__(self, exc_type):
            self.exc_type = exc_type

    with quiet_dropped_stop():
        sys.unraisablehook(Unraisable(KeyboardInterrupt))  # no stop noted: not ours, shown
        note_stop()
        try:
            sys.unraisablehook(Unraisable(KeyboardInterrupt))  # the noted stop: hidden
            sys.unraisablehook(Unraisable(ValueError))  # another failure: shown
        finally:
            clear_stop()
    assert seen == [KeyboardInterrupt, ValueError]
    sys.unraisablehook(Unraisable(OSError))  # the block's end puts the old hook back
    assert seen == [KeyboardInterrupt, ValueError, OSError]


def test_a_stop_dropped_after_the_results_are_written_is_still_reported(tmp_path, capsys, monkeypatch):
    """The results are whole (committed), but the command reports the stop and its status, not 0."""
    import normlab.cli as cli_module

    real = cli_module.reproduce

    def reproduce_then_dropped(args):
        code = real(args)
        note_stop()  # as on_sigint does, its raise dropped by Python after the commit
        return code

    monkeypatch.setattr(cli_module, "reproduce", reproduce_then_dropped)
    out = tmp_path / "fig"
    assert main(["reproduce", *TINY, "--out", str(out)]) == EXIT_INTERRUPTED
    assert capsys.readouterr().err.strip() == "normlab reproduce: interrupted after its results were written"
    assert (out / "mean_curves.csv").is_file()
    monkeypatch.undo()
    assert main(["reproduce", *TINY, "--out", str(out)]) == 0  # the next command starts with no stop noted


def test_write_results_refuses_a_folder_of_other_files(tmp_path):
    cfg = ex.ExperimentConfig(worlds=("3x3",), mixtures=(1.0,), sensitive=False, seeds=1, episodes=1, max_steps=2)
    result = ex.run_figure2(cfg)
    (tmp_path / "paper.tex").write_text("mine")
    with pytest.raises(ValueError, match="paper.tex"):
        ex.write_results(result, tmp_path)
    paths = ex.write_results(result, tmp_path / "out")
    assert json.loads(paths["config"].read_text())["seeds"] == 1


def test_config_checks_types_and_normalises_lists():
    cfg = ex.ExperimentConfig(worlds=["3x3"], mixtures=[1, 0.5], violating_features=[3])
    assert cfg.worlds == ("3x3",) and cfg.mixtures == (1, 0.5) and cfg.violating_features == (3,)
    for bad, match in [
        (dict(seeds=2.0), "seeds"),
        (dict(seeds=True), "seeds"),
        (dict(seed=1.5), "seed"),
        (dict(worlds="6x6"), "worlds"),
        (dict(mixtures=(float("nan"),)), "mixtures"),
        (dict(violating_features=(9,)), "feature 9"),
        (dict(ground="7x7"), "7x7"),
        (dict(sensitive=1), "sensitive"),
    ]:
        with pytest.raises(ValueError, match=match):
            ex.ExperimentConfig(**bad)

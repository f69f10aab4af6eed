import os
import signal
import stat
import threading

import pytest

from normlab.base.atomic import (
    atomic_write_text,
    clear_stop,
    deferred_interrupts,
    note_stop,
    raise_if_stopped,
    staged_directory,
    stop_noted,
)


def test_an_interrupt_in_the_block_is_delivered_after_it():
    done = []
    with pytest.raises(KeyboardInterrupt):
        with deferred_interrupts():
            signal.raise_signal(signal.SIGINT)  # a Ctrl-C in the middle of a commit
            done.append("the rest of the commit")
    assert done == ["the rest of the commit"]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_nested_blocks_hand_the_interrupt_outwards():
    order = []
    with pytest.raises(KeyboardInterrupt):
        with deferred_interrupts():
            with deferred_interrupts():
                signal.raise_signal(signal.SIGINT)
            order.append("inner block ended without raising")
    assert order == ["inner block ended without raising"]


def test_an_inner_block_leaves_the_outer_blocks_handler_and_signal_alone():
    """Inside a block a block is a plain one (no handler swap); the outer block delivers once, at its end."""
    calls = []
    old = signal.signal(signal.SIGINT, lambda s, f: calls.append(s))
    try:
        with deferred_interrupts():
            outer = signal.getsignal(signal.SIGINT)
            for _ in range(3):
                with deferred_interrupts():
                    assert signal.getsignal(signal.SIGINT) == outer
                    signal.raise_signal(signal.SIGINT)
                assert signal.getsignal(signal.SIGINT) == outer and calls == []
        assert calls == [signal.SIGINT]
    finally:
        signal.signal(signal.SIGINT, old)


def test_a_custom_handler_is_called_once_and_restored():
    calls = []
    old = signal.signal(signal.SIGINT, lambda s, f: calls.append(s))
    try:
        with deferred_interrupts():
            signal.raise_signal(signal.SIGINT)
            signal.raise_signal(signal.SIGINT)
            assert calls == []
        assert calls == [signal.SIGINT]
    finally:
        signal.signal(signal.SIGINT, old)


def test_off_the_main_thread_it_is_a_plain_block():
    out = []

    def work():
        with deferred_interrupts():
            out.append(signal.getsignal(signal.SIGINT) is signal.default_int_handler)

    t = threading.Thread(target=work)
    t.start()
    t.join()
    assert out == [True]


def test_atomic_write_keeps_mode_and_follows_symlinks(tmp_path):
    real = tmp_path / "real.json"
    real.write_text("old")
    real.chmod(0o640)
    link = tmp_path / "link.json"
    link.symlink_to(real)
    atomic_write_text(link, "new")
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert real.read_text() == "new" and stat.S_IMODE(real.stat().st_mode) == 0o640
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.json", "real.json"]


def test_a_new_file_gets_the_umask_mode(tmp_path):
    old = os.umask(0o022)
    try:
        atomic_write_text(tmp_path / "new.json", "x")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "new.json").stat().st_mode) == 0o644


def test_errors_name_the_users_path_not_the_temporary_file(tmp_path):
    missing = tmp_path / "no" / "such" / "dir" / "s.json"
    with pytest.raises(FileNotFoundError) as e:
        atomic_write_text(missing, "x")
    assert str(missing) in str(e.value) and ".tmp" not in str(e.value)


def test_staged_directory_is_whole_or_absent(tmp_path):
    out = tmp_path / "out"
    with staged_directory(out) as folder:
        (folder / "a.txt").write_text("1")
        assert not out.exists()
    assert sorted(p.name for p in out.iterdir()) == ["a.txt"]
    with pytest.raises(KeyboardInterrupt):
        with staged_directory(out) as folder:
            (folder / "b.txt").write_text("half")
            raise KeyboardInterrupt
    assert sorted(p.name for p in out.iterdir()) == ["a.txt"]  # untouched
    with staged_directory(out) as folder:
        (folder / "c.txt").write_text("2")
    assert sorted(p.name for p in out.iterdir()) == ["c.txt"]  # replaced whole: no stale a.txt
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_staged_directory_may_refuse_to_replace(tmp_path):
    (tmp_path / "out").mkdir()

    def refuse(path):
        raise ValueError(f"not replacing {path}")

    with pytest.raises(ValueError, match="not replacing"):
        staged_directory(tmp_path / "out", may_replace=refuse)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_sigterm_with_a_python_handler_is_held_back_like_ctrl_c():
    """The CLI turns SIGTERM into a clean stop; inside a commit it waits for the block's end."""

    def stop(signum, frame):
        raise KeyboardInterrupt

    before = signal.signal(signal.SIGTERM, stop)
    try:
        done = []
        with pytest.raises(KeyboardInterrupt):
            with deferred_interrupts():
                os.kill(os.getpid(), signal.SIGTERM)
                done.append("the block ran to its end")
        assert done == ["the block ran to its end"]
        assert signal.getsignal(signal.SIGTERM) is stop
    finally:
        signal.signal(signal.SIGTERM, before)


# --- a stop whose first raise Python dropped is raised again --------------------------------


@pytest.fixture
def noted_stop():
    note_stop()
    yield
    clear_stop()


def test_without_a_noted_stop_the_check_is_silent():
    clear_stop()
    raise_if_stopped()
    assert not stop_noted()


def test_a_noted_stop_is_raised_again_until_cleared(noted_stop):
    for _ in range(2):  # every check raises: a run cannot swallow it once and go on
        with pytest.raises(KeyboardInterrupt):
            raise_if_stopped()
    clear_stop()
    raise_if_stopped()


def test_a_noted_stop_never_splits_an_interrupt_block(noted_stop):
    done = []
    with deferred_interrupts():
        raise_if_stopped()  # the block is whole; its end delivers what it holds
        done.append("the rest of the commit")
    assert done == ["the rest of the commit"]
    with pytest.raises(KeyboardInterrupt):
        raise_if_stopped()


def test_off_the_main_thread_a_noted_stop_is_not_raised(noted_stop):
    errors = []

    def work():
        try:
            raise_if_stopped()
        except BaseException as e:  # noqa: BLE001 - what the thread saw is the test
            errors.append(e)

    t = threading.Thread(target=work)
    t.start()
    t.join()
    assert errors == []


def test_after_a_noted_stop_no_folder_of_results_is_committed(tmp_path, noted_stop):
    out = tmp_path / "out"
    out.mkdir()
    (out / "old.txt").write_text("old")
    with pytest.raises(KeyboardInterrupt):
        with staged_directory(out) as folder:
            (folder / "new.txt").write_text("new")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no staging folder left
    assert [p.name for p in out.iterdir()] == ["old.txt"] and (out / "old.txt").read_text() == "old"

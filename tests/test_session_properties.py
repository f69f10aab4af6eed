"""Property-based tests (hypothesis): random sequences of session operations, interrupts included.

A sequence of operations (instruct, evaluate, skip, let the teacher continue, undo, reset,
save and load, restore an earlier file) runs on a small session; each operation may be
interrupted by a real SIGINT raised at a random line of normlab's code (a tracer counts the
lines the operation executes in normlab and raises the signal at the n-th), which is what a
Ctrl-C or a kernel interrupt does. After every operation:

- the session saves and reloads to itself (strict: every recorded field, bit for bit), and the
  reloaded session's generator, state and episode equal the live one's: the learner is never
  a step ahead of the recorded history;
- after an interrupt the session equals the one before the operation, or the one after it
  (for the teacher's n steps: the one after some of them), never anything in between;
- undo equals a replay of the file without its last step;
- a save interrupted part-way leaves the old file or the new one, and no temporary file.

The learners are small (instruction_steps=5) and the examples few, so that the whole module
runs in well under a minute; ``NORMLAB_EXAMPLES_SCALE=10`` (``make fuzz``) runs ten times as many.
"""

from __future__ import annotations

import copy
import json
import os
import signal
import sys
from pathlib import Path

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, event, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

import normlab as nl  # noqa: E402
from normlab.teach.session import TeachingSession, replay  # noqa: E402

NORMLAB_DIR = str(Path(nl.__file__).resolve().parent)
CONFIG = nl.LearnerConfig(instruction_steps=5, iterations=30)
EXAMPLES = int(os.environ.get("NORMLAB_EXAMPLES_SCALE", "1"))
SETTINGS = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow], database=None)


# -- interrupts at a random line of normlab's code ---------------------------------------------------
class _Counter:
    """A tracer that counts the lines executed in normlab and raises SIGINT at line ``at``."""

    def __init__(self, at: int | None = None) -> None:
        self.at = at
        self.lines = 0

    def _local(self, frame, event, arg):
        if event == "line":
            self.lines += 1
            if self.lines == self.at:
                signal.raise_signal(signal.SIGINT)  # a Ctrl-C here: KeyboardInterrupt, unless held back
        return self._local

    def _global(self, frame, event, arg):
        return self._local if frame.f_code.co_filename.startswith(NORMLAB_DIR) else None

    def run(self, fn):
        previous = sys.gettrace()
        sys.settrace(self._global)
        try:
            return fn()
        finally:
            sys.settrace(previous)


def lines_of(fn) -> int:
    c = _Counter()
    c.run(fn)
    return c.lines


def interrupted(fn, at: int) -> bool:
    """Run fn with a SIGINT at its line ``at``; True if it was interrupted."""
    try:
        _Counter(at).run(fn)
    except KeyboardInterrupt:
        return True
    return False


# -- the operations ------------------------------------------------------------------------------------
OPS = st.one_of(
    st.tuples(st.just("instruct"), st.integers(0, 4)),
    st.tuples(st.just("evaluate"), st.sampled_from(nl.RATINGS)),
    st.tuples(st.just("skip")),
    st.tuples(st.just("teacher"), st.integers(1, 3), st.sampled_from([0.0, 0.5, 1.0])),
    st.tuples(st.just("undo")),
    st.tuples(st.just("reset")),
    st.tuples(st.just("save")),
    st.tuples(st.just("restore")),
)
# an operation, and where (as a fraction of its lines) an interrupt lands, or None
STEPS = st.lists(st.tuples(OPS, st.one_of(st.none(), st.floats(0, 1, exclude_max=True))), min_size=1, max_size=12)
WORLDS = st.sampled_from([("3x3", None, ()), ("6x6", "rooms", (1, 3)), ("5x10", None, ())])


def apply(s: TeachingSession, op: tuple, folder: Path, saved: list[Path]) -> None:
    kind = op[0]
    if kind == "instruct":
        s.instruct(op[1])
    elif kind == "evaluate":
        s.propose()
        s.evaluate(op[1])
    elif kind == "skip":
        s.skip()
    elif kind == "teacher":
        s.run_teacher(op[1], p_instruct=op[2])
    elif kind == "undo":
        if s.n_steps:
            s.undo()
    elif kind == "reset":
        s.reset()
    elif kind == "save":
        s.save(folder / "session.json")
    elif kind == "restore":
        if saved:
            s.restore(saved[-1])


def view(s: TeachingSession) -> tuple:
    """What must agree between a live session and its reloaded file."""
    return (s.to_json(), s.learner.rng.bit_generator.state, s.state, s.episode, s.weights.tobytes())


def check_whole(s: TeachingSession) -> None:
    again = TeachingSession.from_json(s.to_json())  # strict: every recorded field, bit for bit
    assert view(again) == view(s)
    assert again.learner.buffer == s.learner.buffer


def steps_of(s: TeachingSession) -> list:
    return json.loads(s.to_json())["steps"]


@settings(max_examples=400 * EXAMPLES, **SETTINGS)
@given(world=WORLDS, seed=st.integers(0, 2**32 - 1), steps=STEPS)
def test_random_sessions_with_interrupts_stay_whole(tmp_path_factory, world, seed, steps):
    folder = tmp_path_factory.mktemp("props")
    name, teach_on, context = world
    s = TeachingSession(name, seed=seed, config=CONFIG, teach_on=teach_on, context=context or None)
    saved: list[Path] = []
    for op, where in steps:
        if op[0] == "undo" and s.n_steps:
            d = s.to_dict()
            expected_undo = replay({**d, "steps": d["steps"][:-1], "n_steps": s.n_steps - 1}).to_json()
        before = view(s)
        before_steps = steps_of(s)
        file_before = (folder / "session.json").read_bytes() if (folder / "session.json").exists() else None
        if where is None:
            apply(s, op, folder, saved)
        else:
            # the uninterrupted outcome, on a copy (which also counts the lines to choose from)
            twin = copy.deepcopy(s)
            n_lines = lines_of(lambda twin=twin, op=op: apply(twin, op, folder, list(saved)))
            after_steps = steps_of(twin)
            if op[0] == "save":  # the copy wrote the file: put the old one back for the real run
                _put_back(folder / "session.json", file_before)
            at = 1 + int(where * max(n_lines, 1))
            if interrupted(lambda op=op: apply(s, op, folder, saved), at):
                now = steps_of(s)
                if op[0] == "teacher":  # the finished steps are kept, whole
                    assert now[: len(before_steps)] == before_steps and after_steps[: len(now)] == now
                else:
                    assert view(s) == before or s.to_json() == twin.to_json()
                    assert now in (before_steps, after_steps)
                if op[0] == "save":
                    _check_interrupted_save(folder, file_before, s)
                outcome = "as before" if view(s) == before else "as after" if view(s) == view(twin) else "part-way"
                event(f"interrupted {op[0]}: {outcome}")
            else:
                event(f"not interrupted: {op[0]} ended before the chosen line")
        check_whole(s)
        if op[0] == "undo" and before[0] != view(s)[0] and where is None:
            assert s.to_json() == expected_undo
        if op[0] == "save" and (folder / "session.json").exists():
            copy_path = folder / f"saved-{len(saved)}.json"
            copy_path.write_bytes((folder / "session.json").read_bytes())
            saved.append(copy_path)
        assert sorted(p.name for p in folder.iterdir() if ".tmp" in p.name) == []


def _put_back(path: Path, data: bytes | None) -> None:
    if data is None:
        if path.exists():
            path.unlink()
    else:
        path.write_bytes(data)


def _check_interrupted_save(folder: Path, file_before: bytes | None, s: TeachingSession) -> None:
    path = folder / "session.json"
    if path.exists():
        data = path.read_bytes()
        assert data == file_before or data == s.to_json().encode()  # old or new, never half
        TeachingSession.from_json(data)
    else:
        assert file_before is None


@settings(max_examples=60 * EXAMPLES, **SETTINGS)
@given(seed=st.integers(0, 2**16), where=st.floats(0, 1, exclude_max=True), p=st.sampled_from([0.0, 0.5, 1.0]))
def test_an_interrupted_training_run_can_be_run_again(seed, where, p):
    world = nl.paper_world("3x3")
    cfg = nl.TrainingConfig(episodes=2, max_steps=4)

    def teachers():
        return [
            nl.MixedTeacher(nl.DemonstrationTeacher(world), nl.EvaluativeTeacher(world), p),
            nl.LearnerSensitiveTeacher(nl.DemonstrationTeacher(world), nl.EvaluativeTeacher(world)),
        ]

    def rngs():
        return [np.random.default_rng(seed), nl.episode.KeyedStreams(seed)]

    ref = nl.train_batch(world, teachers(), rngs(), CONFIG, cfg)
    ts, rs = teachers(), rngs()
    n_lines = lines_of(lambda: nl.train_batch(world, teachers(), rngs(), CONFIG, cfg))
    if interrupted(lambda: nl.train_batch(world, ts, rs, CONFIG, cfg), 1 + int(where * n_lines)):
        event("training interrupted")
        assert rs[0].bit_generator.state == np.random.default_rng(seed).bit_generator.state
        assert ts[1].score == 0.0 and ts[1].last_good is None
        again = nl.train_batch(world, ts, rs, CONFIG, cfg)
        for a, b in zip(again, ref):
            assert np.array_equal(a.weights, b.weights) and np.array_equal(a.kind, b.kind)


@settings(max_examples=40 * EXAMPLES, **SETTINGS)
@given(seed=st.integers(0, 2**16), steps=st.lists(st.sampled_from(["instruct", "evaluate", "skip"]), max_size=6))
def test_undo_equals_replay_without_the_last_step(seed, steps):
    s = TeachingSession("3x3", seed=seed, config=CONFIG)
    for op in steps:
        apply(s, (op, 1) if op != "skip" else (op,), Path("."), [])
    s.run_teacher(2)
    d = s.to_dict()
    prefix = replay({**d, "steps": d["steps"][:-1], "n_steps": s.n_steps - 1})
    s.undo()
    assert view(s) == view(prefix)

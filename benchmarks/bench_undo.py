"""Undo in constant time: one ``TeachingSession.undo()`` after N steps, against the old replay.

The session's undo restores the snapshot its last step kept (w, the buffer's length, the
generator's state, the episode) and plans once; the old undo replayed every earlier step into a
fresh learner (``TeachingSession._undo_by_replay``, kept as the tests' reference). 6x6 taught on
its rooms (chapter 9's panel) and the 6x6 cells, paper hyperparameters, a mixed automated teacher
giving the steps; then the JavaScript twin's undo on the same steps (``js/tools/bench_undo.mjs``, if
node is there). Prints JSON (median, p90 in ms); no asserts.

    .venv/bin/python benchmarks/bench_undo.py [--steps 1000] [--out results/bench/undo.json]
"""

from __future__ import annotations

import argparse
import copy
import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _timing import report  # noqa: E402

from normlab.teach.session import TeachingSession  # noqa: E402


def _times(fn, sessions) -> dict:
    ms = []
    for s in sessions:
        t0 = time.perf_counter()
        fn(s)
        ms.append(1000 * (time.perf_counter() - t0))
    a = np.asarray(ms)
    return {"n": len(a), "median_ms": round(float(np.median(a)), 3), "p90_ms": round(float(np.percentile(a, 90)), 3)}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--replay-steps", type=int, default=200, help="steps before the (slow) replay undo")
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)
    out = {"what": "one undo after N steps (snapshot) vs the old replay undo", "cases": {}}
    for world, on in (("6x6", "rooms"), ("6x6", None)):
        name = f"{world}{' rooms' if on else ''}"
        s = TeachingSession(world, teach_on=on, seed=0)
        t0 = time.perf_counter()
        s.run_teacher(args.steps, p_instruct=0.5)
        build = time.perf_counter() - t0
        # undo the last of the N steps, from fresh copies, so every timing sees N steps
        copies = [copy.deepcopy(s) for _ in range(args.repeats)]
        snap = _times(lambda c: c.undo(), copies)
        short = TeachingSession(world, teach_on=on, seed=0)
        short.run_teacher(args.replay_steps, p_instruct=0.5)
        replays = [copy.deepcopy(short) for _ in range(3)]
        rep = _times(lambda c: c._undo_by_replay(), replays)
        out["cases"][name] = {
            "steps": args.steps,
            "undo_snapshot": snap,
            "replay_steps": args.replay_steps,
            "undo_replay": rep,
            "build_s": round(build, 2),
        }
    node = shutil.which("node")
    if node is not None:  # the JavaScript twin's undo, the same steps (js/tools/bench_undo.mjs)
        root = Path(__file__).resolve().parents[1]
        res = subprocess.run(
            [node, str(root / "js" / "tools" / "bench_undo.mjs"), str(args.steps), str(args.repeats)],
            capture_output=True,
            text=True,
            check=True,
        )
        out["javascript"] = json.loads(res.stdout)
    report(out, args.out)


if __name__ == "__main__":
    main()

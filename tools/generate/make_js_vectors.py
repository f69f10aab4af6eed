"""Generate the test vectors of the JavaScript twin (js/test/vectors/<family>.json) from Python.

normlab (Python, numpy) is the reference; js/test/*.test.js compare the JavaScript numbers with
these files. Each family is a function returning a JSON-able dict, registered with
``@family("name")``; adding a family is adding one such function (and a test that reads it).

    python tools/generate/make_js_vectors.py            # write every family (make generate-vectors)
    python tools/generate/make_js_vectors.py random     # write only the named families
    python tools/generate/make_js_vectors.py --check    # regenerate in memory; exit 1 if a file differs

The files are deterministic on one machine (same inputs, same bytes). Another kind of CPU rounds
the last bits differently, so ``--check`` (and tests/test_js_vectors.py) compare a committed file
with a fresh one by structure, strings and integers exactly and floats within
``normlab.base.tolerance.VECTOR_TOLERANCE`` (1e-12); writing keeps a file that is current within it. Numbers: ints that fit in a double exactly
(< 2**53) are JSON numbers; wider ones (uint64 outputs, 128-bit states, big seeds) are decimal
strings; floats are written by ``repr`` and so parse back in JavaScript to the same double.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
VECTORS_DIR = ROOT / "js" / "test" / "vectors"

FAMILIES: dict[str, Callable[[], dict]] = {}


def family(name: str) -> Callable[[Callable[[], dict]], Callable[[], dict]]:
    """Register ``fn`` as the generator of ``js/test/vectors/<name>.json``."""

    def register(fn: Callable[[], dict]) -> Callable[[], dict]:
        if name in FAMILIES:
            raise ValueError(f"vector family {name!r} registered twice")
        FAMILIES[name] = fn
        return fn

    return register


# --------------------------------------------------------------------------------------------
# Writing


def _flat(obj) -> bool:
    """True for a value written on one line: a scalar or a list of scalars."""
    if isinstance(obj, (dict, list)):
        return isinstance(obj, list) and not any(isinstance(v, (dict, list)) for v in obj)
    return True


def _dumps(obj, indent: int = 0, width: int = 200) -> str:
    """JSON with one line per record: containers short enough (or flat lists) stay inline."""
    one_line = json.dumps(obj, ensure_ascii=False, allow_nan=False)
    if _flat(obj) or len(one_line) + indent <= width:
        return one_line
    pad = " " * (indent + 1)
    if isinstance(obj, dict):
        items = [f"{pad}{json.dumps(k)}: {_dumps(v, indent + 1, width)}" for k, v in obj.items()]
        return "{\n" + ",\n".join(items) + "\n" + " " * indent + "}"
    items = [pad + _dumps(v, indent + 1, width) for v in obj]
    return "[\n" + ",\n".join(items) + "\n" + " " * indent + "]"


def render(name: str) -> str:
    """The text of ``<name>.json``, freshly generated."""
    data = FAMILIES[name]()
    return _dumps(data) + "\n"


def _selected(names: Sequence[str] | None) -> list[str]:
    if not names:
        return sorted(FAMILIES)
    unknown = [n for n in names if n not in FAMILIES]
    if unknown:
        raise SystemExit(f"unknown vector families: {', '.join(unknown)} (known: {', '.join(sorted(FAMILIES))})")
    return list(names)


def differences(name: str, out_dir: Path = VECTORS_DIR) -> list[str]:
    """How the committed ``<name>.json`` differs from a fresh generation (empty: it is current).

    Structure, strings and integers exactly; floats within
    :data:`normlab.base.tolerance.VECTOR_TOLERANCE` (1e-12, relative to the larger of 1 and the
    numbers): the file may have been made on another kind of CPU, whose last bits differ
    (measured up to 1.1e-14), while any real change of the maths moves far more.
    """
    from normlab.base.tolerance import VECTOR_TOLERANCE, json_differences

    path = out_dir / f"{name}.json"
    if not path.exists():
        return [f"{path} is missing"]
    committed = json.loads(path.read_text(encoding="utf-8"))
    return json_differences(committed, json.loads(render(name)), VECTOR_TOLERANCE)


def stale_families(names: Sequence[str] | None = None, out_dir: Path = VECTORS_DIR) -> list[str]:
    """The families whose committed file is missing or differs from a fresh one beyond the tolerance."""
    return [name for name in _selected(names) if differences(name, out_dir)]


def write(names: Sequence[str] | None = None, out_dir: Path = VECTORS_DIR, force: bool = False) -> list[Path]:
    """Write the named families; a file within the tolerance of a fresh one is kept unless ``force``.

    So regenerating on another kind of CPU changes no committed file whose maths did not change.
    """
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for name in _selected(names):
        path = out_dir / f"{name}.json"
        if force or differences(name, out_dir):
            path.write_text(render(name), encoding="utf-8")
            paths.append(path)
    return paths


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "families", nargs="*", help=f"families to write (default: all of {', '.join(sorted(FAMILIES))})"
    )
    parser.add_argument("--check", action="store_true", help="write nothing; exit 1 if a committed file is stale")
    parser.add_argument("--out-dir", type=Path, default=VECTORS_DIR, help="default: js/test/vectors")
    parser.add_argument("--force", action="store_true", help="rewrite files that are current within the tolerance")
    args = parser.parse_args(argv)
    if args.check:
        stale = 0
        for name in _selected(args.families):
            diff = differences(name, args.out_dir)
            if diff:
                stale += 1
                print(
                    f"stale: {args.out_dir / (name + '.json')} (run python tools/generate/make_js_vectors.py {name}): "
                    + "; ".join(diff),
                    file=sys.stderr,
                )
        return 1 if stale else 0
    written = write(args.families, args.out_dir, force=args.force)
    for path in written:
        print(f"wrote {path}")
    if not written:
        print("every vector file is current (within the tolerance): nothing written")
    return 0


# --------------------------------------------------------------------------------------------
# Family "random": numpy's default_rng (SeedSequence -> PCG64 -> Generator), for js/src/random.js


def _seed_json(seed):
    """A seed with every integer as a decimal string (numpy reads those the same way)."""
    if isinstance(seed, (list, tuple)):
        return [_seed_json(s) for s in seed]
    return str(int(seed))


def _state_json(bit_generator) -> dict:
    st = bit_generator.state
    return {
        "bit_generator": st["bit_generator"],
        "state": {"state": str(st["state"]["state"]), "inc": str(st["state"]["inc"])},
        "has_uint32": int(st["has_uint32"]),
        "uinteger": int(st["uinteger"]),
    }


# Entropy for SeedSequence / default_rng: ints (small, 32-bit edges, beyond 2**53, several
# words), lists in normlab's stream forms [seed, 0], [seed, 1, episode], [seed, 2, step],
# longer than the pool (the "remaining entropy" loop), empty and nested.
_SEEDS = [
    0,
    1,
    42,
    12345,
    2**32 - 1,
    2**32,
    2**53 - 1,
    2**53,
    2**53 + 1,
    2**64 + 3,
    2**128 - 1,
    2**160 + 2**96 + 7,
    [],
    [0],
    [12345, 0],
    [12345, 1, 0],
    [12345, 1, 17],
    [12345, 2, 0],
    [12345, 2, 311],
    [7, 3],
    [2**40, 5],
    [1, 2, 3, 4, 5, 6],
    [[1, 2], [3]],
]
_SPAWNED = [(12345, (0,)), (12345, (1, 2)), ([12345, 1, 3], (4,)), (0, (0,))]


def _seed_sequences() -> list[dict]:
    from numpy.random.bit_generator import _coerce_to_uint32_array

    cases = [(seed, ()) for seed in _SEEDS] + list(_SPAWNED)
    out = []
    for seed, spawn_key in cases:
        ss = np.random.SeedSequence(seed, spawn_key=spawn_key)
        out.append(
            {
                "entropy": _seed_json(seed),
                "spawn_key": [int(k) for k in spawn_key],
                "words": [int(w) for w in _coerce_to_uint32_array(seed)],
                "pool": [int(w) for w in ss.pool],
                "state_uint32": [int(w) for w in ss.generate_state(8, np.uint32)],
                "state_uint64": [str(int(w)) for w in ss.generate_state(4, np.uint64)],
                "pcg64": _state_json(np.random.PCG64(ss)),
            }
        )
    return out


def _raw_outputs() -> list[dict]:
    out = []
    for seed in [0, 12345, [12345, 0], [12345, 1, 17], 2**53 + 1]:
        uint64 = np.random.default_rng(seed).bit_generator.random_raw(8)
        g32 = np.random.default_rng(seed)
        uint32 = [int(g32.integers(0, 2**32, dtype=np.uint32)) for _ in range(9)]
        gd = np.random.default_rng(seed)
        doubles = [float(gd.random()) for _ in range(8)]
        out.append(
            {
                "seed": _seed_json(seed),
                "uint64": [str(int(v)) for v in uint64],
                "uint32": uint32,
                "uint32_state": _state_json(g32.bit_generator),
                "random": doubles,
            }
        )
    return out


def _apply(rng: np.random.Generator, op: str, args: list, kwargs: dict):
    """One call of a stream, in the form the JS test replays it."""
    if op == "integers":
        return int(rng.integers(*args))
    if op == "random":
        return float(rng.random())
    if op == "choice":
        res = rng.choice(args[0], *args[1:], **kwargs)
        return [int(v) for v in res] if isinstance(res, np.ndarray) else int(res)
    if op == "uint32":  # next_uint32: the buffered half of a 64-bit output, or a fresh one
        return int(rng.integers(0, 2**32, dtype=np.uint32))
    if op == "uint64":  # next_uint64 (random_raw), which leaves the 32-bit buffer alone
        return str(int(rng.bit_generator.random_raw()))
    raise ValueError(f"unknown op {op!r}")


def _nofalse(k):
    return {"replace": False, **k}


# One call per entry: (op, args, kwargs). integers(n) at the edges of numpy's 32-bit and 64-bit
# paths, random(), raw outputs, and choice(n, min(100, n), replace=False) across Floyd (with
# k == n: a permutation), the tail shuffle (pop > 10000, size > pop // 50, or // 20 without
# shuffle), choice with replacement and a scalar choice. Draws that consume an odd number of
# 32-bit outputs leave half of one for the next call: the order of the script matters.
_SCRIPT = [
    ("integers", [1], {}),
    ("integers", [2], {}),
    ("random", [], {}),
    ("integers", [3], {}),
    ("choice", [1, 1], _nofalse({})),
    ("integers", [7], {}),
    ("uint32", [], {}),
    ("choice", [2, 2], _nofalse({})),
    ("random", [], {}),
    ("integers", [36], {}),
    ("choice", [5, 5], _nofalse({})),
    ("integers", [4], {}),
    ("uint64", [], {}),
    ("choice", [99, 99], _nofalse({})),
    ("integers", [2**31 - 1], {}),
    ("choice", [100, 100], _nofalse({})),
    ("integers", [2**32 + 5], {}),
    ("random", [], {}),
    ("choice", [101, 100], _nofalse({})),
    ("uint32", [], {}),
    ("choice", [250, 100], _nofalse({})),
    ("integers", [2**32], {}),
    ("choice", [1000, 100], _nofalse({})),
    ("integers", [2**32 - 1], {}),
    ("integers", [2**53], {}),
    ("choice", [10001, 100], _nofalse({})),
    ("integers", [-5, 5], {}),
    ("choice", [20000, 100], _nofalse({})),
    ("choice", [10001, 200], _nofalse({})),
    ("random", [], {}),
    ("choice", [10001, 201], _nofalse({})),
    ("integers", [2**31], {}),
    ("choice", [20000, 401], _nofalse({})),
    ("choice", [10001, 501], _nofalse({"shuffle": False})),
    ("choice", [10001, 500], _nofalse({"shuffle": False})),
    ("choice", [300, 100], _nofalse({"shuffle": False})),
    ("choice", [7, 3], {"replace": True}),
    ("choice", [2**33, 3], {"replace": True}),
    ("choice", [9], _nofalse({})),
    ("integers", [2**53 - 10, 2**53], {}),
    ("choice", [5000, 100], _nofalse({})),
    ("integers", [36], {}),
]
_STREAM_SEEDS = [0, 12345, [12345, 0], [12345, 1, 3], [12345, 2, 57], 2**53 + 1, [99, 7]]


def _stream(seed, script) -> dict:
    rng = np.random.default_rng(seed)
    calls = []
    for op, args, kwargs in script:
        out = _apply(rng, op, args, kwargs)
        calls.append({"op": op, "args": args, "kwargs": kwargs, "out": out, "state": _state_json(rng.bit_generator)})
    return {"seed": _seed_json(seed), "calls": calls, "state": _state_json(rng.bit_generator)}


def _session_like() -> list:
    """A learner's stream: one choice(len(buffer), min(100, len(buffer))) per instruction."""
    script = []
    for n in [*range(1, 131), 499, 500, 1000, 2500, 5000]:
        script.append(("choice", [n, min(100, n)], _nofalse({})))
        if n % 10 == 0:
            script.append(("random", [], {}))
        if n % 15 == 0:
            script.append(("integers", [36], {}))
    return script


@family("random")
def random_vectors() -> dict:
    streams = []
    for i, seed in enumerate(_STREAM_SEEDS):
        r = (5 * i) % len(_SCRIPT)  # each seed meets the calls in another order
        streams.append(_stream(seed, _SCRIPT[r:] + _SCRIPT[:r]))
    streams.append(_stream([12345, 0], list(reversed(_SCRIPT))))
    streams.append(_stream([12345, 0], [("choice", [10050, 10050], _nofalse({})), ("integers", [3], {})]))
    streams.append(_stream([2024, 0], _session_like()))
    return {
        "about": "numpy.random.default_rng draws for js/src/random.js; written by tools/generate/make_js_vectors.py, do not edit",
        "seed_sequences": _seed_sequences(),
        "raw": _raw_outputs(),
        "streams": streams,
    }


# --------------------------------------------------------------------------------------------
# Families of the teaching maths: normlab's numbers for js/src/{worlds,planning,learning,metrics,
# teachers,abstraction,session}.js. Arrays are flattened row-major; floats are repr-exact.


def _nl():
    import normlab  # imported here so that the "random" family needs numpy only

    return normlab


def _flat_list(x) -> list:
    return np.asarray(x).ravel().tolist()


def _custom_grid():
    return _nl().GridWorld("0 1 4\n0 3 0\n0 0 2", name="mine")


def _worlds():
    nl = _nl()
    return {name: nl.paper_world(name) for name in ("6x6", "3x3", "5x10")} | {"mine": _custom_grid()}


@family("worlds")
def _worlds_family() -> dict:
    nl = _nl()
    out = {}
    for key, w in _worlds().items():
        out[key] = {
            "map": w.feature_map.tolist(),
            "next_states": _flat_list(w.next_states),
            "action_mask": [int(x) for x in _flat_list(w.action_mask())],
            "start_states": list(w.start_states),
            "goal_states": list(w.goal_states),
            "violation_states": list(w.violation_states),
            "state_features": _flat_list(w.state_features),
        }
    blue = nl.paper_world("3x3").with_context((1, 3))
    out["3x3 V={1,3}"] = {"violation_states": list(blue.violation_states)}
    return out


_CONFIGS = {
    "paper": dict(beta=10.0, gamma=0.9, iterations=50),
    "soft": dict(beta=1.0, gamma=0.5, iterations=7),
    "sharp": dict(beta=100.0, gamma=0.99, iterations=50),
}


def _weight_sets(world) -> dict:
    nl = _nl()
    rng = np.random.default_rng([2026, world.n_states])
    return {
        "zero": np.zeros(world.n_features),
        "context": nl.context_reward(world),
        "random": rng.normal(0.0, 2.0, world.n_features),
        "steep": np.array([0.0, -50.0, 30.0, -80.0, 100.0])[: world.n_features],
    }


@family("planning")
def _planning_family() -> dict:
    from normlab.core.learning import fast_plan

    cases = []
    for key, w in _worlds().items():
        for wname, weights in _weight_sets(w).items():
            for c in _CONFIGS.values():
                out = fast_plan(w, weights[None], c["beta"], c["gamma"], c["iterations"])
                cases.append(
                    {
                        "world": key,
                        "weights_name": wname,
                        "config": c,
                        "weights": weights.tolist(),
                        "q": _flat_list(out["q"][0]),
                        "v": _flat_list(out["v"][0]),
                        "policy": _flat_list(out["policy"][0]),
                        "log_policy": _flat_list(out["log_policy"][0]),
                    }
                )
    return {"cases": cases}


@family("updates")
def _updates_family() -> dict:
    """One instruction update (a batch, 100 steps and 10), one evaluation update (both scalings)."""
    from normlab import kernels

    cases = []
    for key, w in _worlds().items():
        rng = np.random.default_rng([7, w.n_states])
        for wname, weights in _weight_sets(w).items():
            if wname == "steep":
                continue
            c = _CONFIGS["paper"]
            for n_steps, n in ((100, 1), (10, 37)):
                states = rng.integers(w.n_states, size=n)
                actions = rng.integers(w.n_actions, size=n)
                new = weights.astype(np.float64).copy()
                kernels.instruction_update_one(
                    new,
                    states,
                    actions,
                    w.features_np,
                    w.next_states,
                    c["beta"],
                    c["gamma"],
                    c["iterations"],
                    1e-3,
                    n_steps,
                )
                cases.append(
                    {
                        "kind": "instruction",
                        "world": key,
                        "weights": weights.tolist(),
                        "states": states.tolist(),
                        "actions": actions.tolist(),
                        "instruction_steps": n_steps,
                        "result": new.tolist(),
                    }
                )
            for mode, scaling in ((kernels.EVAL_PAPER, "paper"), (kernels.EVAL_CLIPPED, "clipped_ratio")):
                for f in (0.7, -0.05, 3.0):
                    s, a = int(rng.integers(w.n_states)), int(rng.integers(w.n_actions))
                    new = weights.astype(np.float64).copy()
                    kernels.evaluation_update_one(
                        new, s, a, f, w.features_np, w.next_states, c["beta"], c["gamma"], c["iterations"], 1e-3, mode
                    )
                    cases.append(
                        {
                            "kind": "evaluation",
                            "world": key,
                            "weights": weights.tolist(),
                            "state": s,
                            "action": a,
                            "value": f,
                            "scaling": scaling,
                            "result": new.tolist(),
                        }
                    )
    return {"cases": cases}


@family("learner")
def _learner_family() -> dict:
    """A Learner fed 130 instructions and some evaluations: buffer draws (numpy's choice) and updates."""
    nl = _nl()
    out = []
    for key, steps in (("3x3", 5), ("6x6", 3)):
        w = nl.paper_world(key)
        config = nl.LearnerConfig(instruction_steps=steps)
        learner = nl.Learner(w, config, rng=np.random.default_rng([11, 0]))
        demo = nl.DemonstrationTeacher(w)
        rng = np.random.default_rng(3)
        feed, weights = [], []
        for i in range(140):
            s = int(rng.integers(w.n_states))
            if i % 9 == 4:
                fb = nl.Evaluation(s, int(rng.integers(w.n_actions)), float(rng.normal()))
            else:
                fb = nl.Instruction(s, int(demo.actions[s]) if demo.has_path(s) else int(nl.Action.STAY))
            learner.give(fb)
            feed.append(fb.to_dict())
            weights.append(learner.weights.tolist())
        out.append({"world": key, "instruction_steps": steps, "seed": [11, 0], "feedback": feed, "weights": weights})
    return {"cases": out}


@family("metrics")
def _metrics_family() -> dict:
    nl = _nl()
    cases = []
    for key, w in _worlds().items():
        rng = np.random.default_rng([5, w.n_states])
        for _ in range(3):
            pi = rng.dirichlet(np.full(w.n_actions, 0.5), size=w.n_states)
            row = {"world": key, "policy": _flat_list(pi)}
            for h in (None, 1, 7, 100):
                row[f"goal_success_H{h}"] = float(nl.goal_success(pi, w, horizon=h))
            row["violations_paper"] = float(nl.violation_rate(pi, w))
            row["violations_scripts"] = float(nl.violation_rate(pi, w, definition="scripts"))
            cases.append(row)
    return {"cases": cases}


@family("teachers")
def _teachers_family() -> dict:
    nl = _nl()
    paths, rewards, advantages, mixed = [], [], [], []
    for key, w in _worlds().items():
        for ctx in ((3,), (1, 3), (2,), ()):
            if any(not w.states_with_features(f) for f in ctx):
                continue
            cw = w.with_context(ctx)
            for goal in ("nearest", "first"):
                ctg, actions = nl.path_costs(cw, goal=goal)
                paths.append(
                    {
                        "world": key,
                        "context": list(ctx),
                        "goal": goal,
                        "cost_to_go": [float(x) if np.isfinite(x) else None for x in ctg],
                        "actions": actions.tolist(),
                    }
                )
            rewards.append({"world": key, "context": list(ctx), "reward": nl.context_reward(cw).tolist()})
        rng = np.random.default_rng([9, w.n_states])
        teacher = nl.EvaluativeTeacher(w)
        for _ in range(2):
            pi = rng.dirichlet(np.ones(w.n_actions), size=w.n_states)
            advantages.append(
                {"world": key, "policy": _flat_list(pi), "advantages": _flat_list(teacher.advantages(pi))}
            )
        demo = nl.DemonstrationTeacher(w)
        t = nl.MixedTeacher(demo, teacher, 0.5)
        pi = rng.dirichlet(np.ones(w.n_actions), size=w.n_states)
        draws = []
        for step in range(1, 25):
            s = int(rng.integers(w.n_states))
            a = int(rng.integers(w.n_actions))
            fb = t.feedback(nl.LearnerView(w, s, a, pi), np.random.default_rng([4, 2, step]))
            draws.append({"step": step, "state": s, "action": a, "feedback": fb.to_dict()})
        mixed.append({"world": key, "policy": _flat_list(pi), "p_instruct": 0.5, "seed": 4, "draws": draws})
    return {"paths": paths, "rewards": rewards, "advantages": advantages, "mixed": mixed}


@family("abstraction")
def _abstraction_family() -> dict:
    nl = _nl()
    w6 = nl.paper_world("6x6")
    rooms = nl.block_abstraction(w6, 2)
    coarse = nl.block_abstraction(w6, 3, rule="majority")
    return {
        "rooms": {
            "map": rooms.abstract.feature_map.tolist(),
            "mapping": rooms.mapping.tolist(),
            "name": rooms.abstract.name,
        },
        "majority3": {"map": coarse.abstract.feature_map.tolist(), "mapping": coarse.mapping.tolist()},
    }


@family("style")
def _style_family() -> dict:
    """normlab.views.style: the palette, arrow geometry and text colours every view shares."""
    from dataclasses import asdict

    from normlab import style

    fills = list(style.FEATURE_COLOURS) + ["#000000", "#777777", "#20a386"]
    return {
        "feature_colours": list(style.FEATURE_COLOURS),
        "line_colours": list(style.LINE_COLOURS),
        "mixture_colours": list(style.MIXTURE_COLOURS),
        "goal_colour": style.GOAL_COLOUR,
        "violation_colour": style.VIOLATION_COLOUR,
        "proposal_colour": style.PROPOSAL_COLOUR,
        "policy_colour": style.POLICY_COLOUR,
        "robot_colour": style.ROBOT_COLOUR,
        "action_arrows": list(style.ACTION_ARROWS),
        "arrows": asdict(style.ARROWS),
        "policy_opacity": {str(p): style.policy_opacity(p) for p in (0.0, 0.05, 0.5, 1.0)},
        "text_colour_on": {c: style.text_colour_on(c) for c in fills},
        "min_text_px": style.min_text_px(),
    }


#: Scripted sessions: settings and operations that js/test/session.test.js replays.
SESSION_SCRIPTS = {
    "6x6 cells": {
        "settings": {"world": "6x6", "seed": 3},
        "ops": [
            ["instruct", 0],
            ["evaluate", 2],
            ["skip"],
            ["teacher", 118, 1.0],
            ["evaluate", -1],
            ["undo"],
            ["teacher", 12, 0.5],
            ["instruct", 1],
            ["evaluate", 1],
        ],
    },
    "3x3 clipped": {
        "settings": {"world": "3x3", "seed": 5, "config": {"evaluation_scaling": "clipped_ratio"}, "max_steps": 12},
        "ops": [["teacher", 60, 0.0], ["instruct", 0], ["teacher", 110, 1.0], ["evaluate", -2], ["teacher", 20, 0.3]],
    },
    "5x10 mixed": {
        "settings": {"world": "5x10", "seed": 2, "config": {"instruction_steps": 20}},
        "ops": [["teacher", 230, 0.6], ["skip"], ["evaluate", 0], ["undo"], ["instruct", "left"]],
    },
    "6x6 rooms V={1,3}": {
        "settings": {"world": "6x6", "seed": 1, "teach_on": "rooms", "context": [1, 3]},
        "ops": [["instruct", 0], ["teacher", 105, 1.0], ["evaluate", 1], ["teacher", 15, 0.5]],
    },
}


def run_script(script: dict):
    """A Python TeachingSession driven by a script of operations (instruct, evaluate, skip, teacher, undo)."""
    nl = _nl()
    from normlab.teach.session import TeachingSession

    st = dict(script["settings"])
    if "config" in st:
        st["config"] = nl.LearnerConfig(**st["config"])
    if "context" in st:
        st["context"] = tuple(st["context"])
    session = TeachingSession(**st)
    for op in script["ops"]:
        if op[0] == "instruct":
            session.instruct(op[1])
        elif op[0] == "evaluate":
            session.propose()
            session.evaluate(op[1])
        elif op[0] == "skip":
            session.skip()
        elif op[0] == "teacher":
            session.run_teacher(op[1], p_instruct=op[2])
        elif op[0] == "undo":
            session.undo()
        else:
            raise ValueError(f"unknown operation {op!r}")
    return session


@family("sessions")
def _sessions_family() -> dict:
    out = {}
    for name, script in SESSION_SCRIPTS.items():
        session = run_script(script)
        out[name] = {"script": script, "session": session.to_dict()}
    return out


if __name__ == "__main__":
    sys.exit(main())

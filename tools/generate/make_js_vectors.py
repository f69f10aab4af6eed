"""Generate the test vectors of the JavaScript twin (js/test/vectors/<family>.json) from Python.

normlab (Python, numpy) is the reference; js/test/*.test.js compare the JavaScript numbers with
these files. Each family is a function returning a JSON-able dict, registered with
``@family("name")``; adding a family is adding one such function (and a test that reads it, named
with its module in js/manifest.json: tests/test_js_manifest.py checks that every JS core module
has one). A family registered with a ``home`` is not a test vector but data the page's bundle
imports, written there: ``limits`` (js/src/core/limits.json, normlab's DEFAULT_LIMITS).

    python tools/generate/make_js_vectors.py            # write every family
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
#: Families whose file is not a test vector but data the bundle imports, and where it lives.
HOMES: dict[str, Path] = {}


def family(name: str, home: Path | None = None) -> Callable[[Callable[[], dict]], Callable[[], dict]]:
    """Register ``fn`` as the generator of ``js/test/vectors/<name>.json`` (or ``<home>/<name>.json``)."""

    def register(fn: Callable[[], dict]) -> Callable[[], dict]:
        if name in FAMILIES:
            raise ValueError(f"vector family {name!r} registered twice")
        FAMILIES[name] = fn
        if home is not None:
            HOMES[name] = home
        return fn

    return register


def path_of(name: str, out_dir: Path | None = None) -> Path:
    """Where ``<name>.json`` is written: ``out_dir`` if given, else its home (js/test/vectors by default)."""
    return (out_dir if out_dir is not None else HOMES.get(name, VECTORS_DIR)) / f"{name}.json"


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


def differences(name: str, out_dir: Path | None = None) -> list[str]:
    """How the committed ``<name>.json`` differs from a fresh generation (empty: it is current).

    Structure, strings and integers exactly; floats within
    :data:`normlab.base.tolerance.VECTOR_TOLERANCE` (1e-12, relative to the larger of 1 and the
    numbers): the file may have been made on another kind of CPU, whose last bits differ
    (measured up to 1.1e-14), while any real change of the maths moves far more.
    """
    from normlab.base import tolerance

    path = path_of(name, out_dir)
    if not path.exists():
        return [f"{path} is missing"]
    committed = json.loads(path.read_text(encoding="utf-8"))
    return tolerance.json_differences(committed, json.loads(render(name)), tolerance.VECTOR_TOLERANCE)


def stale_families(names: Sequence[str] | None = None, out_dir: Path | None = None) -> list[str]:
    """The families whose committed file is missing or differs from a fresh one beyond the tolerance."""
    return [name for name in _selected(names) if differences(name, out_dir)]


def write(names: Sequence[str] | None = None, out_dir: Path | None = None, force: bool = False) -> list[Path]:
    """Write the named families; a file within the tolerance of a fresh one is kept unless ``force``.

    So regenerating on another kind of CPU changes no committed file whose maths did not change.
    """
    paths = []
    for name in _selected(names):
        path = path_of(name, out_dir)
        path.parent.mkdir(parents=True, exist_ok=True)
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
    parser.add_argument(
        "--out-dir", type=Path, default=None, help="default: js/test/vectors (js/src/core for the bundle's data)"
    )
    parser.add_argument("--force", action="store_true", help="rewrite files that are current within the tolerance")
    args = parser.parse_args(argv)
    if args.check:
        stale = 0
        for name in _selected(args.families):
            diff = differences(name, args.out_dir)
            if diff:
                stale += 1
                print(
                    f"stale: {path_of(name, args.out_dir)} (run python tools/generate/make_js_vectors.py {name}): "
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
# Family "random": numpy's default_rng (SeedSequence -> PCG64 -> Generator), for js/src/core/random.js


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
        "about": "numpy.random.default_rng draws for js/src/core/random.js; written by tools/generate/make_js_vectors.py, do not edit",
        "seed_sequences": _seed_sequences(),
        "raw": _raw_outputs(),
        "streams": streams,
    }


# --------------------------------------------------------------------------------------------
# Families of the teaching maths: normlab's numbers for js/src/core/{worlds,planning,kernels,
# learning,metrics,teachers,abstraction,style,session}.js. Arrays are flattened row-major; floats
# are repr-exact.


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
    from normlab.core.learning import fast_plan  # the fast backend: kernels.plan_one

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
    from normlab.core import kernels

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
    from dataclasses import asdict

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
    return {"default_config": asdict(nl.LearnerConfig()), "cases": out}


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

    from normlab.views import style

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
        "arrow_lengths": [[p, style.ARROWS.length(p)] for p in (0.0, 0.05, 0.2, 0.5, 1.0)],
        "arrow_stays": [[p, style.ARROWS.stay(p)] for p in (0.0, 0.05, 0.2, 0.5, 1.0)],
        "arrow_heads": [
            [length, width, *style.ARROWS.head(length, width)]
            for length in (0.0, 0.02, 0.09, 0.2, 0.45, 0.62)
            for width in (None, 0.035, 0.076, 0.02)
        ],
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
            ["end", None],  # the way on from the stall: the start stream's cell, then a chosen one
            ["end", 20, "scripted"],
            ["undo"],
            ["end", 13],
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
        "ops": [
            ["end", 0],
            ["instruct", 0],
            ["teacher", 105, 1.0],
            ["evaluate", 1],
            ["teacher", 15, 0.5],
            ["end", None],
        ],
    },
    # the study protocol: instructions without the proposal, evaluations of a shown one, a skip
    # after seeing it, scripted steps (a scripted person's rating), a move not shown, an undo
    "3x3 study": {
        "settings": {"world": "3x3", "seed": 7, "protocol": "study", "config": {"instruction_steps": 10}},
        "ops": [
            ["instruct", "up"],
            ["evaluate", -1],
            ["propose"],
            ["skip"],
            ["instruct", 1, "scripted"],
            ["evaluate", 2, "scripted", False],
            ["teacher", 104, 1.0],
            ["skip", "person", False],
            ["instruct", "left", "person", False],
            ["undo"],
            ["evaluate", 0],
        ],
    },
}


def run_script(script: dict):
    """A Python TeachingSession driven by a script of operations (instruct, evaluate, skip, propose, teacher, end, undo).

    ``["end", start, source]`` ends the episode (``start`` null: the start stream's cell; ``source`` optional).

    ``["instruct", action, source, saw_move]``, ``["evaluate", rating, source, saw_move]`` and
    ``["skip", source, saw_move]`` take the giver's optional ``source`` and ``saw_move``.
    """
    nl = _nl()
    from normlab.teach.session import TeachingSession

    st = dict(script["settings"])
    if "config" in st:
        st["config"] = nl.LearnerConfig(**st["config"])
    if "context" in st:
        st["context"] = tuple(st["context"])
    session = TeachingSession(**st)
    for op in script["ops"]:
        giver = dict(zip(("source", "saw_move"), op[2:] if op[0] != "skip" else op[1:]))
        if op[0] == "instruct":
            session.instruct(op[1], **giver)
        elif op[0] == "evaluate":
            session.propose()
            session.evaluate(op[1], **giver)
        elif op[0] == "skip":
            session.skip(**giver)
        elif op[0] == "propose":
            session.propose()
        elif op[0] == "teacher":
            session.run_teacher(op[1], p_instruct=op[2])
        elif op[0] == "end":
            session.end_episode(op[1], *op[2:])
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


# --------------------------------------------------------------------------------------------
# Family "teacher_specs": normlab.core.teacher_specs, the registry of teachers, for
# js/src/core/teacher_specs.js. Every registered spec's data (the page's teacher menu shows them),
# the mixture family's names and labels, and a short run per teacher: run_teacher(n, teacher=NAME)
# on a small world, which the JS session must reproduce (a registered teacher that JS cannot build
# keeps its run here for the day it can; js/test/teacher_specs.test.js checks it is refused clearly).

#: The teacher runs: the session's settings and the number of steps of run_teacher.
TEACHER_RUN = {"world": "3x3", "seed": 5, "max_steps": 6}
TEACHER_RUN_STEPS = 14
#: P(instruct) values whose mixture names and labels are compared (``f"{p:g}"``, ``f"{1 - p:.1g}"``).
MIXTURE_PS = (0.0, 0.1, 0.25, 0.5, 0.7, 1.0, 1e-05, 0.123456789)


def _spec_json(spec) -> dict:
    return {
        "name": spec.name,
        "label": spec.label,
        "legend": spec.legend,
        "colour": spec.colour,
        "dashed": spec.dashed,
        "p_instruct": spec.p_instruct,
        "family": spec.family,
        "doc": spec.doc,
        "parameters": [{"name": p.name, "default": p.default, "doc": p.doc} for p in spec.parameters],
        "defaults": spec.defaults(),
    }


def _teacher_run(name: str) -> dict:
    from normlab.teach.session import TeachingSession

    session = TeachingSession(**TEACHER_RUN)
    steps = session.run_teacher(TEACHER_RUN_STEPS, teacher=name)
    return {
        "teacher": name,
        "steps": [
            {
                "state": st.state,
                "proposal": st.proposal.action,
                "kind": st.kind,
                "action": st.action,
                "value": None if st.kind != "evaluation" else float(st.value),
                "weights": _flat_list(st.weights),
                "goal_success": float(st.goal_success),
                "violations": float(st.violations),
            }
            for st in steps
        ],
    }


@family("teacher_specs")
def _teacher_specs_family() -> dict:
    from normlab.core import teacher_specs as ts

    mixtures = [ts.mixture(p) for p in MIXTURE_PS]
    names = [s.name for s in ts.registered()] + ["1", "0.5", "0"]
    return {
        "mixture_family": ts.MIXTURE_FAMILY,
        "registered": [_spec_json(s) for s in ts.registered()],
        "mixtures": [{"p": p, **_spec_json(m)} for p, m in zip(MIXTURE_PS, mixtures, strict=True)],
        "run": {"settings": TEACHER_RUN, "n_steps": TEACHER_RUN_STEPS},
        "runs": [_teacher_run(n) for n in names],
    }


# --------------------------------------------------------------------------------------------
# Family "limits": not a test vector but the page's data. js/src/core/session_limits.js imports it
# (and so the bundle holds it): the loader's DEFAULT_LIMITS, so that the page's bounds on a file are
# normlab's. The page's own budgets (maxWork, maxSliceWork) are written in that module.


@family("limits", home=ROOT / "js" / "src" / "core")
def _limits_family() -> dict:
    from dataclasses import asdict

    from normlab.teach import session_limits as limits

    return {
        "about": "normlab.teach.session_limits.DEFAULT_LIMITS for js/src/core/session_limits.js; "
        "written by tools/generate/make_js_vectors.py limits, do not edit",
        "default_limits": asdict(limits.DEFAULT_LIMITS),
    }


# --------------------------------------------------------------------------------------------
# Families of the modules the teaching maths above reach only through whole sessions (or not at
# all): feedback, episode, session_format, session_limits, world_specs, tolerance, render. Each
# records what normlab's own functions return (or whether they refuse an input) for the JS test
# of the module of the same name.


def _refusal(fn, *args) -> dict:
    """``{"refused": False, "out": fn(*args)}``, or ``{"refused": True, "error": ...}`` if normlab raises."""
    try:
        return {"refused": False, "out": fn(*args)}
    except (TypeError, ValueError) as e:
        return {"refused": True, "error": str(e)}


@family("feedback")
def _feedback_family() -> dict:
    from normlab.core import feedback as fb

    calls = []
    makers = {
        "instruction": lambda s, a: fb.Instruction(s, a).to_dict(),
        "evaluation": lambda s, a, v: fb.Evaluation(s, a, v).to_dict(),
        "from_rating": lambda s, a, r, scale=1.0: fb.Evaluation.from_rating(s, a, r, scale).to_dict(),
    }
    cases = [
        ("instruction", [0, 0]),
        ("instruction", [35, 4]),
        ("instruction", [-1, 0]),
        ("instruction", [2, -3]),
        ("instruction", [1.5, 0]),
        ("instruction", [0, "up"]),
        ("instruction", [True, 0]),
        ("evaluation", [3, 1, 0.7]),
        ("evaluation", [3, 1, -123.25]),
        ("evaluation", [3, 1, 0]),
        ("evaluation", [3, 1, "1"]),
        ("evaluation", [3, 1, None]),
        ("evaluation", [3, 1, False]),
        ("evaluation", [-2, 1, 0.5]),
        *[("from_rating", [4, 2, r, scale]) for r in (-2, -1, 0, 1, 2) for scale in (1.0, 0.5, 2.5, 1e-3)],
        ("from_rating", [4, 2, 3]),
        ("from_rating", [4, 2, -3]),
        ("from_rating", [4, 2, 1.5]),
        ("from_rating", [4, 2, "2"]),
        ("from_rating", [4, 2, True]),
        ("from_rating", [4, 2, None]),
        ("from_rating", [4, 2, 2, 0]),
        ("from_rating", [4, 2, 2, -1]),
        ("from_rating", [4, 2, 2, "1"]),
    ]
    for name, args in cases:
        calls.append({"fn": name, "args": args, **_refusal(makers[name], *args)})
    return {"ratings": list(fb.RATINGS), "default_rating_scale": fb.DEFAULT_RATING_SCALE, "calls": calls}


def _episode_policy(world, rng) -> np.ndarray:
    """A policy (S, A) whose rows include exact ties, near ties within 1e-9 and a wall bump on top."""
    pi = rng.dirichlet(np.full(world.n_actions, 0.7), size=world.n_states)
    mask = world.action_mask()
    for s in range(world.n_states):
        allowed = np.flatnonzero(mask[s])
        kind = s % 4
        if kind == 1 and len(allowed) >= 2:  # an exact tie between two allowed actions
            a, b = allowed[:2]
            pi[s, b] = pi[s, a] = max(pi[s, a], pi[s, b])
        elif kind == 2 and len(allowed) >= 2:  # a near tie: the second within 1e-11 of the largest
            top = allowed[np.argmax(pi[s, allowed])]
            other = [a for a in allowed if a != top][0]
            pi[s, other] = pi[s, top] * (1 - 1e-11)
        elif kind == 3 and not mask[s].all():  # the largest probability on a wall bump
            pi[s, np.flatnonzero(~mask[s])[0]] = 2.0
        pi[s] /= pi[s].sum()
    return pi


@family("episode")
def _episode_family() -> dict:
    nl = _nl()
    from normlab.core import episode as ep

    argmax_cases = []
    rng = np.random.default_rng([31, 0])
    for row, mask in [
        ([0.2, 0.2, 0.2, 0.2, 0.2], [True] * 5),
        ([0.1, 0.4, 0.4, 0.05, 0.05], [True] * 5),
        ([0.9, 0.05, 0.02, 0.02, 0.01], [False, True, True, True, True]),
        ([0.5, 0.5, 0.0, 0.0, 0.0], [False, False, True, True, True]),
        ([0.0, 0.0, 0.0, 0.0, 0.0], [False, True, False, True, True]),
        *[(list(rng.dirichlet(np.ones(5))), [bool(x) for x in rng.integers(0, 2, 5)][:4] + [True]) for _ in range(6)],
    ]:
        argmax_cases.append({"policy": row, "mask": mask, "out": ep.masked_argmax(np.array(row), np.array(mask))})
    runs = []
    for key, seed, max_steps, episodes in (("6x6", 3, 7, 4), ("3x3", 0, 5, 3), ("5x10", 12, 9, 3), ("mine", 2, 4, 5)):
        w = _worlds()[key]
        rules = ep.EpisodeRules.of(w, max_steps=max_steps, episodes=episodes)
        streams = ep.KeyedStreams(seed)
        pi = _episode_policy(w, np.random.default_rng([32, w.n_states]))
        es, steps = ep.EpisodeState(), []
        while not ep.finished(rules, es):
            es = ep.begin(rules, es, streams)
            a = ep.propose(rules, pi, es)
            near = [bool(ep.is_proposal(rules, pi, es, b, 1e-9)) for b in range(w.n_actions)]
            exact = [bool(ep.is_proposal(rules, pi, es, b, 0.0)) for b in range(w.n_actions)]
            adv = ep.advance(rules, es, a)
            steps.append(
                {
                    "begun": [es.episode, es.t, es.state],
                    "proposal": a,
                    "is_proposal": near,
                    "is_proposal_exact": exact,
                    "next_state": adv.next_state,
                    "terminated": adv.terminated,
                    "truncated": adv.truncated,
                    "after": [adv.after.episode, adv.after.t, adv.after.state],
                    "finished": ep.finished(rules, adv.after),
                }
            )
            es = adv.after
        runs.append(
            {
                "world": key,
                "seed": seed,
                "max_steps": max_steps,
                "episodes": episodes,
                "start_states": list(rules.start_states),
                "policy": _flat_list(pi),
                "steps": steps,
            }
        )
    nl.paper_world("3x3")  # (the worlds above are normlab's)
    return {
        "streams": {"learner": ep.STREAM_LEARNER, "start": ep.STREAM_START, "teacher": ep.STREAM_TEACHER},
        "masked_argmax": argmax_cases,
        "runs": runs,
    }


def _stall_case(world_key: str, world, d: dict, **kw) -> dict:
    from normlab.core.stall import find_stall, stall_message

    st = find_stall(world, **d, **kw)
    unit = "room" if "rooms" in world_key else "cell"
    return {
        "world": world_key,
        "in": {k: _flat_list(v) if k != "policies" else [list(map(float, r)) for r in v] for k, v in d.items()},
        "kw": kw,
        "out": {
            "stuck": st.stuck,
            "cell": st.cell,
            "steps": st.steps,
            "max_change": None if st.max_change != st.max_change else st.max_change,
            "reason": st.reason,
            "feature": st.feature,
            "aliased_actions": list(st.aliased_actions),
            "action": st.action,
            "escaping": st.escaping,
            "rival": st.rival,
            "gap": None if st.gap != st.gap else st.gap,
            "rate": None if st.rate != st.rate else st.rate,
            "steps_to_flip": st.steps_to_flip,
            "message": stall_message(world, st, unit),
        },
    }


@family("stall")
def _stall_family() -> dict:
    """normlab.core.stall: the stall of real sessions after every step, and made-up histories."""
    from normlab.core import stall
    from normlab.core.teachers import DemonstrationTeacher
    from normlab.teach.session import TeachingSession

    cases = []
    for key, teach_on, script, max_steps in (
        ("6x6", None, ["UP"] * 8, 100),  # chapter 8's stall on the orange column
        ("6x6", None, ["UP"] * 6 + [-2] * 4, 100),  # ... rated -2: stuck (aliasing)
        ("6x6", None, ["UP"] * 6 + [-2] * 4, 12),  # ... the 6th UP's escape too slow for the steps left
        ("6x6", None, ["UP", "UP", "UP", "DOWN", "DOWN", "DOWN", "DOWN"], 100),  # a move of another colour
        ("6x6", None, [-2] * 6, 100),  # ratings only
        ("6x6", None, ["rule"] * 24, 100),  # chapter 9 item 1: the blue corner, a slow escape
        ("6x6", "rooms", ["UP", 2, "RIGHT", -1, "UP", 0, 0], 100),
    ):
        s = TeachingSession(key, teach_on=teach_on, seed=0, max_steps=max_steps)
        demo = DemonstrationTeacher(s.world)
        for op in script:
            p = s.propose()
            if op == "rule":  # chapter 9's exercise rule: -2 into yellow, +2 towards the goal, -1 otherwise
                nxt = int(s.world.next_states[p.state, p.action])
                better = demo.cost_to_go[nxt] < demo.cost_to_go[p.state]
                s.evaluate(-2 if s.world.violation_mask()[nxt] else 2 if better else -1)
            else:
                s.instruct(op) if isinstance(op, str) else s.evaluate(op)
            ep = [r for r in s.history if r.episode == s.episode and not r.episode_done]
            d = dict(
                states=[r.state for r in ep],
                next_states=[r.next_state for r in ep],
                proposed=[r.proposal.action for r in ep],
                taught=[r.action for r in ep],
                policies=[r.proposal.policy for r in ep] + [s.policy[s.state]],
            )
            case = _stall_case(key if teach_on is None else "6x6 rooms", s.world, d, steps_left=s.max_steps - len(ep))
            now = s.stall()  # the session's own check says the same
            assert (case["out"]["stuck"], case["out"]["escaping"]) == (now.stuck, now.escaping), "session"
            cases.append(case)
    w = _worlds()["6x6"]
    # made-up histories: STAY ahead at 0.4, each step moving `change` from UP to STAY (the gap widens)
    # or, with a negative change, from STAY to UP (the gap closes by 2 |change| a step)
    for cell, a, taught, change in (
        (0, 4, -1, 0.0),
        (18, 4, 2, 1e-4),
        (33, 4, 0, 5e-4),
        (18, 4, 0, 2e-3),
        (18, 4, 0, -5e-4),
        (12, 4, -1, -2e-4),
    ):
        rows = [np.array([0.15, 0.15, 0.15, 0.15, 0.4])]
        for _ in range(4):
            r = rows[-1].copy()
            r[4] += change
            r[0] -= change
            rows.append(r)
        d = dict(states=[cell] * 4, next_states=[cell] * 4, proposed=[a] * 4, taught=[taught] * 4, policies=rows)
        cases.append(_stall_case("6x6", w, d))
        cases.append(_stall_case("6x6", w, d, min_steps=5))
        cases.append(_stall_case("6x6", w, d, min_steps=2, tolerance=1e-5))
        for left in (0, 100, 300, 1000):
            cases.append(_stall_case("6x6", w, d, steps_left=left))
    return {
        "steps": stall.STALL_STEPS,
        "tolerance": stall.STALL_TOLERANCE,
        "reasons": list(stall.STALL_REASONS),
        "cases": cases,
    }


@family("tolerance")
def _tolerance_family() -> dict:
    from normlab.base import tolerance as tol

    def enc(x: float):  # JSON has no NaN or infinity: those are written as strings
        return x if np.isfinite(x) else str(x)

    cases = []
    bases = [0.0, 1.0, 0.3, -2.5, 1e6, -1e6, 2e-17, 1e300, float("nan"), float("inf"), float("-inf")]
    moves = [0.0, 5e-324, 1e-16, 4e-13, 2e-12, 5e-10, 2e-9, 1e-6, 1.0]
    for a in bases:
        for d in moves:
            for b in (a + d, a * (1 + d), a - d * max(1.0, abs(a)) if np.isfinite(a) else a):
                for t in (0.0, 1e-12, 1e-9):
                    cases.append([enc(a), enc(float(b)), t, tol.close(a, b, t)])
    cases.append(["nan", 1.0, 1e-9, tol.close(float("nan"), 1.0, 1e-9)])
    cases.append(["inf", 1e308, 1.0, tol.close(float("inf"), 1e308, 1.0)])
    return {
        "vector_tolerance": tol.VECTOR_TOLERANCE,
        "replay_tolerance": tol.REPLAY_TOLERANCE,
        "close": cases,
    }


@family("session_limits")
def _session_limits_family() -> dict:
    from dataclasses import asdict

    from normlab.teach import session_limits as sl

    nl = _nl()
    work = []
    kinds_sets = [[], ["none"], ["instruction"], ["evaluation"], ["instruction", "evaluation", "none", "instruction"]]
    for kinds in kinds_sets:
        for config in (nl.LearnerConfig(), nl.LearnerConfig(iterations=1000, instruction_steps=250)):
            for taught, ground in (((36, 5), None), ((9, 5), (36, 5)), ((1024, 5), None), ((6, 3), None)):
                work.append(
                    {
                        "kinds": kinds,
                        "config": {"iterations": config.iterations, "instruction_steps": config.instruction_steps},
                        "taught": list(taught),
                        "ground": None if ground is None else list(ground),
                        "work": sl.replay_work(kinds, config, taught, ground),
                    }
                )
    checks = []
    limits = sl.DEFAULT_LIMITS
    for name, value in asdict(limits).items():
        for v in (value, value + 1, value * 10, 1):
            try:
                limits.check(name, v, "a test value")
                checks.append([name, v, False])
            except ValueError:
                checks.append([name, v, True])
    return {"default_limits": asdict(limits), "replay_work": work, "check": checks}


def _ring_world():
    """A general deterministic world (not a grid): 6 states on a ring, actions forward, back, stay."""
    nl = _nl()
    features = [[0.0 if s == 5 else 1.0, 1.0 if s == 5 else 0.0, 1.0 if s == 3 else 0.0] for s in range(6)]
    trans = np.zeros((6, 3, 6))
    for s in range(6):
        for a, z in enumerate(((s + 1) % 6, (s + 5) % 6, s)):
            trans[s, a, z] = 1.0
    return nl.World(features, trans, goal_features=(1,), violating_features=(2,), start_features=(0,), name="ring")


@family("world_specs")
def _world_specs_family() -> dict:
    import copy

    nl = _nl()
    from normlab.teach import world_specs as wsp

    worlds = [
        (nl.paper_world("6x6"), "6x6"),
        (nl.paper_world("3x3", (1, 3)), "3x3"),
        (nl.paper_world("5x10", ()), "5x10"),
        (nl.paper_world("6x6"), None),
        (_custom_grid(), None),
        (nl.GridWorld("0 1 4 6\n0 3 0 5\n0 0 2 0", n_features=7, name="seven"), None),
        (_ring_world(), None),
    ]
    specs = []
    for w, paper in worlds:
        spec = wsp.world_spec(w, paper)
        specs.append(
            {"paper": paper, "spec": spec, "stripped": wsp.strip_name(spec), "next_states": _flat_list(w.next_states)}
        )

    def edited(spec, fn):
        d = copy.deepcopy(spec)
        fn(d)
        return d

    six, mine, ring = (specs[i]["spec"] for i in (0, 4, 6))
    big = {**mine, "feature_map": [[4] + [0] * 31] + [[0] * 32 for _ in range(32)], "name": "big"}
    edits = {
        "not an object": [1, 2],
        "no type": edited(six, lambda d: d.pop("type")),
        "unknown type": edited(six, lambda d: d.update(type="maze")),
        "missing name": edited(mine, lambda d: d.pop("name")),
        "unknown field": edited(mine, lambda d: d.update(colour="red")),
        "map as text": edited(mine, lambda d: d.update(feature_map="014\n030\n002")),
        "ragged map": edited(mine, lambda d: d["feature_map"][1].pop()),
        "feature beyond n_features": edited(mine, lambda d: d.update(n_features=4)),
        "another goal feature": edited(mine, lambda d: d.update(goal_features=[3], violating_features=[])),
        "goal feature 9": edited(mine, lambda d: d.update(goal_features=[9])),
        "33x32 grid": big,
        "paper under another name": edited(six, lambda d: d.update(name="mine")),
        "paper alias": edited(six, lambda d: d.update(paper="world1", name="5x10")),
        "paper with other start features": edited(six, lambda d: d.update(start_features=[1])),
        "a grid with more features than its map": edited(mine, lambda d: d.update(n_features=6)),
        "ring with a ragged table": edited(ring, lambda d: d["next_states"][2].pop()),
        "ring leaving its states": edited(ring, lambda d: d["next_states"][2].__setitem__(0, 6)),
        "ring of 2000 states": edited(ring, lambda d: d.update(features=[[1.0, 0.0, 0.0]] * 2000)),
        "paper without its context": edited(six, lambda d: d.update(violating_features=[])),
    }
    refused = []
    for what, spec in edits.items():
        r = _refusal(lambda sp: wsp.world_spec(wsp.world_from_spec(sp), sp.get("paper")), spec)
        refused.append({"what": what, "spec": spec, "refused": r["refused"], "error": r.get("error")})
    return {"specs": specs, "edits": refused}


def _format_session(protocol: str = "free"):
    nl = _nl()
    from normlab.teach import session as session_mod

    s = session_mod.TeachingSession("3x3", seed=1, config=nl.LearnerConfig(instruction_steps=5), protocol=protocol)
    s.instruct(nl.Action.UP)
    s.propose()
    s.evaluate(2)
    s.skip()
    s.run_teacher(8, p_instruct=0.5)
    if protocol == "study":  # a scripted person's steps, and a move its giver was not shown
        s.instruct(nl.Action.RIGHT, source="scripted")
        s.propose()
        s.evaluate(-1, source="scripted", saw_move=False)
    return s


def _edit(base: dict, path, op, value) -> dict:
    """A deep copy of ``base`` with one edit: ``op`` (set, add, mul, delete) at ``path`` (keys; None ends it)."""
    import copy

    d = copy.deepcopy(base)
    keys = [k for k in path if k is not None]
    parent = d
    for k in keys[:-1]:
        parent = parent[k]
    last = keys[-1]
    if op == "set":
        parent[last] = value
    elif op == "add":
        parent[last] += value
    elif op == "mul":
        parent[last] *= value
    else:
        del parent[last]
    return d


def _version_1(d: dict) -> dict:
    """A version 2 session file of the free protocol as version 1 wrote it (no protocol, no saw_* fields)."""
    import copy

    old = copy.deepcopy(d)
    old["version"] = 1
    old.pop("protocol")
    old.pop("episode_ends")
    for st in old["steps"]:
        del st["saw_proposal"], st["saw_move"]
    return old


@family("session_format")
def _session_format_family() -> dict:
    from normlab.teach import session as session_mod
    from normlab.teach import session_format as sf

    base = _format_session().to_dict()
    kinds = [r["kind"] for r in base["steps"]]
    sources = [r["source"] for r in base["steps"]]
    i_eval_person = next(
        i for i, r in enumerate(base["steps"]) if r["kind"] == "evaluation" and r["source"] == "person"
    )
    i_eval_teacher = next(
        i for i, r in enumerate(base["steps"]) if r["kind"] == "evaluation" and r["source"] == "teacher"
    )
    i_skip = kinds.index("none")
    edits = [
        ("weights moved by 1e-6", ["steps", 5, "weights", 0], "add", 1e-6),
        ("weights moved by 4 ULPs", ["steps", 5, "weights", 0], "mul", 1 + 4 * 2.0**-52),
        ("policy moved by 1e-6", ["steps", 3, "policy", 0], "add", 1e-6),
        ("goal success moved by 1e-6", ["steps", 7, "goal_success", None], "add", 1e-6),
        ("violations moved by 1e-6", ["steps", 8, "violations", None], "add", 1e-6),
        ("another rating", ["steps", i_eval_person, "rating", None], "set", 1),
        ("a value on an instruction", ["steps", 0, "value", None], "set", 0.5),
        ("an action on a skip", ["steps", i_skip, "action", None], "set", 2),
        ("a rating on a teacher's evaluation", ["steps", i_eval_teacher, "rating", None], "set", 1),
        ("no rating on the person's evaluation", ["steps", i_eval_person, "rating", None], "set", None),
        ("a state out of range", ["steps", 0, "state", None], "set", 99),
        ("another proposed action", ["steps", 4, "proposed_action", None], "set", 3),
        ("misnumbered", ["steps", 2, "step", None], "set", 7),
        ("an unknown step field", ["steps", 0, "mood", None], "set", "happy"),
        ("no kind", ["steps", 1, "kind", None], "delete", None),
        ("unknown kind", ["steps", 1, "kind", None], "set", "hint"),
        ("unknown source", ["steps", 1, "source", None], "set", "robot"),
        ("episode_done not a flag", ["steps", 1, "episode_done", None], "set", "yes"),
        ("a probability of 1.5", ["steps", 2, "policy", 1], "set", 1.5),
        ("goal success of 2", ["steps", 2, "goal_success", None], "set", 2.0),
        ("another next state", ["steps", 2, "next_state", None], "set", (base["steps"][2]["next_state"] + 1) % 9),
        ("weights of 4 entries", ["steps", 2, "weights", None], "set", [0.0, 0.0, 0.0, 0.0]),
        ("n_steps wrong", ["n_steps", None, None, None], "set", 3),
        ("an unknown field", ["extra", None, None, None], "set", 1),
        ("version 4", ["version", None, None, None], "set", 4),
        ("version 1.5", ["version", None, None, None], "set", 1.5),
        ("an unknown protocol", ["protocol", None, None, None], "set", "exam"),
        ("no saw_move", ["steps", 1, "saw_move", None], "delete", None),
        ("saw_proposal not a flag", ["steps", 1, "saw_proposal", None], "set", 1),
        ("an evaluation not seen", ["steps", i_eval_person, "saw_proposal", None], "set", False),
        ("a teacher's step not seen", ["steps", i_eval_teacher, "saw_proposal", None], "set", False),
        ("a move not shown", ["steps", 2, "saw_move", None], "set", False),
        ("an instruction after seeing, free", ["steps", 0, "saw_proposal", None], "set", True),
        ("the person's evaluation as a scripted person's", ["steps", i_eval_person, "source", None], "set", "scripted"),
        ("another format", ["format", None, None, None], "set", "x"),
        ("steps not a list", ["steps", None, None, None], "set", {}),
        ("no seed", ["seed", None, None, None], "delete", None),
        ("config not an object", ["config", None, None, None], "set", [1]),
        ("unknown setting", ["config", "betta", None, None], "set", 3),
        ("a negative seed", ["seed", None, None, None], "set", -1),
        ("another world", ["world", "paper", None, None], "set", "6x6"),
    ]

    def loads(d):
        return _refusal(lambda text: session_mod.TeachingSession.from_json(text).n_steps, json.dumps(d))

    out = []
    for what, path, op, value in edits:
        d = _edit(base, path, op, value)
        out.append({"what": what, "path": [k for k in path if k is not None], "op": op, "value": value, **loads(d)})
    # the study protocol: a session, and the records session_replay.check_seen refuses in it
    study = _format_session("study").to_dict()
    st = study["steps"]
    i_instruct = next(i for i, r in enumerate(st) if r["kind"] == "instruction" and r["source"] == "person")
    i_scripted = next(i for i, r in enumerate(st) if r["kind"] == "instruction" and r["source"] == "scripted")
    i_eval = next(i for i, r in enumerate(st) if r["kind"] == "evaluation" and r["source"] == "person")
    i_teacher = next(i for i, r in enumerate(st) if r["source"] == "teacher")
    i_teacher_instruct = next(i for i, r in enumerate(st) if r["source"] == "teacher" and r["kind"] == "instruction")
    # each edit: the fields it sets, [path, value] (the first field names it)
    study_edits = [
        ("a person's instruction after seeing", [(["steps", i_instruct, "saw_proposal"], True)]),
        ("a scripted instruction after seeing", [(["steps", i_scripted, "saw_proposal"], True)]),
        ("an evaluation not seen", [(["steps", i_eval, "saw_proposal"], False)]),
        ("a teacher's step not seen", [(["steps", i_teacher, "saw_proposal"], False)]),
        ("a teacher's instruction (it sees)", [(["steps", i_teacher_instruct, "saw_proposal"], True)]),
        (
            "the free protocol allows an instruction after seeing",
            [(["protocol"], "free"), (["steps", i_instruct, "saw_proposal"], True)],
        ),
        (
            "a scripted person's evaluation with no rating",
            [(["steps", i_eval, "source"], "scripted"), (["steps", i_eval, "rating"], None)],
        ),
    ]
    study_out = []
    for what, sets in study_edits:
        d = study
        for path, value in sets:
            d = _edit(d, path, "set", value)
        study_out.append({"what": what, "sets": [[path, value] for path, value in sets], **loads(d)})
    # a version 1 file (the free session as version 1 wrote it) and what normlab reads it as (version 2)
    v1 = _version_1(base)
    v2 = session_mod.TeachingSession.from_json(json.dumps(v1)).to_dict()
    v1_refusals = []
    for what, d in (
        ("a version 1 file with a protocol", {**v1, "protocol": "free"}),
        ("a version 1 file with saw_move", _edit(v1, ["steps", 2, "saw_move"], "set", True)),
        ("a version 1 file with saw_proposal", _edit(v1, ["steps", 0, "saw_proposal"], "set", False)),
    ):
        v1_refusals.append({"what": what, "file": d, **loads(d)})
    return {
        "format": sf.FORMAT,
        "version": sf.VERSION,
        "read_versions": list(sf.READ_VERSIONS),
        "browser_producer": sf.BROWSER_PRODUCER,
        "step_kinds": list(sf.STEP_KINDS),
        "sources": list(sf.SOURCES),
        "rating_sources": list(sf.RATING_SOURCES),
        "protocols": list(sf.PROTOCOLS),
        "v1_step_defaults": dict(sf.V1_STEP_DEFAULTS),
        "fields_since": dict(sf.FIELDS_SINCE),
        "end_keys": list(sf.END_KEYS),
        "step_keys": list(sf.STEP_KEYS),
        "session_keys": list(sf.SESSION_KEYS),
        "cross_tolerance": sf.CROSS_TOLERANCE,
        "session": base,
        "kinds": kinds,
        "sources_of_steps": sources,
        "edits": out,
        "study_session": study,
        "study_edits": study_out,
        "version_1": {"file": v1, "read_as": v2, "refusals": v1_refusals},
    }


#: The attributes of each SVG shape that the twin's grid must share with normlab's (in this order).
SVG_ATTRIBUTES = {
    "svg": ("width", "height", "viewBox"),
    "rect": ("x", "y", "width", "height", "fill", "stroke", "stroke-width", "stroke-dasharray"),
    "circle": ("cx", "cy", "r", "fill", "stroke", "stroke-width", "opacity"),
    "line": ("x1", "y1", "x2", "y2", "stroke", "stroke-width", "opacity"),
    "polygon": ("points", "fill", "opacity"),
    "value": ("x", "y", "text"),
}


def svg_shapes(svg: str) -> list[list]:
    """The picture an SVG string draws, as ``[tag, *attributes]`` rows (:data:`SVG_ATTRIBUTES`).

    Shapes in drawing order; a shape's opacity is its own or its group's. Of the texts only the
    numbers printed in cells (``text-anchor="middle"``) are kept: the other labels (feature numbers,
    "G", titles) are set in each view's own type size. js/test/render.test.js reads the twin's SVG
    the same way.
    """
    import re

    out, group = [], []
    token = re.compile(r"<(/?)(svg|g|rect|circle|line|polygon|text)\b([^>]*?)(/?)>([^<]*)")
    for closing, tag, attrs, selfclosing, text in token.findall(svg):
        a = dict(re.findall(r'([\w:-]+)="([^"]*)"', attrs))
        if tag == "g":
            if closing:
                group.pop()
            elif not selfclosing:
                group.append(a.get("opacity"))
            continue
        if closing:
            continue
        if tag == "text":
            if a.get("text-anchor") == "middle":
                out.append(["value", a["x"], a["y"], text])
            continue
        if tag in ("line", "polygon", "circle") and "opacity" not in a and group and group[-1] is not None:
            a["opacity"] = group[-1]
        out.append([tag, *(a.get(k) for k in SVG_ATTRIBUTES[tag])])
    return out


@family("render")
def _render_family() -> dict:
    """normlab.views.render.grid_svg's pictures (cells, V, highlight, values, policy arrows, robot, proposal), and nice_ticks."""
    nl = _nl()
    from normlab.core import learning as planner
    from normlab.views import render

    worlds = _worlds()
    rooms = nl.block_abstraction(worlds["6x6"], 2).abstract
    cases = []
    for key, w, state, action, cell, weights, highlight, with_values in (
        ("6x6", worlds["6x6"], 0, 1, 46, "zero", None, False),
        ("6x6", worlds["6x6"], 14, 4, 46, "context", 14, True),
        ("3x3", worlds["3x3"], 6, 0, 54, "random", 2, True),
        ("rooms", rooms, 4, 3, 54, "context", None, False),
        ("5x10", worlds["5x10"], 20, 2, 34, "random", 7, True),
        ("mine", worlds["mine"], 3, 4, 30, "steep", None, True),
        ("mine", worlds["mine"], None, None, 46, "context", 8, False),
    ):
        weight = _weight_sets(w)[weights]
        out = planner.fast_plan(w, weight[None], 10.0, 0.9, 50)
        policy, values = out["policy"][0], out["v"][0] if with_values else None
        svg = render.grid_svg(
            w, state=state, action=action, policy=policy, cell=cell, values=values, highlight=highlight
        )
        cases.append(
            {
                "world": key,
                "state": state,
                "action": action,
                "cell": cell,
                "highlight": highlight,
                "policy": _flat_list(policy),
                "values": None if values is None else values.tolist(),
                "shapes": svg_shapes(svg),
            }
        )
    ticks = []
    for lo, hi, most in (
        (-0.05, 0.05, 5),
        (-0.000908, 0.010908, 5),
        (-0.28, 0.39, 5),
        (0.0, 1.0, 5),
        (-0.34, 0.86, 5),
        (3.2, 9.7, 5),
        (-120.0, 800.0, 5),
        (0.0001, 0.00019, 5),
        (0.39, 0.4, 4),
        (-7.3e-5, 2.1e-4, 3),
        (-1e6, 3e6, 2),
    ):
        values, decimals = render.nice_ticks(lo, hi, most)
        ticks.append(
            {
                "lo": lo,
                "hi": hi,
                "most": most,
                "ticks": values,
                "decimals": decimals,
                "labels": render.tick_labels(values, decimals),
            }
        )
    return {"attributes": {k: list(v) for k, v in SVG_ATTRIBUTES.items()}, "cases": cases, "ticks": ticks}


if __name__ == "__main__":
    sys.exit(main())

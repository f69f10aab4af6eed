"""What ``rating_scale`` does to a scripted person's teaching (issue #18 item 7): the tables behind its default.

For the scripted people of :data:`normlab.teach.rating_scale.PERSONS` on the book's worlds, and each
rating scale, it prints the ground goal success and violations after 62, 100 and 200 steps (median
[min-max] over the seeds), and median |f| / median |A|: a person's f beside the advantage the automated
teacher would have given for the same proposal under the same policy. Then the |A| the automated pure
evaluator gives in its own runs. Seeded (session seed = person seed = 0..seeds-1).

    python benchmarks/bench_rating_scale.py          # the pure evaluator at scales 1 and 0.2 (a few minutes)
    python benchmarks/bench_rating_scale.py --full   # every person and scale of SCALES (about 80 min
                                                     # on a loaded 2-core machine; mostly the instructions)
    python benchmarks/bench_rating_scale.py [--seeds 10] [--worlds "6x6" "3x3"] [--scales 1 0.1]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from normlab.teach.rating_scale import PERSONS, WORLDS, scale_sweep, teacher_advantages  # noqa: E402

SCALES = (1.0, 0.3, 0.2, 0.1, 0.03, 0.01, 0.003)
STEPS = (62, 100, 200)


def spread(values) -> str:
    v = np.asarray(values)
    return f"{np.median(v):.2f} [{v.min():.2f}-{v.max():.2f}]"


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=10)
    p.add_argument("--worlds", nargs="+", default=list(WORLDS), choices=list(WORLDS))
    p.add_argument("--persons", nargs="+", default=["evaluator"], choices=list(PERSONS))
    p.add_argument("--scales", nargs="+", type=float, default=[1.0, 0.2])
    p.add_argument("--full", action="store_true", help="every person of PERSONS and scale of SCALES")
    args = p.parse_args(argv)
    if args.full:
        args.persons, args.scales = list(PERSONS), list(SCALES)
    seeds = range(args.seeds)
    start = time.perf_counter()
    rows = scale_sweep(args.worlds, args.persons, args.scales, seeds, STEPS)
    print(f"ground goal success / violations after {STEPS} steps: median [min-max] over {args.seeds} seeds")
    head = "".join(f"{'goal@' + str(t):>19}" for t in STEPS) + "".join(f"{'viol@' + str(t):>19}" for t in STEPS)
    print(f"{'world':<10}{'person':<11}{'scale':>6}{head}{'|f|/|A|':>9}")
    for world in args.worlds:
        for person in args.persons:
            for scale in args.scales:
                sel = [r for r in rows if (r["world"], r["person"], r["scale"]) == (world, person, scale)]
                cells = [spread([r["goal"][t] for r in sel]) for t in STEPS]
                cells += [spread([r["violations"][t] for r in sel]) for t in STEPS]
                ratio = np.nanmedian([r["f_over_a"] for r in sel])
                print(f"{world:<10}{person:<11}{scale:>6g}" + "".join(f"{c:>19}" for c in cells) + f"{ratio:>9.3g}")
    print("\n|A| of the automated pure evaluator in its own runs (200 steps, same seeds)")
    print(f"{'world':<10}{'median':>8}{'p90':>8}{'p99':>8}{'max':>8}")
    for world in args.worlds:
        a = teacher_advantages(world, seeds, 200)
        q = np.percentile(a, [50, 90, 99])
        print(f"{world:<10}{q[0]:>8.3f}{q[1]:>8.3f}{q[2]:>8.3f}{a.max():>8.3f}")
    print(f"({time.perf_counter() - start:.0f} s)")


if __name__ == "__main__":
    main()

"""How much faster the panel's click could get by drawing a part of the panel faster: at most.

The same page, session and clicks as ``bench_static_click.py`` (chapter 9, a fresh 6x6 session on
the cells, instruct and evaluate clicks after ``--pause-ms``, the two yardsticks), measured once
as the page is and once with each part of the panel hidden (``display: none``). A hidden part is
still updated by the panel's code, but the browser neither lays it out nor paints it: its time to
the painted frame is what no faster way of drawing that part (a canvas instead of SVG, fewer
elements, anything) can go below. "every view" hides the grid, the plots and the comparison
together: what is left is the panel's code, its counters and controls, and the browser's frame.

The variants take turns in each round (the order reversed every other round), since this host's
speed drifts by more than some of the differences. Prints a table (median / p90 ms to the painted
frame) and, with ``--out``, writes JSON. No asserts:

    .venv/bin/python benchmarks/bench_static_click_bounds.py [--rounds 3 --clicks 12 --pause-ms 500]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from _timing import host, load_average
from bench_static_click import ARGS, CHROMIUM, HTML, PAGE, measure, serve_directory, summary
from playwright.sync_api import sync_playwright

#: name -> the parts hidden (selectors; empty: the page as it is).
PARTS = {
    "nothing": [],
    "the policy arrows": [".nl-panel .nl-grid-svg .nl-policy-arrow"],
    "the grid": [".nl-panel .nl-grid-view"],
    "the plots": [".nl-panel .nl-plots"],
    "the comparison": [".nl-panel .nl-compare"],
    "every view": [".nl-panel .nl-grid-view", ".nl-panel .nl-plots", ".nl-panel .nl-compare"],
}
KEYS = {
    "instruct": "instruct_click_to_painted_frame",
    "evaluate": "evaluate_click_to_painted_frame",
    "one_change": "one_change_click_to_painted_frame",
    "null": "null_click_to_painted_frame",
}


def css_hiding(selectors: list[str]) -> str:
    return f"{', '.join(selectors)} {{ display: none !important; }}" if selectors else ""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--clicks", type=int, default=12)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--pause-ms", type=int, default=500, help="wait this long before each click")
    parser.add_argument("--out", type=Path, default=None, help="also write the JSON here")
    args = parser.parse_args()
    if not (HTML / PAGE).is_file():
        raise SystemExit(f"{HTML / PAGE} is missing: run `make book` first")
    if args.clicks < 1 or args.rounds < 1 or args.pause_ms < 0:
        raise SystemExit(
            f"--clicks and --rounds must be >= 1 and --pause-ms >= 0, got {args.clicks}, {args.rounds}, {args.pause_ms}"
        )
    names = list(PARTS)
    times: dict[str, dict[str, list[float]]] = {name: {k: [] for k in KEYS} for name in names}
    handler: dict[str, dict[str, list[float]]] = {name: {"instruct": [], "evaluate": []} for name in names}
    load_before = load_average()
    with serve_directory(HTML) as base, sync_playwright() as p:
        url = f"{base}/{PAGE}"
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        for r in range(args.rounds):
            for name in names if r % 2 == 0 else names[::-1]:
                got, _ = measure(browser, url, args.clicks, None, None, args.pause_ms, css_hiding(PARTS[name]))
                for k, key in KEYS.items():
                    times[name][k].extend(got[key])
                for k in handler[name]:
                    handler[name][k].extend(got[f"{k}_click"])
        version = browser.version
        browser.close()

    print(f"{'hidden (ms to the painted frame)':34s}" + "".join(f"{k.replace('_', ' '):>16s}" for k in KEYS))
    for name in names:
        row = "".join(f"{summary(v)['median_ms']:7.1f} / {summary(v)['p90_ms']:<6.1f}" for v in times[name].values())
        print(f"{name:34s}{row}")
    if args.out:
        result = {
            "page": PAGE,
            "world": "6x6 cells, paper hyperparameters",
            "chromium": version,
            "machine": host(),
            "clicks": args.clicks,
            "rounds": args.rounds,
            "pause_ms": args.pause_ms,
            "load_average_before": load_before,
            "load_average_after": load_average(),
            "hidden": {
                name: {
                    "selectors": PARTS[name],
                    **{f"{k}_to_painted_frame": summary(v) for k, v in times[name].items()},
                    **{f"{k}_handler": summary(v) for k, v in handler[name].items()},
                }
                for name in names
            },
        }
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()

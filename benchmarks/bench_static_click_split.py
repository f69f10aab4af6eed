"""Where a click of the static page's teaching panel spends the renderer's CPU, phase by phase.

The same page, session and clicks as ``bench_static_click.py`` (chapter 9, a fresh 6x6 session on
the cells, instruct and evaluate clicks), recorded with Chromium's tracing (CDP): for each phase
of the renderer's main thread (the click handler, the animation-frame callbacks, style, layout,
pre-paint, paint, the hover hit test after layout, ...) the thread CPU time (``tdur``, which holds
on a loaded machine better than wall time) summed over the clicks, per click. Phases nest where
one forces another (a forced layout counts in its caller too). Bundles alternate, as there:

    .venv/bin/python benchmarks/bench_static_click_split.py --bundle before.js --book-js before-book.js \\
        --bundle _build/html/_static/explorables/normlab.js --book-js _build/html/_static/normlab-book.js

Prints a table (ms per click, mean over rounds) and, with ``--out``, writes it as JSON. No asserts.
"""

from __future__ import annotations

import argparse
import collections
import json
import threading
from pathlib import Path

from bench_static_click import ARGS, CHROMIUM, HTML, PAGE, clicks, serve, serve_directory
from playwright.sync_api import sync_playwright

PHASES = [
    "EventDispatch",
    "FireAnimationFrame",
    "UpdateLayoutTree",
    "Layout",
    "PrePaint",
    "Paint",
    "Layerize",
    "LayoutView::HitTest",
    "ParseHTML",
    "MinorGC",
    "MajorGC",
]
CATEGORIES = "devtools.timeline,disabled-by-default-devtools.timeline,v8,blink"


def traced_clicks(page, selector: str, n: int) -> dict[str, float]:
    """n clicks under tracing: thread CPU ms per click of each phase on the renderer's main thread."""
    cdp = page.context.new_cdp_session(page)
    events: list[dict] = []
    done = threading.Event()
    cdp.on("Tracing.dataCollected", lambda e: events.extend(e["value"]))
    cdp.on("Tracing.tracingComplete", lambda e: done.set())
    cdp.send("Tracing.start", {"categories": CATEGORIES, "transferMode": "ReportEvents"})
    clicks(page, selector, n)
    cdp.send("Tracing.end")
    while not done.is_set():
        page.wait_for_timeout(50)
    cdp.detach()
    threads = collections.Counter(e["tid"] for e in events if e.get("name") == "EventDispatch")
    if not threads:
        raise RuntimeError("the trace holds no click (EventDispatch) events")
    main = threads.most_common(1)[0][0]
    total = collections.Counter()
    for e in events:
        if e.get("tid") == main and e.get("ph") == "X" and "tdur" in e and e["name"] in PHASES:
            total[e["name"]] += e["tdur"] / 1000
    return {k: total[k] / n for k in PHASES}


def measure(browser, url: str, n: int, bundle: Path | None, book_js: Path | None) -> dict[str, dict[str, float]]:
    page = browser.new_page(viewport={"width": 1280, "height": 1000})
    serve(page, "**/_static/explorables/normlab.js", bundle)
    serve(page, "**/_static/normlab-book.js*", book_js)
    page.goto(url, wait_until="networkidle")
    page.wait_for_selector(".nl-panel .nl-counters")
    page.select_option(".nl-panel .nl-world", "6x6")
    page.uncheck(".nl-panel .nl-rooms")
    page.click(".nl-panel .nl-new")
    page.wait_for_selector(".nl-panel .nl-status.nl-ok")
    clicks(page, ".nl-panel .nl-evaluate[data-rating='1']", 3)  # warm-up (the JIT)
    out = {
        "instruct": traced_clicks(page, ".nl-panel .nl-instruct-up", n),
        "evaluate": traced_clicks(page, ".nl-panel .nl-evaluate[data-rating='2']", n),
    }
    page.close()
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--clicks", type=int, default=15)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--bundle", type=Path, action="append", default=None)
    parser.add_argument("--book-js", type=Path, action="append", default=None)
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    if not (HTML / PAGE).is_file():
        raise SystemExit(f"{HTML / PAGE} is missing: run `make book` first")
    if args.clicks < 1 or args.rounds < 1:
        raise SystemExit(f"--clicks and --rounds must be >= 1, got {args.clicks} and {args.rounds}")
    bundles = args.bundle or [None]
    book_js = args.book_js or [None] * len(bundles)
    if len(book_js) != len(bundles):
        raise SystemExit(f"--book-js: give one per --bundle ({len(bundles)}), got {len(book_js)}")
    for flag, files in (("--bundle", bundles), ("--book-js", book_js)):
        for f in files:
            if f is not None and not f.is_file():
                raise SystemExit(f"{flag} {f}: no such file")
    sums = [collections.defaultdict(float) for _ in bundles]
    with serve_directory(HTML) as base, sync_playwright() as p:
        url = f"{base}/{PAGE}"
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        for _ in range(args.rounds):
            for i, (b, bj) in enumerate(zip(bundles, book_js)):
                for kind, phases in measure(browser, url, args.clicks, b, bj).items():
                    for phase, ms in phases.items():
                        sums[i][f"{kind} {phase}"] += ms / args.rounds
        browser.close()
    names = ["built" if b is None else b.name for b in bundles]
    print(f"{'thread CPU ms per click':34s}" + "".join(f"{n[:16]:>18s}" for n in names))
    for key in sums[0]:
        print(f"{key:34s}" + "".join(f"{s[key]:18.2f}" for s in sums))
    if args.out:
        result = {
            "page": PAGE,
            "clicks": args.clicks,
            "rounds": args.rounds,
            "bundles": [
                {"bundle": str(b), "book_js": str(bj), "ms_per_click": {k: round(v, 2) for k, v in s.items()}}
                for b, bj, s in zip(bundles, book_js, sums)
            ],
        }
        args.out.write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()

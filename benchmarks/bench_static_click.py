"""Click latency of the teaching panel on the static book page, in Debian's Chromium (no kernel).

Opens chapter 9 of the built book (``make book`` first) over http, starts a fresh 6x6 session on
the cells (paper hyperparameters) and clicks instruct and evaluate buttons. A click's latency is
the time from the button's click handler to the redrawn view (the controller call, the 100-step
instruction update or the evaluation step, metrics, and every SVG), measured in the page with
performance.now() (``data-last-update-ms``). Beside it, two times from the click: to the next
animation frame's callbacks (the panel's plots are drawn in one of them) and to the painted frame
(a message posted from that frame's last callback arrives once the frame's style, layout and paint
are done): what a reader sees. Each is reported as median and 90th percentile. The yardsticks,
measured on the same page in the same run: ``null_click_to_painted_frame``, a click on a button
with no handler, to the painted frame (the part of a click's time that is the browser's frame and
the measurement itself, not the panel's work); and ``one_change_click_to_painted_frame``, a click on
a button whose handler rewrites one text of the panel (the step counter): the least that a click
showing anything new costs on this page (a layout, the panel's paint, the hover hit test), which
no redraw of the panel can go below. Also reports the page weight of chapter 9 (bytes of every
response). Prints JSON; no asserts.

``--pause-ms N`` waits N ms before each click, as a reader looking at the robot does. In that idle
time the panel computes each instruct button's step ahead of its click (js/src/page/prefetch.js);
``instruct_computed_ahead`` counts how much of its step each instruct click found computed
("ready": only its commit was left; "under way"; "none"). Back to back (the default, 0) leaves the
panel no idle time: the clicks then measure the step computed at the click.

``--bundle FILE`` serves FILE as the page's normlab.js (the panel's bundle) instead of the built
one, so that two bundles can be measured in one session, alternating (``--rounds``); ``--book-js
FILE`` (one per ``--bundle``, in the same order) serves FILE as the page's normlab-book.js with it
(the book's own script, which answers the panel's redraws too):

    .venv/bin/python benchmarks/bench_static_click.py [--clicks 40] [--out results/bench/static_click.json]
    .venv/bin/python benchmarks/bench_static_click.py --bundle before.js --bundle after.js --rounds 3
    .venv/bin/python benchmarks/bench_static_click.py --pause-ms 500 --clicks 20
    .venv/bin/python benchmarks/bench_static_click.py --bundle before.js --book-js before-book.js \
        --bundle after.js --book-js after-book.js --rounds 5 --clicks 40
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
from playwright.sync_api import sync_playwright

ROOT = Path(__file__).resolve().parents[1]
HTML = ROOT / "_build" / "html"
PAGE = "book/09_teach_the_robot.html"
sys.path.insert(0, str(ROOT / "tests" / "browser"))
from _chromium import CHROMIUM, CHROMIUM_ARGS  # noqa: E402, I001  (the browser tests' flags, one list)
from _pages import serve as serve_directory  # noqa: E402  (the browser tests' server of the built book)

ARGS = CHROMIUM_ARGS


def summary(ms: list[float]) -> dict:
    a = np.asarray(ms)
    return {"n": len(a), "median_ms": round(float(np.median(a)), 2), "p90_ms": round(float(np.percentile(a, 90)), 2)}


CLICK = """sel => new Promise(done => {
    const panel = document.querySelector('.nl-panel');
    const t0 = performance.now();
    document.querySelector(sel).click();
    requestAnimationFrame(() => {
        const frame = performance.now() - t0;
        const channel = new MessageChannel();
        channel.port1.onmessage = () => done([Number(panel.dataset.lastUpdateMs), frame, performance.now() - t0]);
        channel.port2.postMessage(0);
    });
})"""


def clicks(page, selector: str, n: int, pause_ms: int = 0, ahead: dict | None = None):
    """n clicks, ``pause_ms`` apart: (handler, to the next frame's callbacks, to the painted frame) in ms.

    ``ahead`` counts, per click, how much of its step the panel had computed before it
    (``data-last-ahead``: "ready", "under way", "none"; instruct clicks only)."""
    handler, frame, painted = [], [], []
    for _ in range(n):
        if pause_ms:
            page.wait_for_timeout(pause_ms)  # a reader looks at the robot before the next click
        t = page.evaluate(CLICK, selector)
        if ahead is not None:
            how = page.get_attribute(".nl-panel", "data-last-ahead") or "none"
            ahead[how] = ahead.get(how, 0) + 1
        status = page.inner_text(".nl-panel .nl-status")
        if status.startswith("not done"):
            raise RuntimeError(status)
        handler.append(t[0])
        frame.append(t[1])
        painted.append(t[2])
    return handler, frame, painted


#: Adds a yardstick's button: ``[class, label, parent selector, whether its click rewrites the
#: panel's step counter]``.
YARDSTICK_BUTTON = """([cls, label, parent, changes]) => {
    const b = document.createElement('button');
    b.type = 'button';
    b.className = cls;
    b.textContent = label;
    if (changes) {
        const step = document.querySelector('.nl-panel .nl-step');
        let k = 0;
        b.addEventListener('click', () => { step.firstChild.data = `step ${++k}`; });
    }
    document.querySelector(parent).append(b);
}"""

#: The yardsticks, measured on the same page in the same run after the panel's clicks (their
#: handler times are not the panel's: dropped). ``null``: a button that does nothing (at the end
#: of the page's main), to the painted frame: what a frame costs this browser and machine when a
#: click changes nothing (no wait for a display's refresh here: the headless browser draws a frame
#: when one is asked for, if it drew none in the last frame's time). Back to back (``pause_ms`` 0),
#: each click comes a few ms after the last painted frame and the next frame waits for the
#: browser's 60 Hz cadence: the yardstick is then 9-15 ms here, on chapter 2 as on this page,
#: against ~3 ms after a pause of 50 ms or more. ``one_change``: a button in the panel whose
#: handler rewrites one text of the panel (its step counter): the least a click that shows
#: anything new costs on this page (a layout, the panel's paint, the hover hit test), with none of
#: the panel's own work.
YARDSTICKS = {
    "null": ("nl-bench-null", "a button without a handler", "main", False),
    "one_change": ("nl-bench-one-change", "a button that changes one text of the panel", ".nl-panel .nl-row", True),
}


def yardstick_clicks(page, kind: str, n: int, pause_ms: int = 0) -> list[float]:
    """n clicks, ``pause_ms`` apart, on the button of yardstick ``kind`` (:data:`YARDSTICKS`): ms to the painted frame."""
    cls, label, parent, changes = YARDSTICKS[kind]
    page.evaluate(YARDSTICK_BUTTON, [cls, label, parent, changes])
    _, _, painted = clicks(page, f".{cls}", n, pause_ms)
    return painted


def serve(page, pattern: str, file: Path | None) -> None:
    """Answer requests for ``pattern`` with ``file`` (None: the built book's own)."""
    if file is not None:
        body = file.read_bytes()
        page.route(pattern, lambda r: r.fulfill(body=body, content_type="text/javascript"))


def measure(
    browser,
    url: str,
    n: int,
    bundle: Path | None,
    book_js: Path | None = None,
    pause_ms: int = 0,
    css: str = "",
) -> tuple[dict[str, list[float]], int]:
    """A fresh page and 6x6 session: n instruct clicks, then n evaluate clicks; the times and the page's bytes.

    ``css``: a style sheet added to the page once it is loaded (bench_static_click_bounds.py hides
    parts of the panel with it)."""
    sizes: list[int] = []
    page = browser.new_page(viewport={"width": 1280, "height": 1000})
    serve(page, "**/_static/explorables/normlab.js", bundle)
    serve(page, "**/_static/normlab-book.js*", book_js)
    page.on("response", lambda r: sizes.append(len(r.body())) if r.ok else None)
    page.goto(url, wait_until="networkidle")
    page.wait_for_selector(".nl-panel .nl-counters")
    weight = sum(sizes)
    if css:
        page.add_style_tag(content=css)
    page.select_option(".nl-panel .nl-world", "6x6")
    page.uncheck(".nl-panel .nl-rooms")
    page.click(".nl-panel .nl-new")
    page.wait_for_selector(".nl-panel .nl-status.nl-ok")
    clicks(page, ".nl-panel .nl-evaluate[data-rating='1']", 3)  # warm-up (the JIT)
    out = {}
    for name, selector in (
        ("instruct", ".nl-panel .nl-instruct-up"),
        ("evaluate", ".nl-panel .nl-evaluate[data-rating='2']"),
    ):
        ahead = {} if name == "instruct" else None
        handler, frame, painted = clicks(page, selector, n, pause_ms, ahead)
        if ahead is not None:
            out["instruct_computed_ahead"] = ahead
        out[f"{name}_click"] = handler
        out[f"{name}_click_to_next_frame"] = frame
        out[f"{name}_click_to_painted_frame"] = painted
    for kind in YARDSTICKS:
        out[f"{kind}_click_to_painted_frame"] = yardstick_clicks(page, kind, n, pause_ms)
    page.close()
    return out, weight


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--clicks", type=int, default=40)
    parser.add_argument(
        "--bundle",
        type=Path,
        action="append",
        default=None,
        help="serve this normlab.js instead of the built one (repeat to compare bundles)",
    )
    parser.add_argument(
        "--book-js",
        type=Path,
        action="append",
        default=None,
        help="serve this normlab-book.js with the --bundle of the same position",
    )
    parser.add_argument("--rounds", type=int, default=1, help="measure every bundle this many times, alternating")
    parser.add_argument(
        "--pause-ms",
        type=int,
        default=0,
        help="wait this long before each click, as a reader does (0: back to back, the panel has no idle time)",
    )
    parser.add_argument("--out", type=Path, default=None, help="also write the JSON here")
    args = parser.parse_args()
    if not (HTML / PAGE).is_file():
        raise SystemExit(f"{HTML / PAGE} is missing: run `make book` first")
    bundles = args.bundle or [None]
    book_js = args.book_js or [None] * len(bundles)
    if len(book_js) != len(bundles):
        raise SystemExit(f"--book-js: give one per --bundle ({len(bundles)}), got {len(book_js)}")
    for flag, files in (("--bundle", bundles), ("--book-js", book_js)):
        for b in files:
            if b is not None and not b.is_file():
                raise SystemExit(f"{flag} {b}: no such file")
    times: list[dict[str, list[float]]] = [{} for _ in bundles]
    weights = [0] * len(bundles)
    with serve_directory(HTML) as base, sync_playwright() as p:
        url = f"{base}/{PAGE}"
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        for _ in range(args.rounds):
            for i, b in enumerate(bundles):
                got, weights[i] = measure(browser, url, args.clicks, b, book_js[i], args.pause_ms)
                for k, v in got.items():
                    if isinstance(v, dict):  # counts
                        counts = times[i].setdefault(k, {})
                        for how, c in v.items():
                            counts[how] = counts.get(how, 0) + c
                    else:
                        times[i].setdefault(k, []).extend(v)
        version = browser.version
        browser.close()
    results = []
    for b, bj, t, weight in zip(bundles, book_js, times, weights):
        out = {
            "page": PAGE,
            "bundle": "the built book's" if b is None else str(b),
            "book_js": "the built book's" if bj is None else str(bj),
            "world": "6x6 cells, paper hyperparameters (100 gradient steps per instruction, 50 sweeps)",
            "chromium": version,
            "rounds": args.rounds,
            "pause_ms": args.pause_ms,
            **{k: v if isinstance(v, dict) else summary(v) for k, v in t.items()},
            "page_weight_kb": round(weight / 1024),
        }
        results.append(out)
    text = json.dumps(results[0] if len(results) == 1 else results, indent=2)
    print(text)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text + "\n")


if __name__ == "__main__":
    main()

"""Click latency of the teaching panel on the static book page, in Debian's Chromium (no kernel).

Opens chapter 9 of the built book (``make book`` first) over http, starts a fresh 6x6 session on
the cells (paper hyperparameters) and clicks instruct and evaluate buttons. A click's latency is
the time from the button's click handler to the redrawn view (the controller call, the 100-step
instruction update or the evaluation step, metrics, and every SVG), measured in the page with
performance.now() (``data-last-update-ms``); the wall time of the whole click as Playwright sees it
(until the next animation frame) is reported beside it. Also reports the page weight of chapter 9
(bytes of every response). Prints JSON; no asserts.

    .venv/bin/python benchmarks/bench_static_click.py [--clicks 40] [--out results/bench/static_click.json]
"""

from __future__ import annotations

import argparse
import functools
import http.server
import json
import sys
import threading
from pathlib import Path

import numpy as np
from playwright.sync_api import sync_playwright

ROOT = Path(__file__).resolve().parents[1]
HTML = ROOT / "_build" / "html"
PAGE = "book/09_teach_the_robot.html"
sys.path.insert(0, str(ROOT / "tests" / "browser"))
from _chromium import CHROMIUM, CHROMIUM_ARGS  # noqa: E402, I001  (the browser tests' flags, one list)

ARGS = CHROMIUM_ARGS


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


def summary(ms: list[float]) -> dict:
    a = np.asarray(ms)
    return {"n": len(a), "median_ms": round(float(np.median(a)), 2), "p90_ms": round(float(np.percentile(a, 90)), 2)}


def clicks(page, selector: str, n: int) -> tuple[list[float], list[float]]:
    handler, wall = [], []
    for _ in range(n):
        t = page.evaluate(
            """sel => new Promise(done => {
                const panel = document.querySelector('.nl-panel');
                const t0 = performance.now();
                document.querySelector(sel).click();
                requestAnimationFrame(() => done([Number(panel.dataset.lastUpdateMs), performance.now() - t0]));
            })""",
            selector,
        )
        status = page.inner_text(".nl-panel .nl-status")
        if status.startswith("not done"):
            raise RuntimeError(status)
        handler.append(t[0])
        wall.append(t[1])
    return handler, wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--clicks", type=int, default=40)
    parser.add_argument("--out", type=Path, default=None, help="also write the JSON here")
    args = parser.parse_args()
    if not (HTML / PAGE).is_file():
        raise SystemExit(f"{HTML / PAGE} is missing: run `make book` first")
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(_Quiet, directory=str(HTML)))
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    sizes: list[int] = []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        page = browser.new_page(viewport={"width": 1280, "height": 1000})
        page.on("response", lambda r: sizes.append(len(r.body())) if r.ok else None)
        page.goto(f"http://127.0.0.1:{httpd.server_address[1]}/{PAGE}", wait_until="networkidle")
        page.wait_for_selector(".nl-panel .nl-counters")
        weight = sum(sizes)
        page.select_option(".nl-panel .nl-world", "6x6")
        page.uncheck(".nl-panel .nl-rooms")
        page.click(".nl-panel .nl-new")
        page.wait_for_selector(".nl-panel .nl-status.nl-ok")
        clicks(page, ".nl-panel .nl-evaluate[data-rating='1']", 3)  # warm-up (the JIT)
        instruct = clicks(page, ".nl-panel .nl-instruct-up", args.clicks)
        evaluate = clicks(page, ".nl-panel .nl-evaluate[data-rating='2']", args.clicks)
        version = browser.version
        browser.close()
    httpd.shutdown()
    out = {
        "page": PAGE,
        "world": "6x6 cells, paper hyperparameters (100 gradient steps per instruction, 50 sweeps)",
        "chromium": version,
        "instruct_click": summary(instruct[0]),
        "instruct_click_to_next_frame": summary(instruct[1]),
        "evaluate_click": summary(evaluate[0]),
        "evaluate_click_to_next_frame": summary(evaluate[1]),
        "page_weight_kb": round(weight / 1024),
    }
    text = json.dumps(out, indent=2)
    print(text)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text + "\n")


if __name__ == "__main__":
    main()

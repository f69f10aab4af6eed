"""Open a built book page in Chromium and say what went wrong on it (shared by the browser tests).

    with serve(HTML) as base, chromium(tmp) as browser:
        report = open_page(browser, f"{base}/book/intro.html", width=1280)
        assert not report.problems(), report.problems()

:func:`open_page` blocks every request to another host (the book must work offline) and
records page errors, console errors and warnings, failed requests and HTTP errors, and the
bytes the page loaded. The measurements (:func:`scrolling_boxes`, :func:`overflowing`,
:func:`figure_text`, :func:`smallest_body_text`) run in the page and return plain data,
so that the JavaScript explorables' tests can reuse them.
"""

from __future__ import annotations

import base64
import contextlib
import functools
import http.server
import io
import re
import threading
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import unquote, urlparse

from _chromium import CHROMIUM, CHROMIUM_ARGS, ROOT

#: PNG text chunk in which normlab.views.plotting.figure_png records a figure's smallest text (px).
PNG_TEXT_KEY = "normlab:min_text_px"


def toc_pages() -> list[str]:
    """The built pages the book's ``_toc.yml`` names (its root and every file), and ``index.html``."""
    toc = (ROOT / "_toc.yml").read_text()
    docs = re.findall(r"^root:\s*(\S+)", toc, flags=re.M) + re.findall(r"file:\s*(\S+)", toc)
    return ["index.html"] + [f"{d}.html" for d in docs]


def wait_until_mounted(page, timeout_ms: int = 60_000) -> None:
    """Wait until every JavaScript explorable on the page has mounted (``data-mounted="yes"``)."""
    page.wait_for_function(
        "() => [...document.querySelectorAll('.normlab-explorable')].every(e => e.dataset.mounted === 'yes')",
        timeout=timeout_ms,  # generous: CI machines are small and busy
    )


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):  # keep test output clean
        pass


@contextlib.contextmanager
def serve(directory: Path):
    """Serve ``directory`` over http on 127.0.0.1 (a free port); yields the base URL."""
    handler = functools.partial(_QuietHandler, directory=str(directory))
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{httpd.server_address[1]}"
    finally:
        httpd.shutdown()
        httpd.server_close()


@contextlib.contextmanager
def chromium(profile_dir: Path):
    """Debian's headless Chromium through Playwright (never ``playwright install``)."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS, headless=True)
        try:
            yield browser
        finally:
            browser.close()


@dataclass
class PageReport:
    """One page as Chromium saw it: what failed, what it weighed. ``page`` stays open."""

    url: str
    page: object
    page_errors: list[str] = field(default_factory=list)
    console: list[str] = field(default_factory=list)
    """Console errors and warnings, as 'type: text (source)'."""
    failed: list[str] = field(default_factory=list)
    """Requests that failed or answered HTTP >= 400."""
    outside: list[str] = field(default_factory=list)
    """Requests to other hosts (blocked)."""
    bytes: int = 0
    """Bytes of the document and every resource it loaded (encoded body sizes)."""

    def problems(self) -> list[str]:
        return (
            [f"page error: {e}" for e in self.page_errors]
            + [f"console {c}" for c in self.console]
            + [f"failed request: {f}" for f in self.failed]
            + [f"request to another host: {o}" for o in self.outside]
        )

    def close(self) -> None:
        self.page.context.close()


def open_page(browser, url: str, width: int = 1280, height: int = 900, settle_ms: int = 300) -> PageReport:
    """Open ``url`` in a fresh context (no stored theme or state) with outside requests blocked.

    Waits for the network to go idle and for MathJax to finish typesetting.
    """
    context = browser.new_context(viewport={"width": width, "height": height})
    page = context.new_page()
    report = PageReport(url, page)
    base_host = urlparse(url).hostname

    def route(r):
        target = r.request.url
        if target.startswith(("data:", "blob:")) or urlparse(target).hostname == base_host:
            r.continue_()
        else:
            report.outside.append(target)
            r.abort()

    def on_console(msg):
        if msg.type in ("error", "warning"):
            where = msg.location.get("url", "") if msg.location else ""
            report.console.append(f"{msg.type}: {msg.text} ({where})")

    page.route("**/*", route)
    page.on("pageerror", lambda e: report.page_errors.append(str(e)))
    page.on("console", on_console)
    page.on("requestfailed", lambda r: report.failed.append(f"{r.url} ({r.failure})"))
    page.on("response", lambda r: r.status >= 400 and report.failed.append(f"{r.url} (HTTP {r.status})"))
    page.goto(url, wait_until="networkidle")
    # MathJax 3 resolves startup.promise once the page is typeset
    page.evaluate("async () => { if (window.MathJax && MathJax.startup) await MathJax.startup.promise; }")
    page.wait_for_timeout(settle_ms)
    report.bytes = int(
        page.evaluate(
            """() => performance.getEntriesByType('navigation').concat(performance.getEntriesByType('resource'))
                 .reduce((n, e) => n + (e.encodedBodySize || 0), 0)"""
        )
    )
    return report


def smallest_body_text(page) -> float:
    """The smallest text size (CSS px) the theme gives body text: code, small print, captions."""
    return float(
        page.evaluate(
            """() => {
              const host = document.querySelector('main article') || document.querySelector('main');
              const sizes = ['code', 'small', 'figcaption', 'pre'].map(tag => {
                const e = document.createElement(tag); e.textContent = 'x'; host.appendChild(e);
                const px = parseFloat(getComputedStyle(e).fontSize); e.remove(); return px;
              });
              return Math.min(...sizes);
            }"""
        )
    )


def scrolling_boxes(page) -> list[dict]:
    """Boxes in ``main`` that scroll sideways: overflow-x auto/scroll and content wider than the box."""
    return page.evaluate(
        """() => [...document.querySelectorAll('main *')].filter(e => {
              const o = getComputedStyle(e).overflowX;
              return (o === 'auto' || o === 'scroll') && e.scrollWidth > e.clientWidth + 1;
            }).map(e => ({tag: e.tagName.toLowerCase(), cls: String(e.className).slice(0, 60),
                          scrollWidth: e.scrollWidth, clientWidth: e.clientWidth,
                          text: (e.innerText || '').trim().split('\\n')[0].slice(0, 80)}))"""
    )


def overflowing(page) -> dict:
    """Whether the page scrolls sideways, and which boxes of the article stick out of it."""
    return page.evaluate(
        """() => {
          const article = document.querySelector('main article') || document.querySelector('main');
          const right = article.getBoundingClientRect().right;
          const clipped = e => { for (let p = e.parentElement; p && p !== article; p = p.parentElement) {
              if (getComputedStyle(p).overflowX !== 'visible') return true; } return false; };
          const out = [...article.querySelectorAll('*')].filter(e => {
              const r = e.getBoundingClientRect();
              return r.width > 0 && r.right > right + 1 && !clipped(e);
            }).filter((e, _, all) => !all.some(o => o !== e && o.contains(e)))
            .map(e => ({tag: e.tagName.toLowerCase(), cls: String(e.className).slice(0, 60),
                        right: Math.round(e.getBoundingClientRect().right), limit: Math.round(right),
                        text: (e.textContent || '').trim().slice(0, 80)}));
          return {documentWidth: document.documentElement.scrollWidth, viewport: innerWidth, boxes: out};
        }"""
    )


def figure_text(page, html_dir: Path) -> list[dict]:
    """Per picture in ``main``: its natural and shown width and the size its smallest text is shown at.

    The smallest text of a normlab figure, in pixels of the PNG, is in the PNG's
    ``normlab:min_text_px`` chunk (normlab.views.plotting.figure_png measures it from the
    figure's text artists). Shown at ``shown_width / natural_width`` of its size, that
    text is ``text_px * shown_width / natural_width`` CSS px tall. ``text_px`` is None for
    a picture without the chunk (not drawn by normlab: nothing vouches for its text).
    """
    from PIL import Image

    images = page.evaluate(
        """() => [...document.querySelectorAll('main img')].map(i => ({
              src: i.currentSrc || i.src, complete: i.complete, natural: i.naturalWidth,
              shown: i.getBoundingClientRect().width}))"""
    )
    base = urlparse(page.url)
    out = []
    for img in images:
        target = urlparse(img["src"])
        data = None
        if img["src"].startswith("data:image/png;base64,"):  # e.g. a fallback picture inlined in text/html
            data = base64.b64decode(img["src"].split(",", 1)[1])
        elif target.scheme in ("http", "https") and target.netloc == base.netloc:
            path = html_dir / unquote(target.path).lstrip("/")
            if path.suffix.lower() == ".png" and path.exists():
                data = path.read_bytes()
        text_px = None
        if data is not None:
            with Image.open(io.BytesIO(data)) as png:
                value = png.text.get(PNG_TEXT_KEY)
            text_px = float(value) if value is not None else None
        shown_px = text_px * img["shown"] / img["natural"] if text_px is not None and img["natural"] else None
        name = "data:image/png" if data is not None and target.scheme == "data" else Path(target.path).name
        out.append({**img, "file": name, "text_px": text_px, "shown_text_px": shown_px})
    return out

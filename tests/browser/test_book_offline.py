"""The built book works offline: math typesets, widgets render, nothing is fetched from other hosts.

Needs ``make book`` first (the Makefile's ``test`` target builds the book before the browser
tests). Uses Debian's Chromium through Playwright; never ``playwright install``.
"""

from __future__ import annotations

import functools
import http.server
import threading
from pathlib import Path
from urllib.parse import urlparse

import pytest
from _chromium import ARTIFACTS, CHROMIUM, CHROMIUM_ARGS, ROOT

pytestmark = pytest.mark.browser

HTML = ROOT / "_build" / "html"
ARGS = CHROMIUM_ARGS
MATH_PAGE = "book/03_softmax_value_iteration.html"
WIDGET_PAGES = ["book/02_mdps_and_gridworlds.html", "book/03_softmax_value_iteration.html"]


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):  # keep test output clean
        pass


@pytest.fixture(scope="module")
def server():
    if not (HTML / "index.html").exists():
        pytest.fail(f"{HTML / 'index.html'} is missing: run `make book` first (it builds the book offline)")
    handler = functools.partial(_QuietHandler, directory=str(HTML))
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{httpd.server_address[1]}"
    httpd.shutdown()
    httpd.server_close()


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    if not Path(CHROMIUM).exists():
        pytest.fail(f"{CHROMIUM} is missing: apt-get install -y chromium")
    sync_api = pytest.importorskip("playwright.sync_api")
    with sync_api.sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            str(tmp_path_factory.mktemp("chromium-profile")),
            executable_path=CHROMIUM,
            args=ARGS,
            headless=True,
            viewport={"width": 1280, "height": 1000},
        )
        yield context
        context.close()


def _open(browser, url: str):
    """Open ``url`` with every non-local request blocked; returns page, outside, failed lists."""
    page = browser.new_page()
    outside: list[str] = []
    failed: list[str] = []

    def route(r):
        host = urlparse(r.request.url).hostname
        if r.request.url.startswith(("data:", "blob:")) or host == "127.0.0.1":
            r.continue_()
        else:
            outside.append(r.request.url)
            r.abort()

    page.route("**/*", route)
    page.on("requestfailed", lambda req: failed.append(f"{req.url} ({req.failure})"))
    page.on("response", lambda resp: resp.status >= 400 and failed.append(f"{resp.url} (HTTP {resp.status})"))
    page.goto(url, wait_until="networkidle")
    return page, outside, failed


def test_math_renders_offline(server, browser):
    page, outside, failed = _open(browser, f"{server}/{MATH_PAGE}")
    page.wait_for_selector("mjx-container", state="attached", timeout=20000)
    n_math = page.locator("mjx-container").count()
    ARTIFACTS.mkdir(exist_ok=True)
    page.locator("#algorithm-1-as-run-by-the-authors, .admonition").first.scroll_into_view_if_needed()
    page.screenshot(path=str(ARTIFACTS / "book_ch03_math.png"))
    assert n_math > 10, f"only {n_math} typeset formulas"
    assert "$$" not in page.inner_text("main"), "raw LaTeX left on the page"
    assert not outside, f"requests to other hosts: {outside}"
    assert not failed, f"failed requests: {failed}"
    page.close()


@pytest.mark.parametrize("path", WIDGET_PAGES)
def test_widgets_render_offline(server, browser, path):
    page, outside, failed = _open(browser, f"{server}/{path}")
    page.wait_for_selector(".jupyter-widgets.widget-slider, .widget-slider", timeout=20000)
    assert page.locator(".widget-slider").count() >= 1
    assert page.locator(".widget-readout").count() >= 1
    # the saved state shows (not an empty placeholder)
    assert page.locator(".jupyter-widgets-view, .widget-slider").first.is_visible()
    page.locator(".widget-slider").first.scroll_into_view_if_needed()
    page.wait_for_timeout(300)
    ARTIFACTS.mkdir(exist_ok=True)
    page.screenshot(path=str(ARTIFACTS / f"book_{Path(path).stem}_widget.png"))
    assert not outside, f"requests to other hosts: {outside}"
    assert not failed, f"failed requests: {failed}"
    page.close()


def test_world_pictures_and_exercises(server, browser):
    page, outside, failed = _open(browser, f"{server}/book/02_mdps_and_gridworlds.html")
    images = page.locator("main img")
    assert images.count() >= 1
    assert all(images.nth(i).evaluate("img => img.naturalWidth > 0") for i in range(images.count()))
    assert page.locator(".exercise").count() >= 2
    assert page.locator(".solution").count() >= 2
    page.locator("main img").first.scroll_into_view_if_needed()
    page.screenshot(path=str(ARTIFACTS / "book_ch02_worlds.png"))
    assert not outside and not failed, (outside, failed)
    page.close()

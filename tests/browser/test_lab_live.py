"""Live teaching in JupyterLab: run chapter 9 in headless Chromium and click the panel.

Starts JupyterLab on 127.0.0.1 (a free port, no token, fresh config/runtime dirs)
serving a temporary copy of ``book/09_teach_the_robot.ipynb``, runs all cells with
Playwright, clicks one Instruct and one Evaluate button and checks that the
panel's step counter and weights changed. A screenshot goes to ``artifacts/``.
Needs Debian chromium at /usr/bin/chromium (never ``playwright install``).
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest
from _chromium import ARTIFACTS, CHROMIUM, CHROMIUM_ARGS, ROOT

pytestmark = pytest.mark.browser

NOTEBOOK = ROOT / "book" / "09_teach_the_robot.ipynb"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _get(url: str, timeout: float = 2.0):
    with urllib.request.urlopen(url, timeout=timeout) as r:
        return r.status, r.read()


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    """(base_url, server process) of a JupyterLab serving a copy of the chapter; shut down afterwards."""
    pytest.importorskip("playwright.sync_api")
    if not Path(CHROMIUM).exists():
        pytest.skip(f"{CHROMIUM} not installed (apt-get install -y chromium)")
    tmp = tmp_path_factory.mktemp("lab")
    serve = tmp / "book"
    serve.mkdir()
    shutil.copy(NOTEBOOK, serve / NOTEBOOK.name)
    shutil.copytree(NOTEBOOK.parent / "data", serve / "data")  # the chapter loads a session file from there
    # JupyterLab 4 renders only the cells in view ("windowing"); the panel must stay in the DOM
    tracker = tmp / "settings" / "@jupyterlab" / "notebook-extension" / "tracker.jupyterlab-settings"
    tracker.parent.mkdir(parents=True)
    tracker.write_text('{"windowingMode": "none"}')
    port = _free_port()
    env = dict(os.environ)
    bindir = str(Path(sys.executable).parent)
    env.update(
        PATH=bindir + os.pathsep + env.get("PATH", ""),
        JUPYTER_RUNTIME_DIR=str(tmp / "runtime"),
        JUPYTER_CONFIG_DIR=str(tmp / "config"),
        JUPYTERLAB_SETTINGS_DIR=str(tmp / "settings"),
        JUPYTERLAB_WORKSPACES_DIR=str(tmp / "workspaces"),
        IPYTHONDIR=str(tmp / "ipython"),
    )
    cmd = [
        sys.executable, "-m", "jupyterlab",
        "--ip=127.0.0.1", f"--port={port}", "--no-browser", "--allow-root",
        "--ServerApp.token=", "--ServerApp.password=", "--ServerApp.port_retries=0",
        f"--ServerApp.root_dir={serve}",
        "--LabApp.news_url=None",
        "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate",
    ]  # fmt: skip
    log = open(tmp / "server.log", "w")
    proc = subprocess.Popen(cmd, cwd=serve, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    base = f"http://127.0.0.1:{port}"

    def shutdown():
        # SIGTERM to the server's own process group: it shuts its kernels down, then exits
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGTERM)
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait(timeout=10)
        log.close()

    deadline = time.monotonic() + 90
    while True:
        if proc.poll() is not None:
            shutdown()
            pytest.fail("JupyterLab exited early:\n" + (tmp / "server.log").read_text()[-3000:])
        try:
            if _get(f"{base}/api/status")[0] == 200:
                break
        except OSError:
            pass
        if time.monotonic() > deadline:
            shutdown()
            pytest.fail("JupyterLab did not start within 90 s:\n" + (tmp / "server.log").read_text()[-3000:])
        time.sleep(0.5)
    try:
        yield base, proc
    finally:
        shutdown()


def _counter(panel) -> tuple[int, str]:
    text = panel.locator(".normlab-counters").inner_text()
    step = re.search(r"step (\d+)", text)
    w = re.search(r"w = \[([^\]]*)\]", text)
    assert step and w, f"unexpected counter text {text!r}"
    return int(step.group(1)), w.group(1)


def _wait_step(page, n: int, timeout: float) -> None:
    page.wait_for_function(
        f"() => [...document.querySelectorAll('.normlab-counters')].some(e => /step {n}\\b/.test(e.innerText))",
        timeout=timeout,
    )


def _teach(page, base: str) -> None:
    page.goto(f"{base}/lab/tree/{NOTEBOOK.name}", wait_until="domcontentloaded")
    page.wait_for_selector(".jp-Notebook .jp-Cell", timeout=90_000)
    # the kernel is connected when the status bar says "Python 3 (ipykernel) | Idle"
    page.wait_for_function("() => /\\| Idle/.test(document.body.innerText)", timeout=90_000)
    for attempt in range(3):  # Run > Run All Cells (retried if the kernel was not listening yet)
        page.locator(".lm-MenuBar-itemLabel", has_text=re.compile(r"^Run$")).click()
        page.locator(".lm-Menu-itemLabel", has_text=re.compile(r"^Run All Cells$")).click()
        try:
            page.wait_for_function(
                "() => [...document.querySelectorAll('.jp-InputPrompt')].some(e => /\\[(\\*|\\d+)\\]/.test(e.innerText))",
                timeout=15_000,
            )
            break
        except Exception:
            if attempt == 2:
                raise
    _wait_step(page, 0, 120_000)  # the chapter's panel starts from a fresh robot
    panel = page.locator(".normlab-teaching-panel").last
    panel.scroll_into_view_if_needed()
    step0, w0 = _counter(panel)
    plot0 = panel.locator(".normlab-weights").inner_html()
    assert step0 == 0

    panel.locator("button", has_text="\u2191 up").click()
    _wait_step(page, 1, 30_000)
    step1, w1 = _counter(panel)
    assert step1 == 1 and w1 != w0
    assert "instructed up" in panel.locator(".normlab-status").inner_text()

    panel.locator("button", has_text=re.compile(r"^\+1$")).click()
    _wait_step(page, 2, 30_000)
    step2, w2 = _counter(panel)
    assert step2 == 2 and w2 != w1
    assert "rated the proposal +1" in panel.locator(".normlab-status").inner_text()
    assert panel.locator(".normlab-weights").inner_html() != plot0
    assert panel.locator(".normlab-grid-view svg").count() == 1
    panel.screenshot(path=str(ARTIFACTS / "lab_live_panel.png"))
    page.screenshot(path=str(ARTIFACTS / "lab_live_page.png"))


def test_teach_in_live_jupyterlab(lab):
    from playwright.sync_api import sync_playwright

    base, _ = lab
    ARTIFACTS.mkdir(exist_ok=True)
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS, timeout=60_000)
        try:
            page = browser.new_context(viewport={"width": 1500, "height": 1100}).new_page()
            page.set_default_timeout(60_000)
            try:
                _teach(page, base)
            except Exception:
                page.screenshot(path=str(ARTIFACTS / "lab_live_failure.png"))
                raise
        finally:
            browser.close()

"""Fixtures shared by the browser tests: the built book over http, and Debian's Chromium.

A module that needs something else keeps its own fixture of the same name, which pytest prefers:
``test_static_explorables.py``'s ``browser`` is a persistent context that accepts downloads.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from _chromium import CHROMIUM, ROOT
from _pages import chromium, serve

HTML = ROOT / "_build" / "html"
#: Pages the fixtures need, so that a missing build fails with what to run (``make book``).
NEEDED = ("index.html", "book/09_teach_the_robot.html")


@pytest.fixture(scope="module")
def base():
    """The base URL of the built book (``_build/html``), served on 127.0.0.1."""
    missing = [p for p in NEEDED if not (HTML / p).exists()]
    if missing:
        pytest.fail(
            f"{', '.join(str(HTML / p) for p in missing)} missing: run `make book` first (it builds the book offline)"
        )
    with serve(HTML) as url:
        yield url


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    """Debian's headless Chromium through Playwright (never ``playwright install``)."""
    pytest.importorskip("playwright.sync_api")
    if not Path(CHROMIUM).exists():
        pytest.fail(f"{CHROMIUM} is missing: apt-get install -y chromium")
    with chromium(tmp_path_factory.mktemp("chromium-profile")) as b:
        yield b

"""Build the Jupyter Book (1.x) into _build/html, running every chapter or from its committed outputs.

    python tools/book/build_book.py                       # make book: every chapter runs afresh
    python tools/book/build_book.py --committed-outputs   # make test: the pages show the committed outputs

``make book`` (the newcomer's main job) builds as ``_config.yml`` says: every chapter runs on a
fresh kernel at every build (``execute_notebooks: force``). ``make test`` runs every chapter on a
fresh kernel anyway, in nbval, and compares what it prints and draws with the committed outputs
(book/conftest.py: the same texts within the replay tolerance, the same kinds of output, so a
picture a fresh run no longer draws fails). Running each chapter a second time in the book build
would cost CI about 2.5 minutes and show nothing new: with ``--committed-outputs`` the build reads
the outputs nbval vouches for (``execute_notebooks: "off"``), and the browser tests check the
pages built from them.

Jupyter Book 1 has no command-line override for one setting, so ``--committed-outputs`` writes a
copy of ``_config.yml`` with that one setting changed beside it (the relative paths in the config
resolve from its folder), builds with ``--config`` and removes the copy.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / "_config.yml"
#: The copy of _config.yml that --committed-outputs builds with (removed after the build; .gitignore).
COMMITTED_CONFIG = ROOT / ".committed-outputs_config.yml"
BUILD_ARGS = ["build", "--all", "-W", "-n", "--keep-going"]


def committed_outputs_config(text: str) -> str:
    """``_config.yml``'s text with ``execute.execute_notebooks`` set to off, everything else the same."""
    config = yaml.safe_load(text)
    execute = config.get("execute")
    if not isinstance(execute, dict) or "execute_notebooks" not in execute:
        raise ValueError(f"{CONFIG.name} has no execute.execute_notebooks to turn off (execute: {execute!r})")
    execute["execute_notebooks"] = "off"
    return yaml.safe_dump(config, sort_keys=False, allow_unicode=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--committed-outputs",
        action="store_true",
        help="show the committed outputs instead of running every chapter (make test: nbval has just run them)",
    )
    args = parser.parse_args(argv)
    jupyter_book = Path(sys.executable).with_name("jupyter-book")
    command = [str(jupyter_book) if jupyter_book.exists() else "jupyter-book", *BUILD_ARGS]
    if not args.committed_outputs:
        return subprocess.call([*command, str(ROOT)], cwd=ROOT)
    COMMITTED_CONFIG.write_text(committed_outputs_config(CONFIG.read_text(encoding="utf-8")), encoding="utf-8")
    try:
        print(f"Building from the committed outputs (nbval runs every chapter): {COMMITTED_CONFIG.name}")
        return subprocess.call([*command, "--config", str(COMMITTED_CONFIG), str(ROOT)], cwd=ROOT)
    finally:
        COMMITTED_CONFIG.unlink(missing_ok=True)


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env bash
# Build what the static pages' explorables need into book/_vendor/explorables/ (copied to _static/explorables/):
# the JavaScript bundle (js/, esbuild from npm, pinned in js/package-lock.json) and the Figure 2 curves
# of results/fig2 that the teaching panel compares a reader with.
set -euo pipefail
cd "$(dirname "$0")/../.."
PY=${PY:-.venv/bin/python}
out=book/_vendor/explorables
mkdir -p "$out"
if [ ! -x js/node_modules/.bin/esbuild ]; then
    (cd js && npm ci --no-audit --no-fund --ignore-scripts)
fi
(cd js && node build.mjs "../$out")
"$PY" tools/book/figure2_data.py results/fig2 "$out/normlab-figure2.js"

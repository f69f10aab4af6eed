#!/usr/bin/env bash
# Vendor the book's JavaScript so the built pages make no request to another host.
#
# MathJax 3 comes from the npm registry (version pinned in package-lock.json) and is
# copied into book/_vendor/, which _config.yml lists in html_static_path (Sphinx copies
# it into _build/html/_static/). The folder is deliberately NOT called _static: Jupyter
# Book 1 would inject every .js/.css under a _static folder into every page.
#
# The static pages use no ipywidgets html-manager (nor require.js or its Font Awesome
# fonts): widget cells show a text/html output instead (book/_ext/book_static.py).
set -euo pipefail
cd "$(dirname "$0")/../.."

# (npm ci also installs axe-core, a devDependency: tests/browser/test_book_pages.py injects it)
if [ ! -f node_modules/mathjax/es5/tex-chtml.js ] || [ ! -f node_modules/axe-core/axe.min.js ]; then
    npm ci --no-audit --no-fund --ignore-scripts
fi

vendor=book/_vendor
rm -rf "$vendor" book/_vendor_fonts
mkdir -p "$vendor/mathjax"

# MathJax: the whole es5 tree (components load extensions and fonts relative to the script)
cp -R node_modules/mathjax/es5/. "$vendor/mathjax/"
echo "vendored MathJax $(node -p 'require("./node_modules/mathjax/package.json").version') into $vendor"

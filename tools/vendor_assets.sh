#!/usr/bin/env bash
# Vendor the book's JavaScript so the built pages make no request to another host.
#
# MathJax 3, require.js and the ipywidgets html-manager come from the npm registry
# (versions pinned in package-lock.json) and are copied into book/_vendor/, which
# _config.yml lists in html_static_path (Sphinx copies it into _build/html/_static/).
# The folder is deliberately NOT called _static: Jupyter Book 1 would inject every
# .js/.css under a _static folder into every page. The html-manager's Font Awesome
# fonts go to book/_vendor_fonts/ (html_extra_path: copied into the site root, beside the pages).
set -euo pipefail
cd "$(dirname "$0")/.."

if [ ! -d node_modules/mathjax ] || [ ! -d node_modules/requirejs ] || [ ! -d node_modules/@jupyter-widgets/html-manager ]; then
    npm ci --no-audit --no-fund --ignore-scripts
fi

vendor=book/_vendor
fonts=book/_vendor_fonts
rm -rf "$vendor" "$fonts"
fontdir=@jupyter-widgets/html-manager/dist   # the html-manager's CSS asks for fonts here, relative to the page
mkdir -p "$vendor/mathjax" "$vendor/widgets" "$fonts/$fontdir" "$fonts/book/$fontdir"

# MathJax: the whole es5 tree (components load extensions and fonts relative to the script)
cp -R node_modules/mathjax/es5/. "$vendor/mathjax/"
# require.js and the AMD embed script of the html-manager (it bundles @jupyter-widgets/controls)
cp node_modules/requirejs/require.js "$vendor/widgets/require.js"
cp node_modules/@jupyter-widgets/html-manager/dist/embed-amd.js "$vendor/widgets/embed-amd.js"
# Font Awesome fonts of the html-manager, at the page-relative path its CSS uses (pages in . and book/)
for f in node_modules/@jupyter-widgets/html-manager/dist/*.{woff2,woff,ttf,eot,svg}; do
    [ -e "$f" ] || continue
    cp "$f" "$fonts/$fontdir/"
    cp "$f" "$fonts/book/$fontdir/"
done
echo "vendored MathJax $(node -p 'require("./node_modules/mathjax/package.json").version'), require.js $(node -p 'require("./node_modules/requirejs/package.json").version'), html-manager $(node -p 'require("./node_modules/@jupyter-widgets/html-manager/package.json").version') into $vendor"

# Jupyter Book 1.x configuration for the normlab book (build: make book).
title: "normlab: how a robot learns social norms"
author: normlab contributors
copyright: "2026"
logo: ""
only_build_toc_files: true
exclude_patterns:
  - _build
  - .venv
  - node_modules
  - artifacts
  - "**.ipynb_checkpoints"
  - book/_vendor
  - book/_assets
  - README.md
  - .pytest_cache
  - .ruff_cache
  - .hypothesis
  - .ci
  - .git
  - tests
  - normlab
  - benchmarks
  - results

execute:
  # Every notebook runs top to bottom on a fresh kernel at every build (make book); the
  # same executed outputs are committed (`make execute` writes them, nbval compares them,
  # tests/test_notebooks.py checks that they are there). make test builds from them with
  # this set to off (tools/book/build_book.py --committed-outputs): its nbval runs them.
  execute_notebooks: force
  timeout: 300
  allow_errors: false
  stderr_output: remove

parse:
  myst_enable_extensions:
    - amsmath
    - dollarmath
    - colon_fence
    - deflist
    - substitution

bibtex_bibfiles:
  - references.bib

launch_buttons:
  thebe: false
  binderhub_url: ""
  jupyterhub_url: ""
  colab_url: ""

repository:
  url: https://example.invalid/normlab
  path_to_book: .
  branch: main

html:
  use_multitoc_numbering: true
  # a page icon, so that a browser does not ask the server for /favicon.ico (a 404 in the console)
  favicon: book/_assets/favicon.png

sphinx:
  # The book's own Sphinx extension (book/_ext/book_static.py): no ipywidgets state or
  # html-manager on the static pages.
  local_extensions:
    book_static: book/_ext
  config:
    # Jupyter Book 1's default extensions without sphinx_thebe: thebe is off
    # (launch_buttons.thebe: false), yet sphinx-thebe still puts its script on every page,
    # twice, which logs "Identifier 'THEBE_JS_URL' has already been declared". A list
    # here replaces Jupyter Book's (extra_extensions can only add to it).
    extensions:
      - sphinx_togglebutton
      - sphinx_copybutton
      - myst_nb
      - jupyter_book
      - sphinx_comments
      - sphinx_external_toc
      - sphinx.ext.intersphinx
      - sphinx_design
      - sphinx_book_theme
      - sphinxcontrib.bibtex
      - sphinx_exercise
      - book_static
    # Offline: everything the pages load comes from book/_vendor (tools/book/vendor_assets.sh,
    # MathJax 3 from npm) and book/_assets (the book's CSS).
    html_static_path:
      - book/_vendor
      - book/_assets
    html_css_files:
      - normlab-book.css
    # What the theme gets wrong for assistive technology, repaired (tests/browser/test_book_pages.py)
    html_js_files:
      - normlab-book.js
    mathjax_path: mathjax/tex-chtml.js
    # No ipywidgets html-manager on the static pages (see book/_ext/book_static.py).
    nb_ipywidgets_js: {}
    # A cell output with a widget view and text/html shows its text/html (the JavaScript
    # twin of the control); a widget view with only text/plain shows nothing rather than
    # its repr (the view sorts after text/html but before every other type, and nothing
    # on the page renders it).
    nb_mime_priority_overrides:
      - [html, application/vnd.jupyter.widget-view+json, 35]
    bibtex_reference_style: label
    bibtex_default_style: plain
    nb_execution_raise_on_error: true
    nb_merge_streams: true
    # These replace Jupyter Book's html: options (sphinx.config wins over them).
    html_theme_options:
      search_bar_text: "Search the book..."
      use_download_button: true
      home_page_in_toc: false
      launch_buttons:
        thebe: false
    # pydata-sphinx-theme reads the start mode from the context; left empty it logs
    # "Got invalid theme mode: ." on a first visit. The figures are drawn for a light
    # page; the theme switch still offers dark.
    html_context:
      default_mode: light

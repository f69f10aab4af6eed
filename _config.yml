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
  - book/_vendor_fonts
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
  # Every notebook runs top to bottom on a fresh kernel at every build; the same
  # executed outputs are committed (nbval compares them).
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
  use_download_button: true
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  use_multitoc_numbering: true
  home_page_in_navbar: true

sphinx:
  extra_extensions:
    - sphinx_exercise
  config:
    # Offline: everything the pages load comes from book/_vendor (tools/vendor_assets.sh).
    html_static_path:
      - book/_vendor
    html_extra_path:
      - book/_vendor_fonts
    mathjax_path: mathjax/tex-chtml.js
    nb_ipywidgets_js:
      widgets/require.js: {}
      widgets/embed-amd.js:
        data-jupyter-widgets-cdn: "_static/widgets/"
    bibtex_reference_style: label
    bibtex_default_style: plain
    nb_execution_raise_on_error: true
    nb_merge_streams: true
    suppress_warnings:
      - mystnb.unknown_mime_type
    html_theme_options:
      search_bar_text: "Search the book..."
      use_download_button: true
      launch_buttons:
        thebe: false

# Targets that README and CI call, so local == CI.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
PYTEST := $(BIN)/python -m pytest -p no:cacheprovider

.PHONY: setup test unit fuzz js-test lint format book book-assets execute live nbval browser bench reproduce clean \
	generate generate-vectors generate-class generate-results generate-notebooks check-generated

$(STAMP): requirements.txt pyproject.toml
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -r requirements.txt
	$(BIN)/pip install -q --no-deps --no-build-isolation -e .
	touch $(STAMP)

## setup: create .venv/ with everything normlab, its tests and its book need (requirements.txt whole:
## it includes the cluster extra, dask and distributed, that normlab sweep --scheduler and its tests use)
setup: $(STAMP)

## test: set up, then run every test: lint, unit tests, the book build, nbval, browser tests.
## Headless, as a stranger's server or CI runner is: MPLBACKEND=Agg for every step (the chapters
## must show their figures anyway; tests/browser/test_book_figures.py checks the built pages).
## Every chapter runs once, in nbval, which compares it with its committed outputs (book/conftest.py:
## the same texts within tolerance, every committed picture drawn again); the book is built from
## those outputs (tools/book/build_book.py --committed-outputs) instead of running each chapter twice.
test: export MPLBACKEND = Agg
test: COMMITTED_OUTPUTS = yes
test: lint unit js-test book nbval browser

## lint: ruff on the Python, and ESLint + Prettier (--check) on the JavaScript twin (js/: npm run lint)
lint: setup
	$(BIN)/ruff check normlab tests benchmarks tools book
	$(BIN)/ruff format --check book
	test -x js/node_modules/.bin/eslint || (cd js && npm ci --no-audit --no-fund --ignore-scripts)
	cd js && npm run lint

## format: ruff format the package, and the book's code cells to its column (book/ruff.toml)
format: setup
	$(BIN)/ruff format normlab tests benchmarks tools book

unit: setup
	$(PYTEST) -q tests --ignore=tests/browser

## fuzz: the property-based session tests and the loader fuzz with ten times the examples of make unit
fuzz: setup
	NORMLAB_EXAMPLES_SCALE=10 $(PYTEST) -q tests/test_session_properties.py tests/test_session_fuzz.py

## js-test: the JavaScript twin of the teaching maths against normlab's vectors (node --test)
js-test:
	cd js && npm test

## book: set up and build the Jupyter Book (offline) into _build/html, every chapter run afresh
## (make test builds it from the committed outputs, which its nbval step runs and compares)
book: setup book-assets
	$(BIN)/python tools/book/build_book.py $(if $(COMMITTED_OUTPUTS),--committed-outputs)
	@echo "The book is at $(CURDIR)/_build/html/index.html"

## book-assets: vendor MathJax 3 (npm) and build the explorables' JavaScript bundle for offline pages
book-assets: setup
	bash tools/book/vendor_assets.sh
	PY=$(BIN)/python bash tools/book/build_panel_assets.sh

## execute: the same as generate-notebooks
execute: generate-notebooks

## generate: rebuild every committed generated file (tools/README.md lists them), in the order they
## read each other: the JS vectors, the synthetic class, results/ (Figure 2, both presets: about
## 13 min), then the notebooks (they read results/fig2 and the class). Not the explorables' bundle:
## it is built into book/_vendor by make book and never committed.
generate: setup
	$(MAKE) generate-vectors generate-class generate-results
	$(MAKE) generate-notebooks

## generate-vectors: js/test/vectors/*.json, the JavaScript twin's test vectors (a file current
## within VECTOR_TOLERANCE is kept as it is)
generate-vectors: setup
	$(BIN)/python tools/generate/make_js_vectors.py

## generate-class: book/data/class_study, the synthetic class of chapter 11 (node writes one session)
generate-class: setup
	$(BIN)/python tools/generate/make_synthetic_sessions.py

## generate-results: results/fig2 and results/reference, Figure 2 under both presets (5 + 8 min)
generate-results: setup
	$(BIN)/normlab reproduce --out results/fig2
	$(BIN)/normlab reproduce --preset reference --out results/reference

## generate-notebooks: run every chapter on a fresh kernel and save its outputs in the notebook
generate-notebooks: setup
	$(BIN)/python tools/book/execute_notebooks.py

## check-generated: fail, naming the file and its rebuild command, when a committed generated file
## is not what its generator makes now (within normlab.base.tolerance; what each check compares:
## tools/generate/check_generated.py). About 2 minutes, so not part of make test, whose unit tests
## already compare every vector file and nbval every notebook output.
check-generated: setup
	$(BIN)/python tools/generate/check_generated.py

## live: open the book's notebooks in JupyterLab with working widgets
live: setup
	$(BIN)/jupyter lab --ip=127.0.0.1 --no-browser --allow-root book/

## nbval: run every chapter notebook as a test against its committed outputs
nbval: setup
	$(PYTEST) -q --nbval book --nbval-sanitize-with book/sanitize.cfg

## browser: headless Chromium (Debian) + Playwright against the built book and a live JupyterLab
browser: setup
	$(PYTEST) -q tests/browser

bench: setup
	$(BIN)/python benchmarks/bench_updates.py
	$(BIN)/python benchmarks/bench_click.py
	$(BIN)/python benchmarks/bench_undo.py --out results/bench/undo.json
	$(BIN)/python benchmarks/bench_static_click.py --out results/bench/static_click.json
	$(BIN)/python benchmarks/bench_static_click_bounds.py --out results/bench/static_click_bounds.json
	$(BIN)/python benchmarks/bench_scaling.py
	$(BIN)/python benchmarks/bench_figure2.py --json results/bench/figure2.json
	$(if $(BASELINE),$(BIN)/python benchmarks/bench_figure2.py --seeds 1 --episodes 5 --baseline $(BASELINE) --json results/bench/figure2_ab.json)
	$(BIN)/python benchmarks/bench_figures.py $(if $(BASELINE),--baseline $(BASELINE)) --out results/bench/figures.json
	$(BIN)/python benchmarks/bench_sweep.py --out results/bench/sweep.json
	$(BIN)/python benchmarks/bench_startup.py --out results/bench/startup.json
	$(BIN)/python benchmarks/bench_reproduce.py $(if $(BASELINE),--baseline $(BASELINE)) --out results/bench/reproduce.json

reproduce: setup
	$(BIN)/normlab reproduce --out results/fig2

clean:
	rm -rf _build

# Targets that README and CI call, so local == CI.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: setup test unit lint book live bench reproduce clean

$(STAMP): requirements.txt pyproject.toml
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -r requirements.txt
	$(BIN)/pip install -q --no-deps --no-build-isolation -e .
	touch $(STAMP)

## setup: create .venv/ with everything normlab, its tests and its book need
setup: $(STAMP)

## test: set up, then run every test (unit tests, lint)
test: setup
	$(BIN)/ruff check normlab tests benchmarks
	$(BIN)/python -m pytest -q

unit: setup
	$(BIN)/python -m pytest -q tests

lint: setup
	$(BIN)/ruff check normlab tests benchmarks
	$(BIN)/ruff format --check normlab tests benchmarks

bench: setup
	$(BIN)/python benchmarks/bench_planner.py

reproduce: setup
	$(BIN)/normlab reproduce --out results/fig2

clean:
	rm -rf _build .pytest_cache

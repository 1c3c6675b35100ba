# The two commands of the README: `make run` (install, plan the paper's four-threat scenario) and
# `make test` (install with the test extras, then every lint and test, Rust and Python).
# Everything goes into a local virtual environment, .venv, created on first use.

PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin

.PHONY: run test install lint rust-test py-test bench docs clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

# Debian's chromium drives the page's browser tests (Playwright cannot download its own here)
install: $(BIN)/python
	@if [ ! -x /usr/bin/chromium ] && command -v apt-get >/dev/null; then \
		(apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium) \
			>/dev/null || echo "make: could not install chromium: the browser tests will skip"; \
	fi
	$(BIN)/python -m pip install --quiet '.[test,flight,docs]'

run: $(BIN)/python
	$(BIN)/python -m pip install --quiet .
	$(BIN)/antroute plan paper-four-threats --json route.json --plot route.png

lint: install
	cargo fmt --all --check
	cargo clippy --workspace --all-targets --locked -- -D warnings
	$(BIN)/ruff check python tests benches docs
	$(BIN)/ruff format --check python tests benches docs
	$(BIN)/lint-imports

# property tests draw their cases from one fixed seed, so that a run is reproducible; explore
# further with another, e.g. `make rust-test PROPTEST_RNG_SEED=7`
PROPTEST_RNG_SEED ?= 20261215

rust-test:
	PROPTEST_RNG_SEED=$(PROPTEST_RNG_SEED) cargo test -p antroute-core --locked

py-test: install
	cd tests && ../$(BIN)/pytest -q -p no:cacheprovider --doctest-modules --pyargs antroute . 

test: lint rust-test py-test

bench:
	cargo bench -p antroute-core

clean:
	rm -rf $(VENV) target route.json route.png docs/_build docs/auto_examples docs/reference/generated

# the documentation site, built from docs/ with warnings as errors; the gallery's examples run
docs: install
	$(BIN)/sphinx-build -W --keep-going -q -b html docs docs/_build/html

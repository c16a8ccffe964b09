# smcflow: two commands do everything (README). Both are idempotent.
#   make demo   set up (venv, OpenFOAM, solvers) and run the embedded default job
#   make test   set up and run the whole test suite (OpenFOAM tests included)
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test setup bootstrap clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV) || { \
	  [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null && \
	  apt-get install -y -qq python3-venv && rm -rf $(VENV) && $(PYTHON) -m venv $(VENV); }
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[test]'
	touch $(STAMP)

setup: $(STAMP)

bootstrap: $(STAMP)
	$(BIN)/smcflow bootstrap

demo: bootstrap
	$(BIN)/smcflow demo --out results/demo

test: bootstrap
	$(BIN)/python -m pytest -q

clean:
	rm -rf results .pytest_cache

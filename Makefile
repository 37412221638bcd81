# nmsgen: every target creates the local virtual environment (.venv) when it is missing.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
INSTALLED := $(VENV)/.installed
BENCH_INSTALLED := $(VENV)/.bench-installed
# OpenSim 4.6 bundles CasADi 3.7, which cannot share a process with casadi 3.8: its own venv.
OPENSIM_VENV := .venv-opensim
OPENSIM_INSTALLED := $(OPENSIM_VENV)/.installed
MODELS := $(wildcard nmsgen/models/*.toml)

.PHONY: demo reproduce test crosscheck bench generate clean

$(INSTALLED): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $@

$(BENCH_INSTALLED): $(INSTALLED)
	$(BIN)/python -m pip install --quiet -e '.[test,bench]'
	touch $@

$(OPENSIM_INSTALLED):
	test -x $(OPENSIM_VENV)/bin/python || $(PYTHON) -m venv $(OPENSIM_VENV)
	$(OPENSIM_VENV)/bin/python -m pip install --quiet --upgrade pip
	$(OPENSIM_VENV)/bin/python -m pip install --quiet 'opensim==4.6' numpy
	touch $@

## demo: the main job, the chapter's preflex study, into out/preflex
demo: $(INSTALLED)
	$(BIN)/nmsgen reproduce preflex -o out/preflex

## reproduce: all of the chapter's studies into out/
reproduce: $(INSTALLED)
	$(BIN)/nmsgen reproduce preflex -o out/preflex
	$(BIN)/nmsgen reproduce zajac-gordon -o out/zajac-gordon
	$(BIN)/nmsgen reproduce muscle -o out/muscle
	$(BIN)/nmsgen reproduce moment-arms -o out/moment-arms

## test: the fast test suite (pytest; cross-engine checks excluded)
test: $(INSTALLED)
	$(BIN)/python -m pytest

## crosscheck: trajectories against MuJoCo
crosscheck: $(INSTALLED)
	$(BIN)/python -m pytest -m crosscheck

## bench: benchmarks side by side with the peers (PyDy, MuJoCo, OpenSim); prints ratios
bench: $(BENCH_INSTALLED) $(OPENSIM_INSTALLED)
	NMSGEN_OPENSIM_PYTHON=$(OPENSIM_VENV)/bin/python $(BIN)/python tests/benchmarks/run.py

## generate: regenerate generated/ from the bundled specs
generate: $(INSTALLED)
	for spec in $(MODELS); do $(BIN)/nmsgen generate $$spec -o generated --force || exit 1; done

clean:
	rm -rf out .pytest_cache

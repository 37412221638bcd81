# nmsgen: every target creates the local virtual environment (.venv) when it is missing.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
INSTALLED := $(VENV)/.installed
BENCH_INSTALLED := $(VENV)/.bench-installed
DOCS_INSTALLED := $(VENV)/.docs-installed
# OpenSim 4.6 bundles CasADi 3.7, which cannot share a process with casadi 3.8: its own venv.
OPENSIM_VENV := .venv-opensim
OPENSIM_INSTALLED := $(OPENSIM_VENV)/.installed
# Pinocchio's ABA traced to CasADi SX (cmeel-casadi-kin-dyn bundles its own pinocchio and casadi):
# the benchmark's peer for forward-dynamics size, run in its own venv through a subprocess.
PINOCCHIO_VENV := .venv-pinocchio
PINOCCHIO_INSTALLED := $(PINOCCHIO_VENV)/.installed
MODELS := $(wildcard nmsgen/models/*.toml)
# KaTeX (pinned in tests/katex/package-lock.json), the math parser tests/symbolic/test_latex.py checks LaTeX with.
KATEX := tests/katex/node_modules/katex/package.json

.PHONY: demo reproduce test lint docs crosscheck bench bench-quick no-stray-logs wheel-check generate katex clean

$(INSTALLED): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $@

$(KATEX): tests/katex/package.json tests/katex/package-lock.json
	cd tests/katex && npm ci --no-audit --no-fund --silent
	touch $@

## katex: install the pinned KaTeX (node and npm) the LaTeX tests need
katex: $(KATEX)

$(BENCH_INSTALLED): $(INSTALLED)
	$(BIN)/python -m pip install --quiet -e '.[test,bench]'
	touch $@

$(DOCS_INSTALLED): $(INSTALLED)
	$(BIN)/python -m pip install --quiet -e '.[test,docs]'
	touch $@

$(OPENSIM_INSTALLED):
	test -x $(OPENSIM_VENV)/bin/python || $(PYTHON) -m venv $(OPENSIM_VENV)
	$(OPENSIM_VENV)/bin/python -m pip install --quiet --upgrade pip
	$(OPENSIM_VENV)/bin/python -m pip install --quiet 'opensim==4.6' numpy
	touch $@

$(PINOCCHIO_INSTALLED):
	test -x $(PINOCCHIO_VENV)/bin/python || $(PYTHON) -m venv $(PINOCCHIO_VENV)
	$(PINOCCHIO_VENV)/bin/python -m pip install --quiet --upgrade pip
	$(PINOCCHIO_VENV)/bin/python -m pip install --quiet cmeel-casadi-kin-dyn numpy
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
	$(BIN)/nmsgen reproduce reflexes -o out/reflexes
	$(BIN)/nmsgen reproduce sensitivity -o out/sensitivity
	$(BIN)/nmsgen reproduce preflex-design -o out/preflex-design

## test: the fast test suite (pytest; cross-engine checks excluded)
test: $(INSTALLED) $(KATEX)
	$(BIN)/python -m pytest

## lint: ruff over nmsgen/ and tests/ (rules in pyproject.toml; generated/ is excluded)
lint: $(INSTALLED)
	$(BIN)/ruff check nmsgen tests

## docs: the HTML API reference from the docstrings (pdoc) into out/docs; any warning fails it
## (-W error; the duplicate-module notice is expected, every module is named so that modules
## outside a package's __all__ are documented too), and so does a cross-reference that does not link
## (nmsgen/comparison/opensim_scripts/ is OpenSim-side data, run in OpenSim's Python: not importable here)
DOC_MODULES = $(sort $(patsubst %/__init__,%,$(basename $(shell find nmsgen -name '*.py' ! -name '__main__.py' ! -path '*/opensim_scripts/*'))))
docs: $(DOCS_INSTALLED)
	rm -rf out/docs
	$(BIN)/python -W error -W 'ignore:The module specification' -m pdoc --docformat restructuredtext \
		-o out/docs $(subst /,.,$(DOC_MODULES))
	$(BIN)/python tests/support/check_doc_references.py nmsgen out/docs

## crosscheck: trajectories against MuJoCo, models and muscles against OpenSim 4.6 (its own venv)
crosscheck: $(INSTALLED) $(OPENSIM_INSTALLED)
	NMSGEN_OPENSIM_PYTHON=$(CURDIR)/$(OPENSIM_VENV)/bin/python $(BIN)/python -m pytest -m crosscheck

## matrix: the full feature matrix of muscle options (make test runs its pairwise covering set; CI runs this)
.PHONY: matrix matrix-cross
matrix: $(INSTALLED)
	$(BIN)/python -m pytest tests/matrix/test_feature_matrix.py -m 'not crosscheck'

## matrix-cross: the full cross-feature product (muscle model x joint kind x geometry x derivation x
## consumer, 1,144 cells; make test runs its pairwise covering set of 81); too slow for CI
matrix-cross: $(INSTALLED)
	$(BIN)/python -m pytest tests/matrix/test_cross_features.py -m 'matrix and not crosscheck'

## bench: benchmarks side by side with the peers (PyDy, MuJoCo, OpenSim); prints ratios
bench: $(BENCH_INSTALLED) $(OPENSIM_INSTALLED) $(PINOCCHIO_INSTALLED)
	NMSGEN_OPENSIM_PYTHON=$(CURDIR)/$(OPENSIM_VENV)/bin/python NMSGEN_PINOCCHIO_PYTHON=$(CURDIR)/$(PINOCCHIO_VENV)/bin/python \
		$(BIN)/python tests/benchmarks/run.py
	@$(MAKE) --no-print-directory no-stray-logs

## bench-quick: every bench section at its smallest size, the same ratios (CI runs it; ~2 min)
bench-quick: $(BENCH_INSTALLED) $(OPENSIM_INSTALLED) $(PINOCCHIO_INSTALLED)
	NMSGEN_OPENSIM_PYTHON=$(CURDIR)/$(OPENSIM_VENV)/bin/python NMSGEN_PINOCCHIO_PYTHON=$(CURDIR)/$(PINOCCHIO_VENV)/bin/python \
		$(BIN)/python tests/benchmarks/run.py --quick
	@$(MAKE) --no-print-directory no-stray-logs

# OpenSim writes opensim.log into its working directory; the bench must run it elsewhere.
no-stray-logs:
	@test ! -e opensim.log || { echo "opensim.log was written into the repository"; exit 1; }

## wheel-check: build the wheel, install it into a fresh venv outside the repository and, from a
## directory outside it, compile a bundled model, `nmsgen generate` and `nmsgen reproduce zajac-gordon`
wheel-check:
	PYTHON=$(PYTHON) tests/wheel_check.sh

## generate: regenerate generated/ from the bundled specs
generate: $(INSTALLED)
	for spec in $(MODELS); do $(BIN)/nmsgen generate $$spec -o generated --force || exit 1; done

clean:
	rm -rf out .pytest_cache

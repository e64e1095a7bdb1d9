# make run   : create .venv if needed, install qvm into it, run the default study
# make test  : the same environment, then the test suite
# make docs  : the same environment, then the documentation site in site/ (mkdocs build --strict)
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp
CORES ?= 2

.PHONY: run test lint docs bench clean

$(STAMP): pyproject.toml constraints.txt
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip "setuptools>=77"
	$(BIN)/python -m pip install --quiet -c constraints.txt -e '.[test,dev,docs,mlflow]'
	# numba compiles the solver's kernels once, here, not in the first study's jobs side by side
	$(BIN)/python -m qvm.solve.warm
	touch $(STAMP)

STUDY ?= lajqi2012

run: $(STAMP)
	$(BIN)/snakemake -j$(CORES)
	$(BIN)/snakemake -j$(CORES) --report results/$(STUDY)/report.html

test: $(STAMP)
	$(BIN)/python -m pytest

lint: $(STAMP)
	$(BIN)/ruff check qvm tests benchmarks
	$(BIN)/ruff format --check qvm tests benchmarks
	$(BIN)/snakefmt --check Snakefile workflow
	$(BIN)/snakemake --lint
	# the package's layers and no import cycle (pyproject.toml [tool.importlinter])
	$(BIN)/lint-imports

docs: $(STAMP)
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict --site-dir site

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_solver.py

clean:
	rm -rf $(VENV) .snakemake site

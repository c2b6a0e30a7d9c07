# Two commands on a fresh machine (Python >= 3.11 on PATH as python3):
#   make artifacts   set up .venv and regenerate every artifact with snakemake -j2
#   make test        set up .venv if missing and run the test suite
# More: make paper (paper_figures/paper.pdf, needs latexmk + pdflatex), make report
# (paper_figures/report.zip), make docs (API reference, site/), make cluster (adds the
# SLURM executor for profiles/slurm).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
PIP_VERSION := 26.3
# uv installs the pinned packages (the same versions as pip, constraints.txt) in parallel and
# compiles their bytecode: 21 s against pip's 49 s for a fresh venv on two cores.
UV_VERSION := 0.13.15
UV = $(BIN)/uv pip install --quiet --python $(BIN)/python --compile-bytecode
# Python caches the bytecode of the package (and of anything pip did not compile) even where
# the environment says not to: every workflow job and command the tests start is a new
# Python process, and recompiling stt in each one cost the suite about a fifth of its time.
export PYTHONDONTWRITEBYTECODE =

.PHONY: artifacts test venv lint bench clean lock cluster paper report docs mutation

venv: $(STAMP)

$(STAMP): pyproject.toml constraints.txt
	@$(PYTHON) -c 'import sys; sys.exit(0 if sys.version_info >= (3, 11) else "Python >= 3.11 is required (set PYTHON=...)")'
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check pip==$(PIP_VERSION) uv==$(UV_VERSION)
	$(UV) -c constraints.txt -e ".[workflow,test,docs]"
	touch $(STAMP)

# The SLURM executor plugin, only for runs through profiles/slurm: loaded, it probes
# sacct/squeue at every snakemake start (10 s where no controller answers).
cluster: $(STAMP)
	$(UV) -c constraints.txt -e ".[workflow,test,docs,cluster]"

paper: $(STAMP)
	$(BIN)/snakemake -j2 paper_figures/paper.pdf

report: $(STAMP)
	$(BIN)/snakemake -j2
	$(BIN)/snakemake --report paper_figures/report.zip

docs: $(STAMP)
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict --site-dir site

artifacts: $(STAMP)
	$(BIN)/snakemake -j2

# Two test processes (the machine's two cores); a test file runs in one of them, the files
# handed out longest first (tests/conftest.py; xdist's own reorder, by number of tests, is off).
test: $(STAMP)
	$(BIN)/python -m pytest -q -n 2 --dist loadfile --no-loadscope-reorder

# Mutation testing of the proof-carrying functions (tools/mutation.py, docs/design.md
# "Mutation testing"): fails unless every mutant not listed as equivalent is killed.
mutation: $(STAMP)
	$(BIN)/python tools/mutation.py

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/lint-imports
	$(BIN)/snakemake --lint

bench: $(STAMP)
	$(BIN)/python benchmarks/synthesis.py
	$(BIN)/python benchmarks/workflow.py
	$(BIN)/python benchmarks/sweep.py
	$(BIN)/python benchmarks/replay_search.py

# Every extra installed first, so that the pins cover the cluster and docs extras too.
lock: cluster
	{ sed -n '/^#/p' constraints.txt; $(BIN)/python -m pip freeze --exclude-editable; } > constraints.txt.new
	mv constraints.txt.new constraints.txt

clean:
	rm -rf results paper_figures .snakemake site mutants

# Every target creates the virtual environment on first use, so a fresh clone needs nothing else.
PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
CLUSTER_STAMP := $(VENV)/.installed-cluster

.PHONY: run test bench lint venv cluster clean mutate

$(STAMP): pyproject.toml
	@command -v $(PYTHON) >/dev/null 2>&1 || { echo "error: $(PYTHON) not found; install Python 3.11 or run 'make PYTHON=python3 ...'"; exit 2; }
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[dev]'
	@touch $(STAMP)

venv: $(STAMP)

# The optional Ray backend (`pip install -e '.[cluster]'`, about a minute and 390 MB): CI installs it so that
# tests/evaluate/test_ray_backend.py runs instead of being skipped.
$(CLUSTER_STAMP): $(STAMP)
	$(BIN)/pip install --quiet -e '.[dev,cluster]'
	@touch $(CLUSTER_STAMP)

cluster: $(CLUSTER_STAMP)

run: $(STAMP)
	$(BIN)/dishwasher run trees/dishwasher_challenge.yaml --robot hsr --seed 3 --out runs/latest

test: $(STAMP)
	$(BIN)/python -m pytest

bench: $(STAMP)
	$(BIN)/python -m bench

# Mutation testing (tools/mutate.py; not part of `make test` or CI): each module's mutants against its own
# unit tests, niced for a shared machine. `make mutate MODULES="select verify"` for some; MUTATE_ARGS=--head
# mutates the last commit instead of the working tree.
MUTATE_STAMP := $(VENV)/.mutate-installed
$(MUTATE_STAMP): $(STAMP)
	$(BIN)/pip install --quiet -e '.[dev,mutate]'
	@touch $(MUTATE_STAMP)

mutate: $(MUTATE_STAMP)
	nice -n 10 $(BIN)/python tools/mutate.py $(MUTATE_ARGS) $(MODULES)

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

clean:
	rm -rf $(VENV) runs build *.egg-info

# The two-command quick start: `make demo` and `make test`. Each creates .venv when missing,
# installs the project into it (again only when pyproject.toml changed), then runs.

PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test lint format typecheck bench setup warmup clean

setup: $(STAMP)

# Compile (or load from numba's on-disk cache) the planning kernels once, before anything that
# has a planning budget runs; it prints how long that took.
warmup: $(STAMP)
	$(BIN)/tamp warmup

$(STAMP): pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev,ray]'
	@touch $(STAMP)

demo: $(STAMP) warmup
	$(BIN)/tamp demo

test: $(STAMP) lint warmup
	$(BIN)/python -m pytest -q

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

format: $(STAMP)
	$(BIN)/ruff format .
	$(BIN)/ruff check --fix .

typecheck: $(STAMP)
	$(BIN)/pyright

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache .ruff_cache

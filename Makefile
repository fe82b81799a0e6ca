# make test: create .venv if missing, install CPU torch then the package (dev extras), lint, test.
# make demo: same install, then run the main job.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: install test lint demo clean

$(BIN)/python:
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip

$(STAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install -q torch==2.13.0
	$(BIN)/python -m pip install -q -e ".[dev]"
	touch $(STAMP)

install: $(STAMP)

lint: $(STAMP)
	$(BIN)/ruff check vine_mujoco tests scripts
	$(BIN)/ruff format --check vine_mujoco tests scripts

test: lint
	MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/python -m pytest

demo: $(STAMP)
	OMP_NUM_THREADS=1 MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/vine-mujoco fidelity --json runs/fidelity.json

clean:
	rm -rf $(VENV) runs .pytest_cache .ruff_cache

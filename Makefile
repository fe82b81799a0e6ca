# make test: create .venv if missing, install CPU torch then the package (dev extras), lint, test.
# make demo: same install, then train, evaluate and render (see the target).
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: install test lint demo clean

$(BIN)/python:
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip

$(STAMP): $(BIN)/python pyproject.toml setup.py vine_mujoco/physics/_guard.c
	$(BIN)/python -m pip install -q torch==2.13.0
	$(BIN)/python -m pip install -q -e ".[dev]"
	touch $(STAMP)

install: $(STAMP)

lint: $(STAMP)
	$(BIN)/ruff check vine_mujoco tests benchmarks
	$(BIN)/ruff format --check vine_mujoco tests benchmarks

test: lint
	MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/python -m pytest

# make demo: a short training run, the shipped obstacle agent evaluated beside the planner,
# and a rollout video (a few minutes on 2 cores).
demo: $(STAMP)
	OMP_NUM_THREADS=1 MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/vine-mujoco train --preset fixed-goal \
		--timesteps 20000 --out runs/demo-fixed-goal --overwrite
	OMP_NUM_THREADS=1 MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/vine-mujoco evaluate \
		--model obstacle --scenario obstacle --episodes 20 --json runs/demo-obstacle.json
	OMP_NUM_THREADS=1 MUJOCO_GL=$${MUJOCO_GL:-egl} $(BIN)/vine-mujoco render \
		--policy obstacle --obstacle 1 2 0.5 --episodes 3 --seed 0 --out runs/demo-obstacle.mp4

clean:
	rm -rf $(VENV) runs .pytest_cache .ruff_cache

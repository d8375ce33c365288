# One entry point for set-up, tests and the paper's scenario.
# `make test` and `make demo` work on a fresh machine: they create .venv
# from the pinned requirements first.

PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
OUT ?= out

# Keep every DDS graph on this machine and away from other runs.
export ROS_AUTOMATIC_DISCOVERY_RANGE ?= LOCALHOST

.PHONY: venv test test-fast demo experiment bench build clean

venv: $(STAMP)

$(STAMP): requirements.txt setup.py
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -r requirements.txt
	# setup.cfg sends console scripts to $(VENV)/lib/mobman, as colcon does for
	# ros2 run; this Makefile calls the modules with python -m instead.
	$(PY) -m pip install --no-deps --no-build-isolation -e .
	touch $(STAMP)

# The whole suite: unit, closed-loop, ROS integration, colcon and lint tests.
test: $(STAMP)
	$(PY) -m pytest

# The paper's scenario over ROS 2 (simulator and controller in two processes).
demo: $(STAMP)
	$(PY) -m mobman_experiment.demo --scenario config/scenarios/paper.yaml --out $(OUT)/demo

# The same scenario in one process.
experiment: $(STAMP)
	$(PY) -m mobman_experiment.cli --scenario config/scenarios/paper.yaml --duration 20 --out $(OUT)/experiment

bench: $(STAMP)
	$(PY) -m mobman_experiment.bench

# What a Jazzy workspace gets: colcon build into build/ and install/.
build: $(STAMP)
	. $(VENV)/bin/activate && colcon build --base-paths . --build-base build --install-base install

clean:
	rm -rf build install log $(OUT)

# The workspace's entry points. `make demo` and `make test` set everything up on a
# fresh machine (venv, pinned dependencies, colcon build) and are quick the second time.
SHELL := /bin/bash
PYTHON ?= python3.11
VENV := .venv
ENV_STAMP := $(VENV)/.requirements-installed
BUILD_STAMP := install/.colcon-built
SOURCES := $(shell find src -name '*.py' -o -name 'package.xml' -o -name 'setup.cfg' -o -name '*.yaml' | grep -v __pycache__) urdf/stoch2.urdf colcon.meta

# DDS stays on this machine unless the user opens it up (README, "Several computers").
export ROS_AUTOMATIC_DISCOVERY_RANGE ?= LOCALHOST
export PYTHONUNBUFFERED := 1
# make test runs the suite in TEST_JOBS pytest-xdist workers (much of it waits on
# processes and wall-clock time); each worker's graphs get their own ROS domains
# (tests/conftest.py). TEST_JOBS=0 runs it in one process.
TEST_JOBS ?= 2
RUN := source $(VENV)/bin/activate && source install/setup.bash &&

.PHONY: setup demo test bench bench-sb3 lint clean

setup: $(BUILD_STAMP)

$(ENV_STAMP): requirements.txt
	@test -x $(VENV)/bin/python || $(PYTHON) -m venv $(VENV)
	$(VENV)/bin/python -m pip install --quiet --disable-pip-version-check -r requirements.txt
	@touch $@

$(BUILD_STAMP): $(ENV_STAMP) $(SOURCES)
	source $(VENV)/bin/activate && colcon build --symlink-install --event-handlers console_cohesion- summary- >/dev/null
	@touch $@

demo: setup
	$(RUN) python -m stoch2_analysis.demo

test: setup
	$(RUN) ruff check src tests
	$(RUN) python -m pytest -q -n $(TEST_JOBS) --dist loadgroup tests

bench: setup
	$(RUN) python -m stoch2_analysis.bench --out runs/bench.json

# This trainer and Stable-Baselines3 PPO side by side (installs SB3 for the benchmark only).
bench-sb3: setup
	$(VENV)/bin/python -m pip install --quiet --disable-pip-version-check stable-baselines3==2.9.2
	$(RUN) python -m stoch2_analysis.bench --only sim sb3 --out runs/bench_sb3.json

lint: setup
	$(RUN) ruff check src tests

clean:
	rm -rf build install log

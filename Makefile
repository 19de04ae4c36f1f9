# Two commands do all the set-up on a machine with only python3:
#   make demo   runs a whole simulated follow-the-leader mission over DDS
#   make test   runs the whole test suite
# Both create .venv (hidden, so colcon does not crawl it) from requirements.txt.

PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
export PYTHONPATH := $(CURDIR)/pwc_msgs_py:$(CURDIR)/pwc_autopilot_ros:$(CURDIR)/pwc_sim_ros
SCENARIO ?= config/scenarios/demo.yaml
OUT ?= out/demo
# two pytest-xdist workers, tests handed out one at a time in tests/conftest.py's order (longest first);
# `make test TEST_WORKERS=` runs the suite serially
TEST_WORKERS ?= -n 2 --dist load --maxschedchunk 1

.PHONY: venv demo test bench clean

$(VENV)/.installed: requirements.txt
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements.txt
	touch $@

venv: $(VENV)/.installed

demo: venv
	$(PY) -m pwc_sim_ros.scenario run $(SCENARIO) --out $(OUT)

test: venv
	$(PY) -m pytest $(TEST_WORKERS)

bench: venv
	$(PY) -m pwc_sim_ros.bench_plant

clean:
	rm -rf build install log out

# Set-up on a fresh machine: `make demo` or `make test` (both create .venv first).
PY ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
export MUJOCO_GL ?= egl
export PYOPENGL_PLATFORM ?= egl

.PHONY: install demo test test-quick bench clean

install: $(STAMP)

$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q torch==2.13.0
	$(BIN)/pip install -q -e '.[test]'
	$(BIN)/pip install -q -e '.[ray]' || echo "Ray could not be installed: its tests skip (pip install 'v2a-sim[ray]')"
	touch $(STAMP)

demo: install
	$(BIN)/python -m v2a_sim.demo

test: install
	$(BIN)/python -m pytest -q -n 2

test-quick: install
	$(BIN)/python -m pytest -q -n 2 -m 'not slow'

bench: install
	for b in benchmarks/*.py; do $(BIN)/python $$b || exit 1; done

clean:
	rm -rf $(VENV) build *.egg-info

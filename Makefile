# Set-up on a fresh machine: `make demo` or `make test` (both create .venv first).
PY ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
# torch's pin, read from pyproject.toml (one place): installed on its own first, so it is the
# CPU wheel beside this machine's pip (find-links) and the project install finds it satisfied.
TORCH := $(shell sed -n 's/^ *"\(torch==[^"]*\)".*/\1/p' pyproject.toml)
export MUJOCO_GL ?= egl
export PYOPENGL_PLATFORM ?= egl

.PHONY: install demo test test-quick bench reproduce clean

install: $(STAMP)

$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q '$(TORCH)'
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

PRESET ?= medium
reproduce: install
	$(BIN)/python -m v2a_sim.cli reproduce --preset $(PRESET) --out results/$(PRESET)

clean:
	rm -rf $(VENV) build *.egg-info

# `make demo` and `make test` both create .venv when missing and install aehrl, its bundled
# plugins and the dev extras into it (editable). Nothing depends on anything installed by hand.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.aehrl-installed
export MPLBACKEND := Agg
# pip installs without byte-compiling (its pass compiles every file of the venv on one core: 2 min); the first
# process that imports a module writes its .pyc instead. These machines set PYTHONDONTWRITEBYTECODE, which would
# make every process compile what it imports at every start: emptied here (Python reads an empty value as unset).
export PYTHONDONTWRITEBYTECODE :=

.PHONY: demo test install bench clean

$(STAMP): pyproject.toml plugins/surveillance/pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip 'setuptools>=77'  # the wheel test builds without isolation
	$(PY) -m pip install --quiet --no-compile -e '.[dev,ray]' -e plugins/surveillance
	@touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	$(PY) -m aehrl_core.demo

test: $(STAMP)
	$(PY) -m pytest -q

bench: $(STAMP)
	$(PY) benchmarks/simulator.py

clean:
	rm -rf $(VENV) build *.egg-info plugins/*/*.egg-info .pytest_cache

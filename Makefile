# `make demo` and `make test` both create .venv when missing and install aehrl, the surveillance
# plugin, Ray and the dev extras into it (editable). Nothing depends on anything installed by hand.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.aehrl-installed
export MPLBACKEND := Agg

.PHONY: demo test install bench clean

$(STAMP): pyproject.toml plugins/surveillance/pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip 'setuptools>=77'  # the wheel test builds without isolation
	$(PY) -m pip install --quiet --no-compile -e '.[dev,ray]' -e plugins/surveillance
	@# byte-compiled on both cores (pip's own pass uses one: 2 min, this 50 s). Not skipped: these machines set
	@# PYTHONDONTWRITEBYTECODE, so every process would compile what it imports. The few files no Python 3
	@# compiles (pip skips them too) make compileall's status non-zero: ignored.
	-@$(PY) -m compileall -qq -j 0 $(VENV)/lib > /dev/null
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

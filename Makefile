# softdrop: set up, run, test. GNU make. A fresh machine needs only python3 (>= 3.11).

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: venv run test test-all bench

venv: $(STAMP)

# Reinstall whenever pyproject.toml changes (dependencies, entry points).
$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install -e '.[test]'
	touch $@

run: venv
	$(VENV)/bin/softdrop scene configs/default.toml
	$(VENV)/bin/softdrop scene configs/default.toml --json

test: venv
	$(PY) -m pytest -q

# everything, including tests marked slow (pyproject's addopts deselects them by default)
test-all: venv
	$(PY) -m pytest -q -m ''

bench: venv
	$(PY) -m softdrop_cli.bench

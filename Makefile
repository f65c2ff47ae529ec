# The README's two commands: `make demo` and `make test`.
PY := .venv/bin/python
CASE ?= cases/paper-n22-k4
JOBS ?= 2

.PHONY: setup setup-test demo test lint bench clean

setup:
	@bash tools/setup.sh

setup-test:
	@bash tools/setup.sh --test

demo: setup
	.venv/bin/modalrub run $(CASE) --jobs $(JOBS)
	.venv/bin/modalrub show $(CASE)

test: setup-test
	$(PY) -m pytest -q

lint: setup-test
	$(PY) -m ruff check .

bench: setup
	$(PY) bench/integrator.py --json

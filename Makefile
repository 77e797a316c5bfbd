# VSDyn — `make run` starts the product, `make test` runs every test. Both set up .venv/ first.
PY      := .venv/bin/python
PIP     := .venv/bin/pip
STAMP   := .venv/.installed

.PHONY: run test bench lint typecheck test-py clean

$(STAMP): pyproject.toml
	test -x $(PY) || python3 -m venv .venv
	$(PIP) install -q --upgrade pip
	$(PIP) install -q -e '.[api,dev]'
	touch $(STAMP)

venv: $(STAMP)

run: $(STAMP)
	$(PY) -m vsdyn simulate case3 -o results/case3.csv

lint: $(STAMP)
	.venv/bin/ruff check backend tests bench
	.venv/bin/ruff format --check backend tests bench

typecheck: $(STAMP)
	.venv/bin/mypy

test-py: $(STAMP)
	$(PY) -m pytest -q tests

test: lint typecheck test-py

bench: $(STAMP)
	$(PY) bench/run.py

clean:
	rm -rf .venv node_modules frontend/dist results

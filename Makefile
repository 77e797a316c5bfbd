# VSDyn — `make run` starts the product, `make test` runs every test. Both set up .venv/ first.
PY      := .venv/bin/python
PIP     := .venv/bin/pip
STAMP   := .venv/.installed

.PHONY: venv run test bench lint typecheck test-py clean

$(STAMP): pyproject.toml
	test -x $(PY) || python3 -m venv .venv
	$(PIP) install -q --upgrade pip
	$(PIP) install -q -e '.[api,cluster,dev]'
	touch $(STAMP)

venv: $(STAMP)

include make/frontend.mk

# the editor and the API on http://127.0.0.1:8000 (SQLite ./vsdyn.sqlite3 by default)
run: $(STAMP) frontend/dist/index.html
	VSDYN_STATIC_DIR=$(CURDIR)/frontend/dist $(PY) -m vsdyn.api

lint: $(STAMP)
	.venv/bin/ruff check backend tests bench
	.venv/bin/ruff format --check backend tests bench

typecheck: $(STAMP)
	.venv/bin/mypy

test-py: $(STAMP)
	$(PY) -m pytest -q tests --ignore=tests/e2e

test: lint typecheck test-py test-frontend

bench: $(STAMP)
	$(PY) bench/run.py
	$(MAKE) --no-print-directory bench-ui

clean:
	rm -rf .venv node_modules frontend/dist results

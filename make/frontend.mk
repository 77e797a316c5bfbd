# Frontend targets; the root Makefile includes this file (`include make/frontend.mk`).
# Needs $(PY) and $(STAMP) from the root Makefile.
FRONTEND_SRC := $(shell find frontend/src frontend/index.html frontend/scripts -type f 2>/dev/null) \
                vite.config.ts tsconfig.json package.json package-lock.json

.PHONY: frontend test-frontend test-e2e run-web gen-api bench-ui

node_modules/.package-lock.json: package.json package-lock.json
	npm ci --no-audit --no-fund

frontend/dist/index.html: node_modules/.package-lock.json $(FRONTEND_SRC)
	npm run build

frontend: frontend/dist/index.html

# unit tests, API types check, build, and the browser tests against the real server
test-frontend: $(STAMP)
	PY=$(PY) bash scripts/e2e.sh

test-e2e: $(STAMP) frontend/dist/index.html
	PY=$(PY) bash scripts/e2e.sh --e2e-only

# regenerate frontend/src/api/schema.d.ts from the FastAPI app's OpenAPI
gen-api: $(STAMP) node_modules/.package-lock.json
	npm run gen:api

# the editor and the API on http://127.0.0.1:8000
run-web: $(STAMP) frontend/dist/index.html
	VSDYN_STATIC_DIR=$(CURDIR)/frontend/dist $(PY) -m vsdyn.api

# the live slider end to end in the Debian Chromium against the real server (part of `make bench`)
bench-ui: $(STAMP) frontend/dist/index.html
	$(PY) bench/ui.py

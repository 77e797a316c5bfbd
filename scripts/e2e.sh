#!/usr/bin/env bash
# Frontend checks: npm ci, API types up to date, build, vitest, then the end-to-end tests in the
# Debian Chromium (headless) against the real server, which the tests start themselves.
#   scripts/e2e.sh             everything
#   scripts/e2e.sh --e2e-only  only the browser tests (builds frontend/dist if it is missing)
# The browser tests never skip: without Chromium (and no way to install it) this fails.
set -euo pipefail
cd "$(dirname "$0")/.."

PY=${PY:-.venv/bin/python}
mode=all
if [[ ${1:-} == --e2e-only ]]; then mode=e2e; fi

if [[ ! -x /usr/bin/chromium ]]; then
  echo "e2e: /usr/bin/chromium is missing: installing it with apt"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update
  apt-get install -y chromium
fi
test -x /usr/bin/chromium || { echo "e2e: chromium could not be installed" >&2; exit 1; }

if [[ $mode == all ]]; then
  npm ci --no-audit --no-fund
  node frontend/scripts/gen-api.mjs --check
  npm run build
  npm run test:unit
elif [[ ! -f frontend/dist/index.html ]]; then
  [[ -d node_modules ]] || npm ci --no-audit --no-fund
  npm run build
fi

"$PY" -m pytest -p no:cacheprovider tests/e2e

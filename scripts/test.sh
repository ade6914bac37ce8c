#!/usr/bin/env bash
# npm test: set up, make sure Debian's Chromium is there, run every suite, print a summary.
# Fails when any suite fails or runs no test (pytest's exit 5 included).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
source scripts/lib.sh

export CHROMIUM_PATH="${CHROMIUM_PATH:-/usr/bin/chromium}"
CHROMIUM="$CHROMIUM_PATH"
REPORTS=test-results/junit

ensure_chromium() {
  if [[ -x $CHROMIUM ]]; then
    log "chromium: $CHROMIUM present"
    return
  fi
  local sudo=()
  if [[ $(id -u) -ne 0 ]]; then
    command -v sudo >/dev/null 2>&1 || die "$CHROMIUM is missing; install it with: apt-get install -y chromium"
    sudo=(sudo)
  fi
  log "chromium: apt-get install -y chromium"
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends chromium >/dev/null
  [[ -x $CHROMIUM ]] || die "apt-get installed chromium but $CHROMIUM is still missing"
}

results=()
# run_suite NAME REPORT CMD...: run a suite, remember its exit code and time.
run_suite() {
  local name=$1 report=$2 started rc=0
  shift 2
  log "── $name ──"
  started=$SECONDS
  "$@" || rc=$?
  results+=("$name:$rc:$report:$((SECONDS - started))")
}

setup_started=$SECONDS
bash scripts/setup.sh
ensure_chromium
log "set-up took $((SECONDS - setup_started)) s"

# a free port for the e2e server, so parallel runs on one machine do not collide
E2E_PORT="${E2E_PORT:-$(.venv/bin/python -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')}"
export E2E_PORT

mkdir -p "$REPORTS"
rm -f "$REPORTS"/*.xml

# Linters first: a lint failure fails the run like any failing test.
run_suite ruff - .venv/bin/ruff check backend bench scripts
run_suite ruff-format - .venv/bin/ruff format --check backend bench scripts
run_suite eslint - node_modules/.bin/eslint --max-warnings 0 .
run_suite pytest "$REPORTS/pytest.xml" \
  .venv/bin/pytest backend/tests --junitxml="$REPORTS/pytest.xml" -o junit_family=xunit2
# the frontend, then model/ on its own without the DOM (frontend/src/model/tsconfig.json)
run_suite typecheck - bash -c 'node_modules/.bin/tsc --noEmit -p tsconfig.json &&
  node_modules/.bin/tsc --noEmit -p frontend/src/model/tsconfig.json'
run_suite vitest "$REPORTS/vitest.xml" \
  node_modules/.bin/vitest run --config vitest.config.ts \
  --reporter=default --reporter=junit --outputFile.junit="$ROOT/$REPORTS/vitest.xml"
run_suite e2e "$REPORTS/e2e.xml" \
  node_modules/.bin/playwright test --config playwright.config.ts

.venv/bin/python scripts/test_summary.py "${results[@]}"

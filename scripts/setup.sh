#!/usr/bin/env bash
# Install whatever is missing and skip what is up to date:
#   .venv (Python 3.11, project installed editable with test extras)  keyed on pyproject.toml
#   python3-openvdb libopenvdb-tools (apt, optional: VDB export) skipped when pyopenvdb imports
#   node_modules (npm ci from package-lock.json)                       keyed on package*.json
#   frontend/dist (vite build)                                          keyed on frontend sources
# Each step writes a stamp file with the hash of its inputs inside what it built.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
source scripts/lib.sh

find_python() {
  local candidate
  for candidate in "${JETFIELD_PYTHON:-}" python3.11 python3 python; do
    [[ -n $candidate ]] || continue
    if command -v "$candidate" >/dev/null 2>&1 &&
      "$candidate" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' 2>/dev/null; then
      command -v "$candidate"
      return
    fi
  done
  die "Python 3.11 is required (set JETFIELD_PYTHON to its path)"
}

setup_python() {
  local want stamp=.venv/.jetfield-python.stamp
  want="$(hash_paths pyproject.toml scripts/setup.sh)"
  if [[ -x .venv/bin/python && -x .venv/bin/jetsolve ]] && stamp_ok "$stamp" "$want"; then
    log "python: .venv up to date"
    return
  fi
  if [[ ! -x .venv/bin/python ]]; then
    local python
    python="$(find_python)"
    log "python: creating .venv with $python"
    "$python" -m venv .venv
  fi
  # postgres: psycopg, so the store tests also run against a real PostgreSQL where one is installed.
  log "python: pip install -e '.[test,postgres]' (first time: about a minute)"
  .venv/bin/python -m pip install --disable-pip-version-check --no-input -q -e '.[test,postgres]'
  echo "$want" >"$stamp"
}

setup_node() {
  local want stamp=node_modules/.jetfield-node.stamp major
  major="$(node -p 'process.versions.node.split(".")[0]')"
  ((major >= 20)) || die "Node 20 or newer is required, found $(node --version)"
  want="$(hash_paths package.json package-lock.json)"
  if [[ -d node_modules ]] && stamp_ok "$stamp" "$want"; then
    log "node: node_modules up to date"
    return
  fi
  log "node: npm ci"
  PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund --loglevel=error
  echo "$want" >"$stamp"
}

build_frontend() {
  local want stamp=frontend/dist/.jetfield-build.stamp
  want="$(hash_paths frontend/src frontend/public frontend/build frontend/index.html vite.config.ts tsconfig.json package-lock.json shared/schema/scene.schema.json)"
  if [[ -f frontend/dist/index.html ]] && stamp_ok "$stamp" "$want"; then
    log "frontend: dist up to date"
    return
  fi
  log "frontend: vite build"
  node_modules/.bin/vite build --config vite.config.ts --logLevel warn
  echo "$want" >"$stamp"
}

# OpenVDB for VDB export/import (jetsolve/formats/vdb.py runs it under the system Python).
# Skipped when the binding already imports; never fails set-up: without it VDB is greyed out.
setup_openvdb() {
  local python=/usr/bin/python3
  if "$python" -c 'import pyopenvdb' >/dev/null 2>&1; then
    log "openvdb: pyopenvdb present in $python"
    return
  fi
  local sudo=()
  if [[ $(id -u) -ne 0 ]]; then
    if ! command -v sudo >/dev/null 2>&1 || ! sudo -n true 2>/dev/null; then
      log "openvdb: not installed and not root; VDB export stays unavailable (apt-get install python3-openvdb libopenvdb-tools)"
      return
    fi
    sudo=(sudo -n)
  fi
  if ! command -v apt-get >/dev/null 2>&1; then
    log "openvdb: no apt-get here; VDB export stays unavailable"
    return
  fi
  log "openvdb: apt-get install -y python3-openvdb libopenvdb-tools"
  if ! { DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends python3-openvdb libopenvdb-tools </dev/null >/dev/null 2>&1 ||
    { DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get update -qq </dev/null >/dev/null 2>&1 &&
      DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends python3-openvdb libopenvdb-tools </dev/null >/dev/null 2>&1; }; }; then
    log "openvdb: apt-get failed; VDB export stays unavailable"
    return
  fi
  "$python" -c 'import pyopenvdb' >/dev/null 2>&1 || log "openvdb: installed but pyopenvdb does not import; VDB export stays unavailable"
}

setup_python
setup_openvdb
setup_node
build_frontend

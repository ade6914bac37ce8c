#!/usr/bin/env bash
# Install the benchmark-only extra (pyproject.toml [bench]: PhiFlow, which bench/bench_projection.py
# uses to simulate its input fields) into the project's .venv. Not part of setup.sh or the tests:
# it is heavy and only the benchmarks need it. Runs scripts/setup.sh first if .venv is missing.
# The project's own pins (numpy, scipy) hold: pip resolves the extra against them.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
source scripts/lib.sh

if [[ ! -x .venv/bin/python ]]; then
  log "bench: no .venv yet; running scripts/setup.sh first"
  bash scripts/setup.sh
fi
if .venv/bin/python -c 'import phi, sys; sys.exit(not phi.__version__.startswith("3.4"))' >/dev/null 2>&1; then
  log "bench: phiflow $(.venv/bin/python -c 'import phi; print(phi.__version__)') already installed"
  exit 0
fi
log "bench: pip install -e '.[bench]' (PhiFlow and its dependencies)"
.venv/bin/python -m pip install --disable-pip-version-check --no-input -q -e '.[bench]'
.venv/bin/python -c 'import phi; print("[jetfield] bench: phiflow", phi.__version__, "ready")' >&2

#!/usr/bin/env bash
# npm start: set up what is missing, then serve the app (PORT overrides 8000).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
source scripts/lib.sh

bash scripts/setup.sh
export PORT="${PORT:-8000}"
log "serving http://${JETFIELD_HOST:-127.0.0.1}:$PORT (Ctrl+C stops)"
exec .venv/bin/python -m app

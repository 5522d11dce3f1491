#!/usr/bin/env bash
# Creates (or updates) the project's virtual environment from environment.lock and installs edqd into it.
# Idempotent: a second call only checks. The environment lives in $EDQD_VENV (default: .venv).
set -euo pipefail
cd "$(dirname "$0")/.."
VENV="${EDQD_VENV:-.venv}"
PY="${PYTHON:-python3.11}"
command -v "$PY" >/dev/null 2>&1 || PY=python3
if [ ! -x "$VENV/bin/python" ]; then
  "$PY" -m venv "$VENV"
fi
"$VENV/bin/python" - <<'PYEOF'
import sys
if sys.version_info[:2] != (3, 11):
    sys.exit(f"edqd needs Python 3.11 (environment.lock is compiled for it), got {sys.version.split()[0]}")
PYEOF
"$VENV/bin/python" -m pip install --quiet --disable-pip-version-check --require-hashes -r environment.lock
"$VENV/bin/python" -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .

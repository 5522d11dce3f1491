#!/usr/bin/env bash
# The test command of the README: sets up the environment if needed, then lint and the whole test suite
# (unit, property and workflow tests, including the smoke workflow end to end).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
VENV="${EDQD_VENV:-.venv}"
export PATH="$PWD/$VENV/bin:$PATH"
ruff check .
python -m pytest -q

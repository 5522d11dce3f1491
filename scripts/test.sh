#!/usr/bin/env bash
# Runs the test suite (the README's test command calls this after setting up .venv).
set -euo pipefail
cd "$(dirname "$0")/.."
export NUMBA_CACHE_DIR="${NUMBA_CACHE_DIR:-$PWD/.numba_cache}"
ruff check .
python -m pytest -q

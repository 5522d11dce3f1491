#!/usr/bin/env bash
# The test command of the README: sets up the environment if needed, then lint and the whole test suite
# (unit, property and workflow tests, including the smoke workflow end to end and its report in Chromium).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
# the report's browser test needs Chromium: as root with apt-get and no chromium on the PATH, this installs Debian's
# `chromium` package (install-browser.sh says so first); otherwise that test is skipped and says how to run it
bash scripts/install-browser.sh || echo "test.sh: the report's browser test will be skipped (CI=true: it fails)" >&2
VENV="${EDQD_VENV:-.venv}"
export PATH="$PWD/$VENV/bin:$PATH"
ruff check .
# two workers (EDQD_TEST_WORKERS): the smoke run and the tests that read it on one, the other modules beside them,
# in the order tests/conftest.py gives them (--no-loadscope-reorder: xdist would sort the groups by size)
python -m pytest -q -n "${EDQD_TEST_WORKERS:-2}" --dist loadgroup --no-loadscope-reorder

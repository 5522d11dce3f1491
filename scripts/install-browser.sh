#!/usr/bin/env bash
# Installs Debian's Chromium for the test that opens the workflow's report in a real browser
# (tests/workflow/test_report_browser.py). Does nothing when a chromium is already on PATH; needs root and apt-get
# otherwise, and says so when it cannot (the test then skips, or fails under CI=true).
set -euo pipefail
if command -v chromium >/dev/null 2>&1 || command -v chromium-browser >/dev/null 2>&1; then
  exit 0
fi
if [ "$(id -u)" != 0 ] || ! command -v apt-get >/dev/null 2>&1; then
  echo "install-browser: no chromium on PATH, and this is not root with apt-get: install Debian's 'chromium'" \
       "package (or set EDQD_CHROMIUM to a Chromium binary) to run the report's browser test" >&2
  exit 1
fi
echo "install-browser: no chromium on the PATH: installing the system package 'chromium' with apt-get" \
     "(apt-get update, then apt-get install chromium; as root, once, about a minute) for the report's browser test" >&2
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends chromium >/dev/null
command -v chromium >/dev/null

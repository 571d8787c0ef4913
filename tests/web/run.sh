#!/usr/bin/env bash
# Browser tests of the result page: tests/web/run.sh [PATH/TO/qcard]
# Installs the pinned npm packages when missing or stale (tests/web: playwright-core;
# web/: Plotly.js, which qcard serves), then runs node's test runner. The tests
# drive Debian's chromium (/usr/bin/chromium, or $CHROMIUM; never a downloaded
# browser) against a qcard they start on 127.0.0.1 (port 0) with a temporary
# database. Screenshots go to tests/artifacts/web/.
set -euo pipefail
. "$(dirname "$0")/../node-suite.sh"
suite_qcard "${1:-}"
export CHROMIUM="${CHROMIUM:-/usr/bin/chromium}"
if [ ! -x "$CHROMIUM" ]; then
  echo "run.sh: $CHROMIUM is missing (scripts/deps.sh test installs Debian's chromium)" >&2
  exit 2
fi
suite_npm "$root/web"
suite_npm "$here"
mkdir -p "$root/tests/artifacts/web"
cd "$here"
suite_run "$here"/*.test.mjs

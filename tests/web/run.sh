#!/usr/bin/env bash
# Browser tests of the result page: tests/web/run.sh [PATH/TO/qcard]
# Installs the pinned npm packages when missing (tests/web: playwright-core;
# web/: Plotly.js, which qcard serves), then runs node's test runner. The tests
# drive Debian's chromium (/usr/bin/chromium, or $CHROMIUM; never a downloaded
# browser) against a qcard they start on 127.0.0.1 (port 0) with a temporary
# database. Screenshots go to tests/artifacts/web/.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
qcard="${1:-$root/build/qcard}"
case "$qcard" in /*) ;; *) qcard="$PWD/$qcard" ;; esac
if [ ! -x "$qcard" ]; then
  echo "run.sh: $qcard is not an executable (build first)" >&2
  exit 2
fi
export CHROMIUM="${CHROMIUM:-/usr/bin/chromium}"
if [ ! -x "$CHROMIUM" ]; then
  echo "run.sh: $CHROMIUM is missing (scripts/deps.sh test installs Debian's chromium)" >&2
  exit 2
fi
if [ ! -d "$root/web/node_modules" ]; then
  (cd "$root/web" && npm ci --no-audit --no-fund --loglevel=error)
fi
cd "$here"
if [ ! -d node_modules ]; then
  npm ci --no-audit --no-fund --loglevel=error
fi
mkdir -p "$root/tests/artifacts/web"
export QCARD_BIN="$qcard" QCAR_ROOT="$root"
exec node --test --test-concurrency=1 --test-reporter=spec "$here"/*.test.mjs

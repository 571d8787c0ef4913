#!/usr/bin/env bash
# API tests against the real daemon: tests/api/run.sh [PATH/TO/qcard]
# Installs the pinned npm packages (package-lock.json) when node_modules is
# missing, then runs node's test runner. Every daemon the tests start listens
# on 127.0.0.1 (port 0) with a temporary database.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
qcard="${1:-$root/build/qcard}"
case "$qcard" in /*) ;; *) qcard="$PWD/$qcard" ;; esac
if [ ! -x "$qcard" ]; then
  echo "run.sh: $qcard is not an executable (build first)" >&2
  exit 2
fi
cd "$here"
if [ ! -d node_modules ]; then
  npm ci --no-audit --no-fund --loglevel=error
fi
export QCARD_BIN="$qcard" QCAR_ROOT="$root"
exec node --test --test-concurrency=1 --test-reporter=spec "$here"/*.test.mjs

#!/usr/bin/env bash
# Crash test: tests/crash/run.sh [PATH/TO/qcard] (qcar is taken from the same
# folder). Needs the sqlite3 command-line shell.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
qcard="${1:-$root/build/qcard}"
case "$qcard" in /*) ;; *) qcard="$PWD/$qcard" ;; esac
[ -x "$qcard" ] || { echo "run.sh: $qcard is not an executable (build first)" >&2; exit 2; }
if [ ! -d "$root/tests/api/node_modules" ]; then
  (cd "$root/tests/api" && npm ci --no-audit --no-fund --loglevel=error)
fi
export QCARD_BIN="$qcard" QCAR_ROOT="$root"
exec node --test --test-concurrency=1 --test-reporter=spec "$here"/crash.test.mjs

#!/usr/bin/env bash
# The concurrency tests under ThreadSanitizer: tests/tsan/run.sh [BUILD_DIR]
# (a clang QCAR_SANITIZER=thread build, default build-tsan). Runs the store's
# contract suite (its concurrent claims from four connections; on SQLite, and
# on PostgreSQL too when QCAR_TEST_PG_URL is set) and the pipeline's
# thread-pool tests under ctest, then
# tsan.test.mjs: the TSan-built daemon with 2 workers, 2 compute threads and
# 2 HTTP threads under concurrent polling, cancels, deletes, an evaluate,
# a SIGTERM mid-job and a restart. Any TSan report fails the run.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
build="${1:-$root/build-tsan}"
case "$build" in /*) ;; *) build="$PWD/$build" ;; esac
export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 history_size=4"
(cd "$build" && ctest --output-on-failure -R '^(store\.test_store|core\.test_pipeline)$')
if [ ! -d "$root/tests/api/node_modules" ]; then
  (cd "$root/tests/api" && npm ci --no-audit --no-fund --loglevel=error)
fi
# The daemon keeps running after a report (so that every race of a run is
# listed) and exits 66 at the end; the test checks the exit code and stderr.
export TSAN_OPTIONS="halt_on_error=0 exitcode=66 second_deadlock_stack=1 history_size=4"
export QCARD_BIN="$build/qcard" QCAR_ROOT="$root"
exec node --test --test-concurrency=1 --test-reporter=spec "$here"/tsan.test.mjs

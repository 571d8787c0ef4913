#!/usr/bin/env bash
# The whole test suite: installs what is missing, builds the plain and the
# ASan+UBSan variants, runs the C tests (ctest) on both, then the API and
# browser tests against the real daemon.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh build test

echo "== build (RelWithDebInfo)"
scripts/build.sh build
echo "== ctest"
(cd build && ctest --output-on-failure -j2)

echo "== build (ASan + UBSan + LSan)"
scripts/build.sh build-asan -DQCAR_SANITIZER=address
echo "== ctest under ASan + UBSan"
(cd build-asan && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 ctest --output-on-failure -j2)
echo "== API tests"
tests/api/run.sh build/qcard

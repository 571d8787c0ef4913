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
echo "== browser tests"; tests/web/run.sh build/qcard

# ---- hardening (issue 6): sanitizers, hostile input, crashes, load, fuzzing
t0=$SECONDS
lap() { echo "   ($(( SECONDS - t0 )) s)"; t0=$SECONDS; }
asan_env=(ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1)
echo "== API, access and storage-fault tests against the ASan + UBSan daemon"
env "${asan_env[@]}" tests/api/run.sh build-asan/qcard; lap
echo "== hostile requests against the ASan + UBSan daemon"
env "${asan_env[@]}" tests/hostile/run.sh build-asan/qcard; lap
echo "== crash test: SIGKILL at random moments and inside commits"
tests/crash/run.sh build/qcard; lap
echo "== load: wrk 30 s x 64 connections while 2 jobs run, then a submission flood"
tests/load/load.sh build/qcard 30 64; lap
echo "== TSan build (clang) and the concurrency tests under TSan"
CC=clang cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DQCAR_SANITIZER=thread >/dev/null
cmake --build build-tsan -j"$(nproc)" --target qcard test_store test_pipeline
tests/tsan/run.sh build-tsan; lap
echo "== fuzz build (clang libFuzzer + ASan + UBSan), regressions, 60 s per target"
CC=clang cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DQCAR_SANITIZER=fuzzer >/dev/null
cmake --build build-fuzz -j"$(nproc)" --target fuzz_jobspec fuzz_route
(cd build-fuzz && ctest --output-on-failure -R '^fuzz\.')
tests/fuzz/run.sh build-fuzz 60; lap
echo "== PostgreSQL tests: a throwaway cluster, 3 instances on one database, the API suite on it"
tests/pg/run.sh build/qcard; lap
echo "== container: docker/Dockerfile built with podman on a debootstrapped debian:12-slim, run, SIGTERM, resume"
tests/container/run.sh; lap

#!/usr/bin/env bash
# Short libFuzzer runs of both targets, side by side (one core each):
#   tests/fuzz/run.sh [BUILD_DIR (a QCAR_SANITIZER=fuzzer build)] [SECONDS]
# Seeds: tests/fixtures/jobs/* (jobspec), tests/fuzz/seeds/route (route), and
# the regression inputs. A crash, leak or broken oracle fails the run; the
# input is copied to tests/artifacts/fuzz/ and belongs in
# tests/fuzz/regress/<target>/ once fixed (ctest replays that folder in
# every build). Prints the executions reached by each target.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
build="${1:-$root/build-fuzz}"
secs="${2:-60}"
case "$build" in /*) ;; *) build="$PWD/$build" ;; esac
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$root/tests/artifacts/fuzz"

run() { # target max_len seed-folders...
  local t=$1 max=$2
  shift 2
  mkdir -p "$work/$t/corpus"
  # -rss_limit_mb: a single input may not take more than 2 GB (the job
  # limits allow large profiles); -timeout: 10 s for one input.
  "$build/fuzz_$t" -max_total_time="$secs" -max_len="$max" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$root/tests/artifacts/fuzz/$t-" \
    ${dict:+-dict="$dict"} "$work/$t/corpus" "$@" >"$work/$t.log" 2>&1
}
dict="$here/jobspec.dict" run jobspec 65536 "$root/tests/fixtures/jobs/valid" \
  "$root/tests/fixtures/jobs/invalid" "$here/regress/jobspec" & p1=$!
dict="" run route 4096 "$here/seeds/route" "$here/regress/route" & p2=$!
rc=0
wait $p1 || rc=1
wait $p2 || rc=1
for t in jobspec route; do
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/$t.log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$work/$t.log" | tail -1 || true)
  echo "fuzz_$t: ${execs:-?} executions in ${secs} s (${cov:-cov: ?}, corpus $(ls "$work/$t/corpus" | wc -l) inputs)"
  if grep -qE 'ERROR: (libFuzzer|AddressSanitizer|LeakSanitizer)|runtime error:|oracle failed' "$work/$t.log"; then
    echo "fuzz_$t FAILED:" >&2
    grep -E -A30 'ERROR:|runtime error:|oracle failed' "$work/$t.log" | head -60 >&2
    rc=1
  fi
done
exit $rc

#!/usr/bin/env bash
# Load check (a benchmark with a pass/fail on errors), all on 127.0.0.1:
#   tests/load/load.sh [PATH/TO/qcard] [SECONDS (30)] [CONNECTIONS (64)]
# 1. qcard --workers 2 --max-queue 16; two long jobs run on both workers.
# 2. wrk -t2 -cCONNECTIONS -dSECONDS over the status of both jobs and three
#    list queries: zero non-2xx/3xx answers and zero socket errors, both jobs
#    still running and /api/v1/health 200 afterwards. Prints requests/s, p99.
# 3. A submission flood (120 POSTs, 8 at a time) past --max-queue: every
#    answer is 202, or 429/503 with Retry-After; the queue never holds more
#    than --max-queue jobs; the daemon stays healthy and exits 0 on SIGTERM.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
qcard="${1:-$root/build/qcard}"
secs="${2:-30}"
conns="${3:-64}"
maxq=16
command -v wrk >/dev/null || { echo "load.sh: wrk is missing (scripts/deps.sh test)" >&2; exit 2; }
tmp="$(mktemp -d)"
pid=""
cleanup() {
  if [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null; then kill -KILL "$pid" 2>/dev/null || true; fi
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "load.sh: FAIL: $*" >&2; tail -20 "$tmp/err" >&2 || true; exit 1; }

"$qcard" --listen 127.0.0.1:0 --db "$tmp/load.db" --workers 2 --threads 2 --max-queue "$maxq" \
  --schema-dir "$root/schema" --web "$root/web" >"$tmp/out" 2>"$tmp/err" &
pid=$!
for _ in $(seq 100); do grep -q listening "$tmp/out" && break; sleep 0.1; done
base="$(sed -n 's/.*listening on //p' "$tmp/out")"
[ -n "$base" ] || fail "qcard did not start"

long='{"name": "load", "road": {"duration": 5}, "robust": {"budget": 6000000}, "deterministic": {"budget": 2000000}}'
ids=()
for _ in 1 2; do
  id=$(curl -s -X POST "$base/api/v1/jobs" -H 'Content-Type: application/json' -d "$long" |
    grep -o '"id":"[0-9a-f]*"' | head -1 | cut -d'"' -f4)
  [ -n "$id" ] || fail "could not submit a long job"
  ids+=("$id")
done
running() { curl -s "$base/api/v1/jobs?status=running" | grep -o '"status":"running"' | wc -l; }
for _ in $(seq 50); do [ "$(running)" = 2 ] && break; sleep 0.1; done
[ "$(running)" = 2 ] || fail "the two long jobs are not running"

echo "== wrk -t2 -c$conns -d${secs}s: GET status of 2 jobs and 3 list queries, while 2 jobs run"
wrk -t2 -c"$conns" -d"${secs}s" --timeout 5s --latency -s "$here/paths.lua" "$base" -- \
  "/api/v1/jobs/${ids[0]}" "/api/v1/jobs/${ids[1]}" "/api/v1/jobs" "/api/v1/jobs?limit=10" \
  "/api/v1/jobs?status=running" | tee "$tmp/wrk"
rps=$(sed -n 's/^Requests\/sec: *//p' "$tmp/wrk")
p99=$(awk '$1 == "99%" {print $2}' "$tmp/wrk")
non2xx=$(sed -n 's/.*Non-2xx or 3xx responses: *//p' "$tmp/wrk")
sockerr=$(sed -n 's/.*Socket errors: *//p' "$tmp/wrk")
echo "load: ${rps} requests/s, p99 ${p99}, non-2xx/3xx ${non2xx:-0}, socket errors: ${sockerr:-none}"
[ -z "$non2xx" ] || fail "$non2xx answers were not 2xx/3xx"
[ -z "$sockerr" ] || fail "socket errors: $sockerr"
[ "$(running)" = 2 ] || fail "the long jobs stopped running during the load"
[ "$(curl -s -o /dev/null -w '%{http_code}' "$base/api/v1/health")" = 200 ] || fail "unhealthy after wrk"

echo "(${SECONDS} s so far)"
echo "== submission flood: 120 POSTs, 8 at a time, --max-queue $maxq"
small='{"problem": "zdt1", "robust": {"budget": 4000}}'
seq 120 | xargs -P 8 -I{} curl -s -o /dev/null -w "%{time_total}\n" -D "$tmp/h.{}" -X POST "$base/api/v1/jobs" \
  -H "Content-Type: application/json" -d "$small" >"$tmp/times"
sort -n "$tmp/times" | awk '{a[NR]=$1} END {printf "flood latency: median %.3f s, max %.3f s\n", a[int(NR/2)+1], a[NR]}'
# One awk over every answer's headers (the long jobs keep both cores busy, so
# a process per file would take seconds): status codes, and Retry-After.
read -r accepted refused other noretry < <(awk '
  FNR == 1 { code = $2; files++; if (code == 202) a++; else if (code == 429 || code == 503) { r++; need[FILENAME] = 1 } else o++ }
  tolower($1) == "retry-after:" && $2 ~ /^[0-9]/ { delete need[FILENAME] }
  END { n = 0; for (f in need) n++; print a + 0, r + 0, o + 0 + (120 - files), n }' "$tmp"/h.*)
[ "$other" = 0 ] || fail "$other submissions answered neither 202 nor 429/503"
[ "$noretry" = 0 ] || fail "$noretry refusals without Retry-After"
queued=$(curl -s "$base/api/v1/jobs?status=queued&limit=500" | grep -o '"status":"queued"' | wc -l)
echo "flood: $accepted accepted (202), $refused refused (429/503 with Retry-After), $queued queued (cap $maxq)"
[ "$accepted" -le "$maxq" ] || fail "more jobs accepted than --max-queue"
[ "$queued" -le "$maxq" ] || fail "the queue grew past --max-queue"
[ "$refused" -gt 0 ] || fail "the flood was never refused"
[ "$(curl -s -o /dev/null -w '%{http_code}' "$base/api/v1/health")" = 200 ] || fail "unhealthy after the flood"
echo "(${SECONDS} s so far)"
kill -TERM "$pid"
rc=0
wait "$pid" || rc=$?
pid=""
[ "$rc" = 0 ] || fail "qcard exited $rc after SIGTERM"
echo "load: ok (${SECONDS} s)"

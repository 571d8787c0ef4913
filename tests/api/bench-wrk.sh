#!/usr/bin/env bash
# Benchmark (not a test): requests per second and latency of
# GET /api/v1/jobs/{id} with wrk on loopback while two jobs run.
#   tests/api/bench-wrk.sh [build/qcard] [seconds]
# Starts its own qcard on 127.0.0.1 (free port, temporary database,
# --workers 2), submits two long jobs, runs one bounded wrk, stops qcard.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
qcard="${1:-$root/build/qcard}"
secs="${2:-10}"
command -v wrk >/dev/null || { echo "bench-wrk.sh: wrk is missing (scripts/deps.sh test)" >&2; exit 2; }
tmp="$(mktemp -d)"
trap 'kill -TERM "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; rm -rf "$tmp"' EXIT
"$qcard" --listen 127.0.0.1:0 --db "$tmp/bench.db" --workers 2 --schema-dir "$root/schema" \
  --web "$root/web" >"$tmp/out" 2>"$tmp/err" &
pid=$!
for _ in $(seq 50); do grep -q listening "$tmp/out" && break; sleep 0.1; done
base="$(sed -n 's/.*listening on //p' "$tmp/out")"
job='{"robust": {"budget": 4000000}, "deterministic": {"budget": 2000000}}'
for _ in 1 2; do
  curl -s -X POST "$base/api/v1/jobs" -H 'Content-Type: application/json' -d "$job" >/dev/null
done
id="$(curl -s "$base/api/v1/jobs?limit=1" | grep -o '"id":"[0-9a-f]*"' | head -1 | cut -d'"' -f4)"
sleep 1
echo "running jobs: $(curl -s "$base/api/v1/jobs?status=running" | grep -o '"status":"running"' | wc -l)"
wrk -t2 -c16 -d"${secs}s" --latency "$base/api/v1/jobs/$id"
echo "running jobs after: $(curl -s "$base/api/v1/jobs?status=running" | grep -o '"status":"running"' | wc -l)"
curl -s "$base/metrics" | grep '^qcar_simulations_per_second'

#!/usr/bin/env bash
# Throughput with 1, 2 and 3 instances and the claim latency on a throwaway
# cluster: tests/pg/bench.sh [PATH/TO/qcard] [JOBS] (QCAR_BENCH_MEDIUM=N: also
# N jobs of about 0.5 s of CPU each). Prints one line per
# instance count, then pgbench's latency of the claim transaction alone
# (BEGIN; UPDATE ... FOR UPDATE SKIP LOCKED ... RETURNING; INSERT event;
# COMMIT) with 1, 2 and 3 concurrent claimers on 50000 queued rows.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
qcard="${1:-$root/build/qcard}"
case "$qcard" in /*) ;; *) qcard="$PWD/$qcard" ;; esac
jobs=${2:-60}
bin=${PG_BIN:-/usr/lib/postgresql/15/bin}
dir="$(mktemp -d "${TMPDIR:-/tmp}/qcar-pgbench-XXXXXX")"
trap '"$here/cluster.sh" stop "$dir"; rm -rf "$dir"' EXIT
url="$("$here/cluster.sh" start "$dir")"
export QCARD_BIN="$qcard" QCAR_ROOT="$root" QCAR_API_DB_URL="$url" QCAR_CREATEDB="$bin/createdb"
(cd "$root/tests/api" && node "$here/bench.mjs" "$jobs")
[ -z "${QCAR_BENCH_MEDIUM:-}" ] || (cd "$root/tests/api" && QCAR_BENCH_JOB=medium node "$here/bench.mjs" "$QCAR_BENCH_MEDIUM")

# The claim alone. A qcard start migrates a fresh database; then queue rows.
cdb="${url/\/qcar\?//qcar_claim?}"
"$bin/createdb" --maintenance-db="$url" qcar_claim
out=$("$qcard" --db "$cdb" --listen 127.0.0.1:0 --workers 1 --log-level error & pid=$!; sleep 1; kill $pid; wait $pid || true)
"$bin/psql" -XAq "$cdb" -c "INSERT INTO jobs (id, name, status, request, spec, created_at, updated_at)
  SELECT lpad(to_hex(g), 32, '0'), '', 'queued', '{}', '{}', g, g FROM generate_series(1, 50000) g"
cat >"$dir/claim.sql" <<'SQL'
\set token random(1, 9000000000000000000)
BEGIN;
UPDATE jobs SET status = 'running', attempts = attempts + 1, lease_owner = 'bench/w0', lease_token = :token, lease_until = qcd_now_ms() + 30000, heartbeat_at = qcd_now_ms(), started_at = coalesce(started_at, qcd_now_ms()), updated_at = qcd_now_ms(), row_version = row_version + 1, instance = 'bench' WHERE id = (SELECT id FROM jobs WHERE status = 'queued' ORDER BY created_at, id LIMIT 1 FOR UPDATE SKIP LOCKED) RETURNING id AS claimed, request, attempts, run_seconds, cancel_requested \gset
INSERT INTO events (job_id, at, kind, detail) VALUES (:claimed, qcd_now_ms(), 'claimed', 'bench');
COMMIT;
SQL
for c in 1 2 3; do
  echo "claim transaction, $c concurrent claimer(s):"
  "$bin/pgbench" -n -M extended -f "$dir/claim.sql" -c "$c" -j "$c" -T 5 "$cdb" 2>/dev/null | grep -E 'latency average|tps'
done

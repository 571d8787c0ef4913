#!/usr/bin/env bash
# The API contract as API teams check it in CI: tests/contract/run.sh [PATH/TO/qcard]
#  1. schema/openapi.yaml through Redocly CLI (recommended rules) and Spectral
#     (spectral:oas): any error fails;
#  2. a client generated from it (openapi-typescript -> api.d.ts, typed calls
#     through openapi-fetch) compiled by tsc and run against a real qcard on a
#     loopback port with a temporary database.
# The npm packages are pinned (package-lock.json) and installed when missing.
set -euo pipefail
. "$(dirname "$0")/../node-suite.sh"
suite_qcard "${1:-}"
suite_npm "$here"
cd "$here"
doc="$root/schema/openapi.yaml"
export NO_UPDATE_NOTIFIER=1 REDOCLY_TELEMETRY=off REDOCLY_SUPPRESS_UPDATE_NOTICE=true
echo "-- redocly lint (recommended)"
npx --no-install redocly lint --format=stylish "$doc"
echo "-- spectral lint (spectral:oas)"
npx --no-install spectral lint --fail-severity=error -r "$here/.spectral.yaml" "$doc"
echo "-- a generated client, compiled and run against qcard"
rm -rf out
npx --no-install openapi-typescript "$doc" --default-non-nullable false -o api.d.ts
npx --no-install tsc -p .
work="$(mktemp -d)"
"$qcard" --listen 127.0.0.1:0 --db "$work/qcar.db" --web "$root/web" >"$work/out" 2>"$work/err" &
pid=$!
trap 'kill $pid 2>/dev/null || true; wait $pid 2>/dev/null || true; rm -rf "$work"' EXIT
for _ in $(seq 100); do grep -q 'listening on' "$work/out" && break; sleep 0.1; done
base="$(grep -o 'http://[^ ]*' "$work/out" | head -1)"
[ -n "$base" ] || { echo "contract: qcard did not start: $(cat "$work/err")" >&2; exit 1; }
node out/client.js "$base"
echo "contract: 3 passed, 0 failed"

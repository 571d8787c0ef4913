#!/usr/bin/env bash
# Browser tests of the result page: tests/web/run.sh [PATH/TO/qcard]
# Installs the pinned npm packages when missing or stale (tests/web: playwright-core;
# web/: Plotly.js, which qcard serves), then runs node's test runner. The tests
# drive Debian's chromium (/usr/bin/chromium, or $CHROMIUM; never a downloaded
# browser) against a qcard they start on 127.0.0.1 (port 0) with a temporary
# database. Screenshots go to tests/artifacts/web/.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
qcard="${1:-$root/build/qcard}"
case "$qcard" in /*) ;; *) qcard="$PWD/$qcard" ;; esac
if [ ! -x "$qcard" ]; then
  echo "run.sh: $qcard is not an executable (build first)" >&2
  exit 2
fi
export CHROMIUM="${CHROMIUM:-/usr/bin/chromium}"
if [ ! -x "$CHROMIUM" ]; then
  echo "run.sh: $CHROMIUM is missing (scripts/deps.sh test installs Debian's chromium)" >&2
  exit 2
fi
# npm ci when node_modules is missing or does not hold the pinned versions
# (a checkout from before a dependency changed).
current() {
  (cd "$1" && node -e '
    const p = require("./package.json");
    for (const [n, v] of Object.entries({ ...p.dependencies, ...p.devDependencies })) {
      try { if (require(`./node_modules/${n}/package.json`).version !== v) process.exit(1); } catch { process.exit(1); }
    }')
}
for d in "$root/web" "$here"; do
  if ! current "$d"; then
    (cd "$d" && npm ci --no-audit --no-fund --loglevel=error)
  fi
done
cd "$here"
mkdir -p "$root/tests/artifacts/web"
export QCARD_BIN="$qcard" QCAR_ROOT="$root"
exec node --test --test-concurrency=1 --test-reporter=spec "$here"/*.test.mjs

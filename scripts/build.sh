#!/usr/bin/env bash
# Configure and build one of the CMake presets (CMakePresets.json): default
# (build/), asan (build-asan/), tsan (build-tsan/), fuzz (build-fuzz/).
#   scripts/build.sh [PRESET] [extra cmake -D options]
# Installs web/'s npm packages first when they are missing (the page's
# plotting library, which qcard serves).
set -euo pipefail
cd "$(dirname "$0")/.."
preset=${1:-default}
shift || true
case "$preset" in build) preset=default ;; build-*) preset=${preset#build-} ;; esac
if [ -f web/package.json ] && [ ! -d web/node_modules ]; then
  (cd web && npm ci --no-audit --no-fund --loglevel=error)
fi
cmake --preset "$preset" "$@" >/dev/null
cmake --build --preset "$preset" -j"$(nproc)"

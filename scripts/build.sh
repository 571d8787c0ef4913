#!/usr/bin/env bash
# Configure and build into DIR (default build/). Extra arguments go to cmake.
# QCAR_TARGETS="qcard qcar" builds only those targets (docker/Dockerfile does).
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:-build}
shift || true
if [ -f web/package.json ] && [ ! -d web/node_modules ]; then
  (cd web && npm ci --no-audit --no-fund --loglevel=error)
fi
cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo "$@" >/dev/null
# shellcheck disable=SC2086 # a list of target names
cmake --build "$dir" -j"$(nproc)" ${QCAR_TARGETS:+--target $QCAR_TARGETS}

#!/usr/bin/env bash
# API tests against the real daemon: tests/api/run.sh [PATH/TO/qcard]
# Installs the pinned npm packages (package-lock.json) when node_modules is
# missing, then runs node's test runner. Every daemon the tests start listens
# on 127.0.0.1 (port 0) with a temporary database.
set -euo pipefail
. "$(dirname "$0")/../node-suite.sh"
suite_qcard "${1:-}"
suite_npm "$here"
cd "$here"
suite_run "$here"/*.test.mjs

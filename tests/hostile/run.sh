#!/usr/bin/env bash
# The hostile-request catalogue against the real daemon:
#   tests/hostile/run.sh [PATH/TO/qcard]
# Uses the API tests' helpers and npm packages (tests/api).
set -euo pipefail
. "$(dirname "$0")/../node-suite.sh"
suite_qcard "${1:-}"
suite_npm "$root/tests/api"
suite_run "$here"/hostile.test.mjs

#!/usr/bin/env bash
# Crash test: tests/crash/run.sh [PATH/TO/qcard] (qcar is taken from the same
# folder). Needs the sqlite3 command-line shell.
set -euo pipefail
. "$(dirname "$0")/../node-suite.sh"
suite_qcard "${1:-}"
suite_npm "$root/tests/api"
suite_run "$here"/crash.test.mjs

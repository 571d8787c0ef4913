# node-suite.sh - what every node test runner (tests/*/run.sh) shares.
# Source it from a runner, then:
#   suite_qcard "${1:-}"        resolve and check the qcard binary ($qcard)
#   suite_npm DIR               npm ci in DIR when its node_modules is missing
#                               or holds other versions than package.json pins
#   suite_run FILE...           run node's test runner on FILE... with
#                               QCARD_BIN and QCAR_ROOT set (replaces the shell)
# $root is the repository, $here the runner's folder.
here="$(cd "$(dirname "${BASH_SOURCE[1]}")" && pwd)"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

suite_qcard() {
  qcard="${1:-$root/build/qcard}"
  case "$qcard" in /*) ;; *) qcard="$PWD/$qcard" ;; esac
  if [ ! -x "$qcard" ]; then
    echo "$(basename "$here")/run.sh: $qcard is not an executable (build first)" >&2
    exit 2
  fi
}

# npm ci when node_modules is missing or does not hold the pinned versions
# (a checkout from before a dependency changed).
suite_npm() {
  if ! (cd "$1" && node -e '
    const p = require("./package.json");
    for (const [n, v] of Object.entries({ ...p.dependencies, ...p.devDependencies })) {
      try { if (require(`./node_modules/${n}/package.json`).version !== v) process.exit(1); }
      catch { process.exit(1); }
    }' 2>/dev/null); then
    (cd "$1" && npm ci --no-audit --no-fund --loglevel=error)
  fi
}

suite_run() {
  export QCARD_BIN="$qcard" QCAR_ROOT="$root"
  exec node --test --test-concurrency=1 --test-reporter=spec "$@"
}

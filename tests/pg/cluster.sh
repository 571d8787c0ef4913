#!/usr/bin/env bash
# tests/pg/cluster.sh - a throwaway PostgreSQL 15 cluster for the tests.
#   cluster.sh start DIR   initdb in DIR/data (trust auth, user qcar, C locale),
#                          start it on a free port with its unix socket in DIR and
#                          no TCP listener; prints the URI of database "qcar".
#   cluster.sh restart DIR   stop (fast) and start again
#   cluster.sh down DIR / up DIR / stop DIR
# The server refuses to run as root: as root it runs as the postgres user (the
# Debian postgresql package creates it) and DIR is handed to that user.
set -euo pipefail
bin=${PG_BIN:-/usr/lib/postgresql/15/bin}
cmd=$1
dir=$2
as_pg() {
  if [ "$(id -u)" -eq 0 ]; then runuser -u postgres -- "$@"; else "$@"; fi
}
port_of() { cat "$dir/port"; }
case "$cmd" in
  start)
    [ -x "$bin/initdb" ] || { echo "cluster.sh: $bin/initdb missing (apt-get install postgresql)" >&2; exit 2; }
    mkdir -p "$dir"
    [ "$(id -u)" -eq 0 ] && chown postgres "$dir" && chmod 755 "$dir"
    as_pg "$bin/initdb" -D "$dir/data" -U qcar -A trust --no-locale -E UTF8 --no-sync >"$dir/initdb.log" 2>&1 \
      || { cat "$dir/initdb.log" >&2; exit 1; }
    # A free port (the socket lives in DIR, but the port names it).
    port=$(node -e 'const s = require("net").createServer(); s.listen(0, "127.0.0.1", () => { console.log(s.address().port); s.close(); })')
    echo "$port" >"$dir/port"
    cat >>"$dir/data/postgresql.conf" <<CONF
listen_addresses = ''
unix_socket_directories = '$dir'
port = $port
max_connections = 200
fsync = off
synchronous_commit = on
shared_buffers = 32MB
log_min_messages = warning
CONF
    as_pg "$bin/pg_ctl" -D "$dir/data" -l "$dir/server.log" -w -t 30 start >/dev/null
    as_pg "$bin/createdb" -h "$dir" -p "$port" -U qcar qcar
    echo "postgresql:///qcar?host=$dir&port=$port&user=qcar"
    ;;
  restart)
    as_pg "$bin/pg_ctl" -D "$dir/data" -l "$dir/server.log" -w -t 30 -m fast restart >/dev/null
    ;;
  down)
    as_pg "$bin/pg_ctl" -D "$dir/data" -w -t 30 -m fast stop >/dev/null
    ;;
  up)
    as_pg "$bin/pg_ctl" -D "$dir/data" -l "$dir/server.log" -w -t 30 start >/dev/null
    ;;
  stop)
    as_pg "$bin/pg_ctl" -D "$dir/data" -w -t 30 -m fast stop >/dev/null 2>&1 || true
    ;;
  *) echo "usage: cluster.sh start|restart|down|up|stop DIR" >&2; exit 2 ;;
esac

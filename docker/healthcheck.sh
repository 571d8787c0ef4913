#!/bin/sh
# qcard-healthcheck: the HEALTHCHECK of docker/Dockerfile. GET /api/v1/health on
# the address qcard listens on, read from QCARD_LISTEN as qcard reads it
# (HOST:PORT or [V6]:PORT, default 127.0.0.1:8080); a wildcard host (0.0.0.0,
# [::] or none) is asked on loopback. Exit 0 healthy, 1 not.
listen=${QCARD_LISTEN:-127.0.0.1:8080}
port=${listen##*:}
host=${listen%:*}
case $host in
  '' | 0.0.0.0) host=127.0.0.1 ;;
  '[::]' | '[]') host='[::1]' ;;
esac
case $port in
  '' | *[!0-9]* | 0)
    echo "qcard-healthcheck: cannot tell the port from QCARD_LISTEN=$listen" >&2
    exit 1 ;;
esac
curl -fsS --max-time 4 -o /dev/null "http://$host:$port/api/v1/health" || exit 1

# docker compose -f docker/compose.yaml up --build
# A mirror of ./scripts/serve.sh in a container (see the note in Dockerfile:
# no container engine runs on our machines, so this is not exercised in CI).
# The port is published on loopback only, like the daemon's own default.
services:
  qcard:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: qcar:latest
    ports:
      - "127.0.0.1:8080:8080"
    volumes:
      - qcar-data:/var/lib/qcar
    environment:
      QCARD_WORKERS: "1"
      # QCARD_THREADS: "2"       # compute threads (default: the container's cores)
      # QCARD_TOKEN: "change-me" # require Authorization: Bearer for POST/DELETE
      # QCARD_MAX_QUEUE: "100"
      QCARD_LOG_LEVEL: info
    stop_signal: SIGTERM
    stop_grace_period: 30s
    restart: unless-stopped
volumes:
  qcar-data:

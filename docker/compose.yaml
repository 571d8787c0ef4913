# docker compose -f docker/compose.yaml up --build     (or podman-compose)
# A mirror of ./scripts/serve.sh in a container, built from docker/Dockerfile
# (tests/container/run.sh builds and runs that image with podman).
# The port is published on loopback only, like the daemon's own default; to use
# another port inside the container, set QCARD_LISTEN and change the right-hand
# side of "ports" to match (the health check follows QCARD_LISTEN).
services:
  qcard:
    build:
      context: ..
      dockerfile: docker/Dockerfile
      # Behind a TLS-intercepting proxy: the proxy's CA for apt and npm in the
      # build (see the Dockerfile's opening comment), with the "secrets" block
      # at the end of this file.
      # secrets: [ca]
    image: qcar:latest
    ports:
      - "127.0.0.1:8080:8080"
    volumes:
      - qcar-data:/var/lib/qcar
    environment:
      QCARD_LISTEN: "0.0.0.0:8080"
      QCARD_WORKERS: "1"
      # QCARD_THREADS: "2"       # compute threads (default: the container's cores)
      # QCARD_TOKEN: "change-me" # require Authorization: Bearer for POST/DELETE
      # QCARD_MAX_QUEUE: "100"
      QCARD_LOG_LEVEL: info
    # Also here, not only in the image: an image built in OCI format (podman's
    # default) has no HEALTHCHECK of its own.
    healthcheck:
      test: ["CMD", "qcard-healthcheck"]
      interval: 30s
      timeout: 5s
      start_period: 10s
      retries: 3
    # SIGTERM checkpoints running jobs (the next start resumes them) and exits 0.
    stop_signal: SIGTERM
    stop_grace_period: 30s
    restart: unless-stopped
volumes:
  qcar-data:
# secrets:
#   ca:
#     file: /usr/local/share/ca-certificates/corp-ca.crt

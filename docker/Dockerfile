# qcard in a container: Debian 12, multi-stage, non-root, the database on a volume.
#
# No container engine runs on our machines, so this file is never built in CI.
# Keep it a direct mirror of the README's build steps (scripts/deps.sh build,
# scripts/build.sh build) so that what runs here is what the tests exercised.
#
#   docker build -f docker/Dockerfile -t qcar .
#   docker run -p 127.0.0.1:8080:8080 -v qcar-data:/var/lib/qcar qcar

FROM debian:12-slim AS build
WORKDIR /src
COPY . /src
RUN scripts/deps.sh build \
 && if [ -f web/package.json ]; then \
      apt-get install -y -qq --no-install-recommends nodejs npm >/dev/null; \
    fi \
 && rm -rf build && scripts/build.sh build

FROM debian:12-slim
RUN apt-get update -qq \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      libjansson4 libsqlite3-0 libmicrohttpd12 curl >/dev/null \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --uid 10001 --home-dir /var/lib/qcar --shell /usr/sbin/nologin qcar \
 && mkdir -p /var/lib/qcar /srv/qcar \
 && chown qcar:qcar /var/lib/qcar
COPY --from=build /src/build/qcard /src/build/qcar /usr/local/bin/
COPY --from=build /src/web /srv/qcar/web
COPY --from=build /src/schema /srv/qcar/schema
WORKDIR /srv/qcar
ENV QCARD_LISTEN=0.0.0.0:8080 \
    QCARD_DB=/var/lib/qcar/qcar.db \
    QCARD_WEB=/srv/qcar/web \
    QCARD_SCHEMA_DIR=/srv/qcar/schema
VOLUME ["/var/lib/qcar"]
EXPOSE 8080
USER qcar
# SIGTERM checkpoints running jobs and exits 0; give it time to do so.
STOPSIGNAL SIGTERM
HEALTHCHECK --interval=30s --timeout=3s --start-period=5s --retries=3 \
  CMD curl -fsS http://127.0.0.1:8080/api/v1/health || exit 1
CMD ["qcard"]

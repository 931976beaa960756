# boomcuf HTTP service. Build: docker build -t boomcuf .   Run: docker compose -f docker/compose.yaml up
# docker/test-entrypoint.sh runs the release binary with this file's ENV, CMD and HEALTHCHECK
# (keep one variable per ENV line, and CMD/HEALTHCHECK on one line each, for that script).

FROM rust:1-slim-bookworm AS build
WORKDIR /src
COPY Cargo.toml Cargo.lock ./
COPY src ./src
RUN cargo build --release --locked --bin boomcuf

FROM debian:bookworm-slim
RUN apt-get update \
 && apt-get install -y --no-install-recommends curl ca-certificates \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --uid 10001 --user-group --home-dir /data --shell /usr/sbin/nologin boomcuf \
 && mkdir -p /data && chown boomcuf:boomcuf /data
COPY --from=build /src/target/release/boomcuf /usr/local/bin/boomcuf
ENV BOOMCUF_BIND=0.0.0.0:8080
ENV BOOMCUF_DATA_DIR=/data
ENV BOOMCUF_LOG=info
ENV BOOMCUF_LOG_FORMAT=json
ENV BOOMCUF_SHUTDOWN_GRACE_S=20
VOLUME /data
EXPOSE 8080
USER boomcuf
WORKDIR /data
HEALTHCHECK --interval=30s --timeout=5s --start-period=10s --retries=3 CMD curl -fsS http://127.0.0.1:8080/readyz >/dev/null || exit 1
ENTRYPOINT ["/usr/local/bin/boomcuf"]
CMD ["serve"]

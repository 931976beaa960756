# boomcuf HTTP service (docker/README.md). Build: docker build -t boomcuf .
# Run: docker compose -f docker/compose.yaml up   (http://127.0.0.1:8080, docs at /docs/)
# docker/test-entrypoint.sh runs the release binary with this file's ENV, CMD and HEALTHCHECK
# (keep one variable per ENV line, and CMD/HEALTHCHECK on one line each, for that script).

# The Rust release the host builds are made with (rustc -V), on the runtime's Debian release.
FROM rust:1.95.0-slim-bookworm AS build
WORKDIR /src
# The crates first, in a layer of their own that a change under src/ does not invalidate:
# Cargo.toml and Cargo.lock with stand-in sources. offline-crates.tar is not in the
# repository: CI adds it to its build context (cargo vendor and the source replacement for
# it, docker/container-tests.sh) where there is no network; on any other host the wildcard
# matches nothing and cargo downloads the crates.
COPY Cargo.toml Cargo.lock offline-crates.tar* ./
RUN set -eu; \
    if [ -f offline-crates.tar ]; then tar -xf offline-crates.tar -C "$CARGO_HOME"; rm offline-crates.tar; fi; \
    mkdir src; echo 'fn main() {}' > src/main.rs; touch src/lib.rs; \
    cargo build --release --locked --bin boomcuf; \
    rm -rf src target/release/boomcuf* target/release/deps/boomcuf-* target/release/deps/libboomcuf-* \
        target/release/.fingerprint/boomcuf-*
COPY src ./src
RUN cargo build --release --locked --bin boomcuf

FROM debian:bookworm-slim
RUN useradd --system --uid 10001 --user-group --home-dir /data --shell /usr/sbin/nologin boomcuf \
 && mkdir -p /data && chown boomcuf:boomcuf /data
COPY docker/healthcheck.sh /usr/local/bin/boomcuf-healthcheck
COPY --from=build /src/target/release/boomcuf /usr/local/bin/boomcuf
ENV BOOMCUF_BIND=0.0.0.0:8080
ENV BOOMCUF_DATA_DIR=/data
ENV BOOMCUF_LOG=info
ENV BOOMCUF_LOG_FORMAT=json
ENV BOOMCUF_SHUTDOWN_GRACE_S=20
# No VOLUME: with a PostgreSQL store /data is unused, and a VOLUME line would give every
# replica an anonymous volume. Mount one for the SQLite store (-v boomcuf-data:/data; the
# compose files do). A host directory must be writable by uid 10001 (docker/README.md).
EXPOSE 8080
USER boomcuf
WORKDIR /data
# GET /readyz on the port of BOOMCUF_BIND (set BOOMCUF_BIND rather than passing --bind).
HEALTHCHECK --interval=10s --timeout=3s --start-period=30s --retries=3 CMD ["/usr/local/bin/boomcuf-healthcheck"]
ENTRYPOINT ["/usr/local/bin/boomcuf"]
CMD ["serve"]

# rust:RUST_VERSION-slim-bookworm made here (docker/base-images.sh): Debian's compiler and C
# library headers (the official slim image's gcc and libc6-dev) and a Rust toolchain copied
# from this machine in the build context (toolchain/), laid out like the official image's
# (RUSTUP_HOME=/usr/local/rustup, CARGO_HOME=/usr/local/cargo, cargo and rustc on PATH).
FROM debian:bookworm-slim
ARG RUST_VERSION
RUN apt-get update \
 && apt-get install -y --no-install-recommends ca-certificates gcc libc6-dev \
 && rm -rf /var/lib/apt/lists/*
ENV RUSTUP_HOME=/usr/local/rustup CARGO_HOME=/usr/local/cargo PATH=/usr/local/cargo/bin:/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin RUST_VERSION=${RUST_VERSION}
COPY toolchain/ /usr/local/rustup/toolchains/${RUST_VERSION}-x86_64-unknown-linux-gnu/
RUN mkdir -p /usr/local/cargo/bin \
 && for b in cargo rustc rustdoc; do ln -s "/usr/local/rustup/toolchains/${RUST_VERSION}-x86_64-unknown-linux-gnu/bin/$b" /usr/local/cargo/bin/$b; done \
 && chmod -R a+w /usr/local/cargo \
 && rustc -V | grep -q "^rustc ${RUST_VERSION} " && cargo -V

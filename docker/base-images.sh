#!/usr/bin/env bash
# Makes, on a machine that cannot pull images, the base images that ../Dockerfile and the
# compose files name, from Debian's packages (docker/README.md, "Base images without a
# registry"). The names are read from those files, so the files stay exactly what a user on a
# networked host builds and runs:
#   debian:bookworm-slim       a Debian root file system (debootstrap, minbase) + docker import
#   rust:X.Y.Z-slim-bookworm   that + Debian's gcc and libc6-dev + this machine's Rust X.Y.Z
#   postgres:N-bookworm        that + Debian's postgresql-N, started like the official image
#   caddy:X.Y.Z                that + Debian's caddy (version checked)
# An image that already exists is kept (nothing is rebuilt), so a second run takes a second;
# one a registry has is pulled rather than made.
# Needs root (debootstrap), docker, the Debian mirror apt uses; rustup's toolchain X.Y.Z.
# Usage: docker/base-images.sh        (BOOMCUF_BASE_WORK: work directory, /var/tmp/boomcuf-base)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(dirname "$here")"
work="${BOOMCUF_BASE_WORK:-/var/tmp/boomcuf-base}"
mirror="${BOOMCUF_DEBIAN_MIRROR:-http://deb.debian.org/debian}"

# The names, from the files that use them.
from() { sed -n "s/^FROM \\($1:[^ ]*\\).*/\\1/p" "$root/Dockerfile" | head -n1; }
image() { sed -n "s/^ *image: *\\($1:[^ ]*\\) *\$/\\1/p" "$2" | head -n1; }
debian="$(from debian)"
rust="$(from rust)"
postgres="$(image postgres "$here/compose.postgres.yaml")"
caddy="$(image caddy "$here/compose.tls.yaml")"
for n in debian rust postgres caddy; do
    [ -n "${!n}" ] || { echo "base-images: no $n image named in the Dockerfile / compose files" >&2; exit 1; }
done
[ "$debian" = debian:bookworm-slim ] || { echo "base-images: makes debian:bookworm-slim, not $debian" >&2; exit 1; }
rust_version="$(sed -n 's/^rust:\([0-9]*\.[0-9]*\.[0-9]*\)-slim-bookworm$/\1/p' <<<"$rust")"
pg_major="$(sed -n 's/^postgres:\([0-9]*\)-bookworm$/\1/p' <<<"$postgres")"
caddy_version="$(sed -n 's/^caddy:\([0-9]*\.[0-9]*\.[0-9]*\)$/\1/p' <<<"$caddy")"
[ -n "$rust_version" ] || { echo "base-images: expected rust:X.Y.Z-slim-bookworm, not $rust" >&2; exit 1; }
[ -n "$pg_major" ] || { echo "base-images: expected postgres:N-bookworm, not $postgres" >&2; exit 1; }
[ -n "$caddy_version" ] || { echo "base-images: expected caddy:X.Y.Z, not $caddy" >&2; exit 1; }

# Present, or pulled where a registry answers (BOOMCUF_BASE_PULL=0: never try).
have() {
    docker image inspect "$1" >/dev/null 2>&1 && return 0
    [ "${BOOMCUF_BASE_PULL:-1}" = 1 ] && timeout 120 docker pull -q "$1" >/dev/null 2>&1 && { echo "base-images: pulled $1"; return 0; }
    return 1
}
made=()
mkdir -p "$work"

if ! have "$debian"; then
    echo "base-images: $debian (debootstrap bookworm from $mirror)"
    command -v debootstrap >/dev/null || DEBIAN_FRONTEND=noninteractive apt-get install -y -qq debootstrap >/dev/null
    fs="$work/rootfs"
    rm -rf "$fs"
    nice debootstrap --variant=minbase bookworm "$fs" "$mirror" >"$work/debootstrap.log" 2>&1 \
        || { tail -n 20 "$work/debootstrap.log" >&2; exit 1; }
    # As the official slim image: the bookworm, -updates and -security suites, no
    # documentation, manual pages or translations, no package lists or caches.
    rm -f "$fs/etc/apt/sources.list"
    cp "$here/base/debian.sources" "$fs/etc/apt/sources.list.d/debian.sources"
    printf '%s\n' 'path-exclude /usr/share/doc/*' 'path-include /usr/share/doc/*/copyright' \
        'path-exclude /usr/share/man/*' 'path-exclude /usr/share/info/*' \
        'path-exclude /usr/share/locale/*' 'path-include /usr/share/locale/locale.alias' \
        > "$fs/etc/dpkg/dpkg.cfg.d/docker"
    printf '%s\n' 'APT::Install-Recommends "false";' > "$fs/etc/apt/apt.conf.d/docker-no-recommends"
    chroot "$fs" /bin/sh -c 'apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get -y -qq upgrade && apt-get clean' \
        >"$work/upgrade.log" 2>&1 || { tail -n 20 "$work/upgrade.log" >&2; exit 1; }
    find "$fs/usr/share/doc" -mindepth 2 ! -name copyright -delete 2>/dev/null || true
    rm -rf "$fs"/usr/share/man/* "$fs"/usr/share/info/* "$fs"/var/lib/apt/lists/* "$fs"/var/cache/apt/*.bin \
        "$fs"/var/log/*.log "$fs"/var/log/apt/* "$fs"/tmp/*
    find "$fs/usr/share/locale" -mindepth 1 -maxdepth 1 ! -name locale.alias -exec rm -rf {} +
    tar -C "$fs" --numeric-owner -c . | docker import \
        --change 'ENV PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin' \
        --change 'CMD ["bash"]' - "$debian" >/dev/null
    rm -rf "$fs"
    made+=("$debian")
fi

if ! have "$rust"; then
    echo "base-images: $rust (this machine's Rust $rust_version)"
    rustc_path="$(rustup which --toolchain "$rust_version" rustc 2>/dev/null || true)"
    [ -x "$rustc_path" ] || { echo "base-images: rustup has no toolchain $rust_version (rustup toolchain install $rust_version)" >&2; exit 1; }
    "$rustc_path" -V | grep -q "^rustc $rust_version " || { echo "base-images: $rustc_path is not Rust $rust_version" >&2; exit 1; }
    toolchain="$(cd "$(dirname "$rustc_path")/.." && pwd -P)"
    ctx="$work/rust"
    rm -rf "$ctx"
    mkdir -p "$ctx/toolchain"
    # The compiler, cargo and the standard library; not the documentation (share/).
    cp -a "$toolchain/bin" "$toolchain/lib" "$toolchain/libexec" "$ctx/toolchain/"
    cp "$here/base/rust.Dockerfile" "$ctx/Dockerfile"
    nice docker build -q --build-arg RUST_VERSION="$rust_version" -t "$rust" "$ctx" >/dev/null
    rm -rf "$ctx"
    made+=("$rust")
fi

if ! have "$postgres"; then
    echo "base-images: $postgres (Debian's postgresql-$pg_major)"
    nice docker build -q --build-arg PG_MAJOR="$pg_major" -t "$postgres" \
        -f "$here/base/postgres.Dockerfile" "$here/base" >/dev/null
    made+=("$postgres")
fi

if ! have "$caddy"; then
    echo "base-images: $caddy (Debian's caddy)"
    nice docker build -q --build-arg CADDY_VERSION="$caddy_version" -t "$caddy" \
        -f "$here/base/caddy.Dockerfile" "$here/base" >/dev/null
    made+=("$caddy")
fi

echo "base-images: ${made[*]:-none made}; present: $debian $rust $postgres $caddy"

#!/bin/bash
# The image's HEALTHCHECK: GET /readyz on the address the server listens on, BOOMCUF_BIND
# (0.0.0.0 and :: are reached over the loopback), with nothing but bash (no curl in the
# image). Exit status 0 when the server answers 200, 1 otherwise.
# Usage: boomcuf-healthcheck [HOST:PORT]   (default: $BOOMCUF_BIND, else 127.0.0.1:8080)
bind="${1:-${BOOMCUF_BIND:-127.0.0.1:8080}}"
port="${bind##*:}"
host="${bind%:*}"
host="${host#[}"
host="${host%]}"
case "$host" in
    0.0.0.0 | "") host=127.0.0.1 ;;
    :: | 0:0:0:0:0:0:0:0) host=::1 ;;
esac
exec 3<>"/dev/tcp/$host/$port" || exit 1
printf 'GET /readyz HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n' >&3
IFS= read -r -t 3 status <&3 || exit 1
case "$status" in
    "HTTP/1.1 200 "* | "HTTP/1.0 200 "*) exit 0 ;;
    *) echo "readyz: ${status%$'\r'}"; exit 1 ;;
esac

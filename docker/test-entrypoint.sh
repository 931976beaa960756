#!/usr/bin/env bash
# Runs the release binary the way the image does, without a container engine:
#   * the Dockerfile's CMD after its ENTRYPOINT, in a clean environment holding only the
#     Dockerfile's ENV lines, in the working directory WORKDIR /data;
#   * a temporary directory stands in for the /data volume (BOOMCUF_DATA_DIR and WORKDIR);
#   * BOOMCUF_BIND keeps its form but listens on 127.0.0.1 with a free port instead of
#     0.0.0.0:8080 (the printed address is used).
# Then checks /healthz, /readyz, the image's HEALTHCHECK script, a small job, the docs, JSON
# logs, and a clean exit on SIGTERM with the store left in the volume.
# Usage: docker/test-entrypoint.sh   (BOOMCUF_BIN overrides target/release/boomcuf)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${BOOMCUF_BIN:-$root/target/release/boomcuf}"
dockerfile="$root/Dockerfile"
[ -x "$bin" ] || { echo "no binary at $bin (cargo build --release)" >&2; exit 1; }
command -v curl >/dev/null || { echo "curl is needed" >&2; exit 1; }

tmp="$(mktemp -d)"
data="$tmp/data"
mkdir -p "$data"
pid=""
cleanup() {
    if [ -n "$pid" ]; then kill "$pid" 2>/dev/null || true; fi
    rm -rf "$tmp"
}
trap cleanup EXIT

# The image's environment.
envs=()
while IFS= read -r kv; do
    case "$kv" in
        BOOMCUF_DATA_DIR=/data) kv="BOOMCUF_DATA_DIR=$data" ;;
        BOOMCUF_BIND=*) kv="BOOMCUF_BIND=127.0.0.1:0" ;;
    esac
    envs+=("$kv")
done < <(sed -n 's/^ENV \([A-Z_][A-Z0-9_]*=.*\)$/\1/p' "$dockerfile")
[ "${#envs[@]}" -gt 0 ] || { echo "no ENV lines in $dockerfile" >&2; exit 1; }
printf '%s\n' "${envs[@]}" | grep -q "^BOOMCUF_DATA_DIR=$data\$" || { echo "the image does not keep its data in /data" >&2; exit 1; }

# The image's command.
read -r -a cmd < <(sed -n 's/^CMD \[\(.*\)\]$/\1/p' "$dockerfile" | tr -d '",')
[ "${#cmd[@]}" -gt 0 ] || { echo "no CMD in $dockerfile" >&2; exit 1; }
grep -q '^ENTRYPOINT \["/usr/local/bin/boomcuf"\]$' "$dockerfile" || { echo "unexpected ENTRYPOINT" >&2; exit 1; }

echo "running: ${envs[*]} boomcuf ${cmd[*]}"
(cd "$data" && exec env -i PATH=/usr/local/bin:/usr/bin:/bin HOME="$data" "${envs[@]}" "$bin" "${cmd[@]}" >"$tmp/stdout" 2>"$tmp/stderr") &
pid=$!

url=""
for _ in $(seq 1 300); do
    # The server may not have created its stdout file yet (set -e with pipefail would stop here).
    url="$( { sed -n 's/^listening on //p' "$tmp/stdout" 2>/dev/null || true; } | head -n1)"
    [ -n "$url" ] && break
    kill -0 "$pid" 2>/dev/null || { echo "the server exited:"; cat "$tmp/stderr"; exit 1; }
    sleep 0.1
done
[ -n "$url" ] || { echo "the server did not print its address"; cat "$tmp/stderr"; exit 1; }
echo "serving on $url"

fail() { echo "FAIL: $*"; echo "--- server log"; cat "$tmp/stderr"; exit 1; }

# The whole body first, then grep: `curl | grep -q` fails under pipefail when grep stops
# reading at its match before curl has written everything (curl exit 23).
body() { curl -fsS "$url$1" || true; }
grep -q '"status":"ok"' <<<"$(body /healthz)" || fail "/healthz"
grep -q '"status":"ready"' <<<"$(body /readyz)" || fail "/readyz"

# The HEALTHCHECK command of the image (docker/healthcheck.sh, copied into the image), with
# this server's BOOMCUF_BIND: the port it follows, 0.0.0.0 reached over the loopback; and
# failing where nothing listens.
hc="$(sed -n 's/^HEALTHCHECK .* CMD \(.*\)$/\1/p' "$dockerfile")"
[ "$hc" = '["/usr/local/bin/boomcuf-healthcheck"]' ] || fail "unexpected HEALTHCHECK command: $hc"
grep -q '^COPY docker/healthcheck.sh /usr/local/bin/boomcuf-healthcheck$' "$dockerfile" || fail "the image lacks docker/healthcheck.sh"
hostport="${url#http://}"
env -i BOOMCUF_BIND="$hostport" bash "$root/docker/healthcheck.sh" || fail "HEALTHCHECK with BOOMCUF_BIND=$hostport"
env -i BOOMCUF_BIND="0.0.0.0:${hostport##*:}" bash "$root/docker/healthcheck.sh" || fail "HEALTHCHECK with BOOMCUF_BIND=0.0.0.0:${hostport##*:}"
closed="$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])' 2>/dev/null || echo 1)"
if env -i BOOMCUF_BIND="127.0.0.1:$closed" bash "$root/docker/healthcheck.sh" >/dev/null 2>&1; then
    fail "HEALTHCHECK passes where nothing listens (port $closed)"
fi

job='{"boom":{"length_m":1.0,"section":{"kind":"rectangle","width_m":0.01,"height_m":0.005}},"model":{"expansion":{"order":1},"elements":{"count":4}},"spin":{"from_rad_s":0,"to_rad_s":10,"steps":5},"output":{"modes":3}}'
answer="$(curl -fsS -H 'content-type: application/json' -H 'prefer: wait=60' -d "$job" "$url/v1/analyses")" || fail "POST /v1/analyses"
echo "$answer" | grep -q '"status":"succeeded"' || fail "the job did not succeed: $answer"
grep -qi swagger <<<"$(body /docs/)" || fail "/docs/"
grep -q '^boomcuf_jobs{status="succeeded"} 1$' <<<"$(body /metrics)" || fail "/metrics"

head -n1 "$tmp/stderr" | grep -q '^{' || fail "the log is not JSON (BOOMCUF_LOG_FORMAT)"

kill -TERM "$pid"
status=0
wait "$pid" || status=$?
pid=""
[ "$status" -eq 0 ] || fail "exit status $status after SIGTERM"
[ -s "$data/boomcuf.sqlite3" ] || fail "no store in the data volume"
echo "entrypoint OK"

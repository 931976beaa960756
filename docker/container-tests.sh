#!/usr/bin/env bash
# The image and the compose files against a real container engine (tests/container_docker.rs
# runs this; docker/README.md, "Tests"). One image build, reused by every scenario:
#   build     docker build of ../Dockerfile (the file a user builds; the crates come from an
#             offline-crates.tar in a build context made under target/container/, see below)
#   single    the image alone, SQLite store: non-root user, /readyz and the HEALTHCHECK
#             healthy, a job through the published port, the data kept across docker restart
#             and in the volume across a new container, docker stop draining a running job
#             within the grace, the health check following BOOMCUF_BIND, a bind-mounted host
#             directory owned by uid 10001 (and one owned by root refused with a message)
#   postgres  docker/compose.postgres.yaml with three replicas: 40 jobs; one replica killed
#             and one cut off from the network while running jobs, the database restarted:
#             every job succeeded exactly once, the cut-off replica's jobs taken over after
#             its lease, the replica serving again once reconnected; a pg_dump backup restored
#   tls       docker/compose.yaml with compose.tokens.yaml: on 127.0.0.1, 401 without the token;
#             docker/compose.tls.yaml: HTTPS (HTTP/2) through Caddy with its local CA, tokens
#             required, a body above the service's limit answered by the service (problem+json),
#             one above Caddy's refused by Caddy
#   readme    the README's container commands as written (read from its "The container"
#             section): its `docker build` line is the build phase's (same tag, same
#             Dockerfile); its `docker run` line run verbatim (127.0.0.1:8080, the named volume
#             boomcuf-data), healthy and answering a job; its `docker compose ... up --build`
#             line as `docker-compose` where the engine has no compose plugin, detached, and
#             without `--build` (which would fetch the crates: the build phase made the image
#             it names), answering a job on 127.0.0.1:8080
# Everything else is published on 127.0.0.1 only, on ports the engine picks; the readme
# phase needs 127.0.0.1:8080 free.
# Usage: docker/container-tests.sh [build] [single] [postgres] [tls] [readme] (default: all)
# The base images must exist or be pullable (docker/base-images.sh makes them without a
# registry). Crates: offline-crates.tar is made from `cargo vendor` (crates.io or cargo's
# cache); BOOMCUF_DOCKER_ONLINE=1 builds from the repository as it is (the crates downloaded
# inside the build, as on a user's host).
set -Eeuo pipefail
# A command failing outside a check stops the script; say where. A check on a pipeline reads
# all of it (`grep >/dev/null`, never `grep -q`): with pipefail, `docker logs | grep -q` fails
# when grep stops at the first match and docker logs then writes into a closed pipe (CI once
# failed "no drain in the log" on a log holding the line).
trap 'echo "FAIL: line $LINENO: $BASH_COMMAND exited with status $?"' ERR
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
phases=("$@")
[ "${#phases[@]}" -gt 0 ] || phases=(build single postgres tls readme)
want() { local p; for p in "${phases[@]}"; do [ "$p" = "$1" ] && return 0; done; return 1; }
image=boomcuf:latest
run_id="boomcuf-ci-$$"
work="$root/target/container"
tmp="$(mktemp -d)"
mkdir -p "$work"
containers=()
projects=()
volumes=()

log() { printf '[%s] %s\n' "$(date -u +%H:%M:%S)" "$*"; }
now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }
cleanup() {
    local c p v
    for c in "${containers[@]}"; do docker rm -f "$c" >/dev/null 2>&1 || true; done
    for p in "${projects[@]}"; do docker-compose -p "${p%%|*}" -f "${p#*|}" down -v --remove-orphans >/dev/null 2>&1 || true; done
    for v in "${volumes[@]}"; do docker volume rm -f "$v" >/dev/null 2>&1 || true; done
    rm -rf "$tmp"
}
trap cleanup EXIT
fail() {
    echo "FAIL: $*"
    local c
    for c in "${containers[@]}"; do
        if docker inspect "$c" >/dev/null 2>&1; then echo "--- log of $c"; docker logs --tail 30 "$c" 2>&1; fi
    done
    exit 1
}

# JSON field of a flat answer (the first occurrence): json_field status <<<"$body".
json_field() { { grep -o "\"$1\":\"[^\"]*\"" | head -n1 | sed 's/.*:"\(.*\)"/\1/'; } || true; }
# An analysis of a rectangular beam: $1 (the length) makes the input, and so the job,
# distinct; then the expansion order, elements and spin points: "1 4 5" takes 0.05 s here,
# "4 60 300" 1.2 s, "5 80 200" 3 s (single-threaded, as a worker runs it).
job() {
    local length="$1" order="${2:-1}" elements="${3:-4}" steps="${4:-5}"
    printf '{"boom":{"length_m":%s,"section":{"kind":"rectangle","width_m":0.01,"height_m":0.005}},"model":{"expansion":{"order":%s},"elements":{"count":%s}},"spin":{"from_rad_s":0,"to_rad_s":10,"steps":%s},"output":{"modes":3}}' \
        "$length" "$order" "$elements" "$steps"
}
slow_job="${BOOMCUF_SLOW_JOB:-5 80 200}"
pg_job="${BOOMCUF_PG_JOB:-4 60 300}"
# POST a job to base URL $1 (body $2; more curl options after), print the answer.
submit() { local url="$1" body="$2"; shift 2; curl -sS --max-time 90 -H 'content-type: application/json' "$@" -d "$body" "$url/v1/analyses" || true; }
# The same as a client that honours 429 (its quota of queued jobs, 16): retried every second.
submit_patiently() {
    local a i
    for i in $(seq 1 300); do
        a="$(submit "$@")"
        grep -q '"status":429' <<<"$a" || break
        sleep 1
    done
    printf '%s' "$a"
}
status_of() { { curl -sS --max-time 10 "$1/v1/analyses/$2" || true; } | json_field status; }
host_port() { { docker port "$1" "$2" | grep '^127\.0\.0\.1:' | head -n1 | sed 's/.*://'; } || true; }
wait_ready() { # URL seconds
    local i
    for i in $(seq 1 $(($2 * 10))); do
        curl -fsS --max-time 2 "$1/readyz" 2>/dev/null | grep '"status":"ready"' >/dev/null && return 0
        sleep 0.1
    done
    return 1
}
wait_healthy() { # container seconds
    local i s
    for i in $(seq 1 "$2"); do
        s="$(docker inspect -f '{{.State.Health.Status}}' "$1" 2>/dev/null || true)"
        [ "$s" = healthy ] && return 0
        sleep 1
    done
    echo "health of $1: $s"; docker inspect -f '{{json .State.Health}}' "$1" | tail -c 600; echo
    return 1
}

# ---------------------------------------------------------------------------------------
if want build; then
    if [ "${BOOMCUF_DOCKER_ONLINE:-0}" = 1 ]; then
        ctx="$root"
    else
        # The build context: what .dockerignore lets through (Cargo.toml, Cargo.lock, src/,
        # docker/healthcheck.sh) plus offline-crates.tar: the vendored crates and the cargo
        # configuration that replaces crates.io by them, unpacked into CARGO_HOME by the
        # Dockerfile. Remade only when Cargo.lock changes (the same file keeps the crate
        # layer cached).
        ctx="$work/context"
        tarball="$work/offline-crates.tar"
        lock_sum="$(sha256sum "$root/Cargo.lock" | cut -d' ' -f1)"
        if [ ! -s "$tarball" ] || [ "$(cat "$work/offline-crates.lock-sha256" 2>/dev/null)" != "$lock_sum" ]; then
            log "vendoring the crates of Cargo.lock"
            rm -rf "$work/crates" "$tarball"
            mkdir -p "$work/crates"
            (cd "$root" && cargo vendor --locked --versioned-dirs "$work/crates/vendor" >/dev/null 2>"$work/vendor.log") \
                || { tail -n 20 "$work/vendor.log"; fail "cargo vendor"; }
            printf '%s\n' '[source.crates-io]' 'replace-with = "vendored-sources"' '' \
                '[source.vendored-sources]' 'directory = "/usr/local/cargo/vendor"' > "$work/crates/config.toml"
            tar -C "$work/crates" --sort=name --mtime=@0 --owner=0 --group=0 --numeric-owner -cf "$tarball" config.toml vendor
            rm -rf "$work/crates"
            echo "$lock_sum" > "$work/offline-crates.lock-sha256"
        fi
        rm -rf "$ctx"
        mkdir -p "$ctx/docker"
        cp -p "$root/Cargo.toml" "$root/Cargo.lock" "$root/.dockerignore" "$ctx/"
        cp -a "$root/src" "$ctx/src"
        cp -p "$root/docker/healthcheck.sh" "$ctx/docker/"
        ln "$tarball" "$ctx/offline-crates.tar" 2>/dev/null || cp -p "$tarball" "$ctx/offline-crates.tar"
    fi
    log "docker build -f Dockerfile $ctx"
    t0="$(now)"
    nice docker build -t "$image" -f "$root/Dockerfile" "$ctx" >"$work/build.log" 2>&1 \
        || { tail -n 40 "$work/build.log"; fail "docker build"; }
    log "image built in $(since "$t0") s; $(docker image inspect -f '{{.Size}}' "$image" | awk '{ printf "%.1f MB", $1 / 1e6 }')"
fi
docker image inspect "$image" >/dev/null 2>&1 || fail "no image $image (the build phase makes it)"

# ---------------------------------------------------------------------------------------
if want single; then
    c="$run_id-single"
    vol="$run_id-data"
    containers+=("$c"); volumes+=("$vol")
    [ "$(docker image inspect -f '{{.Config.User}}' "$image")" = boomcuf ] || fail "the image does not run as user boomcuf"
    if docker image inspect -f '{{json .Config.Volumes}}' "$image" | grep /data >/dev/null; then fail "the image declares VOLUME /data"; fi
    t0="$(now)"
    docker run -d --name "$c" -p 127.0.0.1::8080 -v "$vol:/data" --health-interval=1s "$image" >/dev/null
    url="http://127.0.0.1:$(host_port "$c" 8080)"
    wait_ready "$url" 60 || fail "/readyz on $url"
    log "single: ready on $url $(since "$t0") s after docker run"
    wait_healthy "$c" 60 || fail "HEALTHCHECK"
    log "single: HEALTHCHECK healthy $(since "$t0") s after docker run"
    uid="$(docker exec "$c" sh -c 'id -u; grep "^Uid:" /proc/1/status')"
    grep -q '^10001$' <<<"$uid" && grep -q "^Uid:[[:space:]]*10001[[:space:]]" <<<"$uid" || fail "the server does not run as uid 10001: $uid"
    answer="$(submit "$url" "$(job 1.0)" -H 'prefer: wait=60')"
    [ "$(json_field status <<<"$answer")" = succeeded ] || fail "a job through the published port: $answer"
    id="$(json_field id <<<"$answer")"
    log "single: job $id succeeded through the published port"

    docker restart "$c" >/dev/null
    url="http://127.0.0.1:$(host_port "$c" 8080)"
    wait_ready "$url" 60 || fail "/readyz after docker restart"
    [ "$(status_of "$url" "$id")" = succeeded ] || fail "job $id lost across docker restart"
    log "single: job $id kept across docker restart"

    # docker stop: SIGTERM, the running job finishes within BOOMCUF_SHUTDOWN_GRACE_S (20 s).
    slow="$(submit "$url" "$(job 1.1 $slow_job)")"
    slow_id="$(json_field id <<<"$slow")"
    [ -n "$slow_id" ] || fail "submit the slow job: $slow"
    for _ in $(seq 1 100); do [ "$(status_of "$url" "$slow_id")" = running ] && break; sleep 0.1; done
    [ "$(status_of "$url" "$slow_id")" = running ] || fail "the slow job does not run"
    t0="$(now)"
    docker stop -t 30 "$c" >/dev/null
    stop_s="$(since "$t0")"
    code="$(docker inspect -f '{{.State.ExitCode}}' "$c")"
    [ "$code" = 0 ] || fail "exit code $code after docker stop"
    docker logs "$c" 2>&1 | grep 'shutting down' >/dev/null || fail "no drain in the log"
    # A new container on the same volume: the job finished in the drain, not re-queued.
    docker rm "$c" >/dev/null
    docker run -d --name "$c" -p 127.0.0.1::8080 -v "$vol:/data" "$image" >/dev/null
    url="http://127.0.0.1:$(host_port "$c" 8080)"
    wait_ready "$url" 60 || fail "/readyz on a new container"
    [ "$(status_of "$url" "$id")" = succeeded ] || fail "job $id not in the volume"
    s="$(status_of "$url" "$slow_id")"
    [ "$s" = succeeded ] || fail "the job running at docker stop is $s, not succeeded (drained)"
    log "single: docker stop drained the running job in $stop_s s (exit 0); both jobs in the volume for a new container"
    docker rm -f "$c" >/dev/null

    # The HEALTHCHECK follows BOOMCUF_BIND; a host directory owned by uid 10001 as /data.
    c2="$run_id-bind"
    containers+=("$c2")
    hostdir="$tmp/hostdata"
    mkdir -p "$hostdir"
    chown 10001:10001 "$hostdir"
    docker run -d --name "$c2" -e BOOMCUF_BIND=0.0.0.0:9090 -p 127.0.0.1::9090 -v "$hostdir:/data" \
        --health-interval=1s "$image" >/dev/null
    wait_healthy "$c2" 60 || fail "HEALTHCHECK with BOOMCUF_BIND=0.0.0.0:9090"
    url="http://127.0.0.1:$(host_port "$c2" 9090)"
    [ "$(json_field status <<<"$(submit "$url" "$(job 1.2)" -H 'prefer: wait=60')")" = succeeded ] || fail "a job on port 9090"
    [ -s "$hostdir/boomcuf.sqlite3" ] || fail "no store in the bind-mounted directory"
    docker rm -f "$c2" >/dev/null
    # Not writable by 10001 (owned by root, mode 755): the server stops at once and says why.
    rootdir="$tmp/rootdata"
    mkdir -m 755 "$rootdir"
    docker run -d --name "$c2" -v "$rootdir:/data" "$image" >/dev/null
    code="$(docker wait "$c2")"
    [ "$code" != 0 ] || fail "the server started on a /data it cannot write"
    docker logs "$c2" 2>&1 | grep 'data directory /data is not writable' >/dev/null || fail "no message about the unwritable /data"
    docker rm -f "$c2" >/dev/null
    log "single: healthy on BOOMCUF_BIND=0.0.0.0:9090; the store in a bind-mounted directory owned by 10001; a root-owned one refused at start-up (exit $code)"
fi

# ---------------------------------------------------------------------------------------
if want postgres; then
    # Three replicas on one PostgreSQL queue, ports picked by the engine on 127.0.0.1.
    file="$root/docker/compose.postgres.yaml"
    proj="boomcufci$$pg"
    projects+=("$proj|$file")
    dc() { docker-compose -p "$proj" -f "$file" "$@"; }
    t0="$(now)"
    export BOOMCUF_PUBLISH=127.0.0.1:
    dc up -d --no-build --scale boomcuf=3 >"$tmp/pg-up.log" 2>&1 || { cat "$tmp/pg-up.log"; fail "compose up (postgres)"; }
    pgc="$(dc ps -q postgres)"
    mapfile -t reps < <(dc ps -q boomcuf)
    [ "${#reps[@]}" = 3 ] || fail "${#reps[@]} replicas, not 3"
    containers+=("$pgc" "${reps[@]}")
    net="$(docker inspect -f '{{range $k, $v := .NetworkSettings.Networks}}{{$k}}{{end}}' "${reps[0]}")"
    urls=()
    for r in "${reps[@]}"; do
        u="http://127.0.0.1:$(host_port "$r" 8080)"
        wait_ready "$u" 90 || fail "replica $r not ready on $u"
        urls+=("$u")
    done
    log "postgres: 3 replicas ready $(since "$t0") s after compose up"
    psql_() { docker exec "$pgc" psql -U boomcuf -d boomcuf -tAc "$1"; }
    host_of() { docker inspect -f '{{.Config.Hostname}}' "$1"; }
    # The jobs a replica runs now (its worker name starts with its host name).
    running_on() { psql_ "SELECT id FROM jobs WHERE status = 'running' AND worker LIKE '$(host_of "$1")-%' ORDER BY id"; }
    wait_running_on() {
        local i ids
        for i in $(seq 1 300); do
            ids="$(running_on "$1")"
            [ -n "$ids" ] && { echo "$ids"; return 0; }
            sleep 0.1
        done
        return 1
    }
    ids=()
    for k in $(seq 1 40); do
        a="$(submit_patiently "${urls[$((k % 3))]}" "$(job "1.$(printf %03d "$k")" $pg_job)")"
        id="$(json_field id <<<"$a")"
        [ -n "$id" ] || fail "submission $k: $a"
        ids+=("$id")
    done
    log "postgres: 40 jobs submitted"
    killed="${reps[0]}"
    cut="${reps[1]}"
    in_list() { sed "s/.*/'&'/" <<<"$1" | paste -sd, -; }
    # The worker name of a replica's running job; the jobs it held, as the database saw them
    # once it was gone (a job finishing in between is not counted).
    worker_of() { psql_ "SELECT worker FROM jobs WHERE id = '$(head -n1 <<<"$1")'"; }
    held_by() { psql_ "SELECT id FROM jobs WHERE status = 'running' AND worker = '$1' ORDER BY id"; }
    j="$(wait_running_on "$killed")" || fail "replica $killed runs no job"
    killed_worker="$(worker_of "$j")"
    docker kill "$killed" >/dev/null
    killed_jobs="$(held_by "$killed_worker")"
    [ -n "$killed_jobs" ] || fail "the killed replica held no running job"
    log "postgres: killed replica $killed_worker running $(wc -l <<<"$killed_jobs") job(s)"
    cut_host="$(host_of "$cut")"
    cut_jobs=""
    for attempt in 1 2 3; do
        j="$(wait_running_on "$cut")" || fail "replica $cut runs no job"
        cut_worker="$(worker_of "$j")"
        docker network disconnect "$net" "$cut"
        t_cut="$(now)"
        sleep 0.5
        cut_jobs="$(held_by "$cut_worker")"
        [ -n "$cut_jobs" ] && break
        docker network connect "$net" "$cut"
    done
    [ -n "$cut_jobs" ] || fail "the replica to cut off held no running job"
    log "postgres: cut replica $cut_worker off the network, running $(wc -l <<<"$cut_jobs") job(s)"
    # Taken over: each of its jobs claimed by another server once its lease expired.
    for i in $(seq 1 600); do
        left="$(psql_ "SELECT count(*) FROM jobs WHERE id IN ($(in_list "$cut_jobs")) AND worker = '$cut_worker'")"
        [ "$left" = 0 ] && break
        sleep 0.1
    done
    [ "$left" = 0 ] || fail "the cut-off replica's jobs were not taken over"
    takeover_s="$(since "$t_cut")"
    log "postgres: its jobs taken over $takeover_s s after the cut (lease 10 s)"
    docker network connect "$net" "$cut"
    # The database restarted while jobs run: 10 more jobs, then docker restart.
    for k in $(seq 41 50); do
        a="$(submit_patiently "${urls[2]}" "$(job "1.$(printf %03d "$k")" $pg_job)")"
        id="$(json_field id <<<"$a")"
        [ -n "$id" ] || fail "submission $k: $a"
        ids+=("$id")
    done
    unfinished="$(psql_ "SELECT count(*) FROM jobs WHERE status <> 'succeeded'")"
    docker restart "$pgc" >/dev/null
    log "postgres: database restarted with $unfinished job(s) not yet done"
    for i in $(seq 1 "${BOOMCUF_PG_TIMEOUT_S:-300}"); do
        done_n="$(psql_ "SELECT count(*) FROM jobs WHERE status = 'succeeded' AND result_json IS NOT NULL" 2>/dev/null || echo 0)"
        [ "$done_n" = 50 ] && break
        sleep 1
    done
    [ "$done_n" = 50 ] || { psql_ "SELECT status, count(*) FROM jobs GROUP BY 1" || true; fail "$done_n of 50 jobs succeeded"; }
    log "postgres: all 50 jobs succeeded $(since "$t0") s after compose up"
    [ "$(psql_ "SELECT count(*) FROM jobs")" = 50 ] || fail "not 50 jobs in the table"
    for id in "${ids[@]}"; do
        [ "$(psql_ "SELECT status FROM jobs WHERE id = '$id'")" = succeeded ] || fail "job $id"
    done
    # Exactly once: the cut-off replica's jobs were finished by the server that took them over
    # (attempt 2 or later); its own late result was refused ("lease lost" in its log).
    bad="$(psql_ "SELECT count(*) FROM jobs WHERE id IN ($(in_list "$cut_jobs")) AND (worker = '$cut_worker' OR attempts < 2)")"
    [ "$bad" = 0 ] || fail "a job of the cut-off replica finished by it or not retried"
    bad="$(psql_ "SELECT count(*) FROM jobs WHERE id IN ($(in_list "$killed_jobs")) AND (worker = '$killed_worker' OR attempts < 2)")"
    [ "$bad" = 0 ] || fail "a job of the killed replica not retried"
    # (While cut off its write of the outcome fails, "could not record the job's outcome";
    # reconnected, a renewal or the write finds the job taken, "lease lost" / "result not
    # recorded".)
    for id in $cut_jobs; do
        docker logs "$cut" 2>&1 | grep -E "lease lost|result not recorded|could not record the job's outcome" \
            | grep "\"job\":\"$id\"" >/dev/null \
            || { docker logs "$cut" 2>&1 | grep "$id"; fail "the cut-off replica did not notice it lost job $id"; }
    done
    # Rejoined: serving and claiming jobs again (its new jobs), healthy.
    wait_healthy "$cut" 60 || fail "the cut-off replica is not healthy after reconnecting"
    rejoin="$(docker exec "$cut" bash -c 'exec 3<>/dev/tcp/127.0.0.1/8080; printf "GET /metrics HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n" >&3; cat <&3' | grep -c '^boomcuf' || true)"
    [ "$rejoin" -gt 0 ] || fail "the cut-off replica does not answer after reconnecting"
    k="$(psql_ "SELECT count(*) FROM jobs WHERE id IN ($(in_list "$(printf '%s\n' "${ids[@]:40}")")) AND worker = '$cut_worker'")"
    [ "$k" -gt 0 ] || fail "the reconnected replica ran none of the 10 jobs submitted after it rejoined"
    log "postgres: the cut-off replica rejoined: healthy, and ran $k of the 10 jobs submitted after it"
    # Backup: pg_dump through the compose service, restored into a new database.
    dc exec -T postgres pg_dump -U boomcuf -Fc boomcuf > "$tmp/boomcuf.dump" || fail "pg_dump"
    dc exec -T postgres createdb -U boomcuf restored || fail "createdb"
    dc exec -T postgres pg_restore -U boomcuf -d restored --no-owner < "$tmp/boomcuf.dump" || fail "pg_restore"
    n="$(docker exec "$pgc" psql -U boomcuf -d restored -tAc "SELECT count(*) FROM jobs WHERE status = 'succeeded'")"
    [ "$n" = 50 ] || fail "the restored backup holds $n succeeded jobs, not 50"
    log "postgres: pg_dump backup ($(stat -c %s "$tmp/boomcuf.dump") bytes) restored with 50 jobs"
    dc down -v >/dev/null 2>&1
fi
if want tls; then
    # compose.yaml with compose.tokens.yaml (the documented way to open the port): published
    # on the address given, /v1 needs the token.
    token="ci-$(head -c 24 /dev/urandom | od -An -tx1 | tr -d ' \n')"
    printf 'ci %s\n' "$(printf %s "$token" | sha256sum | cut -d' ' -f1)" > "$tmp/tokens"
    chmod 644 "$tmp/tokens"
    export BOOMCUF_TOKENS_SECRET="$tmp/tokens" BOOMCUF_PUBLISH=127.0.0.1:
    files="$root/docker/compose.yaml"
    proj="boomcufci$$tok"
    projects+=("$proj|$files")
    dck() { docker-compose -p "$proj" -f "$root/docker/compose.yaml" -f "$root/docker/compose.tokens.yaml" "$@"; }
    dck up -d --no-build >"$tmp/tok-up.log" 2>&1 || { cat "$tmp/tok-up.log"; fail "compose up (compose.yaml + compose.tokens.yaml)"; }
    c="$(dck ps -q boomcuf)"
    containers+=("$c")
    url="http://$(docker port "$c" 8080 | head -n1)"
    grep -q '^http://127\.0\.0\.1:[0-9]*$' <<<"$url" || fail "compose.yaml published on $url"
    wait_ready "$url" 60 || fail "/readyz (compose.yaml)"
    code="$(curl -sS -o /dev/null -w '%{http_code}' "$url/v1/analyses" || true)"
    [ "$code" = 401 ] || fail "compose.tokens.yaml: $code without the token"
    answer="$(submit "$url" "$(job 1.4)" -H "authorization: Bearer $token" -H 'prefer: wait=60')"
    [ "$(json_field status <<<"$answer")" = succeeded ] || fail "compose.yaml: a job with the token: $answer"
    dck down -v >/dev/null 2>&1
    log "tls: compose.yaml with compose.tokens.yaml: on $url, 401 without the token, a job with it"

    file="$root/docker/compose.tls.yaml"
    proj="boomcufci$$tls"
    projects+=("$proj|$file")
    dct() { docker-compose -p "$proj" -f "$file" "$@"; }
    t0="$(now)"
    export BOOMCUF_HTTP_PUBLISH=127.0.0.1: BOOMCUF_HTTPS_PUBLISH=127.0.0.1:
    dct up -d --no-build >"$tmp/tls-up.log" 2>&1 || { cat "$tmp/tls-up.log"; fail "compose up (tls)"; }
    caddy_c="$(dct ps -q caddy)"
    svc_c="$(dct ps -q boomcuf)"
    containers+=("$caddy_c" "$svc_c")
    [ -z "$(docker port "$svc_c")" ] || fail "the service is published itself: $(docker port "$svc_c")"
    port="$(host_port "$caddy_c" 443)"
    for _ in $(seq 1 100); do
        docker exec "$caddy_c" cat /data/caddy/pki/authorities/local/root.crt > "$tmp/root.crt" 2>/dev/null && break
        sleep 0.2
    done
    [ -s "$tmp/root.crt" ] || fail "no root certificate of Caddy's local CA"
    tls_curl() { curl -sS --max-time 90 --cacert "$tmp/root.crt" --resolve "localhost:$port:127.0.0.1" "$@"; }
    https="https://localhost:$port"
    for _ in $(seq 1 300); do
        tls_curl -f "$https/readyz" 2>/dev/null | grep '"status":"ready"' >/dev/null && break
        sleep 0.2
    done
    tls_curl -f "$https/readyz" | grep '"status":"ready"' >/dev/null || fail "/readyz over HTTPS"
    log "tls: ready over HTTPS (Caddy's local CA) $(since "$t0") s after compose up"
    [ "$(tls_curl -o /dev/null -w '%{http_version}' "$https/healthz")" = 2 ] || fail "not HTTP/2"
    redirect="$(curl -sS -o /dev/null -w '%{http_code} %{redirect_url}' -H 'Host: localhost' "http://127.0.0.1:$(host_port "$caddy_c" 80)/readyz")"
    grep -q '^30[18] https://localhost/readyz$' <<<"$redirect" || fail "HTTP not redirected to HTTPS: $redirect"
    code="$(tls_curl -o "$tmp/out" -w '%{http_code} %{content_type}' -H 'content-type: application/json' -d "$(job 1.3)" "$https/v1/analyses" || true)"
    grep -q '^401 application/problem+json' <<<"$code" || fail "no token: $code $(cat "$tmp/out")"
    answer="$(tls_curl -H "authorization: Bearer $token" -H 'content-type: application/json' -H 'prefer: wait=60' -d "$(job 1.3)" "$https/v1/analyses")"
    [ "$(json_field status <<<"$answer")" = succeeded ] || fail "a job over HTTPS with the token: $answer"
    log "tls: HTTP/2, HTTP redirected, 401 without the token, a job with it"
    # A body above the service's 1 MiB but below Caddy's limit: the service's problem+json 413.
    python3 -c 'import sys; sys.stdout.write("{\"pad\":\"" + "x" * 1500000 + "\"}")' > "$tmp/big.json"
    # The service answers 413 once it has read 1 MiB and closes without reading the rest; a
    # proxy still sending the rest then sometimes sees the connection reset and answers 502
    # (from 1 in 10 to 3 in 5 of the tries here; docs/service.md, "The container"). So: ten
    # tries, at least one problem+json 413 and nothing accepted. With a Caddy limit below
    # 1 MiB none is the service's.
    codes=()
    for _ in 1 2 3 4 5 6 7 8 9 10; do
        codes+=("$(tls_curl -o "$tmp/out" -w '%{http_code}:%{content_type}' -H "authorization: Bearer $token" \
            -H 'content-type: application/json' --data-binary "@$tmp/big.json" "$https/v1/analyses" 2>/dev/null || true)")
        case "${codes[-1]}" in 2* | 3*) fail "a 1.5 MB body accepted: ${codes[-1]} $(head -c 300 "$tmp/out")" ;; esac
    done
    printf '%s\n' "${codes[@]}" | grep '^413:application/problem+json' >/dev/null \
        || fail "a 1.5 MB body never answered by the service: ${codes[*]}"
    log "tls: a 1.5 MB body answered by the service (ten tries: ${codes[*]})"
    # Past Caddy's 2 MiB: refused by Caddy itself, without the service's problem+json (a 3 MB
    # body gets 413, or the connection closed during the upload, 000; with the former `1MB`
    # limit a 1.5 MB body got 502).
    python3 -c 'import sys; sys.stdout.write("{\"pad\":\"" + "x" * 3000000 + "\"}")' > "$tmp/huge.json"
    code="$(tls_curl -o "$tmp/out" -w '%{http_code}' -H "authorization: Bearer $token" \
        -H 'content-type: application/json' --data-binary "@$tmp/huge.json" "$https/v1/analyses" || true)"
    case "${code:-000}" in 000 | 4* | 5*) ;; *) fail "a 3 MB body through Caddy: $code" ;; esac
    log "tls: a 3 MB body refused by Caddy: $code"
    dct down -v >/dev/null 2>&1
fi
# ---------------------------------------------------------------------------------------
if want readme; then
    # As a user runs them: none of the other phases' settings (the tls phase exports
    # BOOMCUF_PUBLISH, which would move compose.yaml's port off 8080).
    unset BOOMCUF_PUBLISH BOOMCUF_TOKENS_SECRET
    lines="$(awk '/^### The container/ { f = 1; next } /^#/ { f = 0 } f && /^    docker / { sub(/^    /, ""); sub(/ +#.*/, ""); print }' "$root/README.md")"
    build_line="$(grep '^docker build ' <<<"$lines" || true)"
    run_line="$(grep '^docker run ' <<<"$lines" || true)"
    compose_line="$(grep '^docker compose ' <<<"$lines" || true)"
    [ -n "$build_line" ] && [ -n "$run_line" ] && [ -n "$compose_line" ] || fail "the README's container commands: $lines"
    [ "$build_line" = "docker build -t $image ." ] || fail "the README builds '$build_line', the build phase 'docker build -t $image .'"
    if curl -sS --max-time 2 http://127.0.0.1:8080/ >/dev/null 2>&1; then fail "127.0.0.1:8080 is taken: the README's commands need it"; fi
    docker volume rm -f boomcuf-data >/dev/null 2>&1 || true
    volumes+=(boomcuf-data)
    log "readme: $run_line"
    c="$(cd "$root" && eval "$run_line")"
    containers+=("$c")
    wait_ready http://127.0.0.1:8080 60 || fail "the README's docker run: /readyz on 127.0.0.1:8080"
    wait_healthy "$c" 90 || fail "the README's docker run: HEALTHCHECK"
    answer="$(submit http://127.0.0.1:8080 "$(job 1.5)" -H 'prefer: wait=60')"
    [ "$(json_field status <<<"$answer")" = succeeded ] || fail "the README's docker run: a job: $answer"
    docker rm -f "$c" >/dev/null
    docker volume rm -f boomcuf-data >/dev/null
    log "readme: docker run as written: healthy, a job succeeded"

    compose=(docker compose)
    docker compose version >/dev/null 2>&1 || compose=(docker-compose)
    # `docker compose -f docker/compose.yaml up --build` -> the engine's compose, detached,
    # the image the build phase made.
    args="${compose_line#docker compose }"
    args="${args/ --build/}"
    proj="boomcufci$$readme"
    projects+=("$proj|$root/docker/compose.yaml")
    log "readme: ${compose[*]} -p $proj $args -d"
    # shellcheck disable=SC2086
    (cd "$root" && "${compose[@]}" -p "$proj" $args -d) >"$tmp/readme-up.log" 2>&1 || { cat "$tmp/readme-up.log"; fail "the README's compose line"; }
    wait_ready http://127.0.0.1:8080 60 || fail "the README's compose line: /readyz on 127.0.0.1:8080"
    answer="$(submit http://127.0.0.1:8080 "$(job 1.6)" -H 'prefer: wait=60')"
    [ "$(json_field status <<<"$answer")" = succeeded ] || fail "the README's compose line: a job: $answer"
    (cd "$root" && "${compose[@]}" -p "$proj" -f docker/compose.yaml down -v) >/dev/null 2>&1
    log "readme: the compose line as written: a job succeeded on 127.0.0.1:8080"
fi
echo "container tests OK (${phases[*]})"

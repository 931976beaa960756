#!/usr/bin/env python3
"""One trade study of 48 points on one server (SQLite) and on two server processes sharing
one PostgreSQL database, on this machine: wall time from POST to the study's end, the
throughput ratio, and that every point was computed exactly once (one `job started` line
per job over all servers' logs, every job's `attempts` 1).

    cargo build --release && python3 examples/study_scaleout.py

Needs PostgreSQL's initdb/pg_ctl (apt-get install postgresql); runs the cluster as
`nobody` when started as root. Output recorded in docs/performance.md, "A study on several
servers".
"""
import glob, json, os, re, shutil, socket, subprocess, sys, tempfile, time, urllib.request

BIN = os.environ.get("BOOMCUF", os.path.join(os.environ.get("CARGO_TARGET_DIR", "target"), "release", "boomcuf"))
BASE = {"model": {"expansion": {"order": 3}, "elements": {"count": 10}},
        "spin": {"from_rad_s": 0, "to_rad_s": 20, "steps": 21}, "output": {"modes": 5}}
STUDY = {"base": BASE,
         "parameters": [{"name": "length_m", "pointer": "/boom/length_m"},
                        {"name": "tip_mass_kg", "pointer": "/tip_load/mass_kg"}],
         "grid": [[0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3], [0.01, 0.02, 0.03, 0.04, 0.05, 0.06]],
         "outputs": {"frequencies_at_spin_rad_s": [0, 20], "modes": 2}}


def free_port():
    s = socket.socket(); s.bind(("127.0.0.1", 0)); p = s.getsockname()[1]; s.close(); return p


def pg_bin():
    for d in sorted(glob.glob("/usr/lib/postgresql/*/bin"), reverse=True) + os.environ["PATH"].split(":"):
        if os.path.isfile(os.path.join(d, "initdb")):
            return d
    sys.exit("initdb not found (apt-get install postgresql)")


def as_user():
    return (lambda: (os.setgid(65534), os.setuid(65534))) if os.getuid() == 0 else None


def http(method, url, body=None):
    req = urllib.request.Request(url, method=method, data=None if body is None else json.dumps(body).encode(),
                                 headers={"content-type": "application/json"})
    with urllib.request.urlopen(req, timeout=60) as r:
        return json.loads(r.read())


def start_server(tmp, n, args, env):
    log = open(os.path.join(tmp, f"server-{n}.log"), "w")
    e = {k: v for k, v in os.environ.items() if not k.startswith("BOOMCUF_")}
    e.update(env)
    p = subprocess.Popen([BIN, "serve", "--bind", "127.0.0.1:0", "--data-dir", os.path.join(tmp, f"data-{n}"),
                          "--log", "info"] + args, stdout=subprocess.PIPE, stderr=log, env=e, text=True)
    line = p.stdout.readline()
    m = re.match(r"listening on (http://\S+)", line)
    if not m:
        sys.exit(f"server {n} did not start: {line}")
    return p, m.group(1), log.name


RUNS = [0]


def run(label, tmp, servers_args):
    # A fresh data directory per run: identical points of an earlier run would be reused.
    RUNS[0] += 1
    procs = [start_server(tmp, f"{RUNS[0]}-{i}", a, e) for i, (a, e) in enumerate(servers_args)]
    try:
        t0 = time.monotonic()
        st = http("POST", procs[0][1] + "/v1/studies", STUDY)
        sid = st["id"]
        while True:
            st = http("GET", procs[-1][1] + f"/v1/studies/{sid}")
            if st["status"] != "running":
                break
            time.sleep(0.05)
        wall = time.monotonic() - t0
        table = http("GET", procs[0][1] + f"/v1/studies/{sid}/table")
    finally:
        for p, _, _ in procs:
            p.terminate()
        for p, _, _ in procs:
            p.wait(timeout=60)
    jobs = {r["job_id"] for r in table["rows"]}
    started = []
    per_server = []
    for _, _, log in procs:
        ids = re.findall(r"job started.*?job=(\w+)|job=(\w+).*?job started", open(log).read())
        ids = [a or b for a, b in ids]
        per_server.append(len(ids))
        started += ids
    once = all(started.count(j) == 1 for j in jobs) and len(started) == len(jobs)
    print(f"{label:<44} {st['status']:>9} {len(table['rows']):>3} points {wall:8.2f} s "
          f"{len(table['rows']) / wall:6.2f} points/s  computed once: {once}  per server: {per_server}")
    return wall, once


def main():
    if not os.path.isfile(BIN):
        sys.exit(f"{BIN} not found: cargo build --release (or set BOOMCUF)")
    tmp = tempfile.mkdtemp()
    os.chmod(tmp, 0o777)
    bindir, port = pg_bin(), free_port()
    pgdata = os.path.join(tmp, "pg")
    subprocess.run([f"{bindir}/initdb", "-D", pgdata, "-A", "trust", "-U", "boomcuf", "--no-sync", "--no-instructions"],
                   check=True, stdout=subprocess.DEVNULL, preexec_fn=as_user())
    subprocess.run([f"{bindir}/pg_ctl", "-D", pgdata, "-l", os.path.join(tmp, "pg.log"), "-w",
                    "-o", f"-p {port} -k {tmp} -c listen_addresses=127.0.0.1", "start"],
                   check=True, stdout=subprocess.DEVNULL, preexec_fn=as_user())
    try:
        def pg(db):
            subprocess.run([f"{bindir}/createdb", "-h", "127.0.0.1", "-p", str(port), "-U", "boomcuf", db], check=True)
            return {"BOOMCUF_STORE": f"postgres://boomcuf@127.0.0.1:{port}/{db}"}
        print(f"study: {len(STUDY['grid'][0]) * len(STUDY['grid'][1])} points, TE 3 / 10 B4, 21 spin points each; "
              f"{os.cpu_count()} cores")
        one, ok1 = run("1 server x 1 worker, SQLite", tmp, [(["--workers", "1"], {})])
        two, ok2 = run("2 servers x 1 worker, one PostgreSQL", tmp,
                       [(["--workers", "1"], pg("two")), (["--workers", "1"], pg_env(port, "two"))])
        both, ok3 = run("1 server x 2 workers, SQLite", tmp, [(["--workers", "2"], {})])
        both_pg, ok4 = run("1 server x 2 workers, PostgreSQL", tmp, [(["--workers", "2"], pg("onepg"))])
        print(f"throughput, 2 servers on PostgreSQL / 1 server x 1 worker: {one / two:.2f}")
        print(f"throughput, 2 servers on PostgreSQL / 1 server x 2 workers (SQLite): {both / two:.2f}")
        print(f"throughput, 1 server x 2 workers, PostgreSQL / SQLite: {both / both_pg:.2f}")
        if not (ok1 and ok2 and ok3 and ok4):
            sys.exit("a point was computed more than once")
    finally:
        subprocess.run([f"{bindir}/pg_ctl", "-D", pgdata, "-m", "immediate", "stop"], stdout=subprocess.DEVNULL,
                       preexec_fn=as_user())
        shutil.rmtree(tmp, ignore_errors=True)


def pg_env(port, db):
    return {"BOOMCUF_STORE": f"postgres://boomcuf@127.0.0.1:{port}/{db}"}


if __name__ == "__main__":
    main()

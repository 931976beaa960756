//! The PostgreSQL store against a real PostgreSQL server: a throw-away cluster (initdb into
//! a temporary directory, `pg_ctl` on a free local port, run as `nobody` when the tests run
//! as root) shared by several `boomcuf serve` processes. Skipped when the PostgreSQL
//! binaries are missing, unless `BOOMCUF_REQUIRE_POSTGRES=1` (set by `.ci/run`, which
//! installs them).

mod support;

use reqwest::blocking::Client;
use serde_json::{json, Value};
use std::os::unix::process::CommandExt;
use std::path::PathBuf;
use std::process::Command;
use std::time::{Duration, Instant};
use support::*;

const T: Duration = Duration::from_secs(120);

/// The directory of `initdb` and `pg_ctl`: `pg_config --bindir`, Debian's versioned
/// directories, or the PATH.
fn pg_bindir() -> Option<PathBuf> {
    let from_config = Command::new("pg_config")
        .arg("--bindir")
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| PathBuf::from(String::from_utf8_lossy(&o.stdout).trim()));
    let mut candidates: Vec<PathBuf> = from_config.into_iter().collect();
    if let Ok(dirs) = std::fs::read_dir("/usr/lib/postgresql") {
        let mut v: Vec<PathBuf> = dirs
            .filter_map(|d| d.ok())
            .map(|d| d.path().join("bin"))
            .collect();
        v.sort();
        candidates.extend(v.into_iter().rev());
    }
    if let Ok(path) = std::env::var("PATH") {
        candidates.extend(std::env::split_paths(&path));
    }
    candidates
        .into_iter()
        .find(|d| d.join("initdb").is_file() && d.join("pg_ctl").is_file())
}

/// A throw-away PostgreSQL cluster; stopped (immediate) and removed on drop.
struct Cluster {
    bin: PathBuf,
    dir: tempfile::TempDir,
    port: u16,
    as_nobody: bool,
}

impl Cluster {
    /// `None` (the test skips) without PostgreSQL, unless it is required.
    fn start() -> Option<Cluster> {
        let Some(bin) = pg_bindir() else {
            assert!(
                std::env::var("BOOMCUF_REQUIRE_POSTGRES").as_deref() != Ok("1"),
                "BOOMCUF_REQUIRE_POSTGRES=1 but no initdb/pg_ctl found (apt-get install postgresql)"
            );
            eprintln!("skipped: PostgreSQL binaries not found (apt-get install postgresql)");
            return None;
        };
        let dir = tempfile::tempdir().expect("tempdir");
        use std::os::unix::fs::PermissionsExt;
        // initdb refuses to run as root: then the cluster belongs to `nobody`.
        let as_nobody = nix_uid() == 0;
        std::fs::set_permissions(dir.path(), std::fs::Permissions::from_mode(0o777)).unwrap();
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .unwrap()
            .local_addr()
            .unwrap()
            .port();
        let c = Cluster {
            bin,
            dir,
            port,
            as_nobody,
        };
        let data = c.data();
        let out = c
            .cmd("initdb")
            .arg("-D")
            .arg(&data)
            .args([
                "-A",
                "trust",
                "-U",
                "boomcuf",
                "-E",
                "UTF8",
                "--no-sync",
                "--no-instructions",
            ])
            .output()
            .expect("initdb");
        assert!(
            out.status.success(),
            "initdb: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let opts = format!(
            "-p {} -k {} -c listen_addresses=127.0.0.1 -c fsync=off -c max_connections=100",
            c.port,
            c.dir.path().display()
        );
        let out = c
            .cmd("pg_ctl")
            .arg("-D")
            .arg(&data)
            .args(["-o", &opts, "-l"])
            .arg(c.dir.path().join("postgres.log"))
            .args(["-w", "-t", "60", "start"])
            .output()
            .expect("pg_ctl start");
        assert!(
            out.status.success(),
            "pg_ctl start: {} {}",
            String::from_utf8_lossy(&out.stderr),
            std::fs::read_to_string(c.dir.path().join("postgres.log")).unwrap_or_default()
        );
        Some(c)
    }

    fn data(&self) -> PathBuf {
        self.dir.path().join("pg")
    }

    fn cmd(&self, tool: &str) -> Command {
        let mut cmd = Command::new(self.bin.join(tool));
        if self.as_nobody {
            cmd.uid(65534).gid(65534);
        }
        cmd
    }

    fn url(&self) -> String {
        format!("postgres://boomcuf@127.0.0.1:{}/postgres", self.port)
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = self
            .cmd("pg_ctl")
            .arg("-D")
            .arg(self.data())
            .args(["-m", "immediate", "-w", "stop"])
            .output();
    }
}

fn nix_uid() -> u32 {
    use std::os::unix::fs::MetadataExt;
    std::fs::metadata("/proc/self")
        .map(|m| m.uid())
        .unwrap_or(1)
}

/// A server on the cluster: one single-threaded worker, a short lease for the tests.
fn server(dir: &TestDir, c: &Cluster, n: usize) -> Server {
    let data = dir.root.path().join(format!("unused-{n}"));
    Server::start_with(
        &data,
        dir.root.path(),
        &["--workers", "1", "--lease-s", "3"],
        &[("BOOMCUF_STORE", &c.url())],
    )
}

fn started_jobs(log: &str) -> Vec<String> {
    log.lines()
        .filter(|l| l.contains("job started"))
        .filter_map(|l| l.split("job=").nth(1))
        .map(|s| s.split_whitespace().next().unwrap_or("").to_string())
        .collect()
}

fn all_started(servers: &[&Server]) -> Vec<Vec<String>> {
    servers
        .iter()
        .map(|s| started_jobs(&s.log_text()))
        .collect()
}

/// `/readyz` and `/metrics` count the worker threads only: with `--workers 1` on a shared
/// store (whose lease thread is a thread of the pool too) both say 1 of 1, never 2
/// (`workers: 1, workers_alive: 2` was seen before).
fn assert_workers_counted(c: &Client, s: &Server) {
    let (code, ready) = get_json(c, &s.url("/readyz"));
    assert_eq!(code, 200, "{ready}");
    assert_eq!(ready["workers"], 1, "{ready}");
    assert_eq!(ready["workers_alive"], 1, "{ready}");
    let metrics = c
        .get(s.url("/metrics"))
        .send()
        .and_then(|r| r.text())
        .expect("metrics");
    for name in ["boomcuf_workers", "boomcuf_workers_alive"] {
        let line = metrics
            .lines()
            .find(|l| l.split_whitespace().next() == Some(name))
            .unwrap_or_else(|| panic!("no {name} in the metrics:\n{metrics}"));
        assert_eq!(line.split_whitespace().nth(1), Some("1"), "{line}");
    }
}

#[test]
fn three_servers_share_one_queue_and_a_study() {
    let Some(pg) = Cluster::start() else { return };
    let dir = TestDir::new();
    let servers: Vec<Server> = (0..3).map(|n| server(&dir, &pg, n)).collect();
    let c = client();
    for s in &servers {
        assert_workers_counted(&c, s);
    }
    // Nine distinct jobs, submitted round-robin.
    let mut ids = Vec::new();
    for k in 0..9 {
        let (code, job) = submit(&c, &servers[k % 3], &small(5, 10.0 + k as f64));
        assert_eq!(code, 202, "{job}");
        ids.push(job["id"].as_str().unwrap().to_string());
    }
    // The same request again, to another server: the same job.
    let (_, again) = submit(&c, &servers[2], &small(5, 10.0));
    assert_eq!(again["id"], ids[0]);
    // While the jobs run (the lease threads renewing) the counts stay 1 of 1.
    for s in &servers {
        assert_workers_counted(&c, s);
    }
    for (k, id) in ids.iter().enumerate() {
        // Read from a server other than the one it was submitted to.
        let done = wait_status(&c, &servers[(k + 1) % 3], id, "succeeded", T);
        assert_eq!(done["attempts"], 1, "{done}");
    }
    for s in &servers {
        assert_workers_counted(&c, s);
    }
    // Each computed exactly once, over all servers.
    let started: Vec<String> = all_started(&[&servers[0], &servers[1], &servers[2]]).concat();
    for id in &ids {
        assert_eq!(
            started.iter().filter(|s| *s == id).count(),
            1,
            "{id}: {started:?}"
        );
    }

    // A study submitted to one server runs on all of them; its table is read from another.
    let study = json!({
        "base": serde_json::from_str::<Value>(&medium(41)).unwrap(),
        "parameters": [{"name": "length_m", "pointer": "/boom/length_m"}],
        "grid": [[0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6]],
        "outputs": {"frequencies_at_spin_rad_s": [0.0], "modes": 1}
    });
    let before = all_started(&[&servers[0], &servers[1], &servers[2]]);
    let r = post_json(&c, &servers[0].url("/v1/studies"), &study.to_string());
    assert_eq!(r.status().as_u16(), 201);
    let sid = r.json::<Value>().unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string();
    let t0 = Instant::now();
    loop {
        let (_, v) = get_json(&c, &servers[1].url(&format!("/v1/studies/{sid}")));
        if v["status"] != "running" {
            assert_eq!(v["status"], "succeeded", "{v}");
            break;
        }
        assert!(t0.elapsed() < T, "{v}");
        std::thread::sleep(Duration::from_millis(100));
    }
    let (_, table) = get_json(&c, &servers[2].url(&format!("/v1/studies/{sid}/table")));
    let rows = table["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 9);
    let after = all_started(&[&servers[0], &servers[1], &servers[2]]);
    let per_server: Vec<usize> = after
        .iter()
        .zip(&before)
        .map(|(a, b)| a.len() - b.len())
        .collect();
    assert_eq!(
        per_server.iter().sum::<usize>(),
        9,
        "every point once: {per_server:?}"
    );
    assert!(
        per_server.iter().filter(|&&n| n > 0).count() >= 2,
        "the study should spread over the servers: {per_server:?}"
    );
    let f1: Vec<f64> = rows
        .iter()
        .map(|r| {
            r["outputs"]["frequencies"][0]["frequencies_hz"][0]
                .as_f64()
                .unwrap()
        })
        .collect();
    assert!(
        f1.windows(2).all(|w| w[1] < w[0]),
        "longer booms are lower: {f1:?}"
    );
    // No server was stopped: no lease was lost, and none may be reported lost (a job that
    // finished between the lease thread's look and its renewal was once).
    for s in &servers {
        let log = s.log_text();
        assert!(!log.contains("lease lost"), "{log}");
    }
}

#[test]
fn a_killed_servers_job_finishes_on_another_and_cancellation_crosses_servers() {
    let Some(pg) = Cluster::start() else { return };
    let dir = TestDir::new();
    let a = server(&dir, &pg, 0);
    let b = server(&dir, &pg, 1);
    let c = client();
    // Occupy b first, so that the job of interest goes to a: submit to b, wait until it
    // runs there.
    let (_, busy) = submit(&c, &b, &long(7));
    let busy_id = busy["id"].as_str().unwrap().to_string();
    let t0 = Instant::now();
    let on = |s: &Server, id: &str| started_jobs(&s.log_text()).iter().any(|j| j == id);
    while !(on(&a, &busy_id) || on(&b, &busy_id)) {
        assert!(t0.elapsed() < T);
        std::thread::sleep(Duration::from_millis(50));
    }
    let busy_on_a = on(&a, &busy_id);
    // Cancel it through the server that does not run it: the flag crosses by the lease
    // renewal.
    let other = if busy_on_a { &b } else { &a };
    wait_running(&c, other, &busy_id);
    let t_cancel = Instant::now();
    let (code, v) = cancel(&c, other, &busy_id);
    assert!(matches!(code, 200 | 202), "{v}");
    wait_status(&c, other, &busy_id, "cancelled", Duration::from_secs(30));
    let latency = t_cancel.elapsed();
    eprintln!("cross-server cancellation took {latency:?}");
    assert!(latency < Duration::from_secs(10), "{latency:?}");

    // A job of some seconds (the paper's model on 401 spin points: 4 s on an idle core; the
    // mid-size model is too fast, about 1 ms a point, to be caught mid-job); kill -9 its
    // server mid-job, the other finishes it.
    let (_, job) = submit(
        &c,
        &a,
        r#"{"spin":{"from_rad_s":0,"to_rad_s":20,"steps":401}}"#,
    );
    let id = job["id"].as_str().unwrap().to_string();
    let running = wait_running(&c, &b, &id);
    assert_eq!(running["attempts"], 1);
    let victim_is_a = {
        let t0 = Instant::now();
        loop {
            if on(&a, &id) {
                break true;
            }
            if on(&b, &id) {
                break false;
            }
            assert!(t0.elapsed() < T);
            std::thread::sleep(Duration::from_millis(20));
        }
    };
    let (mut victim, survivor) = if victim_is_a { (a, b) } else { (b, a) };
    victim.kill();
    let done = wait_status(&c, &survivor, &id, "succeeded", T);
    assert_eq!(
        done["attempts"], 2,
        "claimed again after the lease expired: {done}"
    );
    assert!(on(&survivor, &id), "{}", survivor.log_text());
    let (code, _) = get_json(&c, &survivor.url(&format!("/v1/analyses/{id}/result")));
    assert_eq!(code, 200);
}

/// Labels, `DELETE` of a finished job and the retention on the shared store: a job
/// submitted with a label on one server is listed and filtered on the other; removed on one,
/// it is gone on both; the retention of one server removes the other's old jobs too.
#[test]
fn labels_removal_and_retention_across_servers() {
    let Some(pg) = Cluster::start() else { return };
    let dir = TestDir::new();
    let a = Server::start_with(
        &dir.root.path().join("unused-a"),
        dir.root.path(),
        &[
            "--workers",
            "1",
            "--lease-s",
            "3",
            "--retain-days",
            "0.00005",
        ],
        &[("BOOMCUF_STORE", &pg.url())],
    );
    let b = server(&dir, &pg, 1);
    let c = client();
    let mut body: Value = serde_json::from_str(SMALL).unwrap();
    body["label"] = json!("pg run");
    let (code, job) = submit(&c, &b, &body.to_string());
    assert_eq!(code, 202, "{job}");
    let id = job["id"].as_str().unwrap().to_string();
    wait_status(&c, &a, &id, "succeeded", T);
    let (_, page) = get_json(&c, &a.url("/v1/analyses?label=pg%20run"));
    assert_eq!(page["items"][0]["id"], id.as_str());
    assert_eq!(page["items"][0]["label"], "pg run");
    assert_eq!(page["items"].as_array().unwrap().len(), 1);
    body["label"] = json!("renamed");
    let (code, same) = submit(&c, &a, &body.to_string());
    assert_eq!((code, same["label"].as_str()), (200, Some("pg run")));

    // The retention (server a's) removes it within its 4.32 s and a pass of 1 s; then the
    // same request is computed anew, and removed by DELETE on the other server.
    let t0 = Instant::now();
    while c
        .get(b.url(&format!("/v1/analyses/{id}")))
        .send()
        .unwrap()
        .status()
        .as_u16()
        == 200
    {
        assert!(t0.elapsed() < T, "not removed by the retention");
        std::thread::sleep(Duration::from_millis(100));
    }
    let (code, fresh) = submit(&c, &b, SMALL);
    assert_eq!(code, 202, "{fresh}");
    let fid = fresh["id"].as_str().unwrap().to_string();
    wait_status(&c, &b, &fid, "succeeded", T);
    let r = c
        .delete(a.url(&format!("/v1/analyses/{fid}")))
        .send()
        .unwrap();
    assert_eq!(r.status().as_u16(), 204);
    for s in [&a, &b] {
        let r = c
            .get(s.url(&format!("/v1/analyses/{fid}/result")))
            .send()
            .unwrap();
        expect_problem(r, 404);
    }
    let metrics = c.get(a.url("/metrics")).send().unwrap().text().unwrap();
    assert_eq!(
        metric(&metrics, "boomcuf_jobs_removed_retention_total"),
        Some(1.0)
    );
    assert_eq!(
        metric(&metrics, "boomcuf_jobs_removed_deleted_total"),
        Some(1.0)
    );
}

/// The schema of version 1 (the previous release's `PG_MIGRATIONS[0]`, as it was shipped),
/// to check the migration to version 2 on a database that has jobs.
const PG_SCHEMA_V1: &str = "CREATE TABLE boomcuf_schema (version BIGINT NOT NULL);
     INSERT INTO boomcuf_schema (version) VALUES (1);
     CREATE TABLE jobs (
         seq BIGSERIAL PRIMARY KEY, id TEXT NOT NULL UNIQUE, status TEXT NOT NULL,
         input_key BIGINT NOT NULL, input_json TEXT NOT NULL, solver_version TEXT NOT NULL,
         points_done BIGINT NOT NULL DEFAULT 0, points_total BIGINT NOT NULL,
         created_at TEXT NOT NULL, started_at TEXT, finished_at TEXT,
         attempts BIGINT NOT NULL DEFAULT 0, solve_seconds DOUBLE PRECISION, result_json TEXT,
         error_json TEXT, owner TEXT NOT NULL DEFAULT '', worker TEXT,
         lease_until TIMESTAMPTZ, cancel_requested BOOLEAN NOT NULL DEFAULT FALSE);
     CREATE INDEX jobs_by_input ON jobs(input_key, solver_version);
     CREATE INDEX jobs_by_status ON jobs(status, seq);
     CREATE TABLE mode_shapes (
         job_id TEXT NOT NULL REFERENCES jobs(id) ON DELETE CASCADE,
         spin_rad_s DOUBLE PRECISION NOT NULL, stations BIGINT NOT NULL, points BIGINT NOT NULL,
         shapes_json TEXT NOT NULL, PRIMARY KEY (job_id, spin_rad_s, stations, points));
     CREATE TABLE studies (
         seq BIGSERIAL PRIMARY KEY, id TEXT NOT NULL UNIQUE, owner TEXT NOT NULL,
         spec_json TEXT NOT NULL, points_total BIGINT NOT NULL, created_at TEXT NOT NULL,
         cancelled_at TEXT);
     CREATE TABLE study_points (
         study_id TEXT NOT NULL REFERENCES studies(id) ON DELETE CASCADE,
         idx BIGINT NOT NULL, job_id TEXT NOT NULL REFERENCES jobs(id),
         parameters_json TEXT NOT NULL, PRIMARY KEY (study_id, idx));
     CREATE INDEX study_points_by_job ON study_points(job_id);
     INSERT INTO jobs (id, status, input_key, input_json, solver_version, points_total,
         created_at, finished_at, result_json, owner)
     VALUES ('00000000000000aa', 'succeeded', 1, '{}', 'boomcuf 0.0.0', 1,
         '2026-01-01T00:00:00.000Z', '2026-01-01T00:00:01.000Z', '{}', 'addr:127.0.0.1');";

/// A database of schema version 1 with a job in it: the server migrates it (the job kept,
/// without a label), labels work, and the old finished job can be removed.
#[test]
fn a_version_1_database_is_migrated_and_keeps_its_jobs() {
    let Some(pg) = Cluster::start() else { return };
    let out = pg
        .cmd("psql")
        .args([
            "-h",
            "127.0.0.1",
            "-p",
            &pg.port.to_string(),
            "-U",
            "boomcuf",
        ])
        .args([
            "-d",
            "postgres",
            "-v",
            "ON_ERROR_STOP=1",
            "-q",
            "-c",
            PG_SCHEMA_V1,
        ])
        .output()
        .expect("psql");
    assert!(
        out.status.success(),
        "psql: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let dir = TestDir::new();
    let s = server(&dir, &pg, 0);
    assert!(
        s.log_text().contains("migrated the PostgreSQL schema"),
        "{}",
        s.log_text()
    );
    let c = client();
    let (code, old) = get_json(&c, &s.url("/v1/analyses/00000000000000aa"));
    assert_eq!(
        (code, old["status"].as_str()),
        (200, Some("succeeded")),
        "{old}"
    );
    assert!(old["label"].is_null(), "{old}");
    let mut body: Value = serde_json::from_str(SMALL).unwrap();
    body["label"] = json!("after the migration");
    let (code, job) = submit(&c, &s, &body.to_string());
    assert_eq!(
        (code, job["label"].as_str()),
        (202, Some("after the migration"))
    );
    let r = c
        .delete(s.url("/v1/analyses/00000000000000aa"))
        .send()
        .unwrap();
    assert_eq!(r.status().as_u16(), 204);
}

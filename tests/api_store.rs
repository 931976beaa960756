//! The store: a vanished database is noticed, an unwritable data directory is named at
//! start-up, online backup and restore, and the in-place migration of version-1 stores.

mod support;

use serde_json::Value;
use std::path::Path;
use std::process::Command;
use std::time::Duration;
use support::*;

const T: Duration = Duration::from_secs(60);

fn boomcuf(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_boomcuf"))
        .args(args)
        .env_remove("BOOMCUF_DATA_DIR")
        .output()
        .expect("run boomcuf")
}

fn text(out: &std::process::Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// Defect: after the SQLite file was deleted under a running server, it kept accepting jobs
/// (into the unlinked file) and `/readyz` said the store was fine.
#[test]
fn a_deleted_store_is_noticed() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1"]);
    let c = client();
    let (_, job) = submit(&c, &s, SMALL);
    let id = job["id"].as_str().unwrap().to_string();
    wait_status(&c, &s, &id, "succeeded", T);
    let (code, ready) = get_json(&c, &s.url("/readyz"));
    assert_eq!(code, 200, "{ready}");

    let db = dir.data().join("boomcuf.sqlite3");
    for suffix in ["", "-wal", "-shm"] {
        let _ = std::fs::remove_file(format!("{}{suffix}", db.display()));
    }
    let path = db.display().to_string();

    let (code, ready) = get_json(&c, &s.url("/readyz"));
    assert_eq!(code, 503, "{ready}");
    assert_eq!(ready["store"], false, "{ready}");
    assert!(
        ready["reasons"]
            .as_array()
            .unwrap()
            .contains(&Value::from("store_unavailable")),
        "{ready}"
    );
    assert!(
        ready["store_error"].as_str().unwrap_or("").contains(&path),
        "{ready}"
    );
    let r = post_json(&c, &s.url("/v1/analyses"), &small(3, 3.0));
    let p = expect_problem(r, 503);
    assert_eq!(p["type"], "urn:boomcuf:problem:store-unavailable", "{p}");
    assert!(p["detail"].as_str().unwrap().contains(&path), "{p}");
    let text = c.get(s.url("/metrics")).send().unwrap().text().unwrap();
    assert_eq!(metric(&text, "boomcuf_store_up"), Some(0.0), "{text}");
    assert!(s.log_text().contains(&path));
}

/// Defect: a read-only data directory failed start-up with "unable to open database file",
/// without saying which file.
#[test]
fn an_unwritable_data_dir_fails_start_up_naming_the_path() {
    use std::os::unix::fs::{MetadataExt, PermissionsExt};
    use std::os::unix::process::CommandExt;
    let dir = TestDir::new();
    let root = dir.root.path();
    // Root may write anywhere: then the server runs as `nobody`, the way the image runs as
    // an unprivileged user.
    let as_root = std::fs::metadata(root).unwrap().uid() == 0;
    std::fs::set_permissions(root, std::fs::Permissions::from_mode(0o755)).unwrap();
    let ro = root.join("read-only");
    std::fs::create_dir(&ro).unwrap();
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
    let missing = ro.join("sub").join("data");
    // `nobody` may not reach the checkout's `target/` (a clone under a 0700 `mktemp -d`):
    // it runs a copy of the binary placed in the 0755 test root.
    let program = if as_root {
        let copy = root.join("boomcuf");
        std::fs::copy(env!("CARGO_BIN_EXE_boomcuf"), &copy).unwrap();
        std::fs::set_permissions(&copy, std::fs::Permissions::from_mode(0o755)).unwrap();
        copy
    } else {
        std::path::PathBuf::from(env!("CARGO_BIN_EXE_boomcuf"))
    };
    for data in [&ro, &missing] {
        let mut cmd = serve_command_of(&program, data, &[], &[]);
        if as_root {
            cmd.uid(65534).gid(65534);
        }
        let out = cmd
            .stdout(std::process::Stdio::null())
            .output()
            .expect("run");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(err.contains(&data.display().to_string()), "{err}");
        assert!(
            err.contains("Permission denied") || err.contains("not writable"),
            "{err}"
        );
    }
}

fn job_ids(c: &reqwest::blocking::Client, s: &Server) -> Vec<String> {
    let (_, list) = get_json(c, &s.url("/v1/analyses?limit=100"));
    list["items"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j["id"].as_str().unwrap().to_string())
        .collect()
}

#[test]
fn backup_while_serving_then_restore_into_a_fresh_dir() {
    let dir = TestDir::new();
    let c = client();
    let s = dir.start(&["--workers", "1"]);
    let mut ids = Vec::new();
    for k in 1..=3 {
        let (_, v) = submit(&c, &s, &small(3, k as f64));
        ids.push(v["id"].as_str().unwrap().to_string());
    }
    for id in &ids {
        wait_status(&c, &s, id, "succeeded", T);
    }
    let scraped = c.get(s.url("/metrics")).send().unwrap().text().unwrap();
    assert_eq!(metric(&scraped, "boomcuf_store_up"), Some(1.0), "{scraped}");
    let results: Vec<Value> = ids
        .iter()
        .map(|id| get_json(&c, &s.url(&format!("/v1/analyses/{id}/result"))).1)
        .collect();

    // Backup while the server runs (and a job is in flight).
    let (_, running) = submit(&c, &s, &long(500));
    let running = running["id"].as_str().unwrap().to_string();
    let backup = dir
        .root
        .path()
        .join("backups")
        .join("boomcuf-backup.sqlite3");
    let data = dir.data();
    let out = boomcuf(&[
        "backup",
        "--data-dir",
        data.to_str().unwrap(),
        "--out",
        backup.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out));
    assert!(text(&out).contains("4 jobs"), "{}", text(&out));
    // A job submitted after the backup is not in it.
    let (_, later) = submit(&c, &s, &small(3, 9.0));
    let later = later["id"].as_str().unwrap().to_string();

    // Restore refuses a store that a server holds.
    let out = boomcuf(&[
        "restore",
        backup.to_str().unwrap(),
        "--data-dir",
        data.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    assert!(text(&out).contains("server"), "{}", text(&out));
    drop(s);

    // Restore into a fresh directory; a server started on it has the jobs and results.
    let fresh = dir.root.path().join("restored");
    let out = boomcuf(&[
        "restore",
        backup.to_str().unwrap(),
        "--data-dir",
        fresh.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out));
    let s = Server::start(&fresh, dir.root.path(), &["--workers", "1"]);
    for (id, result) in ids.iter().zip(&results) {
        let (code, v) = get_json(&c, &s.url(&format!("/v1/analyses/{id}")));
        assert_eq!(
            (code, v["status"].as_str()),
            (200, Some("succeeded")),
            "{v}"
        );
        let (_, r) = get_json(&c, &s.url(&format!("/v1/analyses/{id}/result")));
        assert_eq!(&r, result);
    }
    let listed = job_ids(&c, &s);
    assert!(listed.contains(&running), "{listed:?}");
    assert!(!listed.contains(&later), "{listed:?}");
    // The job that was in flight at backup time is queued again (or already running).
    let (_, v) = get_json(&c, &s.url(&format!("/v1/analyses/{running}")));
    assert!(v["status"] == "queued" || v["status"] == "running", "{v}");

    // Restoring over a store that has jobs needs --force.
    drop(s);
    let out = boomcuf(&[
        "restore",
        backup.to_str().unwrap(),
        "--data-dir",
        fresh.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    assert!(text(&out).contains("--force"), "{}", text(&out));
    // Backing up a directory without a store names it.
    let empty = dir.root.path().join("empty");
    let out = boomcuf(&[
        "backup",
        "--data-dir",
        empty.to_str().unwrap(),
        "--out",
        dir.root.path().join("x.sqlite3").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out).contains(empty.to_str().unwrap()),
        "{}",
        text(&out)
    );
}

/// The version-1 schema, as the first release created it.
const V1_SCHEMA: &str = "
    CREATE TABLE jobs (
        seq            INTEGER PRIMARY KEY AUTOINCREMENT,
        id             TEXT NOT NULL UNIQUE,
        status         TEXT NOT NULL,
        input_key      INTEGER NOT NULL,
        input_json     TEXT NOT NULL,
        solver_version TEXT NOT NULL,
        points_done    INTEGER NOT NULL DEFAULT 0,
        points_total   INTEGER NOT NULL,
        created_at     TEXT NOT NULL,
        started_at     TEXT,
        finished_at    TEXT,
        attempts       INTEGER NOT NULL DEFAULT 0,
        solve_seconds  REAL,
        result_json    TEXT,
        error_json     TEXT
    );
    CREATE INDEX jobs_by_input ON jobs(input_key, solver_version);
    CREATE INDEX jobs_by_status ON jobs(status, seq);
    CREATE TABLE mode_shapes (
        job_id      TEXT NOT NULL REFERENCES jobs(id) ON DELETE CASCADE,
        spin_rad_s  REAL NOT NULL,
        stations    INTEGER NOT NULL,
        points      INTEGER NOT NULL,
        shapes_json TEXT NOT NULL,
        PRIMARY KEY (job_id, spin_rad_s, stations, points)
    );
    PRAGMA user_version = 1;";

fn user_version(db: &Path) -> i64 {
    let conn = rusqlite::Connection::open(db).unwrap();
    conn.query_row("PRAGMA user_version", [], |r| r.get(0))
        .unwrap()
}

#[test]
fn a_version_1_store_is_migrated_in_place() {
    let dir = TestDir::new();
    let c = client();
    // A job computed by the current service, then its row written into a version-1 store.
    let s = dir.start(&["--workers", "1"]);
    let (_, v) = submit(&c, &s, SMALL);
    let id = v["id"].as_str().unwrap().to_string();
    wait_status(&c, &s, &id, "succeeded", T);
    let (_, result) = get_json(&c, &s.url(&format!("/v1/analyses/{id}/result")));
    let (_, input) = get_json(&c, &s.url(&format!("/v1/analyses/{id}/input")));
    let (_, status) = get_json(&c, &s.url(&format!("/v1/analyses/{id}")));
    drop(s);

    let old = dir.root.path().join("v1");
    std::fs::create_dir(&old).unwrap();
    let db = old.join("boomcuf.sqlite3");
    {
        let conn = rusqlite::Connection::open(&db).unwrap();
        conn.execute_batch(V1_SCHEMA).unwrap();
        conn.execute(
            "INSERT INTO jobs (id, status, input_key, input_json, solver_version, points_done, \
             points_total, created_at, started_at, finished_at, attempts, solve_seconds, \
             result_json) VALUES (?1, 'succeeded', 0, ?2, ?3, 5, 5, '2026-01-01T00:00:00.000Z', \
             '2026-01-01T00:00:00.001Z', '2026-01-01T00:00:01.000Z', 1, 0.5, ?4)",
            rusqlite::params![
                id,
                input.to_string(),
                status["solver_version"].as_str().unwrap(),
                result.to_string()
            ],
        )
        .unwrap();
    }
    assert_eq!(user_version(&db), 1);

    let s = Server::start(&old, dir.root.path(), &["--workers", "1"]);
    let (code, v) = get_json(&c, &s.url(&format!("/v1/analyses/{id}")));
    assert_eq!(
        (code, v["status"].as_str()),
        (200, Some("succeeded")),
        "{v}"
    );
    let (_, r) = get_json(&c, &s.url(&format!("/v1/analyses/{id}/result")));
    assert_eq!(r, result);
    // New jobs are stored with their owner.
    let (code, v) = submit(&c, &s, &small(3, 2.0));
    assert_eq!(code, 202, "{v}");
    wait_status(&c, &s, v["id"].as_str().unwrap(), "succeeded", T);
    assert!(
        s.log_text().contains("migrated the store"),
        "{}",
        s.log_text()
    );
    drop(s);
    // Migrated to the current schema (4 since the jobs' labels).
    assert_eq!(user_version(&db), 4);
    let conn = rusqlite::Connection::open(&db).unwrap();
    let rows: Vec<(String, Option<String>)> = conn
        .prepare("SELECT owner, label FROM jobs ORDER BY seq")
        .unwrap()
        .query_map([], |r| Ok((r.get(0)?, r.get(1)?)))
        .unwrap()
        .map(|r| r.unwrap())
        .collect();
    assert_eq!(
        rows,
        [(String::new(), None), ("addr:127.0.0.1".to_string(), None)]
    );
}

//! `boomcuf backup` and `boomcuf restore`: copies of the store with SQLite's online backup
//! API (a consistent snapshot, also while a server runs and writes).
//!
//! * `backup --data-dir DIR --out FILE`: reads `DIR/boomcuf.sqlite3` in one read transaction
//!   (WAL: the server goes on writing meanwhile), writes a self-contained file (rollback
//!   journal, not WAL), checks it (`PRAGMA integrity_check`), then renames it into place.
//! * `restore FILE --data-dir DIR [--force]`: checks FILE is a boomcuf store this program can
//!   read, takes the data directory's lock (a running server holds it: the restore is refused),
//!   refuses to replace a store that has jobs unless `--force`, then copies FILE into
//!   `DIR/boomcuf.sqlite3`. The next server start migrates an older schema and re-queues the
//!   jobs that were queued or running when the backup was taken.

use super::store::{self, StoreError, DB_FILE, SCHEMA_VERSION};
use rusqlite::backup::{Backup, StepResult};
use rusqlite::{Connection, OpenFlags};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// What a backup or restore copied.
#[derive(Debug)]
pub struct Copied {
    pub jobs: u64,
    pub schema_version: i64,
    pub path: PathBuf,
}

fn open_err(path: &Path) -> impl Fn(rusqlite::Error) -> StoreError + '_ {
    move |source| StoreError::Open {
        path: path.display().to_string(),
        source,
    }
}

/// Opens a store read-only and checks it is one this program can read.
fn open_source(path: &Path) -> Result<(Connection, i64), StoreError> {
    if !path.is_file() {
        return Err(StoreError::Io {
            path: path.display().to_string(),
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "no store file there"),
        });
    }
    let at = open_err(path);
    let conn = Connection::open_with_flags(
        path,
        OpenFlags::SQLITE_OPEN_READ_ONLY | OpenFlags::SQLITE_OPEN_NO_MUTEX,
    )
    .map_err(&at)?;
    conn.busy_timeout(Duration::from_secs(10)).map_err(&at)?;
    let version: i64 = conn
        .query_row("PRAGMA user_version", [], |r| r.get(0))
        .map_err(&at)?;
    let has_jobs: bool = conn
        .query_row(
            "SELECT COUNT(*) > 0 FROM sqlite_master WHERE type = 'table' AND name = 'jobs'",
            [],
            |r| r.get(0),
        )
        .map_err(&at)?;
    if !has_jobs || !(1..=SCHEMA_VERSION).contains(&version) {
        return Err(StoreError::Corrupt(format!(
            "{} is not a boomcuf store this program can read (schema version {version}; \
             this program reads 1 to {SCHEMA_VERSION})",
            path.display()
        )));
    }
    Ok((conn, version))
}

/// Copies every page of `src` into `dst` in one step (one read transaction on `src`).
fn copy(src: &Connection, dst: &mut Connection, dst_path: &Path) -> Result<(), StoreError> {
    let at = open_err(dst_path);
    let backup = Backup::new(src, dst).map_err(&at)?;
    for _ in 0..600 {
        match backup.step(-1).map_err(&at)? {
            StepResult::Done => return Ok(()),
            // The source or destination is locked for a moment: try again.
            StepResult::Busy | StepResult::Locked => std::thread::sleep(Duration::from_millis(50)),
            StepResult::More => {}
            _ => std::thread::sleep(Duration::from_millis(50)),
        }
    }
    Err(StoreError::Unavailable {
        path: dst_path.display().to_string(),
        reason: "the copy did not complete within 30 s (the store stayed locked)".to_string(),
    })
}

fn count_jobs(conn: &Connection, path: &Path) -> Result<u64, StoreError> {
    let n: i64 = conn
        .query_row("SELECT COUNT(*) FROM jobs", [], |r| r.get(0))
        .map_err(open_err(path))?;
    Ok(n.max(0) as u64)
}

/// Backs up the store of `data_dir` into `out` (atomically: a partial file is never left
/// under that name). Works while a server runs on `data_dir`.
pub fn backup(data_dir: &Path, out: &Path) -> Result<Copied, StoreError> {
    let src_path = data_dir.join(DB_FILE);
    let (src, version) = open_source(&src_path)?;
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|source| StoreError::Io {
            path: dir.display().to_string(),
            source,
        })?;
    }
    let partial = PathBuf::from(format!("{}.partial", out.display()));
    let _ = std::fs::remove_file(&partial);
    let at = open_err(&partial);
    let mut dst = Connection::open(&partial).map_err(&at)?;
    copy(&src, &mut dst, &partial)?;
    drop(src);
    // A self-contained file: no -wal beside it.
    let _: String = dst
        .query_row("PRAGMA journal_mode=DELETE", [], |r| r.get(0))
        .map_err(&at)?;
    let check: String = dst
        .query_row("PRAGMA integrity_check", [], |r| r.get(0))
        .map_err(&at)?;
    if check != "ok" {
        return Err(StoreError::Corrupt(format!(
            "the copy {} failed its integrity check: {check}",
            partial.display()
        )));
    }
    let jobs = count_jobs(&dst, &partial)?;
    dst.close().map_err(|(_, e)| at(e))?;
    std::fs::rename(&partial, out).map_err(|source| StoreError::Io {
        path: out.display().to_string(),
        source,
    })?;
    Ok(Copied {
        jobs,
        schema_version: version,
        path: out.to_path_buf(),
    })
}

/// Restores `file` (a backup) as the store of `data_dir`. Refused while a server holds the
/// store, and over a store with jobs unless `force`.
pub fn restore(file: &Path, data_dir: &Path, force: bool) -> Result<Copied, StoreError> {
    let (src, version) = open_source(file)?;
    store::prepare_data_dir(data_dir)?;
    let _lock = store::lock_data_dir(data_dir).map_err(|e| match e {
        StoreError::Locked { dir, pid } => StoreError::Unavailable {
            path: dir,
            reason: format!(
                "a boomcuf server (pid {pid}) holds this store; stop it before restoring"
            ),
        },
        other => other,
    })?;
    let dst_path = data_dir.join(DB_FILE);
    let at = open_err(&dst_path);
    if dst_path.exists() && !force {
        let existing = Connection::open_with_flags(&dst_path, OpenFlags::SQLITE_OPEN_READ_ONLY)
            .ok()
            .and_then(|c| count_jobs(&c, &dst_path).ok())
            .unwrap_or(0);
        if existing > 0 {
            return Err(StoreError::Corrupt(format!(
                "{} already holds a store with {existing} jobs; pass --force to replace it \
                 (back it up first with `boomcuf backup`)",
                dst_path.display()
            )));
        }
    }
    let mut dst = Connection::open(&dst_path).map_err(&at)?;
    dst.busy_timeout(Duration::from_secs(10)).map_err(&at)?;
    copy(&src, &mut dst, &dst_path)?;
    let jobs = count_jobs(&dst, &dst_path)?;
    dst.close().map_err(|(_, e)| at(e))?;
    Ok(Copied {
        jobs,
        schema_version: version,
        path: dst_path.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::service::store::SqliteStore as Store;

    #[test]
    fn backup_of_an_open_store_restores_elsewhere() {
        let a = tempfile::tempdir().unwrap();
        let store = Store::open(a.path()).unwrap();
        store
            .insert("j1", "{}", "v", 1, "addr:1.2.3.4", None)
            .unwrap();
        let out = a.path().join("copies").join("b.sqlite3");
        let copied = backup(a.path(), &out).unwrap();
        assert_eq!((copied.jobs, copied.schema_version), (1, SCHEMA_VERSION));
        assert!(!Path::new(&format!("{}.partial", out.display())).exists());
        // Refused while the store is held (here by `store`), allowed into a fresh directory.
        let e = restore(&out, a.path(), true).unwrap_err();
        assert!(e.to_string().contains("stop it"), "{e}");
        let b = tempfile::tempdir().unwrap();
        assert_eq!(restore(&out, b.path(), false).unwrap().jobs, 1);
        let e = restore(&out, b.path(), false).unwrap_err();
        assert!(e.to_string().contains("--force"), "{e}");
        assert_eq!(restore(&out, b.path(), true).unwrap().jobs, 1);
        let restored = Store::open(b.path()).unwrap();
        let j = restored.get("j1").unwrap().unwrap();
        assert_eq!(j.owner, "addr:1.2.3.4");
        // Not a store.
        let junk = b.path().join("junk");
        std::fs::write(&junk, "not sqlite").unwrap();
        assert!(restore(&junk, a.path(), true).is_err());
        assert!(backup(&b.path().join("nothing"), &junk).is_err());
    }
}

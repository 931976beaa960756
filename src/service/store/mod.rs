//! The embedded SQLite store (WAL): jobs with their canonical input, result, error,
//! timestamps and owner, plus a cache of computed mode-shape meshes. One connection behind a
//! mutex; every call is short, and the HTTP layer calls it from blocking threads only.
//!
//! The store notices when it is gone: the database file's identity (device, inode) at open
//! time is compared with the path's on every submission and readiness check, and readiness
//! also takes (and drops) the write lock (`BEGIN IMMEDIATE; ROLLBACK`). A server holds an
//! exclusive lock on `boomcuf.lock` in the data directory for its lifetime, so that a second
//! server, or a restore, cannot open the same store.

mod api;
mod postgres;
mod schema;
mod sqlite;
mod studies;
#[cfg(test)]
mod tests;
mod tidy;

pub use api::{CancelRequest, JobStore, Removal, Store};
pub use postgres::PgStore;
use schema::FileId;
pub use schema::{lock_data_dir, prepare_data_dir, SCHEMA_VERSION};
pub use studies::{NewStudyPoint, StudyPointRecord, StudyRecord};

use rusqlite::{params, Connection, OptionalExtension, Row};
use serde::{Deserialize, Serialize};
use std::fs::File;
use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard};
use utoipa::ToSchema;

/// File name of the database inside the data directory.
pub const DB_FILE: &str = "boomcuf.sqlite3";

/// File name of the lock a server holds on its data directory.
pub const LOCK_FILE: &str = "boomcuf.lock";

/// Where a job is in its life.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum JobState {
    Queued,
    Running,
    Succeeded,
    Failed,
    Cancelled,
}

impl JobState {
    pub const ALL: [JobState; 5] = [
        JobState::Queued,
        JobState::Running,
        JobState::Succeeded,
        JobState::Failed,
        JobState::Cancelled,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            JobState::Queued => "queued",
            JobState::Running => "running",
            JobState::Succeeded => "succeeded",
            JobState::Failed => "failed",
            JobState::Cancelled => "cancelled",
        }
    }

    pub fn parse(s: &str) -> Option<JobState> {
        JobState::ALL.into_iter().find(|st| st.as_str() == s)
    }

    pub fn is_terminal(self) -> bool {
        matches!(
            self,
            JobState::Succeeded | JobState::Failed | JobState::Cancelled
        )
    }
}

/// Why a job failed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct JobError {
    /// `solver` (the solver could not compute this model), `internal` (a bug: the solver
    /// panicked) or `input` (the stored input no longer parses).
    pub kind: String,
    pub message: String,
}

/// One row of the `jobs` table (without the result, which can be large).
#[derive(Clone, Debug, PartialEq)]
pub struct JobRecord {
    pub id: String,
    /// Insertion order; the list is sorted on it and the cursor encodes it.
    pub seq: i64,
    pub state: JobState,
    /// Canonical JSON of the validated request.
    pub input_json: String,
    pub solver_version: String,
    pub points_done: usize,
    pub points_total: usize,
    pub created_at: String,
    pub started_at: Option<String>,
    pub finished_at: Option<String>,
    /// How many times a worker started this job (more than 1 after a restart).
    pub attempts: u32,
    pub solve_seconds: Option<f64>,
    pub error: Option<JobError>,
    /// Who submitted it (`token:NAME` or `addr:IP`); empty for jobs stored before owners were.
    pub owner: String,
    /// The submitter's free-text name of the job (not part of its identity); `None` for jobs
    /// submitted without one and for study points.
    pub label: Option<String>,
}

#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("database: {0}")]
    Sql(#[from] rusqlite::Error),
    #[error("data directory {path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error(
        "data directory {path} is not writable: {source} (the store creates {DB_FILE} and its \
         -wal and -shm files there; check the directory's owner and mode, or the volume's \
         read-only flag)"
    )]
    NotWritable {
        path: String,
        source: std::io::Error,
    },
    #[error("cannot open the store {path}: {source}")]
    Open {
        path: String,
        source: rusqlite::Error,
    },
    #[error(
        "the store in {dir} is in use by another process (pid {pid}; lock file {dir}/{LOCK_FILE}): \
         is a boomcuf server running on it?"
    )]
    Locked { dir: String, pid: String },
    #[error("the store {path} is unavailable: {reason}")]
    Unavailable { path: String, reason: String },
    #[error("stored data is inconsistent: {0}")]
    Corrupt(String),
    #[error("database (PostgreSQL): {0}")]
    Postgres(String),
}

pub struct SqliteStore {
    conn: Mutex<Connection>,
    /// The data directory (its file system's free space is checked).
    data_dir: PathBuf,
    /// The database file.
    path: PathBuf,
    /// Below this much free space on the data directory's file system the store refuses jobs
    /// (`--store-min-free-mib`).
    min_free_bytes: u64,
    /// The last write error that meant the store cannot take writes (full, read-only, I/O,
    /// damaged); cleared by a [`SqliteStore::health`] check that passes.
    fault: Mutex<Option<String>>,
    /// When `PRAGMA quick_check` last passed (it reads the whole file: at most every
    /// [`INTEGRITY_EVERY`]).
    checked: Mutex<Option<std::time::Instant>>,
    /// Its identity when it was opened (`None` where the platform has no inodes).
    identity: Option<FileId>,
    /// The exclusive lock on the data directory, held as long as the store is open.
    _lock: File,
}

const NOW: &str = "strftime('%Y-%m-%dT%H:%M:%fZ','now')";

/// The one-row table of the health check's write probe (not part of the schema's versions:
/// created at open if missing, ignored by everything else).
pub(crate) const PROBE_TABLE_SQL: &str =
    "CREATE TABLE IF NOT EXISTS store_probe (id INTEGER PRIMARY KEY, at TEXT NOT NULL);";

/// How often the health check re-runs `PRAGMA quick_check` (at most).
const INTEGRITY_EVERY: std::time::Duration = std::time::Duration::from_secs(10);

/// Free bytes for unprivileged users on the file system of `dir`, if it can be read.
fn free_bytes(dir: &std::path::Path) -> Option<u64> {
    use std::os::unix::ffi::OsStrExt;
    let c = std::ffi::CString::new(dir.as_os_str().as_bytes()).ok()?;
    // SAFETY: statvfs writes only the struct passed; `c` is a valid C string.
    let mut st: libc::statvfs = unsafe { std::mem::zeroed() };
    let rc = unsafe { libc::statvfs(c.as_ptr(), &mut st) };
    (rc == 0).then(|| (st.f_bavail as u64).saturating_mul(st.f_frsize as u64))
}

const JOB_COLUMNS: &str = "id, seq, status, input_json, solver_version, points_done, \
     points_total, created_at, started_at, finished_at, attempts, solve_seconds, error_json, \
     owner, label";

fn job_from_row(row: &Row<'_>) -> rusqlite::Result<JobRecord> {
    let status: String = row.get(2)?;
    let error_json: Option<String> = row.get(12)?;
    let (state, error) = stored_state(&status, error_json.as_deref());
    Ok(JobRecord {
        id: row.get(0)?,
        seq: row.get(1)?,
        state,
        input_json: row.get(3)?,
        solver_version: row.get(4)?,
        points_done: row.get::<_, i64>(5)?.max(0) as usize,
        points_total: row.get::<_, i64>(6)?.max(0) as usize,
        created_at: row.get(7)?,
        started_at: row.get(8)?,
        finished_at: row.get(9)?,
        attempts: row.get::<_, i64>(10)?.max(0) as u32,
        solve_seconds: row.get(11)?,
        error,
        owner: row.get(13)?,
        label: row.get(14)?,
    })
}

/// The state and error of a stored row. An unknown status (no version of this program writes
/// one) or an error record that does not parse is shown, not hidden: the state reads as
/// `failed` with a `store` error saying what was found.
pub(crate) fn stored_state(status: &str, error_json: Option<&str>) -> (JobState, Option<JobError>) {
    let error = error_json.map(|text| {
        serde_json::from_str(text).unwrap_or_else(|e| JobError {
            kind: "store".to_string(),
            message: format!(
                "the stored error record does not parse ({e}): {}",
                text.chars().take(200).collect::<String>()
            ),
        })
    });
    match JobState::parse(status) {
        Some(state) => (state, error),
        None => (
            JobState::Failed,
            Some(JobError {
                kind: "store".to_string(),
                message: format!(
                    "the stored status `{}` is not one this program knows (shown as failed){}",
                    status.chars().take(40).collect::<String>(),
                    error
                        .map(|e| format!("; its error: {}: {}", e.kind, e.message))
                        .unwrap_or_default()
                ),
            }),
        ),
    }
}

/// 64-bit FNV-1a: an index key for the canonical input (equality is checked on the text).
pub fn input_key(canonical: &str) -> i64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in canonical.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h as i64
}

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
mod studies;
#[cfg(test)]
mod tests;

pub use api::{CancelRequest, JobStore, Store};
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
     owner";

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

impl SqliteStore {
    fn unavailable(&self, reason: impl Into<String>) -> StoreError {
        StoreError::Unavailable {
            path: self.path.display().to_string(),
            reason: reason.into(),
        }
    }

    /// Refuses jobs below this much free space on the data directory's file system.
    pub fn with_min_free_bytes(mut self, bytes: u64) -> SqliteStore {
        self.min_free_bytes = bytes;
        self
    }

    /// Can the store take a job? The file is the one opened ([`Self::check_file`]), its file
    /// system has `--store-min-free-mib` free, and, once a write failed, a health check passes
    /// again. A `stat`, a `statvfs` and a lock (and the check while faulty): cheap, on every
    /// submission.
    pub fn check_identity(&self) -> Result<(), StoreError> {
        self.check_file()?;
        self.check_free_space()?;
        let fault = self.fault.lock().unwrap_or_else(|e| e.into_inner()).clone();
        match fault {
            // Faulty since a write failed: a health check (its probe write) decides, so that
            // the store takes jobs again as soon as it can, probes or not.
            Some(_) => self.health(),
            None => Ok(()),
        }
    }

    fn check_free_space(&self) -> Result<(), StoreError> {
        match free_bytes(&self.data_dir) {
            Some(free) if free < self.min_free_bytes => Err(self.unavailable(format!(
                "its file system has {:.1} MiB free, below the {:.0} MiB the store needs \
                 (--store-min-free-mib); free some space",
                free as f64 / 1048576.0,
                self.min_free_bytes as f64 / 1048576.0
            ))),
            _ => Ok(()),
        }
    }

    /// Is the path still the file the store opened? (Deleted or replaced: the service would
    /// write into an unlinked file, lost at the next start.) One `stat`: cheap.
    fn check_file(&self) -> Result<(), StoreError> {
        match std::fs::metadata(&self.path) {
            Ok(meta) if FileId::of(&meta) == self.identity => Ok(()),
            Ok(_) => Err(self.unavailable(
                "the database file was replaced since the service opened it; restart the \
                 service to use the new file",
            )),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Err(self.unavailable(
                "the database file was deleted while the service ran; what it stored since is \
                 lost at the next start (restore a backup with `boomcuf restore`, then restart)",
            )),
            Err(e) => Err(self.unavailable(format!("cannot stat the database file: {e}"))),
        }
    }

    /// Readiness: the file is the one opened, its file system has room, the file passes
    /// `PRAGMA quick_check` (re-run at most every [`INTEGRITY_EVERY`]) and a write commits
    /// (one row of `store_probe`). A pass clears the fault of an earlier failed write.
    pub fn health(&self) -> Result<(), StoreError> {
        self.check_file()?;
        self.check_free_space()?;
        let conn = self.conn();
        let due = self
            .checked
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .is_none_or(|t| t.elapsed() >= INTEGRITY_EVERY);
        if due {
            schema::check_integrity(&conn, &self.path.display().to_string())
                .map_err(|e| self.unavailable(e.to_string()))?;
            *self.checked.lock().unwrap_or_else(|e| e.into_inner()) =
                Some(std::time::Instant::now());
        }
        conn.execute(
            &format!("INSERT OR REPLACE INTO store_probe (id, at) VALUES (1, {NOW})"),
            [],
        )
        .map_err(|e| self.unavailable(format!("cannot write: {e}")))?;
        drop(conn);
        *self.fault.lock().unwrap_or_else(|e| e.into_inner()) = None;
        Ok(())
    }

    /// A write error that means the store cannot take jobs (read-only, full, I/O) as
    /// `Unavailable`; others unchanged.
    fn write_error(&self, e: rusqlite::Error) -> StoreError {
        use rusqlite::ErrorCode as C;
        match e.sqlite_error_code() {
            Some(
                C::ReadOnly
                | C::DiskFull
                | C::CannotOpen
                | C::SystemIoFailure
                | C::NotADatabase
                | C::DatabaseCorrupt
                | C::PermissionDenied,
            ) => {
                *self.fault.lock().unwrap_or_else(|p| p.into_inner()) = Some(e.to_string());
                self.unavailable(e.to_string())
            }
            _ => StoreError::Sql(e),
        }
    }

    fn conn(&self) -> MutexGuard<'_, Connection> {
        // A panic while holding the lock cannot leave SQLite inconsistent (transactions roll
        // back on drop), so a poisoned lock is still usable.
        self.conn.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The newest job with this canonical input and solver version that is not failed or
    /// cancelled (a failed or cancelled job is recomputed on a new submission).
    pub fn find_identical(
        &self,
        canonical: &str,
        solver_version: &str,
    ) -> Result<Option<JobRecord>, StoreError> {
        let sql = format!(
            "SELECT {JOB_COLUMNS} FROM jobs WHERE input_key = ?1 AND solver_version = ?2 \
             AND input_json = ?3 AND status IN ('queued','running','succeeded') \
             ORDER BY seq DESC LIMIT 1"
        );
        Ok(self
            .conn()
            .query_row(
                &sql,
                params![input_key(canonical), solver_version, canonical],
                job_from_row,
            )
            .optional()?)
    }

    /// Inserts a new queued job submitted by `owner`.
    pub fn insert(
        &self,
        id: &str,
        canonical: &str,
        solver_version: &str,
        points_total: usize,
        owner: &str,
    ) -> Result<JobRecord, StoreError> {
        let conn = self.conn();
        conn.execute(
            &format!(
                "INSERT INTO jobs (id, status, input_key, input_json, solver_version, \
                 points_total, created_at, owner) VALUES (?1, 'queued', ?2, ?3, ?4, ?5, {NOW}, ?6)"
            ),
            params![
                id,
                input_key(canonical),
                canonical,
                solver_version,
                points_total as i64,
                owner
            ],
        )
        .map_err(|e| self.write_error(e))?;
        drop(conn);
        self.get(id)?
            .ok_or_else(|| StoreError::Corrupt(format!("job {id} vanished after insert")))
    }

    pub fn get(&self, id: &str) -> Result<Option<JobRecord>, StoreError> {
        let sql = format!("SELECT {JOB_COLUMNS} FROM jobs WHERE id = ?1");
        Ok(self
            .conn()
            .query_row(&sql, params![id], job_from_row)
            .optional()?)
    }

    /// The stored result JSON of a succeeded job.
    pub fn result_json(&self, id: &str) -> Result<Option<String>, StoreError> {
        Ok(self
            .conn()
            .query_row(
                "SELECT result_json FROM jobs WHERE id = ?1",
                params![id],
                |r| r.get::<_, Option<String>>(0),
            )
            .optional()?
            .flatten())
    }

    /// Jobs newest first, optionally only those in `states`, strictly older than `before_seq`.
    pub fn list(
        &self,
        states: &[JobState],
        before_seq: Option<i64>,
        limit: usize,
    ) -> Result<Vec<JobRecord>, StoreError> {
        let mut sql = format!("SELECT {JOB_COLUMNS} FROM jobs WHERE seq < ?1");
        if !states.is_empty() {
            let list: Vec<String> = states.iter().map(|s| format!("'{}'", s.as_str())).collect();
            sql.push_str(&format!(" AND status IN ({})", list.join(",")));
        }
        sql.push_str(" ORDER BY seq DESC LIMIT ?2");
        let conn = self.conn();
        let mut stmt = conn.prepare(&sql)?;
        let rows = stmt.query_map(
            params![before_seq.unwrap_or(i64::MAX), limit as i64],
            job_from_row,
        )?;
        Ok(rows.collect::<Result<Vec<_>, _>>()?)
    }

    /// Queued -> running (one more attempt). False if the job is not queued any more.
    pub fn mark_running(&self, id: &str) -> Result<bool, StoreError> {
        let n = self
            .conn()
            .execute(
                &format!(
                    "UPDATE jobs SET status = 'running', started_at = {NOW}, points_done = 0, \
                 attempts = attempts + 1 WHERE id = ?1 AND status = 'queued'"
                ),
                params![id],
            )
            .map_err(|e| self.write_error(e))?;
        Ok(n == 1)
    }

    pub fn mark_succeeded(
        &self,
        id: &str,
        result_json: &str,
        points_done: usize,
        solve_seconds: f64,
    ) -> Result<(), StoreError> {
        self.conn()
            .execute(
                &format!(
                    "UPDATE jobs SET status = 'succeeded', finished_at = {NOW}, result_json = ?2, \
                 points_done = ?3, solve_seconds = ?4, error_json = NULL WHERE id = ?1"
                ),
                params![id, result_json, points_done as i64, solve_seconds],
            )
            .map_err(|e| self.write_error(e))?;
        Ok(())
    }

    pub fn mark_failed(
        &self,
        id: &str,
        error: &JobError,
        points_done: usize,
        solve_seconds: Option<f64>,
    ) -> Result<(), StoreError> {
        let error_json = serde_json::to_string(error).unwrap_or_else(|_| "{}".to_string());
        self.conn()
            .execute(
                &format!(
                    "UPDATE jobs SET status = 'failed', finished_at = {NOW}, error_json = ?2, \
                 points_done = ?3, solve_seconds = ?4 WHERE id = ?1"
                ),
                params![id, error_json, points_done as i64, solve_seconds],
            )
            .map_err(|e| self.write_error(e))?;
        Ok(())
    }

    /// Queued or running -> cancelled. False if the job had already finished.
    pub fn mark_cancelled(&self, id: &str, points_done: usize) -> Result<bool, StoreError> {
        let n = self
            .conn()
            .execute(
                &format!(
                    "UPDATE jobs SET status = 'cancelled', finished_at = {NOW}, points_done = ?2 \
                 WHERE id = ?1 AND status IN ('queued','running')"
                ),
                params![id, points_done as i64],
            )
            .map_err(|e| self.write_error(e))?;
        Ok(n == 1)
    }

    /// Running -> queued (shutdown before the job finished: it runs again at the next start).
    pub fn requeue(&self, id: &str) -> Result<(), StoreError> {
        self.conn()
            .execute(
                "UPDATE jobs SET status = 'queued', started_at = NULL, points_done = 0 \
             WHERE id = ?1 AND status = 'running'",
                params![id],
            )
            .map_err(|e| self.write_error(e))?;
        Ok(())
    }

    /// At start-up: jobs left running by a previous process go back to the queue; returns
    /// every queued job, oldest first.
    pub fn recover(&self) -> Result<Vec<JobRecord>, StoreError> {
        let conn = self.conn();
        conn.execute(
            "UPDATE jobs SET status = 'queued', started_at = NULL, points_done = 0 \
             WHERE status = 'running'",
            [],
        )?;
        let sql = format!("SELECT {JOB_COLUMNS} FROM jobs WHERE status = 'queued' ORDER BY seq");
        let mut stmt = conn.prepare(&sql)?;
        let rows = stmt.query_map([], job_from_row)?;
        Ok(rows.collect::<Result<Vec<_>, _>>()?)
    }

    /// Number of jobs in each state (states with none included, as 0).
    pub fn counts(&self) -> Result<Vec<(JobState, u64)>, StoreError> {
        let conn = self.conn();
        let mut stmt = conn.prepare("SELECT status, COUNT(*) FROM jobs GROUP BY status")?;
        let rows = stmt.query_map([], |r| Ok((r.get::<_, String>(0)?, r.get::<_, i64>(1)?)))?;
        let mut out: Vec<(JobState, u64)> = JobState::ALL.iter().map(|&s| (s, 0)).collect();
        for row in rows {
            let (status, n) = row?;
            if let Some(slot) = out.iter_mut().find(|(s, _)| s.as_str() == status) {
                slot.1 = n.max(0) as u64;
            }
        }
        Ok(out)
    }

    pub fn cached_shapes(
        &self,
        id: &str,
        spin_rad_s: f64,
        stations: usize,
        points: usize,
    ) -> Result<Option<String>, StoreError> {
        Ok(self
            .conn()
            .query_row(
                "SELECT shapes_json FROM mode_shapes WHERE job_id = ?1 AND spin_rad_s = ?2 \
                 AND stations = ?3 AND points = ?4",
                params![id, spin_rad_s, stations as i64, points as i64],
                |r| r.get(0),
            )
            .optional()?)
    }

    pub fn cache_shapes(
        &self,
        id: &str,
        spin_rad_s: f64,
        stations: usize,
        points: usize,
        shapes_json: &str,
    ) -> Result<(), StoreError> {
        self.conn().execute(
            "INSERT OR REPLACE INTO mode_shapes (job_id, spin_rad_s, stations, points, \
             shapes_json) VALUES (?1, ?2, ?3, ?4, ?5)",
            params![id, spin_rad_s, stations as i64, points as i64, shapes_json],
        )?;
        Ok(())
    }
}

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
    /// The database file.
    path: PathBuf,
    /// Its identity when it was opened (`None` where the platform has no inodes).
    identity: Option<FileId>,
    /// The exclusive lock on the data directory, held as long as the store is open.
    _lock: File,
}

const NOW: &str = "strftime('%Y-%m-%dT%H:%M:%fZ','now')";

const JOB_COLUMNS: &str = "id, seq, status, input_json, solver_version, points_done, \
     points_total, created_at, started_at, finished_at, attempts, solve_seconds, error_json, \
     owner";

fn job_from_row(row: &Row<'_>) -> rusqlite::Result<JobRecord> {
    let status: String = row.get(2)?;
    let error_json: Option<String> = row.get(12)?;
    Ok(JobRecord {
        id: row.get(0)?,
        seq: row.get(1)?,
        // An unknown status cannot be written by this code; read it as failed.
        state: JobState::parse(&status).unwrap_or(JobState::Failed),
        input_json: row.get(3)?,
        solver_version: row.get(4)?,
        points_done: row.get::<_, i64>(5)?.max(0) as usize,
        points_total: row.get::<_, i64>(6)?.max(0) as usize,
        created_at: row.get(7)?,
        started_at: row.get(8)?,
        finished_at: row.get(9)?,
        attempts: row.get::<_, i64>(10)?.max(0) as u32,
        solve_seconds: row.get(11)?,
        error: error_json.and_then(|s| serde_json::from_str(&s).ok()),
        owner: row.get(13)?,
    })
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

    /// Is the path still the file the store opened? (Deleted or replaced: the service would
    /// write into an unlinked file, lost at the next start.) One `stat`: cheap.
    pub fn check_identity(&self) -> Result<(), StoreError> {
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

    /// Readiness: the file is the one opened and the write lock can be taken.
    pub fn health(&self) -> Result<(), StoreError> {
        self.check_identity()?;
        self.conn()
            .execute_batch("BEGIN IMMEDIATE; ROLLBACK;")
            .map_err(|e| self.unavailable(format!("cannot write: {e}")))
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
            ) => self.unavailable(e.to_string()),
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
        let n = self.conn().execute(
            &format!(
                "UPDATE jobs SET status = 'running', started_at = {NOW}, points_done = 0, \
                 attempts = attempts + 1 WHERE id = ?1 AND status = 'queued'"
            ),
            params![id],
        )?;
        Ok(n == 1)
    }

    pub fn mark_succeeded(
        &self,
        id: &str,
        result_json: &str,
        points_done: usize,
        solve_seconds: f64,
    ) -> Result<(), StoreError> {
        self.conn().execute(
            &format!(
                "UPDATE jobs SET status = 'succeeded', finished_at = {NOW}, result_json = ?2, \
                 points_done = ?3, solve_seconds = ?4, error_json = NULL WHERE id = ?1"
            ),
            params![id, result_json, points_done as i64, solve_seconds],
        )?;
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
        self.conn().execute(
            &format!(
                "UPDATE jobs SET status = 'failed', finished_at = {NOW}, error_json = ?2, \
                 points_done = ?3, solve_seconds = ?4 WHERE id = ?1"
            ),
            params![id, error_json, points_done as i64, solve_seconds],
        )?;
        Ok(())
    }

    /// Queued or running -> cancelled. False if the job had already finished.
    pub fn mark_cancelled(&self, id: &str, points_done: usize) -> Result<bool, StoreError> {
        let n = self.conn().execute(
            &format!(
                "UPDATE jobs SET status = 'cancelled', finished_at = {NOW}, points_done = ?2 \
                 WHERE id = ?1 AND status IN ('queued','running')"
            ),
            params![id, points_done as i64],
        )?;
        Ok(n == 1)
    }

    /// Running -> queued (shutdown before the job finished: it runs again at the next start).
    pub fn requeue(&self, id: &str) -> Result<(), StoreError> {
        self.conn().execute(
            "UPDATE jobs SET status = 'queued', started_at = NULL, points_done = 0 \
             WHERE id = ?1 AND status = 'running'",
            params![id],
        )?;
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

//! The SQLite store's job and mode-shape queries (the store's type, its columns and the
//! records are in `mod.rs`; opening and migrating in `schema.rs`).

use super::*;

impl SqliteStore {
    pub(super) fn unavailable(&self, reason: impl Into<String>) -> StoreError {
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

    pub(super) fn check_free_space(&self) -> Result<(), StoreError> {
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
    pub(super) fn check_file(&self) -> Result<(), StoreError> {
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
    pub(super) fn write_error(&self, e: rusqlite::Error) -> StoreError {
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

    pub(super) fn conn(&self) -> MutexGuard<'_, Connection> {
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
        label: Option<&str>,
    ) -> Result<JobRecord, StoreError> {
        let conn = self.conn();
        conn.execute(
            &format!(
                "INSERT INTO jobs (id, status, input_key, input_json, solver_version, \
                 points_total, created_at, owner, label) \
                 VALUES (?1, 'queued', ?2, ?3, ?4, ?5, {NOW}, ?6, ?7)"
            ),
            params![
                id,
                input_key(canonical),
                canonical,
                solver_version,
                points_total as i64,
                owner,
                label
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

    /// Jobs newest first, optionally only those in `states` and with exactly this `label`,
    /// strictly older than `before_seq`.
    pub fn list(
        &self,
        states: &[JobState],
        label: Option<&str>,
        before_seq: Option<i64>,
        limit: usize,
    ) -> Result<Vec<JobRecord>, StoreError> {
        let mut sql =
            format!("SELECT {JOB_COLUMNS} FROM jobs WHERE seq < ?1 AND (?3 IS NULL OR label = ?3)");
        if !states.is_empty() {
            let list: Vec<String> = states.iter().map(|s| format!("'{}'", s.as_str())).collect();
            sql.push_str(&format!(" AND status IN ({})", list.join(",")));
        }
        sql.push_str(" ORDER BY seq DESC LIMIT ?2");
        let conn = self.conn();
        let mut stmt = conn.prepare(&sql)?;
        let rows = stmt.query_map(
            params![before_seq.unwrap_or(i64::MAX), limit as i64, label],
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

    /// The partial result of a cancelled job (`JobStore::keep_partial_result`).
    pub fn keep_partial_result(&self, id: &str, result_json: &str) -> Result<(), StoreError> {
        self.conn()
            .execute(
                "UPDATE jobs SET result_json = ?2 WHERE id = ?1 AND status = 'cancelled'",
                params![id, result_json],
            )
            .map_err(|e| self.write_error(e))?;
        Ok(())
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

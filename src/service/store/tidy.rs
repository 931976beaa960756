//! Keeping the SQLite store tidy: a finished job removed on request (`DELETE` of a finished
//! job) or once it is older than the retention (`--retain-days`), with its result and mode
//! shapes. A job that is a study's point stays (the study's table reads it).

use super::api::Removal;
use super::{stored_state, SqliteStore, StoreError};
use rusqlite::{params, OptionalExtension, TransactionBehavior};
use std::time::Duration;

/// The finished jobs no study refers to (the condition both removals share).
const REMOVABLE: &str = "status IN ('succeeded','failed','cancelled') \
     AND NOT EXISTS (SELECT 1 FROM study_points p WHERE p.job_id = jobs.id)";

impl SqliteStore {
    /// Removes a finished job with its result and mode shapes; not one that is queued or
    /// running, nor one that a study's point is.
    pub fn remove_finished(&self, id: &str) -> Result<Removal, StoreError> {
        let mut conn = self.conn();
        let tx = conn
            .transaction_with_behavior(TransactionBehavior::Immediate)
            .map_err(|e| self.write_error(e))?;
        let status: Option<String> = tx
            .query_row("SELECT status FROM jobs WHERE id = ?1", params![id], |r| {
                r.get(0)
            })
            .optional()?;
        let Some(status) = status else {
            return Ok(Removal::NotFound);
        };
        if !stored_state(&status, None).0.is_terminal() {
            return Ok(Removal::NotFinished);
        }
        let studies: Vec<String> = {
            let mut stmt = tx.prepare(
                "SELECT DISTINCT study_id FROM study_points WHERE job_id = ?1 ORDER BY study_id",
            )?;
            let rows = stmt.query_map(params![id], |r| r.get(0))?;
            rows.collect::<Result<_, _>>()?
        };
        if !studies.is_empty() {
            return Ok(Removal::InStudies(studies));
        }
        tx.execute("DELETE FROM mode_shapes WHERE job_id = ?1", params![id])
            .map_err(|e| self.write_error(e))?;
        tx.execute("DELETE FROM jobs WHERE id = ?1", params![id])
            .map_err(|e| self.write_error(e))?;
        tx.commit().map_err(|e| self.write_error(e))?;
        Ok(Removal::Removed)
    }

    /// Removes up to `limit` finished jobs (oldest first) whose finish time is more than
    /// `age` ago, with their results and mode shapes, except those of studies; their ids.
    pub fn purge_finished(&self, age: Duration, limit: usize) -> Result<Vec<String>, StoreError> {
        // SQLite's date modifier takes fractional seconds; the stored times are RFC 3339
        // with milliseconds, UTC, so the text comparison is the time order.
        let modifier = format!("-{:.3} seconds", age.as_secs_f64());
        let chosen = format!(
            "SELECT id FROM jobs WHERE {REMOVABLE} AND finished_at IS NOT NULL \
             AND finished_at < strftime('%Y-%m-%dT%H:%M:%fZ', 'now', ?1) \
             ORDER BY seq LIMIT ?2"
        );
        let mut conn = self.conn();
        let tx = conn
            .transaction_with_behavior(TransactionBehavior::Immediate)
            .map_err(|e| self.write_error(e))?;
        let ids: Vec<String> = {
            let mut stmt = tx.prepare(&chosen)?;
            let rows = stmt.query_map(params![modifier, limit as i64], |r| r.get(0))?;
            rows.collect::<Result<_, _>>()?
        };
        for id in &ids {
            tx.execute("DELETE FROM mode_shapes WHERE job_id = ?1", params![id])
                .map_err(|e| self.write_error(e))?;
            tx.execute("DELETE FROM jobs WHERE id = ?1", params![id])
                .map_err(|e| self.write_error(e))?;
        }
        tx.commit().map_err(|e| self.write_error(e))?;
        Ok(ids)
    }
}

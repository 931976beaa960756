//! Keeping the PostgreSQL store tidy: SQLite's `tidy.rs` in PostgreSQL (a finished job removed
//! on request or after the retention, with its result and mode shapes; study points stay).

use super::{PgStore, NOW};
use crate::service::store::api::Removal;
use crate::service::store::{stored_state, StoreError};
use std::time::Duration;

impl PgStore {
    pub(super) fn remove_finished_job(&self, id: &str) -> Result<Removal, StoreError> {
        self.block(async {
            let mut c = self.client().await?;
            let tx = c.transaction().await.map_err(|e| self.err(e))?;
            let row = tx
                .query_opt("SELECT status FROM jobs WHERE id = $1 FOR UPDATE", &[&id])
                .await
                .map_err(|e| self.err(e))?;
            let Some(row) = row else {
                return Ok(Removal::NotFound);
            };
            let status: String = row.try_get(0).map_err(|e| self.err(e))?;
            if !stored_state(&status, None).0.is_terminal() {
                return Ok(Removal::NotFinished);
            }
            let studies = tx
                .query(
                    "SELECT DISTINCT study_id FROM study_points WHERE job_id = $1 \
                     ORDER BY study_id",
                    &[&id],
                )
                .await
                .map_err(|e| self.err(e))?
                .iter()
                .map(|r| r.try_get::<_, String>(0))
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| self.err(e))?;
            if !studies.is_empty() {
                return Ok(Removal::InStudies(studies));
            }
            tx.execute("DELETE FROM mode_shapes WHERE job_id = $1", &[&id])
                .await
                .map_err(|e| self.err(e))?;
            tx.execute("DELETE FROM jobs WHERE id = $1", &[&id])
                .await
                .map_err(|e| self.err(e))?;
            tx.commit().await.map_err(|e| self.err(e))?;
            Ok(Removal::Removed)
        })
    }

    pub(super) fn purge_finished_jobs(
        &self,
        age: Duration,
        limit: usize,
    ) -> Result<Vec<String>, StoreError> {
        // The cutoff written as the stored times are (`NOW`'s format), compared as text.
        let cutoff = NOW.replace(
            "clock_timestamp()",
            "(clock_timestamp() - make_interval(secs => $1))",
        );
        let sql = format!(
            "DELETE FROM jobs WHERE id IN (SELECT id FROM jobs \
             WHERE status IN ('succeeded','failed','cancelled') AND finished_at IS NOT NULL \
             AND finished_at < {cutoff} \
             AND NOT EXISTS (SELECT 1 FROM study_points p WHERE p.job_id = jobs.id) \
             ORDER BY seq LIMIT $2 FOR UPDATE SKIP LOCKED) RETURNING id"
        );
        self.block(async {
            let c = self.client().await?;
            // Mode shapes go with their job (ON DELETE CASCADE).
            let rows = c
                .query(sql.as_str(), &[&age.as_secs_f64(), &(limit as i64)])
                .await
                .map_err(|e| self.err(e))?;
            rows.iter()
                .map(|r| r.try_get::<_, String>(0))
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| self.err(e))
        })
    }
}

//! The studies of the SQLite store: a study row (its request, owner, point count, whether it
//! was cancelled) and one row per point naming its job. A job may serve several points and
//! studies (identical analyses are one job).

use super::{JobError, JobState, SqliteStore, StoreError, NOW};
use rusqlite::{params, OptionalExtension};

/// One row of `studies`.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyRecord {
    pub id: String,
    pub seq: i64,
    pub owner: String,
    /// The study request as submitted (parsed and re-encoded).
    pub spec_json: String,
    pub points_total: usize,
    pub created_at: String,
    pub cancelled_at: Option<String>,
}

/// One point of a study with its job's state.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyPointRecord {
    pub index: usize,
    pub job_id: String,
    /// The point's parameter values, a JSON object by name.
    pub parameters_json: String,
    pub state: JobState,
    pub points_done: usize,
    pub points_total: usize,
    pub error: Option<JobError>,
}

/// A new study's point: its index, its job and its parameter values (JSON object).
pub struct NewStudyPoint {
    pub index: usize,
    pub job_id: String,
    pub parameters_json: String,
}

impl SqliteStore {
    /// Inserts a study and its points (one transaction; the jobs exist already).
    pub fn insert_study(
        &self,
        id: &str,
        owner: &str,
        spec_json: &str,
        points: &[NewStudyPoint],
    ) -> Result<(), StoreError> {
        let mut conn = self.conn();
        let tx = conn.transaction().map_err(|e| self.write_error(e))?;
        tx.execute(
            &format!(
                "INSERT INTO studies (id, owner, spec_json, points_total, created_at) \
                 VALUES (?1, ?2, ?3, ?4, {NOW})"
            ),
            params![id, owner, spec_json, points.len() as i64],
        )
        .map_err(|e| self.write_error(e))?;
        {
            let mut stmt = tx.prepare(
                "INSERT INTO study_points (study_id, idx, job_id, parameters_json) \
                 VALUES (?1, ?2, ?3, ?4)",
            )?;
            for p in points {
                stmt.execute(params![id, p.index as i64, p.job_id, p.parameters_json])
                    .map_err(|e| self.write_error(e))?;
            }
        }
        tx.commit().map_err(|e| self.write_error(e))?;
        Ok(())
    }

    pub fn get_study(&self, id: &str) -> Result<Option<StudyRecord>, StoreError> {
        Ok(self
            .conn()
            .query_row(
                "SELECT id, seq, owner, spec_json, points_total, created_at, cancelled_at \
                 FROM studies WHERE id = ?1",
                params![id],
                |r| {
                    Ok(StudyRecord {
                        id: r.get(0)?,
                        seq: r.get(1)?,
                        owner: r.get(2)?,
                        spec_json: r.get(3)?,
                        points_total: r.get::<_, i64>(4)?.max(0) as usize,
                        created_at: r.get(5)?,
                        cancelled_at: r.get(6)?,
                    })
                },
            )
            .optional()?)
    }

    /// The study's points in index order, each with its job's state.
    pub fn study_points(&self, id: &str) -> Result<Vec<StudyPointRecord>, StoreError> {
        let conn = self.conn();
        let mut stmt = conn.prepare(
            "SELECT p.idx, p.job_id, p.parameters_json, j.status, j.points_done, \
             j.points_total, j.error_json FROM study_points p JOIN jobs j ON j.id = p.job_id \
             WHERE p.study_id = ?1 ORDER BY p.idx",
        )?;
        let rows = stmt.query_map(params![id], |r| {
            let status: String = r.get(3)?;
            let error_json: Option<String> = r.get(6)?;
            let (state, error) = super::stored_state(&status, error_json.as_deref());
            Ok(StudyPointRecord {
                index: r.get::<_, i64>(0)?.max(0) as usize,
                job_id: r.get(1)?,
                parameters_json: r.get(2)?,
                state,
                points_done: r.get::<_, i64>(4)?.max(0) as usize,
                points_total: r.get::<_, i64>(5)?.max(0) as usize,
                error,
            })
        })?;
        Ok(rows.collect::<Result<Vec<_>, _>>()?)
    }

    /// Marks the study cancelled; false if it already was.
    pub fn mark_study_cancelled(&self, id: &str) -> Result<bool, StoreError> {
        let n = self.conn().execute(
            &format!(
                "UPDATE studies SET cancelled_at = {NOW} WHERE id = ?1 AND cancelled_at IS NULL"
            ),
            params![id],
        )?;
        Ok(n == 1)
    }

    /// Whether a study other than `except` that is not cancelled has `job_id` as a point.
    pub fn job_in_other_live_study(&self, job_id: &str, except: &str) -> Result<bool, StoreError> {
        Ok(self
            .conn()
            .query_row(
                "SELECT 1 FROM study_points p JOIN studies s ON s.id = p.study_id \
                 WHERE p.job_id = ?1 AND p.study_id <> ?2 AND s.cancelled_at IS NULL LIMIT 1",
                params![job_id, except],
                |_| Ok(()),
            )
            .optional()?
            .is_some())
    }
}

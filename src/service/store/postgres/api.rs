//! The PostgreSQL store's [`JobStore`] implementation: the queries, each run on the store's
//! own runtime (`PgStore::block`).

use super::*;
use crate::service::store::api::Removal;

impl JobStore for PgStore {
    fn describe(&self) -> String {
        self.shown.clone()
    }

    fn check_identity(&self) -> Result<(), StoreError> {
        // No file to be replaced; the connection is checked by the query itself.
        Ok(())
    }

    fn health(&self) -> Result<(), StoreError> {
        self.block(async {
            let c = self.client().await?;
            let row = c
                .query_one("SELECT pg_is_in_recovery()", &[])
                .await
                .map_err(|e| self.err(e))?;
            let standby: bool = row.try_get(0).map_err(|e| self.err(e))?;
            if standby {
                return Err(StoreError::Unavailable {
                    path: self.shown.clone(),
                    reason: "the database is a read-only standby".to_string(),
                });
            }
            Ok(())
        })
    }

    fn find_identical(&self, canonical: &str, v: &str) -> Result<Option<JobRecord>, StoreError> {
        self.block(async {
            let c = self.client().await?;
            self.identical(&c, canonical, v).await
        })
    }

    fn insert(
        &self,
        id: &str,
        canonical: &str,
        v: &str,
        points_total: usize,
        owner: &str,
        label: Option<&str>,
    ) -> Result<JobRecord, StoreError> {
        self.block(async {
            let c = self.client().await?;
            self.insert_job(&c, id, canonical, v, points_total, owner, label)
                .await
        })
    }

    fn insert_unless_identical(
        &self,
        id: &str,
        canonical: &str,
        v: &str,
        points_total: usize,
        owner: &str,
        label: Option<&str>,
    ) -> Result<(JobRecord, bool), StoreError> {
        self.block(async {
            let mut c = self.client().await?;
            let tx = c.transaction().await.map_err(|e| self.err(e))?;
            // Two servers given the same request at once: one job (the lock is per identity
            // key, held to the commit).
            tx.execute("SELECT pg_advisory_xact_lock($1)", &[&input_key(canonical)])
                .await
                .map_err(|e| self.err(e))?;
            let out = match self.identical(&tx, canonical, v).await? {
                Some(existing) => (existing, false),
                None => (
                    self.insert_job(&tx, id, canonical, v, points_total, owner, label)
                        .await?,
                    true,
                ),
            };
            tx.commit().await.map_err(|e| self.err(e))?;
            Ok(out)
        })
    }

    fn get(&self, id: &str) -> Result<Option<JobRecord>, StoreError> {
        self.block(async {
            let c = self.client().await?;
            self.job(&c, id).await
        })
    }

    fn result_json(&self, id: &str) -> Result<Option<String>, StoreError> {
        self.block(async {
            let c = self.client().await?;
            let row = c
                .query_opt("SELECT result_json FROM jobs WHERE id = $1", &[&id])
                .await
                .map_err(|e| self.err(e))?;
            Ok(row.and_then(|r| r.try_get::<_, Option<String>>(0).ok().flatten()))
        })
    }

    fn list(
        &self,
        states: &[JobState],
        label: Option<&str>,
        before_seq: Option<i64>,
        limit: usize,
    ) -> Result<Vec<JobRecord>, StoreError> {
        let names: Vec<String> = states.iter().map(|s| s.as_str().to_string()).collect();
        self.block(async {
            let c = self.client().await?;
            let sql = format!(
                "SELECT {JOB_COLUMNS} FROM jobs WHERE seq < $1 \
                 AND (cardinality($2::text[]) = 0 OR status = ANY($2)) \
                 AND ($4::text IS NULL OR label = $4) \
                 ORDER BY seq DESC LIMIT $3"
            );
            let rows = c
                .query(
                    sql.as_str(),
                    &[
                        &before_seq.unwrap_or(i64::MAX),
                        &names,
                        &(limit as i64),
                        &label,
                    ],
                )
                .await
                .map_err(|e| self.err(e))?;
            rows.iter()
                .map(job_from_row)
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| self.err(e))
        })
    }

    fn mark_running(&self, id: &str) -> Result<bool, StoreError> {
        let sql = format!(
            "UPDATE jobs SET status = 'running', started_at = {NOW}, points_done = 0, \
             attempts = attempts + 1, worker = $2, lease_until = now() + interval '60 seconds' \
             WHERE id = $1 AND status = 'queued'"
        );
        Ok(self.exec(sql.as_str(), &[&id, &self.worker])? == 1)
    }

    fn mark_succeeded(&self, id: &str, result: &str, n: usize, s: f64) -> Result<(), StoreError> {
        let sql = format!(
            "UPDATE jobs SET status = 'succeeded', finished_at = {NOW}, result_json = $2, \
             points_done = $3, solve_seconds = $4, error_json = NULL, lease_until = NULL \
             WHERE id = $1 AND status = 'running' AND worker = $5"
        );
        let changed = self.exec(sql.as_str(), &[&id, &result, &(n as i64), &s, &self.worker])?;
        if changed == 0 {
            tracing::warn!(job = %id, "result not recorded: this server's lease on the job was lost");
        }
        Ok(())
    }

    fn mark_failed(
        &self,
        id: &str,
        error: &JobError,
        n: usize,
        s: Option<f64>,
    ) -> Result<(), StoreError> {
        let error_json = serde_json::to_string(error).unwrap_or_else(|_| "{}".to_string());
        let sql = format!(
            "UPDATE jobs SET status = 'failed', finished_at = {NOW}, error_json = $2, \
             points_done = $3, solve_seconds = $4, lease_until = NULL \
             WHERE id = $1 AND status = 'running' AND worker = $5"
        );
        self.exec(
            sql.as_str(),
            &[&id, &error_json, &(n as i64), &s, &self.worker],
        )?;
        Ok(())
    }

    fn mark_cancelled(&self, id: &str, n: usize) -> Result<bool, StoreError> {
        let sql = format!(
            "UPDATE jobs SET status = 'cancelled', finished_at = {NOW}, points_done = $2, \
             lease_until = NULL WHERE id = $1 AND (status = 'queued' OR \
             (status = 'running' AND worker = $3))"
        );
        Ok(self.exec(sql.as_str(), &[&id, &(n as i64), &self.worker])? == 1)
    }

    fn keep_partial_result(&self, id: &str, result_json: &str) -> Result<(), StoreError> {
        self.exec(
            "UPDATE jobs SET result_json = $2 WHERE id = $1 AND status = 'cancelled'",
            &[&id, &result_json],
        )?;
        Ok(())
    }

    fn requeue(&self, id: &str) -> Result<(), StoreError> {
        self.exec(
            "UPDATE jobs SET status = 'queued', started_at = NULL, points_done = 0, \
             worker = NULL, lease_until = NULL WHERE id = $1 AND status = 'running' \
             AND worker = $2",
            &[&id, &self.worker],
        )?;
        Ok(())
    }

    fn recover(&self) -> Result<Vec<JobRecord>, StoreError> {
        // The database is the queue: a dead server's jobs are claimed again when their
        // leases expire; nothing is put in this server's memory.
        Ok(Vec::new())
    }

    fn counts(&self) -> Result<Vec<(JobState, u64)>, StoreError> {
        self.block(async {
            let c = self.client().await?;
            let rows = c
                .query("SELECT status, COUNT(*) FROM jobs GROUP BY status", &[])
                .await
                .map_err(|e| self.err(e))?;
            let mut out: Vec<(JobState, u64)> = JobState::ALL.iter().map(|&s| (s, 0)).collect();
            for r in rows {
                let status: String = r.try_get(0).map_err(|e| self.err(e))?;
                let n: i64 = r.try_get(1).map_err(|e| self.err(e))?;
                if let Some(slot) = out.iter_mut().find(|(s, _)| s.as_str() == status) {
                    slot.1 = n.max(0) as u64;
                }
            }
            Ok(out)
        })
    }

    fn cached_shapes(
        &self,
        id: &str,
        w: f64,
        stations: usize,
        points: usize,
    ) -> Result<Option<String>, StoreError> {
        self.block(async {
            let c = self.client().await?;
            let row = c
                .query_opt(
                    "SELECT shapes_json FROM mode_shapes WHERE job_id = $1 AND spin_rad_s = $2 \
                     AND stations = $3 AND points = $4",
                    &[&id, &w, &(stations as i64), &(points as i64)],
                )
                .await
                .map_err(|e| self.err(e))?;
            row.map(|r| r.try_get(0))
                .transpose()
                .map_err(|e| self.err(e))
        })
    }

    fn cache_shapes(
        &self,
        id: &str,
        w: f64,
        stations: usize,
        points: usize,
        json: &str,
    ) -> Result<(), StoreError> {
        self.exec(
            "INSERT INTO mode_shapes (job_id, spin_rad_s, stations, points, shapes_json) \
             VALUES ($1, $2, $3, $4, $5) ON CONFLICT (job_id, spin_rad_s, stations, points) \
             DO UPDATE SET shapes_json = EXCLUDED.shapes_json",
            &[&id, &w, &(stations as i64), &(points as i64), &json],
        )?;
        Ok(())
    }

    fn insert_study(
        &self,
        id: &str,
        owner: &str,
        spec: &str,
        points: &[NewStudyPoint],
    ) -> Result<(), StoreError> {
        self.block(async {
            let mut c = self.client().await?;
            let tx = c.transaction().await.map_err(|e| self.err(e))?;
            let sql = format!(
                "INSERT INTO studies (id, owner, spec_json, points_total, created_at) \
                 VALUES ($1, $2, $3, $4, {NOW})"
            );
            tx.execute(sql.as_str(), &[&id, &owner, &spec, &(points.len() as i64)])
                .await
                .map_err(|e| self.err(e))?;
            let stmt = tx
                .prepare(
                    "INSERT INTO study_points (study_id, idx, job_id, parameters_json) \
                     VALUES ($1, $2, $3, $4)",
                )
                .await
                .map_err(|e| self.err(e))?;
            for p in points {
                tx.execute(
                    &stmt,
                    &[&id, &(p.index as i64), &p.job_id, &p.parameters_json],
                )
                .await
                .map_err(|e| self.err(e))?;
            }
            tx.commit().await.map_err(|e| self.err(e))
        })
    }

    fn get_study(&self, id: &str) -> Result<Option<StudyRecord>, StoreError> {
        self.block(async {
            let c = self.client().await?;
            let row = c
                .query_opt(
                    "SELECT id, seq, owner, spec_json, points_total, created_at, cancelled_at \
                     FROM studies WHERE id = $1",
                    &[&id],
                )
                .await
                .map_err(|e| self.err(e))?;
            let Some(r) = row else { return Ok(None) };
            let get = || -> Result<StudyRecord, tokio_postgres::Error> {
                Ok(StudyRecord {
                    id: r.try_get(0)?,
                    seq: r.try_get(1)?,
                    owner: r.try_get(2)?,
                    spec_json: r.try_get(3)?,
                    points_total: r.try_get::<_, i64>(4)?.max(0) as usize,
                    created_at: r.try_get(5)?,
                    cancelled_at: r.try_get(6)?,
                })
            };
            get().map(Some).map_err(|e| self.err(e))
        })
    }

    fn study_points(&self, id: &str) -> Result<Vec<StudyPointRecord>, StoreError> {
        self.block(async {
            let c = self.client().await?;
            let rows = c
                .query(
                    "SELECT p.idx, p.job_id, p.parameters_json, j.status, j.points_done, \
                     j.points_total, j.error_json FROM study_points p JOIN jobs j \
                     ON j.id = p.job_id WHERE p.study_id = $1 ORDER BY p.idx",
                    &[&id],
                )
                .await
                .map_err(|e| self.err(e))?;
            let point = |r: &Row| -> Result<StudyPointRecord, tokio_postgres::Error> {
                let status: String = r.try_get(3)?;
                let error_json: Option<String> = r.try_get(6)?;
                let (state, error) =
                    crate::service::store::stored_state(&status, error_json.as_deref());
                Ok(StudyPointRecord {
                    index: r.try_get::<_, i64>(0)?.max(0) as usize,
                    job_id: r.try_get(1)?,
                    parameters_json: r.try_get(2)?,
                    state,
                    points_done: r.try_get::<_, i64>(4)?.max(0) as usize,
                    points_total: r.try_get::<_, i64>(5)?.max(0) as usize,
                    error,
                })
            };
            rows.iter()
                .map(point)
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| self.err(e))
        })
    }

    fn mark_study_cancelled(&self, id: &str) -> Result<bool, StoreError> {
        let sql = format!(
            "UPDATE studies SET cancelled_at = {NOW} WHERE id = $1 AND cancelled_at IS NULL"
        );
        Ok(self.exec(sql.as_str(), &[&id])? == 1)
    }

    fn job_in_other_live_study(&self, job: &str, except: &str) -> Result<bool, StoreError> {
        self.block(async {
            let c = self.client().await?;
            let row = c
                .query_opt(
                    "SELECT 1 FROM study_points p JOIN studies s ON s.id = p.study_id \
                     WHERE p.job_id = $1 AND p.study_id <> $2 AND s.cancelled_at IS NULL LIMIT 1",
                    &[&job, &except],
                )
                .await
                .map_err(|e| self.err(e))?;
            Ok(row.is_some())
        })
    }

    fn remove_finished(&self, id: &str) -> Result<Removal, StoreError> {
        self.remove_finished_job(id)
    }

    fn purge_finished(&self, age: Duration, limit: usize) -> Result<Vec<String>, StoreError> {
        self.purge_finished_jobs(age, limit)
    }

    fn is_shared(&self) -> bool {
        true
    }

    fn claim(&self, lease: Duration) -> Result<Option<JobRecord>, StoreError> {
        let sql = format!(
            "UPDATE jobs SET status = 'running', started_at = {NOW}, points_done = 0, \
             attempts = attempts + 1, worker = $1, \
             lease_until = now() + make_interval(secs => $2) \
             WHERE seq = (SELECT seq FROM jobs WHERE status = 'queued' \
                          OR (status = 'running' AND lease_until < now()) \
                          ORDER BY seq FOR UPDATE SKIP LOCKED LIMIT 1) \
             RETURNING {JOB_COLUMNS}"
        );
        self.block(async {
            let c = self.client().await?;
            let row = c
                .query_opt(sql.as_str(), &[&self.worker, &lease.as_secs_f64()])
                .await
                .map_err(|e| self.err(e))?;
            row.map(|r| job_from_row(&r))
                .transpose()
                .map_err(|e| self.err(e))
        })
    }

    fn renew(
        &self,
        id: &str,
        points_done: usize,
        lease: Duration,
    ) -> Result<Option<bool>, StoreError> {
        self.block(async {
            let c = self.client().await?;
            let row = c
                .query_opt(
                    "UPDATE jobs SET lease_until = now() + make_interval(secs => $3), \
                     points_done = $2 WHERE id = $1 AND status = 'running' AND worker = $4 \
                     RETURNING cancel_requested",
                    &[
                        &id,
                        &(points_done as i64),
                        &lease.as_secs_f64(),
                        &self.worker,
                    ],
                )
                .await
                .map_err(|e| self.err(e))?;
            row.map(|r| r.try_get(0))
                .transpose()
                .map_err(|e| self.err(e))
        })
    }

    fn request_cancel(&self, id: &str) -> Result<CancelRequest, StoreError> {
        let sql = format!(
            "UPDATE jobs SET status = 'cancelled', finished_at = {NOW}, cancel_requested = TRUE \
             WHERE id = $1 AND status = 'queued'"
        );
        if self.exec(sql.as_str(), &[&id])? == 1 {
            return Ok(CancelRequest::Cancelled);
        }
        let n = self.exec(
            "UPDATE jobs SET cancel_requested = TRUE WHERE id = $1 AND status = 'running'",
            &[&id],
        )?;
        Ok(if n == 1 {
            CancelRequest::Requested
        } else {
            CancelRequest::NotActive
        })
    }

    fn count_queued(&self, owner: Option<&str>, in_study: bool) -> Result<usize, StoreError> {
        self.block(async {
            let c = self.client().await?;
            let row = c
                .query_one(
                    "SELECT COUNT(*) FROM jobs j WHERE j.status = 'queued' \
                     AND ($1::text IS NULL OR j.owner = $1) \
                     AND EXISTS (SELECT 1 FROM study_points p WHERE p.job_id = j.id) = $2",
                    &[&owner, &in_study],
                )
                .await
                .map_err(|e| self.err(e))?;
            let n: i64 = row.try_get(0).map_err(|e| self.err(e))?;
            Ok(n.max(0) as usize)
        })
    }
}

//! The store interface: what the queue and the HTTP layer ask of a job store, implemented by
//! SQLite (one server, the default) and PostgreSQL (several servers sharing one queue).
//! Every method is blocking: call it from a blocking thread, never on the async executor.
//!
//! The shared-queue methods (`claim`, `renew`, `request_cancel`, the counts) matter only
//! when [`JobStore::is_shared`]: then the database, not the server's memory, is the queue.

use super::{
    JobRecord, JobState, NewStudyPoint, SqliteStore, StoreError, StudyPointRecord, StudyRecord,
};
use std::time::Duration;

/// What asking to cancel a job in a shared store did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CancelRequest {
    /// It was queued: it is cancelled now.
    Cancelled,
    /// It is running (on some server): its worker stops at its next lease renewal.
    Requested,
    /// It is not queued or running.
    NotActive,
}

/// What removing a finished job did.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Removal {
    /// It is gone, with its result and mode shapes.
    Removed,
    /// No such job.
    NotFound,
    /// It is queued or running (cancel it first).
    NotFinished,
    /// Points of these studies are this job: it stays while they refer to it.
    InStudies(Vec<String>),
}

/// A job store.
pub trait JobStore: Send + Sync {
    /// Where the store is, for logs and errors (a data directory, or `postgres://host/db`
    /// without the password).
    fn describe(&self) -> String;
    /// Is the store still the one opened? Cheap; called on every submission.
    fn check_identity(&self) -> Result<(), StoreError>;
    /// Readiness: the store answers and can be written.
    fn health(&self) -> Result<(), StoreError>;
    fn find_identical(
        &self,
        canonical: &str,
        solver_version: &str,
    ) -> Result<Option<JobRecord>, StoreError>;
    fn insert(
        &self,
        id: &str,
        canonical: &str,
        solver_version: &str,
        points_total: usize,
        owner: &str,
        label: Option<&str>,
    ) -> Result<JobRecord, StoreError>;
    fn get(&self, id: &str) -> Result<Option<JobRecord>, StoreError>;
    fn result_json(&self, id: &str) -> Result<Option<String>, StoreError>;
    /// Jobs newest first: those in `states` (all: empty), with exactly this `label` (any:
    /// `None`), strictly older than `before_seq`.
    fn list(
        &self,
        states: &[JobState],
        label: Option<&str>,
        before_seq: Option<i64>,
        limit: usize,
    ) -> Result<Vec<JobRecord>, StoreError>;
    fn mark_running(&self, id: &str) -> Result<bool, StoreError>;
    fn mark_succeeded(
        &self,
        id: &str,
        result_json: &str,
        points_done: usize,
        solve_seconds: f64,
    ) -> Result<(), StoreError>;
    fn mark_failed(
        &self,
        id: &str,
        error: &super::JobError,
        points_done: usize,
        solve_seconds: Option<f64>,
    ) -> Result<(), StoreError>;
    fn mark_cancelled(&self, id: &str, points_done: usize) -> Result<bool, StoreError>;
    /// The partial result of a cancelled job (its finished spin points, `partial` set): kept
    /// beside it and served by `GET /result`. Only a job already cancelled takes one.
    fn keep_partial_result(&self, id: &str, result_json: &str) -> Result<(), StoreError>;
    fn requeue(&self, id: &str) -> Result<(), StoreError>;
    fn recover(&self) -> Result<Vec<JobRecord>, StoreError>;
    fn counts(&self) -> Result<Vec<(JobState, u64)>, StoreError>;
    fn cached_shapes(
        &self,
        id: &str,
        spin_rad_s: f64,
        stations: usize,
        points: usize,
    ) -> Result<Option<String>, StoreError>;
    fn cache_shapes(
        &self,
        id: &str,
        spin_rad_s: f64,
        stations: usize,
        points: usize,
        shapes_json: &str,
    ) -> Result<(), StoreError>;
    fn insert_study(
        &self,
        id: &str,
        owner: &str,
        spec_json: &str,
        points: &[NewStudyPoint],
    ) -> Result<(), StoreError>;
    fn get_study(&self, id: &str) -> Result<Option<StudyRecord>, StoreError>;
    fn study_points(&self, id: &str) -> Result<Vec<StudyPointRecord>, StoreError>;
    fn mark_study_cancelled(&self, id: &str) -> Result<bool, StoreError>;
    fn job_in_other_live_study(&self, job_id: &str, except: &str) -> Result<bool, StoreError>;
    /// Removes a finished (succeeded, failed or cancelled) job with its result and mode
    /// shapes, unless a study's point is this job.
    fn remove_finished(&self, id: &str) -> Result<Removal, StoreError>;
    /// Removes up to `limit` finished jobs (oldest first) whose finish time is more than
    /// `age` ago (those of studies excepted), with their results and mode shapes; their ids.
    fn purge_finished(&self, age: Duration, limit: usize) -> Result<Vec<String>, StoreError>;

    // The shared queue (PostgreSQL). SQLite's queue is the server's memory: these are unused.
    /// Several servers share this store's queue.
    fn is_shared(&self) -> bool {
        false
    }
    /// The identical job, or a new one, atomically across servers: `(job, true)` if new.
    fn insert_unless_identical(
        &self,
        id: &str,
        canonical: &str,
        solver_version: &str,
        points_total: usize,
        owner: &str,
        label: Option<&str>,
    ) -> Result<(JobRecord, bool), StoreError> {
        match self.find_identical(canonical, solver_version)? {
            Some(existing) => Ok((existing, false)),
            None => Ok((
                self.insert(id, canonical, solver_version, points_total, owner, label)?,
                true,
            )),
        }
    }
    /// Takes the oldest queued job (or one whose lease expired) for this server, running,
    /// with a lease of `lease`.
    fn claim(&self, _lease: Duration) -> Result<Option<JobRecord>, StoreError> {
        Ok(None)
    }
    /// Renews this server's lease on a running job and records its progress; `Some(true)`
    /// when a client asked to cancel it, `None` when the lease was lost (another server took
    /// the job after it expired).
    fn renew(
        &self,
        _id: &str,
        _points_done: usize,
        _lease: Duration,
    ) -> Result<Option<bool>, StoreError> {
        Ok(Some(false))
    }
    /// Cancels a queued job, or flags a running one for its server.
    fn request_cancel(&self, _id: &str) -> Result<CancelRequest, StoreError> {
        Ok(CancelRequest::NotActive)
    }
    /// Queued jobs: those of `owner` (all owners: `None`), ordinary or study points.
    fn count_queued(&self, _owner: Option<&str>, _in_study: bool) -> Result<usize, StoreError> {
        Ok(0)
    }
}

/// The store as the service holds it.
pub type Store = dyn JobStore;

impl JobStore for SqliteStore {
    fn describe(&self) -> String {
        self.path.display().to_string()
    }
    fn check_identity(&self) -> Result<(), StoreError> {
        SqliteStore::check_identity(self)
    }
    fn health(&self) -> Result<(), StoreError> {
        SqliteStore::health(self)
    }
    fn find_identical(&self, c: &str, v: &str) -> Result<Option<JobRecord>, StoreError> {
        SqliteStore::find_identical(self, c, v)
    }
    fn insert(
        &self,
        id: &str,
        c: &str,
        v: &str,
        n: usize,
        owner: &str,
        label: Option<&str>,
    ) -> Result<JobRecord, StoreError> {
        SqliteStore::insert(self, id, c, v, n, owner, label)
    }
    fn get(&self, id: &str) -> Result<Option<JobRecord>, StoreError> {
        SqliteStore::get(self, id)
    }
    fn result_json(&self, id: &str) -> Result<Option<String>, StoreError> {
        SqliteStore::result_json(self, id)
    }
    fn list(
        &self,
        states: &[JobState],
        label: Option<&str>,
        before: Option<i64>,
        limit: usize,
    ) -> Result<Vec<JobRecord>, StoreError> {
        SqliteStore::list(self, states, label, before, limit)
    }
    fn mark_running(&self, id: &str) -> Result<bool, StoreError> {
        SqliteStore::mark_running(self, id)
    }
    fn mark_succeeded(&self, id: &str, r: &str, n: usize, s: f64) -> Result<(), StoreError> {
        SqliteStore::mark_succeeded(self, id, r, n, s)
    }
    fn mark_failed(
        &self,
        id: &str,
        e: &super::JobError,
        n: usize,
        s: Option<f64>,
    ) -> Result<(), StoreError> {
        SqliteStore::mark_failed(self, id, e, n, s)
    }
    fn mark_cancelled(&self, id: &str, n: usize) -> Result<bool, StoreError> {
        SqliteStore::mark_cancelled(self, id, n)
    }
    fn keep_partial_result(&self, id: &str, r: &str) -> Result<(), StoreError> {
        SqliteStore::keep_partial_result(self, id, r)
    }
    fn requeue(&self, id: &str) -> Result<(), StoreError> {
        SqliteStore::requeue(self, id)
    }
    fn recover(&self) -> Result<Vec<JobRecord>, StoreError> {
        SqliteStore::recover(self)
    }
    fn counts(&self) -> Result<Vec<(JobState, u64)>, StoreError> {
        SqliteStore::counts(self)
    }
    fn cached_shapes(
        &self,
        id: &str,
        w: f64,
        st: usize,
        p: usize,
    ) -> Result<Option<String>, StoreError> {
        SqliteStore::cached_shapes(self, id, w, st, p)
    }
    fn cache_shapes(
        &self,
        id: &str,
        w: f64,
        st: usize,
        p: usize,
        json: &str,
    ) -> Result<(), StoreError> {
        SqliteStore::cache_shapes(self, id, w, st, p, json)
    }
    fn insert_study(
        &self,
        id: &str,
        owner: &str,
        spec: &str,
        points: &[NewStudyPoint],
    ) -> Result<(), StoreError> {
        SqliteStore::insert_study(self, id, owner, spec, points)
    }
    fn get_study(&self, id: &str) -> Result<Option<StudyRecord>, StoreError> {
        SqliteStore::get_study(self, id)
    }
    fn study_points(&self, id: &str) -> Result<Vec<StudyPointRecord>, StoreError> {
        SqliteStore::study_points(self, id)
    }
    fn mark_study_cancelled(&self, id: &str) -> Result<bool, StoreError> {
        SqliteStore::mark_study_cancelled(self, id)
    }
    fn job_in_other_live_study(&self, job: &str, except: &str) -> Result<bool, StoreError> {
        SqliteStore::job_in_other_live_study(self, job, except)
    }
    fn remove_finished(&self, id: &str) -> Result<Removal, StoreError> {
        SqliteStore::remove_finished(self, id)
    }
    fn purge_finished(&self, age: Duration, limit: usize) -> Result<Vec<String>, StoreError> {
        SqliteStore::purge_finished(self, age, limit)
    }
}

//! The worker threads: each takes mode-shape work first (a client is waiting for it), else the
//! oldest queued analysis, and runs it with a [`Cancel`] that answers the job's cancel flag,
//! the shutdown abort flag and the per-job time limit.

use super::shapes::run_shapes;
use super::{lock, LiveJob, Shared, Work, IDLE_POLL, RENEW_EVERY};
use crate::analysis::{run_with, AnalysisRequest, AnalysisResult, Control, RunError, RunSettings};
use crate::service::store::{JobError, JobRecord, JobState, StoreError};
use crate::solver::Cancel;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

struct ExitGuard(Arc<Shared>);

impl Drop for ExitGuard {
    fn drop(&mut self) {
        *lock(&self.0.alive) -= 1;
        self.0.exited.notify_all();
    }
}

/// The next piece of work, or `None` once the pool closes.
fn next_work(shared: &Shared) -> Option<Work> {
    let mut st = lock(&shared.state);
    loop {
        if st.closed {
            return None;
        }
        if let Some(w) = st.shapes.pop_front() {
            st.busy += 1;
            st.shapes_running += 1;
            return Some(Work::Shapes(w));
        }
        if shared.store.is_shared() {
            // The database is the queue: claim outside the lock, then wait a poll interval
            // (or a local submission's signal) if there was nothing.
            drop(st);
            let claimed = shared.store.claim(shared.lease);
            st = lock(&shared.state);
            match claimed {
                Ok(Some(rec)) => {
                    let job = LiveJob::new(&rec.id, rec.points_total, &rec.owner, false);
                    job.set(|s| s.state = JobState::Running);
                    st.live.insert(rec.id.clone(), job.clone());
                    st.busy += 1;
                    return Some(Work::Claimed(job, Box::new(rec)));
                }
                Ok(None) => {}
                Err(e) => tracing::warn!(error = %e, "could not claim a job from the store"),
            }
            st = match shared.work.wait_timeout(st, IDLE_POLL) {
                Ok((g, _)) => g,
                Err(e) => e.into_inner().0,
            };
            continue;
        }
        if let Some(job) = st.queued.pop_front() {
            st.busy += 1;
            return Some(Work::Analysis(job));
        }
        st = match shared.work.wait(st) {
            Ok(g) => g,
            Err(e) => e.into_inner(),
        };
    }
}

/// A shared store's lease keeper (one thread per server): every [`RENEW_EVERY`] it renews
/// the leases of this server's running jobs, writes their progress, and sets the cancel flag
/// of a job a client cancelled on another server, or whose lease was lost; it also refreshes
/// the queue depth shown by `/readyz` and `/metrics`. Exits with the last worker.
pub(super) fn lease_loop(shared: Arc<Shared>) {
    struct LeaseGuard(Arc<Shared>);
    impl Drop for LeaseGuard {
        fn drop(&mut self) {
            self.0.lease_alive.store(false, Ordering::SeqCst);
        }
    }
    // Dropped after the exit guard: for a moment the worker count is one low, never high.
    let _lease = LeaseGuard(shared.clone());
    let _guard = ExitGuard(shared.clone());
    loop {
        std::thread::sleep(RENEW_EVERY);
        let running: Vec<Arc<LiveJob>> = {
            let st = lock(&shared.state);
            if st.closed && st.busy == 0 {
                return;
            }
            st.live
                .values()
                .filter(|j| j.state().state == JobState::Running)
                .cloned()
                .collect()
        };
        for job in running {
            match shared
                .store
                .renew(&job.id, job.state().points_done, shared.lease)
            {
                Ok(Some(false)) => {}
                Ok(Some(true)) => {
                    if !job.is_cancel_requested() {
                        tracing::info!(job = %job.id, "cancellation requested on another server");
                    }
                    job.cancel.store(true, Ordering::SeqCst);
                }
                // The worker wrote the outcome between the snapshot above and the renewal:
                // the job is no longer running, and its lease was not lost (a result written
                // after a real loss is refused and logged by the store).
                Ok(None) if job.finishing.load(Ordering::SeqCst) => {
                    tracing::debug!(job = %job.id, "lease not renewed: the job finished meanwhile");
                }
                Ok(None) => {
                    tracing::warn!(job = %job.id, "lease lost (another server took the job); stopping it");
                    job.cancel.store(true, Ordering::SeqCst);
                }
                Err(e) => tracing::warn!(job = %job.id, error = %e, "could not renew the lease"),
            }
        }
        if let Ok(n) = shared.store.count_queued(None, false) {
            shared.shared_depth.store(n as u64, Ordering::Relaxed);
        }
    }
}

pub(super) fn worker_loop(shared: Arc<Shared>) {
    let _guard = ExitGuard(shared.clone());
    while let Some(work) = next_work(&shared) {
        match work {
            Work::Shapes(w) => {
                run_shapes(&shared, w);
                let mut st = lock(&shared.state);
                st.busy -= 1;
                st.shapes_running -= 1;
            }
            Work::Claimed(job, rec) => {
                let final_state = run_claimed(&shared, &job, *rec);
                {
                    let mut st = lock(&shared.state);
                    st.busy -= 1;
                    st.live.remove(&job.id);
                }
                job.set(|s| s.state = final_state);
            }
            Work::Analysis(job) => {
                let final_state = run_job(&shared, &job);
                {
                    let mut st = lock(&shared.state);
                    st.busy -= 1;
                    st.live.remove(&job.id);
                }
                // Store first, then the channel: whoever sees the final state finds it stored.
                job.set(|s| s.state = final_state);
            }
        }
    }
}

/// Why a run was stopped by its [`Cancel`].
#[derive(Default)]
pub(super) struct StopReason {
    pub timed_out: AtomicBool,
}

/// The run settings of one piece of work: the pool's threads, and a cancel check that answers
/// `cancelled`, the pool's abort flag and the time limit (which it records in `reason`).
pub(super) fn settings_for(
    shared: &Arc<Shared>,
    cancelled: Arc<AtomicBool>,
    reason: Arc<StopReason>,
) -> RunSettings {
    let pool = shared.clone();
    let started = Instant::now();
    let limit = shared.time_limit;
    RunSettings {
        cancel: Cancel::when(move || {
            if cancelled.load(Ordering::SeqCst) || pool.abort.load(Ordering::SeqCst) {
                return true;
            }
            let late = limit.is_some_and(|l| started.elapsed() > l);
            if late {
                reason.timed_out.store(true, Ordering::SeqCst);
            }
            late
        }),
        ..shared.settings.clone()
    }
}

/// Runs one job to its end; returns the state it was left in (in the store too).
fn run_job(shared: &Arc<Shared>, job: &Arc<LiveJob>) -> JobState {
    let id = job.id.as_str();
    let store = &shared.store;
    let record = match store.get(id) {
        Ok(Some(r)) => r,
        Ok(None) => {
            tracing::error!(job = %id, "queued job missing from the store");
            return JobState::Failed;
        }
        Err(e) => {
            tracing::error!(job = %id, error = %e, "store unavailable; job left queued");
            return JobState::Queued;
        }
    };
    match store.mark_running(id) {
        Ok(true) => {}
        Ok(false) => return record.state,
        Err(e) => {
            tracing::error!(job = %id, error = %e, "store unavailable; job left queued");
            return JobState::Queued;
        }
    }
    job.set(|s| {
        s.state = JobState::Running;
        s.points_done = 0;
    });
    run_record(shared, job, record)
}

/// Runs a job claimed from a shared store (already `running` there, `attempts` counted).
fn run_claimed(shared: &Arc<Shared>, job: &Arc<LiveJob>, mut record: JobRecord) -> JobState {
    // The claim counted this attempt; the log line counts from the previous ones.
    record.attempts = record.attempts.saturating_sub(1);
    run_record(shared, job, record)
}

/// Runs a job that is running in the store, from its record.
fn run_record(shared: &Arc<Shared>, job: &Arc<LiveJob>, record: JobRecord) -> JobState {
    let id = job.id.as_str();
    let request: AnalysisRequest = match serde_json::from_str(&record.input_json) {
        Ok(r) => r,
        Err(e) => {
            let err = JobError {
                kind: "input".to_string(),
                message: format!("the stored input no longer parses: {e}"),
            };
            job.finishing.store(true, Ordering::SeqCst);
            return record_failure(shared, id, &err, 0, None);
        }
    };
    tracing::info!(
        job = %id,
        points = record.points_total,
        attempt = record.attempts + 1,
        "job started"
    );
    let t0 = Instant::now();
    let mut done = 0usize;
    let reason = Arc::new(StopReason::default());
    let settings = settings_for(shared, job.cancel_flag(), reason.clone());
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        run_with(&request, &settings, &mut |p| {
            done = p.points_done;
            job.set(|s| {
                s.points_done = p.points_done;
                s.points_total = p.points_total;
                s.spin_rad_s = p.spin_rad_s.or(s.spin_rad_s);
                s.phase = Some(p.phase);
                s.seconds_left = p.seconds_left;
            });
            if settings.cancel.is_cancelled() {
                Control::Cancel
            } else {
                Control::Continue
            }
        })
    }));
    let seconds = t0.elapsed().as_secs_f64();
    let timed_out = reason.timed_out.load(Ordering::SeqCst);
    record_outcome(shared, job, outcome, done, seconds, timed_out)
}

/// What a run ended with.
type Outcome = std::thread::Result<Result<AnalysisResult, RunError>>;

/// Writes a finished run's outcome to the store; returns the job's state.
fn record_outcome(
    shared: &Arc<Shared>,
    job: &LiveJob,
    outcome: Outcome,
    done: usize,
    seconds: f64,
    timed_out: bool,
) -> JobState {
    let id = job.id.as_str();
    job.finishing.store(true, Ordering::SeqCst);
    let fail = |kind: &str, message: String| {
        let err = JobError {
            kind: kind.to_string(),
            message,
        };
        record_failure(shared, id, &err, done, Some(seconds))
    };
    match outcome {
        Ok(Ok(result)) => record_success(shared, id, &result, seconds, &fail),
        Ok(Err(RunError::Cancelled { points_done, .. })) if timed_out => {
            let limit = shared.time_limit.map_or(0.0, |l| l.as_secs_f64());
            tracing::warn!(job = %id, seconds, "job stopped at its time limit");
            shared.metrics.timed_out.fetch_add(1, Ordering::Relaxed);
            fail(
                "time-limit",
                format!(
                    "stopped after {seconds:.1} s, at the per-job time limit of {limit} s \
                     (--job-time-limit-s), {points_done} spin points done"
                ),
            )
        }
        Ok(Err(RunError::Cancelled {
            points_done,
            partial,
            ..
        })) => record_stopped(shared, job, points_done, partial),
        Ok(Err(e)) => {
            tracing::warn!(job = %id, error = %e, "job failed");
            fail("solver", e.to_string())
        }
        Err(panic) => {
            let what = panic_message(&panic);
            tracing::error!(job = %id, panic = %what, "solver panicked");
            fail(
                "internal",
                format!("the solver stopped unexpectedly: {what}"),
            )
        }
    }
}

/// A result to store: the job succeeds, or fails when the result cannot be encoded or
/// stored (`fail`).
fn record_success(
    shared: &Arc<Shared>,
    id: &str,
    result: &AnalysisResult,
    seconds: f64,
    fail: &dyn Fn(&str, String) -> JobState,
) -> JobState {
    let store = &shared.store;
    match serde_json::to_string(result) {
        Ok(json) => {
            let total = result.spin_points.len();
            let stored = with_retries(id, "the result", || {
                store.mark_succeeded(id, &json, total, seconds)
            });
            match stored {
                Ok(()) => {
                    shared.metrics.observe_solve(seconds);
                    tracing::info!(job = %id, seconds, "job succeeded");
                    JobState::Succeeded
                }
                Err(e) => {
                    tracing::error!(
                        job = %id,
                        error = %e,
                        "the job's result could not be stored; the job fails"
                    );
                    fail(
                        "store",
                        format!(
                            "the result ({total} spin points, {seconds:.1} s) was computed \
                             but could not be stored: {e}; submit the request again once \
                             the store takes writes"
                        ),
                    )
                }
            }
        }
        Err(e) => fail("internal", format!("the result could not be encoded: {e}")),
    }
}

/// A run stopped before its end: cancelled on request (the finished points kept beside it),
/// or interrupted by the shutdown (re-queued).
fn record_stopped(
    shared: &Arc<Shared>,
    job: &LiveJob,
    points_done: usize,
    partial: Option<Box<AnalysisResult>>,
) -> JobState {
    let id = job.id.as_str();
    let store = &shared.store;
    if job.is_cancel_requested() {
        let stored = with_retries(id, "the cancellation", || {
            store.mark_cancelled(id, points_done).map(|_| ())
        });
        if let Err(e) = stored {
            return unrecorded(shared, id, JobState::Cancelled, e);
        }
        // The finished points, kept beside the cancelled job (best effort: the
        // cancellation itself is recorded).
        if let Some(text) = partial.and_then(|r| serde_json::to_string(&r).ok()) {
            log_store(
                id,
                with_retries(id, "the partial result", || {
                    store.keep_partial_result(id, &text)
                }),
            );
        }
        tracing::info!(job = %id, points_done, "job cancelled");
        JobState::Cancelled
    } else {
        // If the store does not take it, the next start re-queues the job left running.
        log_store(id, with_retries(id, "the re-queue", || store.requeue(id)));
        tracing::info!(
            job = %id,
            points_done,
            "job interrupted by shutdown; re-queued"
        );
        JobState::Queued
    }
}

/// The message of a caught panic.
pub(super) fn panic_message(panic: &Box<dyn std::any::Any + Send>) -> String {
    panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".to_string())
}

fn log_store(id: &str, r: Result<(), StoreError>) {
    if let Err(e) = r {
        tracing::error!(job = %id, error = %e, "could not record the job's outcome");
    }
}

/// How long a worker waits before each new attempt at a store write of a finished run.
const OUTCOME_RETRIES: [Duration; 3] = [
    Duration::from_millis(100),
    Duration::from_millis(500),
    Duration::from_secs(2),
];

/// How often an outcome that could not be written is tried again, in the background.
pub(super) const UNRECORDED_RETRY: Duration = Duration::from_secs(2);

/// `write`, tried again after each of [`OUTCOME_RETRIES`] while it fails.
fn with_retries(
    id: &str,
    what: &str,
    mut write: impl FnMut() -> Result<(), StoreError>,
) -> Result<(), StoreError> {
    let mut result = write();
    for delay in OUTCOME_RETRIES {
        let Err(e) = &result else { break };
        tracing::warn!(job = %id, error = %e, retry_in_s = delay.as_secs_f64(), "could not store {what}; retrying");
        std::thread::sleep(delay);
        result = write();
    }
    result
}

/// Marks the job failed with `err` (retried); when even that cannot be written, the job is
/// kept as [`unrecorded`].
fn record_failure(
    shared: &Arc<Shared>,
    id: &str,
    err: &JobError,
    done: usize,
    seconds: Option<f64>,
) -> JobState {
    let stored = with_retries(id, "the failure", || {
        shared.store.mark_failed(id, err, done, seconds)
    });
    match stored {
        Ok(()) => JobState::Failed,
        Err(e) => {
            lock(&shared.state)
                .unrecorded
                .insert(id.to_string(), Unrecorded::failed(err.clone()));
            spawn_unrecorded_retry(shared, id, e, JobState::Failed)
        }
    }
}

/// The final state of a job that the store did not take (it is still `running` there).
#[derive(Clone, Debug)]
pub struct Unrecorded {
    pub state: JobState,
    /// What it failed with (or why it could not be recorded).
    pub error: JobError,
}

impl Unrecorded {
    fn failed(error: JobError) -> Unrecorded {
        Unrecorded {
            state: JobState::Failed,
            error,
        }
    }
}

/// A cancellation that could not be written: kept as an unrecorded cancelled job.
fn unrecorded(shared: &Arc<Shared>, id: &str, state: JobState, e: StoreError) -> JobState {
    let error = JobError {
        kind: "store".to_string(),
        message: format!("the job was cancelled but the store could not record it: {e}"),
    };
    lock(&shared.state)
        .unrecorded
        .insert(id.to_string(), Unrecorded { state, error });
    spawn_unrecorded_retry(shared, id, e, state)
}

/// Writes the unrecorded outcome of `id` every [`UNRECORDED_RETRY`] until the store takes it
/// (or the job is cancelled meanwhile, which writes it itself); until then the job reads as
/// its unrecorded state (never as `running` without a worker).
fn spawn_unrecorded_retry(
    shared: &Arc<Shared>,
    id: &str,
    e: StoreError,
    state: JobState,
) -> JobState {
    tracing::error!(
        job = %id,
        error = %e,
        state = state.as_str(),
        "could not record the job's outcome; the store is tried again every {} s",
        UNRECORDED_RETRY.as_secs()
    );
    let store = shared.store.clone();
    let id_owned = id.to_string();
    let pending = shared.clone();
    let spawned = std::thread::Builder::new()
        .name("boomcuf-outcome".to_string())
        .spawn(move || {
            let mut attempts = 0u64;
            loop {
                std::thread::sleep(UNRECORDED_RETRY);
                let Some(u) = lock(&pending.state).unrecorded.get(&id_owned).cloned() else {
                    return;
                };
                let written = match u.state {
                    JobState::Cancelled => store.mark_cancelled(&id_owned, 0).map(|_| ()),
                    _ => store.mark_failed(&id_owned, &u.error, 0, None),
                };
                attempts += 1;
                match written {
                    Ok(()) => {
                        lock(&pending.state).unrecorded.remove(&id_owned);
                        tracing::info!(job = %id_owned, state = u.state.as_str(), attempts, "the job's outcome is recorded now");
                        return;
                    }
                    // Said at the first attempts, then every 30th (once a minute).
                    Err(e) if attempts <= 3 || attempts.is_multiple_of(30) => {
                        tracing::warn!(job = %id_owned, attempts, error = %e, "the store still does not take the job's outcome");
                    }
                    Err(_) => {}
                }
            }
        });
    if let Err(e) = spawned {
        tracing::error!(job = %id, error = %e, "could not start the outcome retry thread");
    }
    state
}

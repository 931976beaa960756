//! The bounded job queue and its pool of worker threads (plain `std` threads: solver work
//! never runs on the async executor).
//!
//! * Submission is serialized by the queue lock, so the identical-request check and the
//!   insert are atomic.
//! * Every queued or running job has a [`LiveJob`]: its cancellation flag and a `watch`
//!   channel of its progress, which the status, events and `Prefer: wait` paths read.
//! * Mode-shape solves are work of the same pool ([`shapes`]), ahead of queued analyses.
//! * Every run polls a cancel check between the solver's steps ([`worker`]): the job's flag,
//!   the shutdown abort flag and the per-job time limit.
//! * Shutdown: [`Pool::close`] stops dequeuing; [`Pool::abort_running`] makes running jobs
//!   stop within one solver step and go back to the queue (they run again at the next start).

mod shapes;
mod studies;
mod worker;

pub use shapes::{ShapeError, ShapeModel, ShapeRefused};

use super::auth::Client;
use super::metrics::Metrics;
use super::store::{CancelRequest, JobRecord, JobState, Store, StoreError};
use crate::analysis::Phase;
use shapes::ShapeWork;
use std::collections::{HashMap, VecDeque};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};
use tokio::sync::watch;

use crate::analysis::RunSettings;

/// The latest known state of a queued or running job.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LiveState {
    pub state: JobState,
    pub points_done: usize,
    pub points_total: usize,
    /// The spin rate finished last [rad/s].
    pub spin_rad_s: Option<f64>,
    /// The phase running, and the estimated time left [s] (`analysis::Eta`).
    pub phase: Option<Phase>,
    pub seconds_left: Option<f64>,
}

pub struct LiveJob {
    pub id: String,
    /// Who submitted it (`Client::id`): the key of the per-client quota.
    pub owner: String,
    /// A point of a study: not counted in the client's quota of waiting jobs nor in the
    /// queue capacity, but in the study queue's (`--study-queue-capacity`).
    pub in_study: bool,
    cancel: Arc<AtomicBool>,
    /// Set by the worker before it writes the run's outcome: the store then no longer holds
    /// the job as running, and the lease thread must not take that for a lost lease.
    finishing: AtomicBool,
    tx: watch::Sender<LiveState>,
}

impl LiveJob {
    fn new(id: &str, points_total: usize, owner: &str, in_study: bool) -> Arc<LiveJob> {
        let (tx, _) = watch::channel(LiveState {
            state: JobState::Queued,
            points_done: 0,
            points_total,
            spin_rad_s: None,
            phase: None,
            seconds_left: None,
        });
        Arc::new(LiveJob {
            id: id.to_string(),
            owner: owner.to_string(),
            in_study,
            cancel: Arc::new(AtomicBool::new(false)),
            finishing: AtomicBool::new(false),
            tx,
        })
    }

    /// The job's cancel flag, shared with its run's cancel check.
    fn cancel_flag(&self) -> Arc<AtomicBool> {
        self.cancel.clone()
    }

    /// True once a client asked to cancel the job.
    fn is_cancel_requested(&self) -> bool {
        self.cancel.load(Ordering::SeqCst)
    }

    pub fn state(&self) -> LiveState {
        *self.tx.borrow()
    }

    pub fn subscribe(&self) -> watch::Receiver<LiveState> {
        self.tx.subscribe()
    }

    fn set(&self, f: impl FnOnce(&mut LiveState)) {
        self.tx.send_modify(f);
    }
}

#[derive(Debug, thiserror::Error)]
pub enum SubmitError {
    #[error("the queue is full ({0} jobs waiting)")]
    Full(usize),
    #[error("client {client} has {queued} jobs waiting (the most allowed: {limit})")]
    Quota {
        client: String,
        queued: usize,
        limit: usize,
    },
    #[error("the service is shutting down")]
    ShuttingDown,
    #[error(transparent)]
    Store(#[from] StoreError),
}

pub enum Submitted {
    New(JobRecord),
    /// An identical request (same canonical input, same solver version) already exists.
    Existing(JobRecord),
}

pub enum CancelOutcome {
    /// It was waiting; it is cancelled now.
    Cancelled,
    /// It is running; the worker stops within one solver step.
    Requested(Arc<LiveJob>),
    /// It is running on another server sharing the store; that server stops it at its next
    /// lease renewal ([`RENEW_EVERY`]), then within one solver step.
    Remote,
    /// Not queued or running (finished, or unknown).
    NotActive,
}

struct QueueState {
    queued: VecDeque<Arc<LiveJob>>,
    /// Queued and running jobs.
    live: HashMap<String, Arc<LiveJob>>,
    /// Mode-shape solves waiting for a worker.
    shapes: VecDeque<Box<ShapeWork>>,
    /// Workers computing something (a job or a mode-shape solve).
    busy: usize,
    shapes_running: usize,
    closed: bool,
    /// Finished jobs whose outcome the store did not take (still `running` there), retried
    /// in the background (`worker::spawn_unrecorded_retry`).
    unrecorded: HashMap<String, worker::Unrecorded>,
}

/// What a worker takes next.
enum Work {
    Analysis(Arc<LiveJob>),
    /// A job this server claimed from a shared store (already `running` there).
    Claimed(Arc<LiveJob>, Box<JobRecord>),
    Shapes(Box<ShapeWork>),
}

/// How the pool runs its work.
#[derive(Clone, Debug)]
pub struct PoolConfig {
    /// Worker threads.
    pub workers: usize,
    /// Settings of every run (threads per run).
    pub settings: RunSettings,
    /// Queued analyses beyond the running ones.
    pub capacity: usize,
    /// Queued mode-shape solves beyond the running ones.
    pub shape_capacity: usize,
    /// Wall-time limit of one run (job or mode-shape solve); `None`: none.
    pub time_limit: Option<Duration>,
    /// Queued study points beyond the running ones (all studies together).
    pub study_capacity: usize,
    /// The lease of a claimed job in a shared store (renewed every [`RENEW_EVERY`]).
    pub lease: Duration,
}

/// How often a server renews the leases of its running jobs in a shared store, records
/// their progress and reads their cancellation flags: the latency of a cancellation or of
/// progress seen from another server (docs/service.md, "Several servers").
pub const RENEW_EVERY: Duration = Duration::from_millis(500);

/// How often an idle worker asks a shared store for a job (a submission to this server
/// wakes it at once; one to another server is seen within this).
pub const IDLE_POLL: Duration = Duration::from_millis(250);

struct Shared {
    state: Mutex<QueueState>,
    /// Signalled when a job is queued or the queue closes.
    work: Condvar,
    /// Signalled when a worker thread exits.
    exited: Condvar,
    alive: Mutex<usize>,
    abort: AtomicBool,
    store: Arc<Store>,
    metrics: Arc<Metrics>,
    settings: RunSettings,
    capacity: usize,
    shape_capacity: usize,
    time_limit: Option<Duration>,
    study_capacity: usize,
    lease: Duration,
    /// Queued jobs in a shared store (all servers), refreshed with the lease renewals.
    shared_depth: AtomicU64,
    id_counter: AtomicU64,
    /// The lease thread runs (it counts in `alive`, for the drain, but is no worker).
    lease_alive: AtomicBool,
}

pub struct Pool {
    shared: Arc<Shared>,
    workers: usize,
    handles: Mutex<Vec<JoinHandle<()>>>,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // Job bookkeeping stays consistent across a panic (the solver runs outside the lock).
    m.lock().unwrap_or_else(|e| e.into_inner())
}

impl Pool {
    /// Starts the worker threads and queues the jobs the store says are waiting (those of a
    /// previous process included).
    pub fn start(
        store: Arc<Store>,
        metrics: Arc<Metrics>,
        config: PoolConfig,
    ) -> Result<Arc<Pool>, StoreError> {
        let PoolConfig {
            workers,
            settings,
            capacity,
            shape_capacity,
            time_limit,
            study_capacity,
            lease,
        } = config;
        let recovered = store.recover()?;
        let mut state = QueueState {
            queued: VecDeque::new(),
            live: HashMap::new(),
            shapes: VecDeque::new(),
            busy: 0,
            shapes_running: 0,
            closed: false,
            unrecorded: HashMap::new(),
        };
        for job in &recovered {
            let in_study = store.job_in_other_live_study(&job.id, "")?;
            let live = LiveJob::new(&job.id, job.points_total, &job.owner, in_study);
            state.live.insert(job.id.clone(), live.clone());
            state.queued.push_back(live);
        }
        if !recovered.is_empty() {
            tracing::info!(jobs = recovered.len(), "re-queued jobs of a previous run");
        }
        let shared = Arc::new(Shared {
            state: Mutex::new(state),
            work: Condvar::new(),
            exited: Condvar::new(),
            alive: Mutex::new(0),
            abort: AtomicBool::new(false),
            store,
            metrics,
            settings,
            capacity,
            shape_capacity,
            time_limit,
            study_capacity,
            lease,
            shared_depth: AtomicU64::new(0),
            id_counter: AtomicU64::new(0),
            lease_alive: AtomicBool::new(false),
        });
        let pool = Arc::new(Pool {
            shared: shared.clone(),
            workers,
            handles: Mutex::new(Vec::new()),
        });
        let mut handles = lock(&pool.handles);
        for n in 0..workers {
            let shared = shared.clone();
            *lock(&shared.alive) += 1;
            let spawned = std::thread::Builder::new()
                .name(format!("boomcuf-worker-{n}"))
                .spawn(move || worker::worker_loop(shared));
            match spawned {
                Ok(h) => handles.push(h),
                Err(e) => {
                    *lock(&pool.shared.alive) -= 1;
                    tracing::error!(error = %e, "could not start a worker thread");
                }
            }
        }
        if shared.store.is_shared() {
            let sh = shared.clone();
            // The count and the flag change together under the lock that `alive_workers`
            // reads them under: `/readyz` never counts the lease thread as a worker.
            {
                let mut alive = lock(&shared.alive);
                *alive += 1;
                shared.lease_alive.store(true, Ordering::SeqCst);
            }
            let spawned = std::thread::Builder::new()
                .name("boomcuf-leases".to_string())
                .spawn(move || worker::lease_loop(sh));
            match spawned {
                Ok(h) => handles.push(h),
                Err(e) => {
                    let mut alive = lock(&pool.shared.alive);
                    shared.lease_alive.store(false, Ordering::SeqCst);
                    *alive -= 1;
                    drop(alive);
                    tracing::error!(error = %e, "could not start the lease thread");
                }
            }
        }
        drop(handles);
        Ok(pool)
    }

    /// Queues a validated request (canonical JSON) for `client`, named `label`, or returns
    /// the identical existing job (whose label stays the one it was submitted with). Refused when the store is gone, while shutting down, when the client has
    /// its quota of jobs waiting, or the queue is full. Blocking (SQLite): call from a
    /// blocking thread.
    pub fn submit(
        &self,
        canonical: &str,
        solver_version: &str,
        points_total: usize,
        client: &Client,
        label: Option<&str>,
    ) -> Result<Submitted, SubmitError> {
        let sh = &self.shared;
        sh.store.check_identity()?;
        if sh.store.is_shared() {
            return self.submit_shared(canonical, solver_version, points_total, client, label);
        }
        let mut st = lock(&sh.state);
        if let Some(existing) = sh.store.find_identical(canonical, solver_version)? {
            // A job whose outcome the store did not take is not one to wait for.
            if !st.unrecorded.contains_key(&existing.id) {
                return Ok(Submitted::Existing(existing));
            }
        }
        if st.closed {
            return Err(SubmitError::ShuttingDown);
        }
        let waiting = st
            .queued
            .iter()
            .filter(|j| j.owner == client.id && !j.in_study)
            .count();
        if waiting >= client.max_queued {
            return Err(SubmitError::Quota {
                client: client.id.clone(),
                queued: waiting,
                limit: client.max_queued,
            });
        }
        let ordinary = st.queued.iter().filter(|j| !j.in_study).count();
        if ordinary >= sh.capacity {
            return Err(SubmitError::Full(ordinary));
        }
        let record = loop {
            let id = new_id(&sh.id_counter);
            if sh.store.get(&id)?.is_none() {
                break sh.store.insert(
                    &id,
                    canonical,
                    solver_version,
                    points_total,
                    &client.id,
                    label,
                )?;
            }
        };
        let live = LiveJob::new(&record.id, points_total, &client.id, false);
        st.live.insert(record.id.clone(), live.clone());
        st.queued.push_back(live);
        drop(st);
        sh.work.notify_one();
        Ok(Submitted::New(record))
    }

    /// [`Pool::submit`] on a shared store: the quota and the capacity counted in the
    /// database (all servers' waiting jobs), the identity check and the insert atomic there.
    fn submit_shared(
        &self,
        canonical: &str,
        solver_version: &str,
        points_total: usize,
        client: &Client,
        label: Option<&str>,
    ) -> Result<Submitted, SubmitError> {
        let sh = &self.shared;
        if let Some(existing) = sh.store.find_identical(canonical, solver_version)? {
            return Ok(Submitted::Existing(existing));
        }
        if self.is_closed() {
            return Err(SubmitError::ShuttingDown);
        }
        let waiting = sh.store.count_queued(Some(&client.id), false)?;
        if waiting >= client.max_queued {
            return Err(SubmitError::Quota {
                client: client.id.clone(),
                queued: waiting,
                limit: client.max_queued,
            });
        }
        let ordinary = sh.store.count_queued(None, false)?;
        if ordinary >= sh.capacity {
            return Err(SubmitError::Full(ordinary));
        }
        let id = new_id(&sh.id_counter);
        let (record, new) = sh.store.insert_unless_identical(
            &id,
            canonical,
            solver_version,
            points_total,
            &client.id,
            label,
        )?;
        sh.work.notify_one();
        Ok(if new {
            Submitted::New(record)
        } else {
            Submitted::Existing(record)
        })
    }

    /// Cancels a queued job at once, or asks a running one to stop. Blocking (SQLite).
    pub fn cancel(&self, id: &str) -> Result<CancelOutcome, StoreError> {
        let sh = &self.shared;
        let mut st = lock(&sh.state);
        if let Some(u) = st.unrecorded.get(id).cloned() {
            // Finished, but its outcome is not stored: cancelling writes the cancellation
            // now (or says the store cannot take it); the job is never left `running`.
            drop(st);
            sh.store.mark_cancelled(id, 0)?;
            lock(&sh.state).unrecorded.remove(id);
            tracing::info!(job = %id, was = u.state.as_str(), "cancelled after its outcome could not be stored");
            return Ok(CancelOutcome::Cancelled);
        }
        if let Some(pos) = st.queued.iter().position(|j| j.id == id) {
            let job = st.queued.remove(pos);
            st.live.remove(id);
            drop(st);
            sh.store.mark_cancelled(id, 0)?;
            if let Some(job) = job {
                job.set(|s| s.state = JobState::Cancelled);
            }
            tracing::info!(job = %id, "cancelled while queued");
            return Ok(CancelOutcome::Cancelled);
        }
        match st.live.get(id) {
            Some(job) => {
                job.cancel.store(true, Ordering::SeqCst);
                tracing::info!(job = %id, "cancellation requested");
                Ok(CancelOutcome::Requested(job.clone()))
            }
            None if sh.store.is_shared() => {
                drop(st);
                // Queued in the database, or running on another server (whose lease
                // renewal reads the flag).
                Ok(match sh.store.request_cancel(id)? {
                    CancelRequest::Cancelled => {
                        tracing::info!(job = %id, "cancelled while queued");
                        CancelOutcome::Cancelled
                    }
                    CancelRequest::Requested => {
                        tracing::info!(job = %id, "cancellation requested from the job's server");
                        CancelOutcome::Remote
                    }
                    CancelRequest::NotActive => CancelOutcome::NotActive,
                })
            }
            None => Ok(CancelOutcome::NotActive),
        }
    }

    /// Several servers share the store's queue (PostgreSQL).
    pub fn is_shared(&self) -> bool {
        self.shared.store.is_shared()
    }

    /// The final state of a job whose outcome the store did not take yet (it reads as this
    /// state, not as `running`).
    pub fn unrecorded(&self, id: &str) -> Option<worker::Unrecorded> {
        lock(&self.shared.state).unrecorded.get(id).cloned()
    }

    /// The live handle of a queued or running job.
    pub fn live(&self, id: &str) -> Option<Arc<LiveJob>> {
        lock(&self.shared.state).live.get(id).cloned()
    }

    /// Ordinary jobs waiting for a worker (what `--queue-capacity` bounds; the points of
    /// studies wait in a queue of their own, `--study-queue-capacity`).
    pub fn queue_depth(&self) -> usize {
        if self.shared.store.is_shared() {
            return self.shared.shared_depth.load(Ordering::Relaxed) as usize;
        }
        lock(&self.shared.state)
            .queued
            .iter()
            .filter(|j| !j.in_study)
            .count()
    }

    pub fn busy_workers(&self) -> usize {
        lock(&self.shared.state).busy
    }

    pub fn workers(&self) -> usize {
        self.workers
    }

    /// Worker threads running (the lease thread of a shared store is not one).
    /// The flag is read under the count's lock, which its changes take too (at start, the
    /// thread's exit lowers the count first): never more than the configured workers.
    pub fn alive_workers(&self) -> usize {
        let alive = lock(&self.shared.alive);
        let lease = usize::from(self.shared.lease_alive.load(Ordering::SeqCst));
        alive.saturating_sub(lease)
    }

    pub fn capacity(&self) -> usize {
        self.shared.capacity
    }

    pub fn is_closed(&self) -> bool {
        lock(&self.shared.state).closed
    }

    /// Stops taking and starting jobs; running ones go on.
    pub fn close(&self) {
        lock(&self.shared.state).closed = true;
        self.shared.work.notify_all();
    }

    /// Running jobs stop within one solver step and go back to the queue.
    pub fn abort_running(&self) {
        self.shared.abort.store(true, Ordering::SeqCst);
    }

    /// Waits up to `timeout` for every worker thread to exit; true if they all did.
    pub fn wait_idle(&self, timeout: Duration) -> bool {
        let deadline = Instant::now() + timeout;
        let mut alive = lock(&self.shared.alive);
        while *alive > 0 {
            let now = Instant::now();
            if now >= deadline {
                return false;
            }
            alive = match self.shared.exited.wait_timeout(alive, deadline - now) {
                Ok((g, _)) => g,
                Err(e) => e.into_inner().0,
            };
        }
        drop(alive);
        for h in lock(&self.handles).drain(..) {
            let _ = h.join();
        }
        true
    }
}

/// A job id: 16 hex digits, unpredictable (hashed time, counter and process randomness).
pub(crate) fn new_id(counter: &AtomicU64) -> String {
    use std::hash::{BuildHasher, Hasher};
    let mut h = std::collections::hash_map::RandomState::new().build_hasher();
    h.write_u64(counter.fetch_add(1, Ordering::Relaxed));
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos())
        .unwrap_or(0);
    h.write_u128(nanos);
    format!("{:016x}", h.finish())
}

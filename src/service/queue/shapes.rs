//! Mode-shape solves as work of the pool: they take a worker like a job (so the worker bound
//! holds and `/metrics` counts them), are queued ahead of analyses (a client waits for each),
//! and stop when their client goes away: dropping the [`ShapeTicket`] cancels the solve.

use super::worker::{panic_message, settings_for, StopReason};
use super::{lock, Pool, Shared};
use crate::analysis::request::ModeShapeOutput;
use crate::analysis::result::ModeShapeSet;
use crate::analysis::{mode_shapes_at, satellite_shapes_at, AnalysisRequest, RunError};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use tokio::sync::oneshot;

/// Why a mode-shape solve gave no meshes.
#[derive(Debug, thiserror::Error)]
pub enum ShapeError {
    /// The solver could not compute them.
    #[error("{0}")]
    Solver(String),
    /// Stopped at the per-job time limit [s].
    #[error("stopped at the per-job time limit of {0} s (--job-time-limit-s)")]
    TimeLimit(f64),
    /// Stopped because the service is shutting down or the client left.
    #[error("stopped before it finished (the service is shutting down)")]
    Stopped,
    /// The solver panicked.
    #[error("the solver stopped unexpectedly: {0}")]
    Internal(String),
}

/// Why a mode-shape solve was not queued (both answer 503 with Retry-After).
#[derive(Debug, thiserror::Error)]
pub enum ShapeRefused {
    /// `--shape-queue-capacity` solves are waiting already.
    #[error("{0} mode-shape solves are waiting")]
    Full(usize),
    /// The pool is closed: the service is shutting down.
    #[error("the service is shutting down")]
    ShuttingDown,
}

/// Which model's shapes: the boom clamped at its mount, or the coupled satellite (hub and
/// every boom, `analysis::satellite_shapes_at`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShapeModel {
    Clamped,
    Satellite,
}

/// A mode-shape solve waiting for, or running on, a worker.
pub(crate) struct ShapeWork {
    model: ShapeModel,
    request: AnalysisRequest,
    spin_rad_s: f64,
    output: ModeShapeOutput,
    cancel: Arc<AtomicBool>,
    reply: oneshot::Sender<Result<ModeShapeSet, ShapeError>>,
}

/// The client's side of a mode-shape solve: await [`ShapeTicket::result`]; dropping the
/// ticket before then cancels the solve.
pub struct ShapeTicket {
    rx: Option<oneshot::Receiver<Result<ModeShapeSet, ShapeError>>>,
    cancel: Arc<AtomicBool>,
}

impl ShapeTicket {
    /// The meshes, once a worker has computed them.
    pub async fn result(mut self) -> Result<ModeShapeSet, ShapeError> {
        let rx = self.rx.take().ok_or(ShapeError::Stopped)?;
        let out = rx.await.unwrap_or(Err(ShapeError::Stopped));
        // Finished: nothing left to cancel.
        self.cancel = Arc::new(AtomicBool::new(false));
        out
    }
}

impl Drop for ShapeTicket {
    fn drop(&mut self) {
        self.cancel.store(true, Ordering::SeqCst);
    }
}

impl Pool {
    /// Queues a mode-shape solve ahead of the analyses; `503`-worthy when its queue is full
    /// or the pool is closed.
    pub fn solve_shapes(
        &self,
        model: ShapeModel,
        request: AnalysisRequest,
        spin_rad_s: f64,
        output: ModeShapeOutput,
    ) -> Result<ShapeTicket, ShapeRefused> {
        let sh = &self.shared;
        let (tx, rx) = oneshot::channel();
        let cancel = Arc::new(AtomicBool::new(false));
        {
            let mut st = lock(&sh.state);
            if st.closed {
                return Err(ShapeRefused::ShuttingDown);
            }
            if st.shapes.len() >= sh.shape_capacity {
                return Err(ShapeRefused::Full(st.shapes.len()));
            }
            st.shapes.push_back(Box::new(ShapeWork {
                model,
                request,
                spin_rad_s,
                output,
                cancel: cancel.clone(),
                reply: tx,
            }));
        }
        sh.work.notify_one();
        Ok(ShapeTicket {
            rx: Some(rx),
            cancel,
        })
    }

    /// Mode-shape solves running now.
    pub fn shapes_running(&self) -> usize {
        lock(&self.shared.state).shapes_running
    }

    /// Mode-shape solves waiting for a worker.
    pub fn shapes_queued(&self) -> usize {
        lock(&self.shared.state).shapes.len()
    }
}

/// Runs one mode-shape solve on this worker and sends the answer (unless the client left).
pub(super) fn run_shapes(shared: &Arc<Shared>, work: Box<ShapeWork>) {
    let metrics = &shared.metrics;
    if work.cancel.load(Ordering::SeqCst) {
        metrics.shapes_cancelled.fetch_add(1, Ordering::Relaxed);
        return;
    }
    let reason = Arc::new(StopReason::default());
    let settings = settings_for(shared, work.cancel.clone(), reason.clone());
    let t0 = std::time::Instant::now();
    let outcome = catch_unwind(AssertUnwindSafe(|| match work.model {
        ShapeModel::Clamped => {
            mode_shapes_at(&work.request, work.spin_rad_s, &work.output, &settings)
        }
        ShapeModel::Satellite => {
            satellite_shapes_at(&work.request, work.spin_rad_s, &work.output, &settings)
        }
    }));
    let answer = match outcome {
        Ok(Ok(set)) => Ok(set),
        Ok(Err(RunError::Cancelled { .. })) if reason.timed_out.load(Ordering::SeqCst) => Err(
            ShapeError::TimeLimit(shared.time_limit.map_or(0.0, |l| l.as_secs_f64())),
        ),
        Ok(Err(RunError::Cancelled { .. })) => Err(ShapeError::Stopped),
        Ok(Err(e)) => Err(ShapeError::Solver(e.to_string())),
        Err(panic) => Err(ShapeError::Internal(panic_message(&panic))),
    };
    if work.cancel.load(Ordering::SeqCst) {
        metrics.shapes_cancelled.fetch_add(1, Ordering::Relaxed);
        tracing::info!("mode-shape solve stopped: its client went away");
        return;
    }
    metrics.shapes_solved.fetch_add(1, Ordering::Relaxed);
    tracing::info!(
        seconds = t0.elapsed().as_secs_f64(),
        spin_rad_s = work.spin_rad_s,
        "mode-shape solve finished"
    );
    let _ = work.reply.send(answer);
}

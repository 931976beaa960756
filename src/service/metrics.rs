//! Prometheus text-format metrics (exposition format 0.0.4), written by hand: a few
//! counters and one histogram do not need a metrics library.

use super::store::JobState;
use std::fmt::Write;
use std::sync::atomic::{AtomicU64, Ordering};

/// Upper bounds of the solve-time histogram buckets [s].
pub const SOLVE_BUCKETS_S: [f64; 12] = [
    0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 5.0, 10.0, 30.0, 60.0, 300.0, 1800.0,
];

#[derive(Default)]
pub struct Metrics {
    solve_buckets: [AtomicU64; SOLVE_BUCKETS_S.len()],
    solve_count: AtomicU64,
    /// Sum of solve times in microseconds.
    solve_sum_us: AtomicU64,
    pub submitted: AtomicU64,
    pub reused: AtomicU64,
    pub rejected_full: AtomicU64,
    pub rejected_invalid: AtomicU64,
    /// Mode-shape solves answered.
    pub shapes_solved: AtomicU64,
    /// Mode-shape solves stopped because their client went away.
    pub shapes_cancelled: AtomicU64,
    /// Runs stopped at the per-job time limit.
    pub timed_out: AtomicU64,
    /// Submissions refused with 429 (the client's quota of queued jobs).
    pub rejected_quota: AtomicU64,
    /// Requests refused with 401 (no or an invalid token).
    pub auth_failures: AtomicU64,
    /// Cancellations refused with 403 (another client's job).
    pub auth_forbidden: AtomicU64,
    /// Requests refused before routing (414, 431, 400, 505, 408, 413, connection caps).
    pub requests_refused: AtomicU64,
    /// Finished jobs removed by `DELETE`.
    pub removed_deleted: AtomicU64,
    /// Finished jobs removed by the retention (`--retain-days`).
    pub removed_retention: AtomicU64,
    /// Open connections and the counts of the connection guard (`wire::conns`).
    pub connections: std::sync::Arc<crate::service::wire::conns::Connections>,
}

/// What the pool and the store say at scrape time.
pub struct Snapshot {
    pub queue_depth: usize,
    pub queue_capacity: usize,
    pub workers: usize,
    pub workers_alive: usize,
    pub workers_busy: usize,
    /// Mode-shape solves running and waiting.
    pub shapes_running: usize,
    pub shapes_queued: usize,
    pub jobs: Vec<(JobState, u64)>,
    /// The store is the file opened and writable.
    pub store_up: bool,
    pub max_queued_per_client: usize,
    /// Bearer tokens configured (0: authentication off).
    pub tokens: usize,
}

impl Metrics {
    pub fn observe_solve(&self, seconds: f64) {
        for (bound, bucket) in SOLVE_BUCKETS_S.iter().zip(&self.solve_buckets) {
            if seconds <= *bound {
                bucket.fetch_add(1, Ordering::Relaxed);
            }
        }
        self.solve_count.fetch_add(1, Ordering::Relaxed);
        let us = (seconds.max(0.0) * 1e6).min(u64::MAX as f64) as u64;
        self.solve_sum_us.fetch_add(us, Ordering::Relaxed);
    }

    pub fn render(&self, snap: &Snapshot) -> String {
        let mut out = String::new();
        for (name, help, v) in gauges(snap) {
            let _ = writeln!(out, "# HELP {name} {help}\n# TYPE {name} gauge\n{name} {v}");
        }
        let _ = writeln!(
            out,
            "# HELP boomcuf_jobs Jobs in the store by status.\n# TYPE boomcuf_jobs gauge"
        );
        for (state, n) in &snap.jobs {
            let _ = writeln!(out, "boomcuf_jobs{{status=\"{}\"}} {n}", state.as_str());
        }
        for (name, help, v) in self.counters() {
            let _ = writeln!(
                out,
                "# HELP {name} {help}\n# TYPE {name} counter\n{name} {}",
                v.load(Ordering::Relaxed)
            );
        }
        self.render_connections(&mut out);
        self.render_solve_histogram(&mut out);
        out
    }

    /// The connection guard's gauge and counters.
    fn render_connections(&self, out: &mut String) {
        use crate::service::wire::conns::Timeout;
        let c = &self.connections;
        let _ = writeln!(
            out,
            "# HELP boomcuf_connections_open Connections being served.\n\
             # TYPE boomcuf_connections_open gauge\nboomcuf_connections_open {}",
            c.open()
        );
        let _ = writeln!(
            out,
            "# HELP boomcuf_connections_refused_total Connections over a cap (--max-connections, \
             --max-connections-per-client), answered 503 or 429.\n\
             # TYPE boomcuf_connections_refused_total counter\n\
             boomcuf_connections_refused_total {}\n\
             # HELP boomcuf_connections_dropped_total Connections over a cap closed without an \
             answer (too many refusals in flight).\n\
             # TYPE boomcuf_connections_dropped_total counter\n\
             boomcuf_connections_dropped_total {}",
            c.refused_total.load(Ordering::Relaxed),
            c.dropped_total.load(Ordering::Relaxed)
        );
        let _ = writeln!(
            out,
            "# HELP boomcuf_connections_timed_out_total Connections closed at a timeout: head \
             (408, --header-timeout-s), body (--body-timeout-s), idle or send \
             (--idle-timeout-s).\n# TYPE boomcuf_connections_timed_out_total counter"
        );
        for t in Timeout::ALL {
            let _ = writeln!(
                out,
                "boomcuf_connections_timed_out_total{{phase=\"{}\"}} {}",
                t.label(),
                c.timed_out[t as usize].load(Ordering::Relaxed)
            );
        }
    }

    /// The counters in the order they are rendered: name, help, value.
    fn counters(&self) -> [(&'static str, &'static str, &AtomicU64); 13] {
        [
            (
                "boomcuf_jobs_submitted_total",
                "New jobs queued since start.",
                &self.submitted,
            ),
            (
                "boomcuf_jobs_reused_total",
                "Submissions answered with an identical existing job.",
                &self.reused,
            ),
            (
                "boomcuf_submissions_rejected_full_total",
                "Submissions refused with 503 because the queue was full.",
                &self.rejected_full,
            ),
            (
                "boomcuf_submissions_rejected_invalid_total",
                "Submissions refused as invalid (400/413/415/422).",
                &self.rejected_invalid,
            ),
            (
                "boomcuf_mode_shape_solves_total",
                "Mode-shape solves answered.",
                &self.shapes_solved,
            ),
            (
                "boomcuf_mode_shape_solves_cancelled_total",
                "Mode-shape solves stopped because their client went away.",
                &self.shapes_cancelled,
            ),
            (
                "boomcuf_runs_timed_out_total",
                "Jobs and mode-shape solves stopped at the per-job time limit.",
                &self.timed_out,
            ),
            (
                "boomcuf_submissions_rejected_quota_total",
                "Submissions refused with 429: the client had its quota of queued jobs.",
                &self.rejected_quota,
            ),
            (
                "boomcuf_auth_failures_total",
                "Requests refused with 401: no valid bearer token.",
                &self.auth_failures,
            ),
            (
                "boomcuf_auth_forbidden_total",
                "Cancellations refused with 403: the job belongs to another client.",
                &self.auth_forbidden,
            ),
            (
                "boomcuf_requests_refused_total",
                "Requests refused before routing (over-long target 414, head too large 431, malformed 400, HTTP version 505, head timeout 408, declared body too large 413, connection caps 429/503).",
                &self.requests_refused,
            ),
            (
                "boomcuf_jobs_removed_deleted_total",
                "Finished jobs removed by DELETE, with their results and mode shapes.",
                &self.removed_deleted,
            ),
            (
                "boomcuf_jobs_removed_retention_total",
                "Finished jobs removed by the retention (--retain-days), with their results and mode shapes.",
                &self.removed_retention,
            ),
        ]
    }

    /// The solve-time histogram: cumulative buckets, `+Inf`, sum and count.
    fn render_solve_histogram(&self, out: &mut String) {
        let name = "boomcuf_solve_duration_seconds";
        let _ = writeln!(
            out,
            "# HELP {name} Wall time of successful analyses.\n# TYPE {name} histogram"
        );
        for (bound, bucket) in SOLVE_BUCKETS_S.iter().zip(&self.solve_buckets) {
            let _ = writeln!(
                out,
                "{name}_bucket{{le=\"{bound}\"}} {}",
                bucket.load(Ordering::Relaxed)
            );
        }
        let count = self.solve_count.load(Ordering::Relaxed);
        let _ = writeln!(out, "{name}_bucket{{le=\"+Inf\"}} {count}");
        let sum = self.solve_sum_us.load(Ordering::Relaxed) as f64 / 1e6;
        let _ = writeln!(out, "{name}_sum {sum}\n{name}_count {count}");
    }
}

/// The gauges before `boomcuf_jobs`, in the order they are rendered: name, help, value.
fn gauges(snap: &Snapshot) -> [(&'static str, &'static str, usize); 10] {
    [
        (
            "boomcuf_queue_depth",
            "Jobs waiting for a worker.",
            snap.queue_depth,
        ),
        (
            "boomcuf_queue_capacity",
            "Most jobs that may wait; beyond it submissions get 503.",
            snap.queue_capacity,
        ),
        (
            "boomcuf_workers",
            "Configured worker threads.",
            snap.workers,
        ),
        (
            "boomcuf_workers_alive",
            "Worker threads running.",
            snap.workers_alive,
        ),
        (
            "boomcuf_workers_busy",
            "Worker threads computing a job or a mode-shape solve.",
            snap.workers_busy,
        ),
        (
            "boomcuf_mode_shape_solves_running",
            "Mode-shape solves on a worker now.",
            snap.shapes_running,
        ),
        (
            "boomcuf_mode_shape_solves_queued",
            "Mode-shape solves waiting for a worker.",
            snap.shapes_queued,
        ),
        (
            "boomcuf_store_up",
            "1 when the store is the database file opened at start and takes writes, else 0.",
            usize::from(snap.store_up),
        ),
        (
            "boomcuf_max_queued_per_client",
            "Most jobs one client may have waiting; beyond it submissions get 429.",
            snap.max_queued_per_client,
        ),
        (
            "boomcuf_auth_tokens",
            "Bearer tokens configured (0: authentication is off).",
            snap.tokens,
        ),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn histogram_is_cumulative() {
        let m = Metrics::default();
        m.observe_solve(0.07);
        m.observe_solve(3.0);
        let text = m.render(&Snapshot {
            queue_depth: 2,
            queue_capacity: 8,
            workers: 2,
            workers_alive: 2,
            workers_busy: 1,
            shapes_running: 0,
            shapes_queued: 0,
            jobs: vec![(JobState::Queued, 2)],
            store_up: false,
            max_queued_per_client: 16,
            tokens: 0,
        });
        assert!(text.contains("boomcuf_store_up 0\n"));
        assert!(text.contains("boomcuf_max_queued_per_client 16\n"));
        assert!(text.contains("boomcuf_queue_depth 2\n"));
        assert!(text.contains("boomcuf_jobs{status=\"queued\"} 2\n"));
        assert!(text.contains("boomcuf_solve_duration_seconds_bucket{le=\"0.05\"} 0\n"));
        assert!(text.contains("boomcuf_solve_duration_seconds_bucket{le=\"0.1\"} 1\n"));
        assert!(text.contains("boomcuf_solve_duration_seconds_bucket{le=\"5\"} 2\n"));
        assert!(text.contains("boomcuf_solve_duration_seconds_bucket{le=\"+Inf\"} 2\n"));
        assert!(text.contains("boomcuf_solve_duration_seconds_count 2\n"));
        assert!(text.contains("boomcuf_solve_duration_seconds_sum 3.07\n"));
    }
}

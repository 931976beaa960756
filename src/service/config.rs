//! `boomcuf serve` settings: every one a flag and an environment variable of the same name.

use crate::analysis::{Limits, RunSettings};
use clap::{Args, ValueEnum};
use std::net::SocketAddr;
use std::path::PathBuf;

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum LogFormat {
    Text,
    Json,
}

/// Settings of the HTTP service.
#[derive(Args, Clone, Debug)]
pub struct ServeArgs {
    /// Address to listen on (port 0: any free port; the bound address is printed on stdout).
    #[arg(long, env = "BOOMCUF_BIND", default_value = "127.0.0.1:8080")]
    pub bind: SocketAddr,

    /// Directory of the SQLite job store (created if missing). Unused with a PostgreSQL
    /// `--store`.
    #[arg(long, env = "BOOMCUF_DATA_DIR", default_value = "./data")]
    pub data_dir: PathBuf,

    /// The job store: `sqlite` (in --data-dir; one server) or a PostgreSQL connection string
    /// `postgres://USER:PASSWORD@HOST:PORT/DB` (several servers share its queue; README,
    /// "Which store").
    #[arg(
        long,
        env = "BOOMCUF_STORE",
        default_value = "sqlite",
        hide_env_values = true
    )]
    pub store: String,

    /// With a PostgreSQL store: the lease of a running job [s]. Its server renews it twice a
    /// second; a job whose server died is taken by another once its lease has expired.
    #[arg(long, env = "BOOMCUF_LEASE_S", default_value_t = 10.0)]
    pub lease_s: f64,

    /// The SQLite store refuses jobs (503, `/readyz` not ready) when its data directory's
    /// file system has less free space than this [MiB], before a write fails on a full disk.
    #[arg(long, env = "BOOMCUF_STORE_MIN_FREE_MIB", default_value_t = 64)]
    pub store_min_free_mib: u64,

    /// Jobs computed at the same time [default: the number of cores, or 1 when
    /// --solver-threads is above 1].
    #[arg(long, env = "BOOMCUF_WORKERS", value_parser = clap::value_parser!(u16).range(1..))]
    pub workers: Option<u16>,

    /// Linear-algebra threads per job [default: 1]. Above 1 only with one worker: threads are
    /// never nested (docs/service.md, "Throughput").
    #[arg(long, env = "BOOMCUF_SOLVER_THREADS", value_parser = clap::value_parser!(u16).range(1..))]
    pub solver_threads: Option<u16>,

    /// Jobs that may wait for a worker; beyond it a submission gets 503 with Retry-After.
    #[arg(long, env = "BOOMCUF_QUEUE_CAPACITY", default_value_t = 64)]
    pub queue_capacity: usize,

    /// Seconds a client is told to wait (Retry-After) when the queue is full.
    #[arg(long, env = "BOOMCUF_RETRY_AFTER_S", default_value_t = 10)]
    pub retry_after_s: u64,

    /// Largest request body [bytes].
    #[arg(long, env = "BOOMCUF_MAX_BODY_BYTES", default_value_t = 1_048_576)]
    pub max_body_bytes: usize,

    /// Largest model [degrees of freedom].
    #[arg(long, env = "BOOMCUF_MAX_DOFS", default_value_t = Limits::default().max_dofs)]
    pub max_dofs: usize,

    /// Most beam elements.
    #[arg(long, env = "BOOMCUF_MAX_ELEMENTS", default_value_t = Limits::default().max_elements)]
    pub max_elements: usize,

    /// Most modes per spin point.
    #[arg(long, env = "BOOMCUF_MAX_MODES", default_value_t = Limits::default().max_modes)]
    pub max_modes: usize,

    /// Most spin points per analysis.
    #[arg(long, env = "BOOMCUF_MAX_SPIN_POINTS", default_value_t = Limits::default().max_spin_points)]
    pub max_spin_points: usize,

    /// Largest estimated peak memory of one job [MiB] (the cost model of docs/reliability.md).
    /// Default: 4096, or less so that `--workers` such jobs fit in 80 % of the machine's (or
    /// the container's) memory; a larger value given here is taken, with a warning.
    #[arg(long, env = "BOOMCUF_MAX_JOB_MEMORY_MIB")]
    pub max_job_memory_mib: Option<f64>,

    /// Largest estimated work of one job on the reference machine [s].
    #[arg(long, env = "BOOMCUF_MAX_JOB_WORK_S", default_value_t = Limits::default().max_job_work_s)]
    pub max_job_work_s: f64,

    /// Most points of one mode-shape mesh (stations x points across).
    #[arg(long, env = "BOOMCUF_MAX_MESH_POINTS", default_value_t = Limits::default().max_mesh_points)]
    pub max_mesh_points: usize,

    /// Most mesh points x modes of one set of mode shapes (the size of an answer).
    #[arg(long, env = "BOOMCUF_MAX_MESH_POINT_MODES", default_value_t = Limits::default().max_mesh_point_modes)]
    pub max_mesh_point_modes: usize,

    /// Longest `Prefer: wait=N` honoured [s].
    #[arg(long, env = "BOOMCUF_MAX_WAIT_S", default_value_t = 60)]
    pub max_wait_s: u64,

    /// Browser origins allowed by CORS (comma-separated, e.g. `https://dash.example.org`;
    /// `*` for any). None: no CORS headers.
    #[arg(long, env = "BOOMCUF_CORS_ORIGINS", value_delimiter = ',')]
    pub cors_origins: Vec<String>,

    /// On SIGTERM/SIGINT, how long running jobs may take to finish before they are stopped
    /// and put back in the queue for the next start [s].
    #[arg(long, env = "BOOMCUF_SHUTDOWN_GRACE_S", default_value_t = 10.0)]
    pub shutdown_grace_s: f64,

    /// Wall-time limit of one run (an analysis job or a mode-shape solve) [s]; a run past it
    /// stops within one solver step and fails with `time-limit`. 0: no limit.
    #[arg(long, env = "BOOMCUF_JOB_TIME_LIMIT_S", default_value_t = 1800.0)]
    pub job_time_limit_s: f64,

    /// Mode-shape solves that may wait for a worker; beyond it `GET .../modes/{k}` gets 503.
    #[arg(long, env = "BOOMCUF_SHAPE_QUEUE_CAPACITY", default_value_t = 8)]
    pub shape_queue_capacity: usize,

    /// Remove finished jobs (succeeded, failed, cancelled) with their results and mode shapes
    /// once their finish time is more than this many days ago (fractions allowed: 0.5 is 12
    /// hours); checked every tenth of it, at least every hour. Points of trade studies stay.
    /// Default: kept until deleted.
    #[arg(long, env = "BOOMCUF_RETAIN_DAYS", value_name = "DAYS")]
    pub retain_days: Option<f64>,

    /// Log filter (tracing EnvFilter syntax, e.g. `info`, `boomcuf=debug,tower_http=info`).
    #[arg(long, env = "BOOMCUF_LOG", default_value = "info")]
    pub log: String,

    /// Log format on stderr.
    #[arg(long, env = "BOOMCUF_LOG_FORMAT", value_enum, default_value_t = LogFormat::Text)]
    pub log_format: LogFormat,

    // Reliability (docs/reliability.md): fairness, authentication, request limits.
    /// Jobs one client may have waiting in the queue (the client: its token's name, or its
    /// address without tokens); beyond it a submission gets 429 with Retry-After.
    #[arg(long, env = "BOOMCUF_MAX_QUEUED_PER_CLIENT", default_value_t = 16,
          value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub max_queued_per_client: u32,

    /// Bearer tokens, one `name sha256hex` a line (`#` comments): the SHA-256 of each token,
    /// never the token. With tokens, everything under /v1 needs `Authorization: Bearer`.
    #[arg(long, env = "BOOMCUF_TOKENS_FILE", value_name = "FILE")]
    pub tokens_file: Option<PathBuf>,

    /// Bearer tokens as `name:sha256hex,...` (together with --tokens-file's).
    #[arg(
        long,
        env = "BOOMCUF_TOKENS",
        value_name = "NAME:SHA256,...",
        hide_env_values = true
    )]
    pub tokens: Option<String>,

    /// Longest request target (path and query) [bytes]; a longer one gets 414 before it is
    /// parsed.
    #[arg(long, env = "BOOMCUF_MAX_URI_BYTES", default_value_t = 8192,
          value_parser = clap::value_parser!(u32).range(256..=65_000))]
    pub max_uri_bytes: u32,

    // Connections (docs/reliability.md, "Slow and idle clients, open connections").
    /// Longest time from the first byte of a request head to its end [s]; a slower head
    /// gets 408 and the connection is closed.
    #[arg(long, env = "BOOMCUF_HEADER_TIMEOUT_S", default_value_t = 10.0)]
    pub header_timeout_s: f64,

    /// Longest time from the end of a request head to the end of its body [s]; a slower
    /// body gets 408 (or the connection is closed).
    #[arg(long, env = "BOOMCUF_BODY_TIMEOUT_S", default_value_t = 30.0)]
    pub body_timeout_s: f64,

    /// A connection with nothing outstanding (no request, no answer being computed or sent)
    /// is closed after this [s]; so is one whose client reads nothing of an answer for as
    /// long. Keep it above 15 s, the keep-alive interval of the event streams.
    #[arg(long, env = "BOOMCUF_IDLE_TIMEOUT_S", default_value_t = 30.0)]
    pub idle_timeout_s: f64,

    /// Most open connections; a connection over it gets 503 and is closed. 0: the limit on
    /// open files (raised to its hard limit at start) less 96 kept for the store and the
    /// refusals.
    #[arg(long, env = "BOOMCUF_MAX_CONNECTIONS", default_value_t = 0)]
    pub max_connections: usize,

    /// Most open connections from one client address; one more gets 429 and is closed.
    /// Behind a reverse proxy every client has the proxy's address: raise it there.
    #[arg(long, env = "BOOMCUF_MAX_CONNECTIONS_PER_CLIENT", default_value_t = 64,
          value_parser = clap::value_parser!(u32).range(1..))]
    pub max_connections_per_client: u32,

    // Trade studies (`POST /v1/studies`, docs/service.md).
    /// Most points of one study.
    #[arg(long, env = "BOOMCUF_MAX_STUDY_POINTS", default_value_t = 1000,
          value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub max_study_points: u32,

    /// Largest estimated work of one study, its points together, on the reference machine
    /// [s] (the cost model of docs/reliability.md, summed).
    #[arg(long, env = "BOOMCUF_MAX_STUDY_WORK_S", default_value_t = 86_400.0)]
    pub max_study_work_s: f64,

    /// Longest time the checks of one study's points may take [s]; a study whose checks take
    /// longer gets 422 (use fewer points, or split it).
    #[arg(long, env = "BOOMCUF_MAX_STUDY_VALIDATION_S", default_value_t = 5.0)]
    pub max_study_validation_s: f64,

    /// Submissions (`POST /v1/analyses` and `/v1/studies`) one client may make per minute,
    /// with bursts of as many; one more gets 429 with Retry-After. 0: no limit.
    #[arg(long, env = "BOOMCUF_MAX_SUBMISSIONS_PER_MINUTE", default_value_t = 0)]
    pub max_submissions_per_minute: u32,

    /// Study points that may wait for a worker, all studies together; a study that does not
    /// fit gets 503 with Retry-After.
    #[arg(long, env = "BOOMCUF_STUDY_QUEUE_CAPACITY", default_value_t = 2000)]
    pub study_queue_capacity: usize,
}

/// Longest retention [days] (100 years: beyond it, leave `--retain-days` out).
pub const MAX_RETAIN_DAYS: f64 = 36_525.0;

/// How jobs use the cores.
#[derive(Clone, Debug, PartialEq)]
pub struct Parallelism {
    pub workers: usize,
    pub run: RunSettings,
}

/// Share of the machine's memory the workers' jobs may take together (the rest: the HTTP
/// side, the store's cache, the mode-shape meshes being encoded, the operating system).
pub const JOB_MEMORY_SHARE: f64 = 0.8;

/// The per-job memory limit: given, or the default fitted to the machine.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JobMemory {
    pub limit_bytes: f64,
    pub workers: usize,
    /// The machine's or container's memory, when it could be read [bytes].
    pub machine_bytes: Option<f64>,
    /// The limit was given (`--max-job-memory-mib`), not chosen.
    pub given: bool,
}

impl JobMemory {
    pub fn choose(given_mib: Option<f64>, workers: usize, machine_bytes: Option<f64>) -> JobMemory {
        let default = Limits::default().max_job_memory_bytes;
        let fitted = |m: f64| JOB_MEMORY_SHARE * m / workers.max(1) as f64;
        let limit_bytes = match (given_mib, machine_bytes) {
            (Some(mib), _) => mib * 1048576.0,
            (None, Some(m)) => default.min(fitted(m)),
            (None, None) => default,
        };
        JobMemory {
            limit_bytes,
            workers,
            machine_bytes,
            given: given_mib.is_some(),
        }
    }

    /// True when `workers` jobs at the limit would need more than the machine's share.
    pub fn oversubscribed(&self) -> bool {
        self.machine_bytes
            .is_some_and(|m| self.limit_bytes * self.workers as f64 > JOB_MEMORY_SHARE * m)
    }
}

/// The memory this process may use [bytes]: the smaller of the machine's (`MemTotal`) and the
/// control group's limit (a container's `--memory`), if either can be read.
pub fn machine_memory_bytes() -> Option<f64> {
    let total = std::fs::read_to_string("/proc/meminfo").ok().and_then(|s| {
        s.lines()
            .find_map(|l| l.strip_prefix("MemTotal:"))
            .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
            .map(|kib| kib * 1024.0)
    });
    // cgroup v2, then v1 (whose "no limit" is a huge number).
    let cgroup = [
        "/sys/fs/cgroup/memory.max",
        "/sys/fs/cgroup/memory/memory.limit_in_bytes",
    ]
    .iter()
    .find_map(|p| std::fs::read_to_string(p).ok())
    .and_then(|s| s.trim().parse::<f64>().ok())
    .filter(|&b| b > 0.0 && b < 1e18);
    match (total, cgroup) {
        (Some(t), Some(c)) => Some(t.min(c)),
        (t, c) => t.or(c),
    }
}

pub fn cores() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

impl ServeArgs {
    pub fn limits(&self) -> Limits {
        Limits {
            max_dofs: self.max_dofs,
            max_elements: self.max_elements,
            max_modes: self.max_modes,
            max_spin_points: self.max_spin_points,
            max_job_memory_bytes: self.job_memory().limit_bytes,
            max_job_work_s: self.max_job_work_s,
            max_mesh_points: self.max_mesh_points,
            max_mesh_point_modes: self.max_mesh_point_modes,
        }
    }

    /// The PostgreSQL connection string of `--store`, if it is one.
    pub fn postgres_url(&self) -> Option<&str> {
        let s = self.store.trim();
        (s.starts_with("postgres://") || s.starts_with("postgresql://")).then_some(s)
    }

    /// The limits of one study (those of each point, its point count, its summed work).
    pub fn study_limits(&self) -> crate::trade::StudyLimits {
        crate::trade::StudyLimits {
            analysis: self.limits(),
            max_points: self.max_study_points as usize,
            max_work_s: self.max_study_work_s,
            max_validation_s: self.max_study_validation_s,
        }
    }

    /// The per-job memory limit and what it was chosen from.
    pub fn job_memory(&self) -> JobMemory {
        let workers = self.parallelism().map_or(1, |p| p.workers);
        JobMemory::choose(self.max_job_memory_mib, workers, machine_memory_bytes())
    }

    /// Workers and threads per job; refuses nested threading (several multi-threaded jobs).
    pub fn parallelism(&self) -> Result<Parallelism, String> {
        let threads = self.solver_threads.map(usize::from);
        let workers = self.workers.map(usize::from);
        let (workers, threads) = match (workers, threads) {
            (Some(w), Some(t)) if w > 1 && t > 1 => {
                return Err(format!(
                    "--workers {w} with --solver-threads {t} would nest threads; choose \
                     several single-threaded workers or one worker with threaded linear algebra"
                ))
            }
            (Some(w), t) => (w, t.unwrap_or(1)),
            (None, Some(t)) if t > 1 => (1, t),
            (None, t) => (cores(), t.unwrap_or(1)),
        };
        Ok(Parallelism {
            workers,
            run: RunSettings {
                threads,
                ..RunSettings::default()
            },
        })
    }

    pub fn validate(&self) -> Result<(), String> {
        if self.queue_capacity == 0 {
            return Err("--queue-capacity must be at least 1".to_string());
        }
        if !(self.shutdown_grace_s.is_finite() && self.shutdown_grace_s >= 0.0) {
            return Err("--shutdown-grace-s must be a non-negative number".to_string());
        }
        if let Some(mib) = self.max_job_memory_mib {
            if !(mib.is_finite() && mib > 0.0) {
                return Err(format!(
                    "--max-job-memory-mib must be a positive number of MiB, not {mib:?}"
                ));
            }
        }
        if !(self.max_job_work_s.is_finite() && self.max_job_work_s > 0.0) {
            return Err("--max-job-work-s must be a positive number of seconds".to_string());
        }
        if !(self.job_time_limit_s.is_finite() && self.job_time_limit_s >= 0.0) {
            return Err("--job-time-limit-s must be a non-negative number of seconds".to_string());
        }
        if self.shape_queue_capacity == 0 {
            return Err("--shape-queue-capacity must be at least 1".to_string());
        }
        if !(self.lease_s.is_finite() && (2.0..=3600.0).contains(&self.lease_s)) {
            return Err("--lease-s must be between 2 and 3600 seconds".to_string());
        }
        if self.postgres_url().is_none() && self.store != "sqlite" {
            return Err(format!(
                "--store must be `sqlite` or a `postgres://` (or `postgresql://`) connection \
                 string, not `{}`",
                if self.store.contains('@') {
                    "<hidden>"
                } else {
                    self.store.as_str()
                }
            ));
        }
        if !(self.max_study_validation_s.is_finite()
            && (0.01..=3600.0).contains(&self.max_study_validation_s))
        {
            return Err(
                "--max-study-validation-s must be between 0.01 and 3600 seconds".to_string(),
            );
        }
        if !(self.max_study_work_s.is_finite() && self.max_study_work_s > 0.0) {
            return Err("--max-study-work-s must be a positive number of seconds".to_string());
        }
        if self.study_queue_capacity < self.max_study_points as usize {
            return Err(format!(
                "--study-queue-capacity {} is below --max-study-points {}: no study of the \
                 largest size could be queued",
                self.study_queue_capacity, self.max_study_points
            ));
        }
        for (flag, v) in [
            ("--header-timeout-s", self.header_timeout_s),
            ("--body-timeout-s", self.body_timeout_s),
            ("--idle-timeout-s", self.idle_timeout_s),
        ] {
            if !(v.is_finite() && (0.1..=3600.0).contains(&v)) {
                return Err(format!(
                    "{flag} must be between 0.1 and 3600 seconds, not {v}"
                ));
            }
        }
        if let Some(d) = self.retain_days {
            if !(d.is_finite() && d > 0.0 && d <= MAX_RETAIN_DAYS) {
                return Err(format!(
                    "--retain-days must be above 0 and at most {MAX_RETAIN_DAYS} days, not {d}"
                ));
            }
        }
        if self.max_body_bytes < 1024 {
            return Err("--max-body-bytes must be at least 1024".to_string());
        }
        self.parallelism().map(|_| ())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct T {
        #[command(flatten)]
        a: ServeArgs,
    }

    fn args(v: &[&str]) -> ServeArgs {
        T::parse_from(std::iter::once("t").chain(v.iter().copied())).a
    }

    #[test]
    fn parallelism_rules() {
        let d = args(&[]).parallelism().unwrap();
        assert_eq!(d.workers, cores());
        assert_eq!(d.run.threads, 1);
        let p = args(&["--solver-threads", "2"]).parallelism().unwrap();
        assert_eq!((p.workers, p.run.threads), (1, 2));
        let p = args(&["--workers", "3"]).parallelism().unwrap();
        assert_eq!((p.workers, p.run.threads), (3, 1));
        assert!(args(&["--workers", "2", "--solver-threads", "2"])
            .parallelism()
            .is_err());
        assert!(T::try_parse_from(["t", "--workers", "0"]).is_err());
    }

    #[test]
    fn job_memory_fits_the_workers_into_the_machine() {
        const GIB: f64 = 1024.0 * 1024.0 * 1024.0;
        // 24 GiB, 2 workers: the 4 GiB default fits (2 x 4 <= 0.8 x 24).
        let m = JobMemory::choose(None, 2, Some(24.0 * GIB));
        assert_eq!(m.limit_bytes, 4.0 * GIB);
        assert!(!m.oversubscribed() && !m.given);
        // 16 GiB, 8 workers: lowered to 0.8 x 16 / 8 = 1.6 GiB.
        let m = JobMemory::choose(None, 8, Some(16.0 * GIB));
        assert!((m.limit_bytes - 1.6 * GIB).abs() < 1.0);
        assert!(!m.oversubscribed());
        // Given: taken as is, and flagged when it does not fit.
        let m = JobMemory::choose(Some(8192.0), 4, Some(16.0 * GIB));
        assert_eq!(m.limit_bytes, 8.0 * GIB);
        assert!(m.given && m.oversubscribed());
        // Unknown machine: the default.
        assert_eq!(JobMemory::choose(None, 64, None).limit_bytes, 4.0 * GIB);
    }
}

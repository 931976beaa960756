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

    /// Directory of the SQLite job store (created if missing).
    #[arg(long, env = "BOOMCUF_DATA_DIR", default_value = "./data")]
    pub data_dir: PathBuf,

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
}

/// How jobs use the cores.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Parallelism {
    pub workers: usize,
    pub run: RunSettings,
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
        }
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
            run: RunSettings { threads },
        })
    }

    pub fn validate(&self) -> Result<(), String> {
        if self.queue_capacity == 0 {
            return Err("--queue-capacity must be at least 1".to_string());
        }
        if !(self.shutdown_grace_s.is_finite() && self.shutdown_grace_s >= 0.0) {
            return Err("--shutdown-grace-s must be a non-negative number".to_string());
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
}

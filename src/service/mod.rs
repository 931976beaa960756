//! The HTTP service (`boomcuf serve`): asynchronous analysis jobs on a bounded pool of
//! worker threads, kept in an embedded SQLite store.
//!
//! * [`config`]: flags and environment variables;
//! * `store`: SQLite (WAL): jobs, inputs, results, errors, timestamps, mode-shape cache;
//! * `queue`: the bounded queue, the worker threads, cancellation and progress;
//! * `http`: axum routing and thin handlers; `problem`: RFC 9457 errors;
//!   `dto`: the service's JSON types; [`openapi`]: the OpenAPI document;
//! * `metrics`: Prometheus text format; `canonical`: the identity of a request; `label`: a
//!   job's free-text name;
//! * `auth`: bearer tokens and the client identity; `wire`: the connection guard (request
//!   lines and heads checked before hyper parses them); [`backup`]: backup and restore.

pub(crate) mod auth;
pub mod backup;
pub(crate) mod canonical;
pub mod config;
pub(crate) mod dashboard;
pub(crate) mod dto;
pub(crate) mod http;
pub(crate) mod label;
pub(crate) mod metrics;
pub mod openapi;
mod openapi_limits;
pub(crate) mod problem;
pub(crate) mod queue;
mod retention;
pub(crate) mod store;
/// Public for the fuzz target (tests/fuzz); not part of the library's API.
#[doc(hidden)]
pub mod wire;

use axum::serve::ListenerExt;
use config::{LogFormat, ServeArgs};
use std::future::IntoFuture;
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::watch;
use tower_http::cors::CorsLayer;

/// After the drain, how long open connections get to finish before the process exits.
const CLOSE_CONNECTIONS_S: u64 = 5;

#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    #[error("invalid configuration: {0}")]
    Config(String),
    #[error(transparent)]
    Store(#[from] store::StoreError),
    #[error("cannot listen on {addr}: {source}")]
    Bind {
        addr: std::net::SocketAddr,
        source: std::io::Error,
    },
    #[error("{0}")]
    Io(#[from] std::io::Error),
}

/// Sets up `tracing` on stderr as configured (a second call is a no-op).
pub fn init_logging(args: &ServeArgs) -> Result<(), ServeError> {
    let filter = tracing_subscriber::EnvFilter::try_new(&args.log)
        .map_err(|e| ServeError::Config(format!("--log `{}`: {e}", args.log)))?;
    use std::io::IsTerminal;
    let builder = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_ansi(std::io::stderr().is_terminal())
        .with_writer(std::io::stderr);
    let _ = match args.log_format {
        LogFormat::Text => builder.try_init(),
        LogFormat::Json => builder.json().try_init(),
    };
    Ok(())
}

/// A path no client can guess: the synthetic requests of the connection guard use it.
fn refused_path() -> String {
    use std::hash::{BuildHasher, Hasher};
    let word = |salt: u64| {
        let mut h = std::collections::hash_map::RandomState::new().build_hasher();
        h.write_u64(salt);
        h.write_u32(std::process::id());
        h.finish()
    };
    format!("/.boomcuf-refused/{:016x}{:016x}", word(1), word(2))
}

/// States the per-job memory limit at start-up, and warns when the workers' jobs at that
/// limit would not fit the machine.
fn log_job_memory(m: &config::JobMemory) {
    let mib = |b: f64| (b / 1048576.0).round();
    let machine_mib = m.machine_bytes.map(mib);
    if m.oversubscribed() {
        tracing::warn!(
            limit_mib = mib(m.limit_bytes),
            workers = m.workers,
            machine_mib,
            "--max-job-memory-mib: {} workers at this limit may need more than {:.0} % of the \
             machine's memory; lower it or --workers (docs/reliability.md)",
            m.workers,
            100.0 * config::JOB_MEMORY_SHARE
        );
    } else {
        tracing::info!(
            limit_mib = mib(m.limit_bytes),
            workers = m.workers,
            machine_mib,
            given = m.given,
            "per-job memory limit"
        );
    }
}

/// Runs the service until SIGTERM or SIGINT, then drains: no new jobs (503), running jobs
/// get `--shutdown-grace-s` to finish and are otherwise stopped and re-queued for the next
/// start; the listener stays open (status calls are answered) until the drain ends.
pub fn serve(args: ServeArgs) -> Result<(), ServeError> {
    let checked = check_config(&args)?;
    init_logging(&args)?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .thread_name("boomcuf-http")
        .build()?;
    runtime.block_on(run(args, checked))
}

/// What the configuration gives once checked (before logging, the store or the listener).
struct Checked {
    par: config::Parallelism,
    cors: Option<CorsLayer>,
    tokens: auth::Tokens,
}

/// Configuration and limits: every error here stops the service before it starts anything.
fn check_config(args: &ServeArgs) -> Result<Checked, ServeError> {
    args.validate().map_err(ServeError::Config)?;
    let par = args.parallelism().map_err(ServeError::Config)?;
    let cors = http::cors(&args.cors_origins).map_err(ServeError::Config)?;
    let tokens = auth::Tokens::load(args.tokens_file.as_deref(), args.tokens.as_deref())
        .map_err(ServeError::Config)?;
    Ok(Checked { par, cors, tokens })
}

/// The stages of a running service: store, queue, listener, router, signal handler, server.
async fn run(args: ServeArgs, checked: Checked) -> Result<(), ServeError> {
    let Checked { par, cors, tokens } = checked;
    let store = open_store(&args).await?;
    let store_shown = store.describe();
    let metrics = Arc::new(metrics::Metrics::default());
    let pool = start_pool(&args, &par, store.clone(), metrics.clone())?;
    if let Some(days) = args.retain_days {
        retention::spawn(store.clone(), metrics.clone(), days);
    }
    let (listener, addr) = bind(&args, tokens.is_empty()).await?;
    log_job_memory(&args.job_memory());
    let wire_limits = wire_limits(&args);
    let metrics_conns = metrics.connections.clone();
    let (shutdown_tx, shutdown_rx) = watch::channel(false);
    let refused_path = refused_path();
    let access = Arc::new(auth::Access {
        tokens,
        max_queued_per_client: args.max_queued_per_client as usize,
        metrics: metrics.clone(),
        submissions: auth::SubmissionRate::new(args.max_submissions_per_minute),
    });
    let ctx = Arc::new(http::Ctx {
        store,
        pool: pool.clone(),
        metrics,
        limits: args.limits(),
        study_limits: args.study_limits(),
        max_body_bytes: args.max_body_bytes,
        // Mode-shape solves run beside the jobs: single-threaded, never nested threads.
        retry_after_s: args.retry_after_s,
        max_wait: Duration::from_secs(args.max_wait_s),
        shutdown: shutdown_rx,
        access: access.clone(),
        refused_path: refused_path.clone(),
    });
    let app = http::router(ctx, args.max_body_bytes, cors);
    tracing::info!(
        %addr,
        workers = par.workers,
        solver_threads = par.run.threads,
        store = %store_shown,
        tokens = access.tokens.len(),
        max_queued_per_client = access.max_queued_per_client,
        max_uri_bytes = args.max_uri_bytes,
        max_connections = wire_limits.max_connections,
        max_connections_per_client = wire_limits.max_connections_per_client,
        header_timeout_s = args.header_timeout_s,
        body_timeout_s = args.body_timeout_s,
        idle_timeout_s = args.idle_timeout_s,
        "boomcuf service started"
    );
    // The tests and the container check read this line.
    println!("listening on http://{addr}");
    let listener = wire::GuardedListener::new(listener, wire_limits, &refused_path, metrics_conns);
    let drained_rx = drain_on_signal(pool, shutdown_tx, args.shutdown_grace_s);
    serve_until_drained(listener, app, drained_rx).await
}

/// The connection limits; the cap on open connections fitted to the open-file limit (raised
/// to its hard limit first), with a warning when a given cap does not fit in it.
fn wire_limits(args: &ServeArgs) -> wire::WireLimits {
    use wire::conns::RESERVED_FDS;
    let fds = wire::conns::raise_fd_limit();
    let fitted = fds.map(|n| (n as usize).saturating_sub(RESERVED_FDS).max(16));
    let max_connections = match (args.max_connections, fitted) {
        (0, Some(f)) => f,
        (0, None) => 1024,
        (given, Some(f)) if given > f => {
            tracing::warn!(
                max_connections = given,
                open_file_limit = fds,
                "--max-connections is above the open-file limit less {RESERVED_FDS}: accept may \
                 fail with `Too many open files` before the cap is reached (raise `ulimit -n`)"
            );
            given
        }
        (given, _) => given,
    };
    wire::WireLimits {
        max_uri_bytes: args.max_uri_bytes as usize,
        max_body_bytes: args.max_body_bytes as u64,
        header_timeout: Duration::from_secs_f64(args.header_timeout_s),
        body_timeout: Duration::from_secs_f64(args.body_timeout_s),
        idle_timeout: Duration::from_secs_f64(args.idle_timeout_s),
        max_connections,
        max_connections_per_client: args.max_connections_per_client as usize,
    }
}

/// The store `--store` names: SQLite in `--data-dir` (the default) or PostgreSQL (opened on
/// a blocking thread: its client runs a runtime of its own).
async fn open_store(args: &ServeArgs) -> Result<Arc<store::Store>, ServeError> {
    match args.postgres_url() {
        None => Ok(Arc::new(
            store::SqliteStore::open(&args.data_dir)?
                .with_min_free_bytes(args.store_min_free_mib.saturating_mul(1 << 20)),
        )),
        Some(url) => {
            let url = url.to_string();
            let opened = tokio::task::spawn_blocking(move || store::PgStore::open(&url))
                .await
                .map_err(|e| ServeError::Config(format!("opening the store: {e}")))??;
            tracing::info!(
                store = %opened.describe_store(),
                worker = opened.worker(),
                "PostgreSQL store: the queue is shared with the other servers of this database"
            );
            Ok(Arc::new(opened))
        }
    }
}

/// The queue and its worker threads (which re-queue the jobs the store says are waiting).
fn start_pool(
    args: &ServeArgs,
    par: &config::Parallelism,
    store: Arc<store::Store>,
    metrics: Arc<metrics::Metrics>,
) -> Result<Arc<queue::Pool>, ServeError> {
    Ok(queue::Pool::start(
        store,
        metrics,
        queue::PoolConfig {
            workers: par.workers,
            settings: par.run.clone(),
            capacity: args.queue_capacity,
            shape_capacity: args.shape_queue_capacity,
            time_limit: (args.job_time_limit_s > 0.0)
                .then(|| Duration::from_secs_f64(args.job_time_limit_s)),
            study_capacity: args.study_queue_capacity,
            lease: Duration::from_secs_f64(args.lease_s),
        },
    )?)
}

/// The listening socket and its address; warns when it is reachable beyond the loopback
/// without authentication.
async fn bind(
    args: &ServeArgs,
    no_tokens: bool,
) -> Result<(tokio::net::TcpListener, SocketAddr), ServeError> {
    let listener = tokio::net::TcpListener::bind(args.bind)
        .await
        .map_err(|source| ServeError::Bind {
            addr: args.bind,
            source,
        })?;
    let addr = listener.local_addr()?;
    if no_tokens && !addr.ip().is_loopback() {
        tracing::warn!(
            %addr,
            "listening beyond the loopback without authentication: anyone who can reach \
             this address may submit and cancel jobs (configure --tokens-file or \
             BOOMCUF_TOKENS, and TLS in a reverse proxy; docs/reliability.md)"
        );
    }
    Ok((listener, addr))
}

/// SIGTERM/SIGINT: refuse new jobs at once, then drain with the listener still open; the
/// returned channel turns true when the running jobs are done or re-queued.
fn drain_on_signal(
    pool: Arc<queue::Pool>,
    shutdown_tx: watch::Sender<bool>,
    grace_s: f64,
) -> watch::Receiver<bool> {
    let (drained_tx, drained_rx) = watch::channel(false);
    tokio::spawn(async move {
        wait_for_signal().await;
        tracing::info!(
            grace_s,
            "shutting down: no new jobs (503); running jobs drain, status calls are still answered"
        );
        pool.close();
        let _ = shutdown_tx.send(true);
        drain(&pool, grace_s).await;
        let _ = drained_tx.send(true);
    });
    drained_rx
}

/// Serves until the drain ends, then gives open connections [`CLOSE_CONNECTIONS_S`] to
/// finish before returning.
async fn serve_until_drained(
    listener: wire::GuardedListener,
    app: axum::Router,
    drained_rx: watch::Receiver<bool>,
) -> Result<(), ServeError> {
    let listener = listener.tap_io(|io| {
        // Small answers (status, events) go out at once.
        let _ = io.inner().set_nodelay(true);
    });
    let server = axum::serve(
        listener,
        app.into_make_service_with_connect_info::<SocketAddr>(),
    )
    .with_graceful_shutdown(until_true(drained_rx.clone()))
    .into_future();
    tokio::select! {
        served = server => served?,
        _ = async {
            until_true(drained_rx).await;
            tokio::time::sleep(Duration::from_secs(CLOSE_CONNECTIONS_S)).await;
        } => {
            tracing::warn!(
                seconds = CLOSE_CONNECTIONS_S,
                "connections still open after the drain; closing them"
            );
        }
    }
    tracing::info!("stopped");
    Ok(())
}

/// Resolves when the channel holds `true` (or its sender is gone).
async fn until_true(mut rx: watch::Receiver<bool>) {
    let _ = rx.wait_for(|v| *v).await;
}

async fn drain(pool: &Arc<queue::Pool>, grace_s: f64) {
    pool.close();
    let p = pool.clone();
    let grace = Duration::from_secs_f64(grace_s);
    let finished = tokio::task::spawn_blocking(move || p.wait_idle(grace))
        .await
        .unwrap_or(false);
    if !finished {
        tracing::info!("grace period over: stopping running jobs and re-queuing them");
        pool.abort_running();
        let p = pool.clone();
        let stopped = tokio::task::spawn_blocking(move || p.wait_idle(Duration::from_secs(60)))
            .await
            .unwrap_or(false);
        if !stopped {
            tracing::warn!("a worker did not stop; its job will run again at the next start");
        }
    }
    tracing::info!("drained: closing the listener");
}

async fn wait_for_signal() {
    let ctrl_c = async {
        if tokio::signal::ctrl_c().await.is_err() {
            std::future::pending::<()>().await;
        }
    };
    #[cfg(unix)]
    let term = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! {
        _ = ctrl_c => {}
        _ = term => {}
    }
}

//! The HTTP service (`boomcuf serve`): asynchronous analysis jobs on a bounded pool of
//! worker threads, kept in an embedded SQLite store.
//!
//! * [`config`]: flags and environment variables;
//! * `store`: SQLite (WAL): jobs, inputs, results, errors, timestamps, mode-shape cache;
//! * `queue`: the bounded queue, the worker threads, cancellation and progress;
//! * `http`: axum routing and thin handlers; `problem`: RFC 9457 errors;
//!   `dto`: the service's JSON types; [`openapi`]: the OpenAPI document;
//! * `metrics`: Prometheus text format; `canonical`: the identity of a request.

pub(crate) mod canonical;
pub mod config;
pub(crate) mod dto;
pub(crate) mod http;
pub(crate) mod metrics;
pub mod openapi;
mod openapi_limits;
pub(crate) mod problem;
pub(crate) mod queue;
pub(crate) mod store;

use config::{LogFormat, ServeArgs};
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::watch;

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

/// Runs the service until SIGTERM or SIGINT, then drains: no new jobs, running jobs get
/// `--shutdown-grace-s` to finish and are otherwise stopped and re-queued for the next start.
pub fn serve(args: ServeArgs) -> Result<(), ServeError> {
    args.validate().map_err(ServeError::Config)?;
    let par = args.parallelism().map_err(ServeError::Config)?;
    let cors = http::cors(&args.cors_origins).map_err(ServeError::Config)?;
    init_logging(&args)?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .thread_name("boomcuf-http")
        .build()?;
    runtime.block_on(async move {
        let store = Arc::new(store::Store::open(&args.data_dir)?);
        let metrics = Arc::new(metrics::Metrics::default());
        let pool = queue::Pool::start(
            store.clone(),
            metrics.clone(),
            queue::PoolConfig {
                workers: par.workers,
                settings: par.run.clone(),
                capacity: args.queue_capacity,
                shape_capacity: args.shape_queue_capacity,
                time_limit: (args.job_time_limit_s > 0.0)
                    .then(|| Duration::from_secs_f64(args.job_time_limit_s)),
            },
        )?;
        let listener = tokio::net::TcpListener::bind(args.bind)
            .await
            .map_err(|source| ServeError::Bind {
                addr: args.bind,
                source,
            })?;
        let addr = listener.local_addr()?;
        let (shutdown_tx, shutdown_rx) = watch::channel(false);
        let ctx = Arc::new(http::Ctx {
            store,
            pool: pool.clone(),
            metrics,
            limits: args.limits(),
            max_body_bytes: args.max_body_bytes,
            // Mode-shape solves run beside the jobs: single-threaded, never nested threads.
            retry_after_s: args.retry_after_s,
            max_wait: Duration::from_secs(args.max_wait_s),
            shutdown: shutdown_rx,
        });
        let app = http::router(ctx, args.max_body_bytes, cors);
        tracing::info!(
            %addr,
            workers = par.workers,
            solver_threads = par.run.threads,
            data_dir = %args.data_dir.display(),
            "boomcuf service started"
        );
        // The tests and the container check read this line.
        println!("listening on http://{addr}");
        let signal_pool = pool.clone();
        let server = axum::serve(listener, app).with_graceful_shutdown(async move {
            wait_for_signal().await;
            tracing::info!("shutting down: no new jobs; draining");
            signal_pool.close();
            let _ = shutdown_tx.send(true);
        });
        server.await?;
        drain(&pool, args.shutdown_grace_s).await;
        Ok(())
    })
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
    tracing::info!("stopped");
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

//! The PostgreSQL store (`--store postgres://...`): the same tables as SQLite's, shared by
//! several `boomcuf serve` processes, with the database as the queue.
//!
//! * Client: `tokio-postgres` with the `deadpool-postgres` pool (well kept, async, no
//!   compile-time database needed as `sqlx`'s checked queries would be). The store's methods
//!   are blocking like SQLite's (called from blocking threads), so the store has a small
//!   runtime of its own and runs each query with `block_on` on it.
//! * Claims: `UPDATE ... WHERE seq = (SELECT ... FOR UPDATE SKIP LOCKED LIMIT 1)`: a queued
//!   job, or a running one whose lease expired (its server died), goes to exactly one
//!   server, with a lease (`lease_until`) that the server renews while it runs the job.
//! * Every write of an outcome is conditioned on `worker` = this server and the job
//!   running: a server that lost its lease cannot overwrite the new owner's result.
//! * Cancellation and progress across servers by polling: the lease renewal writes
//!   `points_done` and reads `cancel_requested` (docs/service.md, "Several servers").
//! * Migrations: `boomcuf_schema(version)`, `PG_MIGRATIONS[v]` takes version `v` to `v + 1`,
//!   each in one transaction under an advisory lock (servers starting together migrate once).

use super::api::{CancelRequest, JobStore};
use super::{
    input_key, JobError, JobRecord, JobState, NewStudyPoint, StoreError, StudyPointRecord,
    StudyRecord,
};
use deadpool_postgres::{GenericClient, Manager, ManagerConfig, Pool, RecyclingMethod};
use std::future::Future;
use std::time::Duration;
use tokio_postgres::{NoTls, Row};

mod api;
mod tidy;

/// The schema this program writes in PostgreSQL.
pub const PG_SCHEMA_VERSION: i64 = 2;

/// `PG_MIGRATIONS[v]` takes the database from version `v` to `v + 1`.
const PG_MIGRATIONS: [&str; 2] = [
    // 0 -> 1: jobs (with the lease columns), mode shapes, studies: SQLite's schema 3.
    "CREATE TABLE jobs (
         seq              BIGSERIAL PRIMARY KEY,
         id               TEXT NOT NULL UNIQUE,
         status           TEXT NOT NULL,
         input_key        BIGINT NOT NULL,
         input_json       TEXT NOT NULL,
         solver_version   TEXT NOT NULL,
         points_done      BIGINT NOT NULL DEFAULT 0,
         points_total     BIGINT NOT NULL,
         created_at       TEXT NOT NULL,
         started_at       TEXT,
         finished_at      TEXT,
         attempts         BIGINT NOT NULL DEFAULT 0,
         solve_seconds    DOUBLE PRECISION,
         result_json      TEXT,
         error_json       TEXT,
         owner            TEXT NOT NULL DEFAULT '',
         worker           TEXT,
         lease_until      TIMESTAMPTZ,
         cancel_requested BOOLEAN NOT NULL DEFAULT FALSE
     );
     CREATE INDEX jobs_by_input ON jobs(input_key, solver_version);
     CREATE INDEX jobs_by_status ON jobs(status, seq);
     CREATE TABLE mode_shapes (
         job_id      TEXT NOT NULL REFERENCES jobs(id) ON DELETE CASCADE,
         spin_rad_s  DOUBLE PRECISION NOT NULL,
         stations    BIGINT NOT NULL,
         points      BIGINT NOT NULL,
         shapes_json TEXT NOT NULL,
         PRIMARY KEY (job_id, spin_rad_s, stations, points)
     );
     CREATE TABLE studies (
         seq          BIGSERIAL PRIMARY KEY,
         id           TEXT NOT NULL UNIQUE,
         owner        TEXT NOT NULL,
         spec_json    TEXT NOT NULL,
         points_total BIGINT NOT NULL,
         created_at   TEXT NOT NULL,
         cancelled_at TEXT
     );
     CREATE TABLE study_points (
         study_id        TEXT NOT NULL REFERENCES studies(id) ON DELETE CASCADE,
         idx             BIGINT NOT NULL,
         job_id          TEXT NOT NULL REFERENCES jobs(id),
         parameters_json TEXT NOT NULL,
         PRIMARY KEY (study_id, idx)
     );
     CREATE INDEX study_points_by_job ON study_points(job_id);",
    // 1 -> 2: the job's label (SQLite's schema 4); the finish time indexed for the retention.
    "ALTER TABLE jobs ADD COLUMN label TEXT;
     CREATE INDEX jobs_by_label ON jobs(label, seq);
     CREATE INDEX jobs_by_finished ON jobs(finished_at);",
];

/// The advisory lock key of the migrations (any constant; "boomcuf" in ASCII).
const MIGRATION_LOCK: i64 = 0x0062_6f6f_6d63_7566;

/// Connections of one server: its workers' claims and renewals plus the HTTP side's
/// queries (SQLite's single connection serializes them all; here up to this many at once).
const POOL_SIZE: usize = 8;

/// How long to wait for a connection from the pool (or a new one) before the store counts
/// as unavailable [s].
const CONNECT_TIMEOUT_S: u64 = 5;

/// TCP keepalive on the store's connections, where the connection string does not set it:
/// probes after this long idle [s] (tokio-postgres' default is 2 hours, so a database host
/// that vanished without a reset, a dropped NAT entry or a failed-over address, held a
/// claim's or renewal's query for hours), every [`KEEPALIVE_INTERVAL_S`], given up after
/// [`KEEPALIVE_RETRIES`] unanswered: a dead connection is an error within about a minute,
/// which the pool replaces, and the lease (`--lease-s`) decides about the job.
const KEEPALIVE_IDLE_S: u64 = 30;
/// Between keepalive probes [s].
const KEEPALIVE_INTERVAL_S: u64 = 10;
/// Unanswered keepalive probes before the connection is dropped.
const KEEPALIVE_RETRIES: u32 = 3;
/// tokio-postgres' own idle time before the first keepalive probe (a connection string
/// without `keepalives_idle`).
const DRIVER_KEEPALIVE_IDLE: Duration = Duration::from_secs(2 * 60 * 60);

/// The keepalive settings the connection string leaves at the driver's defaults.
fn keepalive_defaults(config: &mut tokio_postgres::Config) {
    if config.get_keepalives_idle() == DRIVER_KEEPALIVE_IDLE {
        config.keepalives_idle(Duration::from_secs(KEEPALIVE_IDLE_S));
    }
    if config.get_keepalives_interval().is_none() {
        config.keepalives_interval(Duration::from_secs(KEEPALIVE_INTERVAL_S));
    }
    if config.get_keepalives_retries().is_none() {
        config.keepalives_retries(KEEPALIVE_RETRIES);
    }
}

/// The time of a write, as SQLite writes it (RFC 3339, milliseconds, UTC).
const NOW: &str =
    "to_char(clock_timestamp() AT TIME ZONE 'UTC', 'YYYY-MM-DD\"T\"HH24:MI:SS.MS\"Z\"')";

const JOB_COLUMNS: &str = "id, seq, status, input_json, solver_version, points_done, \
     points_total, created_at, started_at, finished_at, attempts, solve_seconds, error_json, \
     owner, label";

fn job_from_row(row: &Row) -> Result<JobRecord, tokio_postgres::Error> {
    let status: String = row.try_get(2)?;
    let error_json: Option<String> = row.try_get(12)?;
    let (state, error) = super::stored_state(&status, error_json.as_deref());
    Ok(JobRecord {
        id: row.try_get(0)?,
        seq: row.try_get(1)?,
        state,
        input_json: row.try_get(3)?,
        solver_version: row.try_get(4)?,
        points_done: row.try_get::<_, i64>(5)?.max(0) as usize,
        points_total: row.try_get::<_, i64>(6)?.max(0) as usize,
        created_at: row.try_get(7)?,
        started_at: row.try_get(8)?,
        finished_at: row.try_get(9)?,
        attempts: row.try_get::<_, i64>(10)?.max(0) as u32,
        solve_seconds: row.try_get(11)?,
        error,
        owner: row.try_get(13)?,
        label: row.try_get(14)?,
    })
}

pub struct PgStore {
    pool: Pool,
    /// The store's own runtime (the connections' tasks run on it); `None` only while
    /// dropping.
    rt: Option<tokio::runtime::Runtime>,
    /// This server's name in `jobs.worker`: host, process id and a random word.
    worker: String,
    /// `postgres://host:port/db`, without user or password.
    shown: String,
}

impl Drop for PgStore {
    fn drop(&mut self) {
        // A runtime may not be dropped inside another's async context (the service drops
        // its store there): shut it down without waiting.
        if let Some(rt) = self.rt.take() {
            rt.shutdown_background();
        }
    }
}

/// A connection failure (no server error code: refused, closed, timed out) means the store
/// is unavailable; a server's error is a database error.
fn pg_error(shown: &str, e: tokio_postgres::Error) -> StoreError {
    if e.code().is_none() {
        StoreError::Unavailable {
            path: shown.to_string(),
            reason: e.to_string(),
        }
    } else {
        StoreError::Postgres(e.to_string())
    }
}

impl PgStore {
    /// Connects to `url` (`postgres://user:password@host:port/db` or the key=value form),
    /// migrates the schema, and returns the store. Blocking: not on an async thread.
    pub fn open(url: &str) -> Result<PgStore, StoreError> {
        let mut config: tokio_postgres::Config =
            url.parse().map_err(|e| StoreError::Unavailable {
                path: "--store".to_string(),
                reason: format!("not a PostgreSQL connection string: {e}"),
            })?;
        config.application_name("boomcuf");
        config.connect_timeout(Duration::from_secs(CONNECT_TIMEOUT_S));
        keepalive_defaults(&mut config);
        let shown = describe(&config);
        let rt = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .thread_name("boomcuf-postgres")
            .enable_all()
            .build()
            .map_err(|e| StoreError::Io {
                path: shown.clone(),
                source: e,
            })?;
        let manager = Manager::from_config(
            config,
            NoTls,
            ManagerConfig {
                recycling_method: RecyclingMethod::Fast,
            },
        );
        let pool = rt
            .block_on(async {
                Pool::builder(manager)
                    .max_size(POOL_SIZE)
                    .runtime(deadpool_postgres::Runtime::Tokio1)
                    .wait_timeout(Some(Duration::from_secs(CONNECT_TIMEOUT_S)))
                    .create_timeout(Some(Duration::from_secs(CONNECT_TIMEOUT_S)))
                    .build()
            })
            .map_err(|e| StoreError::Unavailable {
                path: shown.clone(),
                reason: format!("cannot set up the connection pool: {e}"),
            })?;
        let store = PgStore {
            pool,
            rt: Some(rt),
            worker: worker_name(),
            shown,
        };
        let from = store.block(store.migrate())?;
        if from < PG_SCHEMA_VERSION {
            tracing::info!(store = %store.shown, from, to = PG_SCHEMA_VERSION, "migrated the PostgreSQL schema");
        }
        Ok(store)
    }

    /// `postgres://host:port/db` (no user or password).
    pub fn describe_store(&self) -> &str {
        &self.shown
    }

    /// This server's name in the `worker` column.
    pub fn worker(&self) -> &str {
        &self.worker
    }

    fn block<T>(&self, f: impl Future<Output = Result<T, StoreError>>) -> Result<T, StoreError> {
        match &self.rt {
            Some(rt) => rt.block_on(f),
            None => Err(StoreError::Unavailable {
                path: self.shown.clone(),
                reason: "the store is closing".to_string(),
            }),
        }
    }

    async fn client(&self) -> Result<deadpool_postgres::Client, StoreError> {
        self.pool.get().await.map_err(|e| StoreError::Unavailable {
            path: self.shown.clone(),
            reason: format!("no connection: {e}"),
        })
    }

    fn err(&self, e: tokio_postgres::Error) -> StoreError {
        pg_error(&self.shown, e)
    }

    /// Runs the migrations under the advisory lock; returns the version found.
    async fn migrate(&self) -> Result<i64, StoreError> {
        let mut c = self.client().await?;
        let e = |e| pg_error(&self.shown, e);
        let tx = c.transaction().await.map_err(e)?;
        tx.execute("SELECT pg_advisory_xact_lock($1)", &[&MIGRATION_LOCK])
            .await
            .map_err(e)?;
        tx.batch_execute("CREATE TABLE IF NOT EXISTS boomcuf_schema (version BIGINT NOT NULL)")
            .await
            .map_err(e)?;
        let found: Option<i64> = tx
            .query_opt("SELECT version FROM boomcuf_schema", &[])
            .await
            .map_err(e)?
            .map(|r| r.try_get(0))
            .transpose()
            .map_err(e)?;
        let version = found.unwrap_or(0);
        if version > PG_SCHEMA_VERSION {
            return Err(StoreError::Corrupt(format!(
                "{}: the database has schema version {version}, newer than this program's \
                 {PG_SCHEMA_VERSION}",
                self.shown
            )));
        }
        for step in PG_MIGRATIONS.iter().skip(version.max(0) as usize) {
            tx.batch_execute(step).await.map_err(e)?;
        }
        if found.is_none() {
            tx.execute(
                "INSERT INTO boomcuf_schema (version) VALUES ($1)",
                &[&PG_SCHEMA_VERSION],
            )
            .await
            .map_err(e)?;
        } else {
            tx.execute(
                "UPDATE boomcuf_schema SET version = $1",
                &[&PG_SCHEMA_VERSION],
            )
            .await
            .map_err(e)?;
        }
        tx.commit().await.map_err(e)?;
        Ok(version)
    }

    async fn job<C: GenericClient>(
        &self,
        c: &C,
        id: &str,
    ) -> Result<Option<JobRecord>, StoreError> {
        let sql = format!("SELECT {JOB_COLUMNS} FROM jobs WHERE id = $1");
        let row = c
            .query_opt(sql.as_str(), &[&id])
            .await
            .map_err(|e| self.err(e))?;
        row.map(|r| job_from_row(&r))
            .transpose()
            .map_err(|e| self.err(e))
    }

    async fn identical<C: GenericClient>(
        &self,
        c: &C,
        canonical: &str,
        solver_version: &str,
    ) -> Result<Option<JobRecord>, StoreError> {
        let sql = format!(
            "SELECT {JOB_COLUMNS} FROM jobs WHERE input_key = $1 AND solver_version = $2 \
             AND input_json = $3 AND status IN ('queued','running','succeeded') \
             ORDER BY seq DESC LIMIT 1"
        );
        let row = c
            .query_opt(
                sql.as_str(),
                &[&input_key(canonical), &solver_version, &canonical],
            )
            .await
            .map_err(|e| self.err(e))?;
        row.map(|r| job_from_row(&r))
            .transpose()
            .map_err(|e| self.err(e))
    }

    // The job's columns, one by one (as `JobStore::insert` takes them) and the client.
    #[allow(clippy::too_many_arguments)]
    async fn insert_job<C: GenericClient>(
        &self,
        c: &C,
        id: &str,
        canonical: &str,
        solver_version: &str,
        points_total: usize,
        owner: &str,
        label: Option<&str>,
    ) -> Result<JobRecord, StoreError> {
        let sql = format!(
            "INSERT INTO jobs (id, status, input_key, input_json, solver_version, points_total, \
             created_at, owner, label) VALUES ($1, 'queued', $2, $3, $4, $5, {NOW}, $6, $7) \
             RETURNING {JOB_COLUMNS}"
        );
        let row = c
            .query_one(
                sql.as_str(),
                &[
                    &id,
                    &input_key(canonical),
                    &canonical,
                    &solver_version,
                    &(points_total as i64),
                    &owner,
                    &label,
                ],
            )
            .await
            .map_err(|e| self.err(e))?;
        job_from_row(&row).map_err(|e| self.err(e))
    }

    /// Executes one statement; the number of rows changed.
    fn exec(
        &self,
        sql: &str,
        params: &[&(dyn tokio_postgres::types::ToSql + Sync)],
    ) -> Result<u64, StoreError> {
        self.block(async {
            let c = self.client().await?;
            c.execute(sql, params).await.map_err(|e| self.err(e))
        })
    }
}

fn describe(config: &tokio_postgres::Config) -> String {
    use tokio_postgres::config::Host;
    let host = match config.get_hosts().first() {
        Some(Host::Tcp(h)) => h.clone(),
        #[cfg(unix)]
        Some(Host::Unix(p)) => p.display().to_string(),
        None => "localhost".to_string(),
    };
    let port = config.get_ports().first().copied().unwrap_or(5432);
    let db = config.get_dbname().or(config.get_user()).unwrap_or("");
    format!("postgres://{host}:{port}/{db}")
}

/// `host-pid-random`: unique among the servers of one database.
fn worker_name() -> String {
    use std::hash::{BuildHasher, Hasher};
    let host = std::fs::read_to_string("/etc/hostname")
        .ok()
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "host".to_string());
    let mut h = std::collections::hash_map::RandomState::new().build_hasher();
    h.write_u32(std::process::id());
    format!("{host}-{}-{:08x}", std::process::id(), h.finish() as u32)
}

#[cfg(test)]
mod keepalive_tests {
    use super::*;

    #[test]
    fn keepalives_default_to_a_minute_and_the_connection_string_wins() {
        let mut plain: tokio_postgres::Config = "postgres://u@db.example:5432/boomcuf"
            .parse()
            .expect("a connection string");
        keepalive_defaults(&mut plain);
        assert!(plain.get_keepalives());
        assert_eq!(plain.get_keepalives_idle(), Duration::from_secs(30));
        assert_eq!(
            plain.get_keepalives_interval(),
            Some(Duration::from_secs(10))
        );
        assert_eq!(plain.get_keepalives_retries(), Some(3));
        let mut given: tokio_postgres::Config =
            "postgres://u@db.example/boomcuf?keepalives_idle=300&keepalives_interval=7&keepalives_retries=9"
                .parse()
                .expect("a connection string");
        keepalive_defaults(&mut given);
        assert_eq!(given.get_keepalives_idle(), Duration::from_secs(300));
        assert_eq!(
            given.get_keepalives_interval(),
            Some(Duration::from_secs(7))
        );
        assert_eq!(given.get_keepalives_retries(), Some(9));
    }
}

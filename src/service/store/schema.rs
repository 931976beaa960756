//! Opening a store: the data directory (created, probed for writes, locked for the server's
//! lifetime), the database's pragmas (WAL), the schema version and its in-place migrations,
//! and the file's identity, compared later to notice a deleted or replaced database.

use super::{SqliteStore, StoreError, DB_FILE, LOCK_FILE};
use rusqlite::Connection;
use std::fs::File;
use std::path::Path;
use std::sync::Mutex;

/// The schema this program writes; older stores are migrated in place at open.
pub const SCHEMA_VERSION: i64 = 4;

/// `MIGRATIONS[v]` takes a store from schema version `v` to `v + 1` (in one transaction).
pub(super) const MIGRATIONS: [&str; 4] = [
    // 0 -> 1: the first schema.
    "CREATE TABLE IF NOT EXISTS jobs (
         seq            INTEGER PRIMARY KEY AUTOINCREMENT,
         id             TEXT NOT NULL UNIQUE,
         status         TEXT NOT NULL,
         input_key      INTEGER NOT NULL,
         input_json     TEXT NOT NULL,
         solver_version TEXT NOT NULL,
         points_done    INTEGER NOT NULL DEFAULT 0,
         points_total   INTEGER NOT NULL,
         created_at     TEXT NOT NULL,
         started_at     TEXT,
         finished_at    TEXT,
         attempts       INTEGER NOT NULL DEFAULT 0,
         solve_seconds  REAL,
         result_json    TEXT,
         error_json     TEXT
     );
     CREATE INDEX IF NOT EXISTS jobs_by_input ON jobs(input_key, solver_version);
     CREATE INDEX IF NOT EXISTS jobs_by_status ON jobs(status, seq);
     CREATE TABLE IF NOT EXISTS mode_shapes (
         job_id      TEXT NOT NULL REFERENCES jobs(id) ON DELETE CASCADE,
         spin_rad_s  REAL NOT NULL,
         stations    INTEGER NOT NULL,
         points      INTEGER NOT NULL,
         shapes_json TEXT NOT NULL,
         PRIMARY KEY (job_id, spin_rad_s, stations, points)
     );",
    // 1 -> 2: who submitted each job (`token:NAME` or `addr:IP`; '' for older jobs).
    "ALTER TABLE jobs ADD COLUMN owner TEXT NOT NULL DEFAULT '';",
    // 2 -> 3: trade studies; each point refers to an ordinary job (shared when identical).
    "CREATE TABLE IF NOT EXISTS studies (
         seq          INTEGER PRIMARY KEY AUTOINCREMENT,
         id           TEXT NOT NULL UNIQUE,
         owner        TEXT NOT NULL,
         spec_json    TEXT NOT NULL,
         points_total INTEGER NOT NULL,
         created_at   TEXT NOT NULL,
         cancelled_at TEXT
     );
     CREATE TABLE IF NOT EXISTS study_points (
         study_id        TEXT NOT NULL REFERENCES studies(id) ON DELETE CASCADE,
         idx             INTEGER NOT NULL,
         job_id          TEXT NOT NULL REFERENCES jobs(id),
         parameters_json TEXT NOT NULL,
         PRIMARY KEY (study_id, idx)
     );
     CREATE INDEX IF NOT EXISTS study_points_by_job ON study_points(job_id);",
    // 3 -> 4: the submitter's label of a job (NULL for older jobs); the finish time indexed
    // for the retention (`--retain-days`).
    "ALTER TABLE jobs ADD COLUMN label TEXT;
     CREATE INDEX IF NOT EXISTS jobs_by_label ON jobs(label, seq);
     CREATE INDEX IF NOT EXISTS jobs_by_finished ON jobs(finished_at);",
];

/// Which file a path named when it was opened (device and inode).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct FileId(u64, u64);

impl FileId {
    #[cfg(unix)]
    pub(super) fn of(meta: &std::fs::Metadata) -> Option<FileId> {
        use std::os::unix::fs::MetadataExt;
        Some(FileId(meta.dev(), meta.ino()))
    }

    #[cfg(not(unix))]
    pub(super) fn of(_meta: &std::fs::Metadata) -> Option<FileId> {
        None
    }
}

/// Takes the exclusive lock on `data_dir` (its `boomcuf.lock`), which a server holds while it
/// runs and a restore while it writes; fails if another process holds it.
pub fn lock_data_dir(data_dir: &Path) -> Result<File, StoreError> {
    use std::io::{Read, Seek, Write};
    let path = data_dir.join(LOCK_FILE);
    let mut file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .map_err(|source| StoreError::NotWritable {
            path: data_dir.display().to_string(),
            source,
        })?;
    match file.try_lock() {
        Ok(()) => {}
        Err(std::fs::TryLockError::WouldBlock) => {
            let mut pid = String::new();
            let _ = file.read_to_string(&mut pid);
            let pid = pid.trim();
            return Err(StoreError::Locked {
                dir: data_dir.display().to_string(),
                pid: if pid.is_empty() { "unknown" } else { pid }.to_string(),
            });
        }
        Err(std::fs::TryLockError::Error(source)) => {
            return Err(StoreError::Io {
                path: path.display().to_string(),
                source,
            })
        }
    }
    // Informational: who holds it (read by the error above in another process).
    let _ = file.set_len(0);
    let _ = file.rewind();
    let _ = write!(file, "{}", std::process::id());
    let _ = file.flush();
    Ok(file)
}

/// Creates `data_dir` if needed and checks that files can be created in it.
pub fn prepare_data_dir(data_dir: &Path) -> Result<(), StoreError> {
    let shown = data_dir.display().to_string();
    std::fs::create_dir_all(data_dir).map_err(|source| StoreError::Io {
        path: shown.clone(),
        source: std::io::Error::new(
            source.kind(),
            format!("cannot create the directory: {source}"),
        ),
    })?;
    let probe = data_dir.join(format!(".boomcuf-write-probe-{}", std::process::id()));
    match std::fs::OpenOptions::new()
        .write(true)
        .create(true)
        .truncate(true)
        .open(&probe)
    {
        Ok(_) => {
            let _ = std::fs::remove_file(&probe);
            Ok(())
        }
        Err(source) => Err(StoreError::NotWritable {
            path: shown,
            source,
        }),
    }
}

/// Runs the migrations from `version` up to [`SCHEMA_VERSION`], one transaction each.
pub(crate) fn migrate(conn: &Connection, version: i64) -> rusqlite::Result<()> {
    for v in version.max(0)..SCHEMA_VERSION {
        let step = MIGRATIONS[v as usize];
        conn.execute_batch(&format!(
            "BEGIN; {step} PRAGMA user_version = {}; COMMIT;",
            v + 1
        ))?;
    }
    Ok(())
}

impl SqliteStore {
    /// Opens (creating if needed) the store in `data_dir`, migrating an older schema in
    /// place, and takes the data directory's lock. Errors name the directory or the file.
    pub fn open(data_dir: &Path) -> Result<SqliteStore, StoreError> {
        prepare_data_dir(data_dir)?;
        let lock = lock_data_dir(data_dir)?;
        let path = data_dir.join(DB_FILE);
        let shown = path.display().to_string();
        let at = |source: rusqlite::Error| StoreError::Open {
            path: shown.clone(),
            source,
        };
        refuse_empty_file(&path)?;
        let conn = Connection::open(&path).map_err(|e| damaged_or(&shown, e))?;
        let version = SqliteStore::set_up(&conn).map_err(|e| match e {
            StoreError::Sql(source) => damaged_or(&shown, source),
            StoreError::Corrupt(why) => StoreError::Corrupt(format!("{shown}: {why}")),
            other => other,
        })?;
        check_integrity(&conn, &shown)?;
        conn.execute_batch(super::PROBE_TABLE_SQL).map_err(at)?;
        if (1..SCHEMA_VERSION).contains(&version) {
            tracing::info!(
                path = %shown,
                from = version,
                to = SCHEMA_VERSION,
                "migrated the store to the current schema"
            );
        }
        // Can we write? (A read-only file or volume fails here, not at the first job.)
        conn.execute_batch("BEGIN IMMEDIATE; ROLLBACK;")
            .map_err(at)?;
        let identity = std::fs::metadata(&path).ok().and_then(|m| FileId::of(&m));
        Ok(SqliteStore {
            conn: Mutex::new(conn),
            data_dir: data_dir.to_path_buf(),
            path,
            identity,
            _lock: lock,
            min_free_bytes: 0,
            fault: Mutex::new(None),
            checked: Mutex::new(None),
        })
    }

    /// Pragmas and migrations; returns the schema version found.
    fn set_up(conn: &Connection) -> Result<i64, StoreError> {
        conn.busy_timeout(std::time::Duration::from_secs(5))?;
        let mode: String = conn.query_row("PRAGMA journal_mode=WAL", [], |r| r.get(0))?;
        if !mode.eq_ignore_ascii_case("wal") {
            return Err(StoreError::Corrupt(format!(
                "could not switch the journal to WAL (got {mode})"
            )));
        }
        conn.execute_batch("PRAGMA synchronous=NORMAL; PRAGMA foreign_keys=ON;")?;
        let version: i64 = conn.query_row("PRAGMA user_version", [], |r| r.get(0))?;
        if version > SCHEMA_VERSION {
            return Err(StoreError::Corrupt(format!(
                "the database has schema version {version}, newer than this program's {SCHEMA_VERSION}"
            )));
        }
        migrate(conn, version)?;
        Ok(version)
    }
}

/// What to do about a store file that is not one (the service never silently replaces it).
const DAMAGED_HINT: &str = "restore a backup (`boomcuf restore FILE --data-dir DIR`), or move \
     the file away (with its -wal and -shm files) to start with an empty store";

/// An existing database file of 0 bytes: SQLite would take it as a new, empty store and every
/// job would be gone without a word. A store this service wrote is never empty.
fn refuse_empty_file(path: &Path) -> Result<(), StoreError> {
    match std::fs::metadata(path) {
        Ok(meta) if meta.is_file() && meta.len() == 0 => Err(StoreError::Corrupt(format!(
            "the store file {} is empty (0 bytes): the jobs it held are not in it; {DAMAGED_HINT}",
            path.display()
        ))),
        _ => Ok(()),
    }
}

/// An error opening the file: `Corrupt` with what to do when the file is not a database or is
/// damaged, else `Open`.
fn damaged_or(shown: &str, source: rusqlite::Error) -> StoreError {
    use rusqlite::ErrorCode as C;
    match source.sqlite_error_code() {
        Some(C::NotADatabase | C::DatabaseCorrupt) => StoreError::Corrupt(format!(
            "the store file {shown} is damaged ({source}); {DAMAGED_HINT}"
        )),
        _ => StoreError::Open {
            path: shown.to_string(),
            source,
        },
    }
}

/// `PRAGMA quick_check` (every page and index entry read once; no cross-checks of indexes):
/// a damaged file stops the start-up with its first problem.
pub(super) fn check_integrity(conn: &Connection, shown: &str) -> Result<(), StoreError> {
    let problems: Vec<String> = {
        let mut stmt = conn
            .prepare("PRAGMA quick_check(5)")
            .map_err(|e| damaged_or(shown, e))?;
        let rows = stmt
            .query_map([], |r| r.get::<_, String>(0))
            .map_err(|e| damaged_or(shown, e))?;
        rows.collect::<Result<_, _>>()
            .map_err(|e| damaged_or(shown, e))?
    };
    if problems.len() == 1 && problems[0] == "ok" {
        return Ok(());
    }
    Err(StoreError::Corrupt(format!(
        "the store file {shown} is damaged (PRAGMA quick_check: {}); {DAMAGED_HINT}",
        problems.join("; ")
    )))
}

use super::schema::MIGRATIONS;
use super::*;

#[test]
fn lifecycle_dedup_and_recovery() {
    let dir = tempfile::tempdir().unwrap();
    let store = SqliteStore::open(dir.path()).unwrap();
    let a = store
        .insert("a", "{\"x\":1}", "v1", 5, "addr:127.0.0.1", None)
        .unwrap();
    assert_eq!(a.state, JobState::Queued);
    assert_eq!(a.points_total, 5);
    assert_eq!(a.owner, "addr:127.0.0.1");
    assert_eq!(
        store.find_identical("{\"x\":1}", "v1").unwrap().unwrap().id,
        "a"
    );
    assert!(store.find_identical("{\"x\":1}", "v2").unwrap().is_none());
    assert!(store.find_identical("{\"x\":2}", "v1").unwrap().is_none());
    assert!(store.mark_running("a").unwrap());
    assert!(!store.mark_running("a").unwrap());
    store
        .insert("b", "{\"x\":2}", "v1", 3, "token:bob", None)
        .unwrap();
    drop(store);

    // A new process: `a` was running, goes back to the queue with `b`.
    let store = SqliteStore::open(dir.path()).unwrap();
    let queued: Vec<(String, String)> = store
        .recover()
        .unwrap()
        .into_iter()
        .map(|j| (j.id, j.owner))
        .collect();
    assert_eq!(
        queued,
        [
            ("a".to_string(), "addr:127.0.0.1".to_string()),
            ("b".to_string(), "token:bob".to_string())
        ]
    );
    assert!(store.mark_running("a").unwrap());
    store.mark_succeeded("a", "{\"r\":1}", 5, 0.5).unwrap();
    let a = store.get("a").unwrap().unwrap();
    assert_eq!(a.state, JobState::Succeeded);
    assert_eq!(a.attempts, 2);
    assert!(a.finished_at.is_some());
    assert_eq!(store.result_json("a").unwrap().unwrap(), "{\"r\":1}");
    assert!(store.mark_cancelled("b", 0).unwrap());
    assert!(!store.mark_cancelled("a", 0).unwrap());
    // A cancelled job is not reused.
    assert!(store.find_identical("{\"x\":2}", "v1").unwrap().is_none());

    let newest: Vec<String> = store
        .list(&[], None, None, 10)
        .unwrap()
        .into_iter()
        .map(|j| j.id)
        .collect();
    assert_eq!(newest, ["b", "a"]);
    let only = store.list(&[JobState::Succeeded], None, None, 10).unwrap();
    assert_eq!(only.len(), 1);
    let older = store.list(&[], None, Some(only[0].seq), 10).unwrap();
    assert!(older.is_empty());
    let counts = store.counts().unwrap();
    assert!(counts.contains(&(JobState::Succeeded, 1)));
    assert!(counts.contains(&(JobState::Cancelled, 1)));
    assert!(counts.contains(&(JobState::Running, 0)));
}

#[test]
fn a_version_1_store_is_migrated_in_place() {
    let dir = tempfile::tempdir().unwrap();
    {
        let conn = Connection::open(dir.path().join(DB_FILE)).unwrap();
        conn.execute_batch(MIGRATIONS[0]).unwrap();
        conn.execute_batch("PRAGMA user_version = 1;").unwrap();
        // Only the first migration ran: no owner column yet.
        conn.execute(
            "INSERT INTO jobs (id, status, input_key, input_json, solver_version, \
             points_total, created_at) VALUES ('old', 'queued', 1, '{}', 'v1', 2, 'then')",
            [],
        )
        .unwrap();
    }
    let store = SqliteStore::open(dir.path()).unwrap();
    let old = store.get("old").unwrap().unwrap();
    assert_eq!((old.owner.as_str(), old.state), ("", JobState::Queued));
    let version: i64 = store
        .conn()
        .query_row("PRAGMA user_version", [], |r| r.get(0))
        .unwrap();
    assert_eq!(version, SCHEMA_VERSION);
    store.insert("new", "{}", "v2", 1, "token:a", None).unwrap();
    drop(store);
    // Opening again is a no-op.
    let store = SqliteStore::open(dir.path()).unwrap();
    assert_eq!(store.get("new").unwrap().unwrap().owner, "token:a");
}

#[test]
fn one_process_holds_the_store_and_a_deleted_file_is_noticed() {
    let dir = tempfile::tempdir().unwrap();
    let store = SqliteStore::open(dir.path()).unwrap();
    store.health().unwrap();
    // flock is per open file description: a second open in this process conflicts too.
    match SqliteStore::open(dir.path()) {
        Err(StoreError::Locked { pid, .. }) => assert_eq!(pid, std::process::id().to_string()),
        other => panic!("expected Locked, got {:?}", other.map(|_| ())),
    }
    std::fs::remove_file(dir.path().join(DB_FILE)).unwrap();
    let e = store.health().unwrap_err();
    assert!(matches!(e, StoreError::Unavailable { .. }), "{e}");
    assert!(e
        .to_string()
        .contains(&dir.path().join(DB_FILE).display().to_string()));
    assert!(store.check_identity().is_err());
}

#[test]
fn a_version_3_store_gets_labels_and_keeps_its_jobs() {
    let dir = tempfile::tempdir().unwrap();
    {
        let conn = Connection::open(dir.path().join(DB_FILE)).unwrap();
        for step in &MIGRATIONS[..3] {
            conn.execute_batch(step).unwrap();
        }
        conn.execute_batch("PRAGMA user_version = 3;").unwrap();
        conn.execute(
            "INSERT INTO jobs (id, status, input_key, input_json, solver_version, \
             points_total, created_at, owner) VALUES ('old', 'succeeded', 1, '{}', 'v1', 2, \
             'then', 'addr:1')",
            [],
        )
        .unwrap();
    }
    let store = SqliteStore::open(dir.path()).unwrap();
    let old = store.get("old").unwrap().unwrap();
    assert_eq!((old.label, old.state), (None, JobState::Succeeded));
    store
        .insert("new", "{}", "v2", 1, "addr:1", Some("named"))
        .unwrap();
    let named = store.list(&[], Some("named"), None, 10).unwrap();
    assert_eq!(named.len(), 1);
    assert_eq!(named[0].label.as_deref(), Some("named"));
    assert!(store.list(&[], Some("name"), None, 10).unwrap().is_empty());
    assert_eq!(store.list(&[], None, None, 10).unwrap().len(), 2);
}

#[test]
fn finished_jobs_are_removed_with_their_shapes_but_not_a_studys() {
    let dir = tempfile::tempdir().unwrap();
    let store = SqliteStore::open(dir.path()).unwrap();
    for id in ["done", "queued", "point"] {
        store.insert(id, id, "v", 1, "addr:1", None).unwrap();
    }
    for id in ["done", "point"] {
        assert!(store.mark_running(id).unwrap());
        store.mark_succeeded(id, "{}", 1, 0.1).unwrap();
    }
    store.cache_shapes("done", 0.0, 2, 2, "[]").unwrap();
    let point = NewStudyPoint {
        index: 0,
        job_id: "point".to_string(),
        parameters_json: "{}".to_string(),
    };
    store.insert_study("s1", "addr:1", "{}", &[point]).unwrap();

    assert_eq!(
        store.remove_finished("queued").unwrap(),
        Removal::NotFinished
    );
    assert_eq!(
        store.remove_finished("point").unwrap(),
        Removal::InStudies(vec!["s1".to_string()])
    );
    assert_eq!(store.remove_finished("nope").unwrap(), Removal::NotFound);
    // Younger than an hour: the retention keeps them.
    let hour = std::time::Duration::from_secs(3600);
    assert!(store.purge_finished(hour, 10).unwrap().is_empty());
    assert_eq!(store.remove_finished("done").unwrap(), Removal::Removed);
    assert!(store.get("done").unwrap().is_none());
    assert!(store.cached_shapes("done", 0.0, 2, 2).unwrap().is_none());
    let shapes: i64 = store
        .conn()
        .query_row("SELECT COUNT(*) FROM mode_shapes", [], |r| r.get(0))
        .unwrap();
    assert_eq!(shapes, 0);

    // Older than the retention: removed, oldest first, `limit` at a time; not queued ones,
    // not a study's point.
    for id in ["a", "b", "c"] {
        store.insert(id, id, "v", 1, "addr:1", None).unwrap();
        assert!(store.mark_cancelled(id, 0).unwrap());
    }
    std::thread::sleep(std::time::Duration::from_millis(20));
    let tiny = std::time::Duration::from_millis(5);
    assert_eq!(store.purge_finished(tiny, 2).unwrap(), ["a", "b"]);
    assert_eq!(store.purge_finished(tiny, 2).unwrap(), ["c"]);
    assert!(store.purge_finished(tiny, 2).unwrap().is_empty());
    assert!(store.get("queued").unwrap().is_some());
    assert!(store.get("point").unwrap().is_some());
}

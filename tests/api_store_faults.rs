//! A store that cannot be written or read: a full disk (a small tmpfs, when this test may
//! mount one), a job whose result cannot be stored, and a damaged or emptied database file at
//! start-up.

mod support;

use serde_json::Value;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};
use support::*;

const T: Duration = Duration::from_secs(60);

/// A tmpfs of `mib` MiB mounted at `dir` for the test's lifetime (lazily unmounted after).
struct Tmpfs(PathBuf);

impl Tmpfs {
    fn mount(dir: &Path, mib: u32) -> Option<Tmpfs> {
        std::fs::create_dir_all(dir).ok()?;
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={mib}M"), "tmpfs"])
            .arg(dir)
            .output()
            .map(|o| o.status.success())
            .unwrap_or(false);
        ok.then(|| Tmpfs(dir.to_path_buf()))
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg("-l").arg(&self.0).status();
    }
}

/// Writes `path` until the file system is full; returns the bytes written.
fn fill(path: &Path) -> u64 {
    let mut f = std::fs::File::create(path).expect("filler");
    let chunk = vec![0x5au8; 64 * 1024];
    let mut n = 0u64;
    loop {
        match f.write(&chunk) {
            Ok(0) | Err(_) => break,
            Ok(k) => n += k as u64,
        }
    }
    let _ = f.sync_all();
    n
}

/// Defect: on a full disk `/readyz` said 200 `store: true` and `boomcuf_store_up` was 1 while
/// every POST got 503; a job whose result could not be written stayed `running` for ever (no
/// worker on it, DELETE 202 doing nothing, the same request attached to it), and the log said
/// "could not record the job's outcome", then "job succeeded". Now readiness sees the full
/// disk, the job ends `failed` (kind `store`) naming the cause, the log never says it
/// succeeded, and once there is room again the same request runs anew.
#[test]
fn a_full_disk_is_not_ready_and_a_result_that_cannot_be_stored_fails_the_job() {
    let dir = TestDir::new();
    let Some(_tmpfs) = Tmpfs::mount(&dir.data(), 64) else {
        println!("SKIPPED: cannot mount a tmpfs here (needs root)");
        return;
    };
    let s = dir.start(&["--workers", "1", "--store-min-free-mib", "1"]);
    let c = client();
    let (code, ready) = get_json(&c, &s.url("/readyz"));
    assert_eq!(code, 200, "{ready}");

    // A job of about 2 s whose result is some hundreds of KB; the disk fills while it runs.
    let body = medium(2001);
    let (code, job) = submit(&c, &s, &body);
    assert_eq!(code, 202, "{job}");
    let id = job["id"].as_str().unwrap().to_string();
    wait_running(&c, &s, &id);
    let filler = dir.data().join("filler");
    let filled = fill(&filler);

    let (code, ready) = get_json(&c, &s.url("/readyz"));
    assert_eq!(code, 503, "{ready}");
    assert_eq!(ready["store"], false, "{ready}");
    assert!(
        ready["store_error"]
            .as_str()
            .unwrap_or("")
            .contains("--store-min-free-mib"),
        "{ready}"
    );
    let text = c.get(s.url("/metrics")).send().unwrap().text().unwrap();
    assert_eq!(metric(&text, "boomcuf_store_up"), Some(0.0));
    let p = expect_problem(post_json(&c, &s.url("/v1/analyses"), &small(3, 4.0)), 503);
    assert_eq!(p["type"], "urn:boomcuf:problem:store-unavailable", "{p}");

    let t0 = Instant::now();
    let done = wait_for(&c, &s, &id, T, "finished", |v| v["status"] != "running");
    let took = t0.elapsed();
    assert_eq!(done["status"], "failed", "{done}");
    assert_eq!(done["error"]["kind"], "store", "{done}");
    let message = done["error"]["message"].as_str().unwrap();
    assert!(message.contains("could not be stored"), "{done}");
    let log = s.log_text();
    assert!(
        !log.lines()
            .any(|l| l.contains(&id) && l.contains("job succeeded")),
        "{log}"
    );
    // Never cancelled as if it still ran: it is finished, so DELETE removes it (204); its
    // outcome not stored yet, the cancellation is written instead (200); a store that takes
    // neither: 503.
    let r = c
        .delete(s.url(&format!("/v1/analyses/{id}")))
        .send()
        .unwrap();
    assert!(
        [200, 204, 503].contains(&r.status().as_u16()),
        "{}",
        r.status()
    );

    // Room again: the same request is a new job at once (no readiness probe needed to clear
    // the store's fault), it succeeds, and the server is ready.
    std::fs::remove_file(&filler).unwrap();
    let (code, again) = submit(&c, &s, &body);
    assert_eq!(code, 202, "{again}");
    assert_ne!(again["id"], Value::from(id.as_str()), "{again}");
    let (code, ready) = get_json(&c, &s.url("/readyz"));
    assert_eq!(code, 200, "{ready}");
    // The failure is in the store now (the list reads the store alone), whichever way it got
    // there: written after the result's retries, or kept in memory and written once there
    // was room.
    let t1 = Instant::now();
    loop {
        let (_, list) = get_json(&c, &s.url("/v1/analyses?status=failed"));
        let ids: Vec<&str> = list["items"]
            .as_array()
            .unwrap()
            .iter()
            .filter_map(|j| j["id"].as_str())
            .collect();
        if ids.contains(&id.as_str()) {
            break;
        }
        assert!(
            t1.elapsed() < Duration::from_secs(10),
            "{list}\n{}",
            s.log_text()
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    let kept = s.log_text().contains("the job's outcome is recorded now");
    let again_id = again["id"].as_str().unwrap();
    wait_status(&c, &s, again_id, "succeeded", T);
    println!(
        "filled the 64 MiB tmpfs with {:.1} MiB; the job failed {:.1} s later: {message}; \
         the failure was {}",
        filled as f64 / 1048576.0,
        took.as_secs_f64(),
        if kept {
            "kept in memory, then written once there was room"
        } else {
            "written after the result's retries"
        }
    );
}

/// Defect: after random bytes were written into the database file, a restart accepted it
/// silently; an emptied (0-byte) file started as an empty store, every job gone without a
/// word. Now both stop the start-up naming the file and what to do.
#[test]
fn a_damaged_or_emptied_store_file_stops_start_up() {
    let dir = TestDir::new();
    let mut s = dir.start(&["--workers", "1"]);
    let c = client();
    for n in 0..20 {
        let (code, job) = submit(&c, &s, &small(3, 1.0 + f64::from(n)));
        assert_eq!(code, 202, "{job}");
        wait_status(&c, &s, job["id"].as_str().unwrap(), "succeeded", T);
    }
    assert!(s.terminate(T).success());
    let db = dir.data().join("boomcuf.sqlite3");
    let shown = db.display().to_string();
    let len = std::fs::metadata(&db).unwrap().len();
    assert!(len > 8192, "{len}");
    let original = std::fs::read(&db).unwrap();
    // A clean shutdown checkpoints the WAL into the file; whatever is left is kept aside.
    let side: Vec<(PathBuf, Vec<u8>)> = ["-wal", "-shm"]
        .iter()
        .map(|sfx| PathBuf::from(format!("{shown}{sfx}")))
        .filter_map(|p| std::fs::read(&p).ok().map(|b| (p, b)))
        .collect();
    for (p, _) in &side {
        std::fs::remove_file(p).unwrap();
    }

    // Random bytes over everything after the first page (the header stays valid).
    let mut damaged = original.clone();
    let mut x: u32 = 0x1234_5678;
    for b in damaged.iter_mut().skip(4096) {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        *b = x as u8;
    }
    std::fs::write(&db, &damaged).unwrap();
    let (status, err) = dir.start_fails(&dir.data(), &[]);
    assert_eq!(status.code(), Some(1), "{err}");
    assert!(err.contains("damaged") && err.contains(&shown), "{err}");
    assert!(err.contains("boomcuf restore"), "{err}");

    std::fs::write(&db, b"").unwrap();
    let (status, err) = dir.start_fails(&dir.data(), &[]);
    assert_eq!(status.code(), Some(1), "{err}");
    assert!(
        err.contains("is empty (0 bytes)") && err.contains(&shown),
        "{err}"
    );
    // The empty file is left as it was, not replaced by a new store.
    assert_eq!(std::fs::metadata(&db).unwrap().len(), 0);

    // The original file starts again, with its jobs.
    std::fs::write(&db, &original).unwrap();
    for (p, bytes) in &side {
        std::fs::write(p, bytes).unwrap();
    }
    let s = dir.start(&["--workers", "1"]);
    let (code, list) = get_json(&c, &s.url("/v1/analyses?limit=100"));
    assert_eq!(code, 200, "{list}");
    assert_eq!(list["items"].as_array().map(Vec::len), Some(20), "{list}");
}

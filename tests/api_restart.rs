//! Persistence: jobs survive the process. A crash (SIGKILL) or a SIGTERM with a job in flight,
//! then a new process on the same data directory: the job runs again and completes.

mod support;

use std::time::Duration;
use support::*;

const T: Duration = Duration::from_secs(90);

#[test]
fn a_crash_with_a_job_in_flight_loses_nothing() {
    let dir = TestDir::new();
    let c = client();
    let mut s = dir.start(&["--workers", "1"]);
    let (_, done) = submit(&c, &s, SMALL);
    let done = done["id"].as_str().unwrap().to_string();
    wait_status(&c, &s, &done, "succeeded", T);
    let (_, result_before) = get_json(&c, &s.url(&format!("/v1/analyses/{done}/result")));
    let (_, a) = submit(&c, &s, &medium(200));
    let a = a["id"].as_str().unwrap().to_string();
    let (_, b) = submit(&c, &s, &small(3, 4.0));
    let b = b["id"].as_str().unwrap().to_string();
    wait_running(&c, &s, &a);
    s.kill();

    let s = dir.start(&["--workers", "1"]);
    let (code, v) = get_json(&c, &s.url(&format!("/v1/analyses/{a}")));
    assert_eq!(code, 200);
    assert!(v["status"] == "queued" || v["status"] == "running", "{v}");
    let v = wait_status(&c, &s, &a, "succeeded", T);
    assert_eq!(v["attempts"], 2, "{v}");
    assert_eq!(v["progress"]["points_done"], 200);
    let (_, result) = get_json(&c, &s.url(&format!("/v1/analyses/{a}/result")));
    assert_eq!(result["spin_points"].as_array().unwrap().len(), 200);
    wait_status(&c, &s, &b, "succeeded", T);
    // The job finished before the crash is untouched.
    let (_, result_after) = get_json(&c, &s.url(&format!("/v1/analyses/{done}/result")));
    assert_eq!(result_before, result_after);
    let (_, list) = get_json(&c, &s.url("/v1/analyses"));
    assert_eq!(list["items"].as_array().unwrap().len(), 3);
    // Identical requests still find their (old) jobs.
    let (code, again) = submit(&c, &s, SMALL);
    assert_eq!((code, again["id"].as_str()), (200, Some(done.as_str())));
}

#[test]
fn sigterm_puts_the_running_job_back_in_the_queue() {
    let dir = TestDir::new();
    let c = client();
    let mut s = dir.start(&["--workers", "1", "--shutdown-grace-s", "0"]);
    let (_, a) = submit(&c, &s, &medium(200));
    let a = a["id"].as_str().unwrap().to_string();
    let (_, b) = submit(&c, &s, &small(3, 5.0));
    let b = b["id"].as_str().unwrap().to_string();
    wait_running(&c, &s, &a);
    let status = s.terminate(Duration::from_secs(30));
    assert!(status.success(), "exit status {status:?}\n{}", s.log_text());
    let log = s.log_text();
    assert!(log.contains("re-queued"), "{log}");

    let s = dir.start(&["--workers", "1"]);
    let v = wait_status(&c, &s, &a, "succeeded", T);
    assert_eq!(v["attempts"], 2, "{v}");
    let v = wait_status(&c, &s, &b, "succeeded", T);
    assert_eq!(v["attempts"], 1, "{v}");
    assert!(s.log_text().contains("re-queued jobs of a previous run"));
}

#[test]
fn sigterm_lets_a_running_job_finish_within_the_grace_period() {
    let dir = TestDir::new();
    let c = client();
    let mut s = dir.start(&["--workers", "1", "--shutdown-grace-s", "60"]);
    // Long enough to be seen running by a 40 ms poll, far inside the 60 s grace: 40 points
    // took 0.09 s in the service after the reduced-basis work and the job had
    // finished before the first poll (CI, 2026-12-15); 2001 points take 0.9 s
    // (`boomcuf analyze`).
    let (_, a) = submit(&c, &s, &medium(2001));
    let a = a["id"].as_str().unwrap().to_string();
    wait_running(&c, &s, &a);
    let status = s.terminate(Duration::from_secs(60));
    assert!(status.success(), "{status:?}");

    let s = dir.start(&["--workers", "1"]);
    let (_, v) = get_json(&c, &s.url(&format!("/v1/analyses/{a}")));
    assert_eq!(v["status"], "succeeded", "{v}");
    assert_eq!(v["attempts"], 1);
}

/// Defect: after SIGTERM new submissions got a refused connection instead of the documented
/// 503. Now the listener stays open while running jobs drain: submissions get 503
/// `shutting-down` with Retry-After, `/readyz` 503, status calls are answered; the listener
/// closes when the drain ends.
#[test]
fn sigterm_answers_503_while_running_jobs_drain() {
    let dir = TestDir::new();
    let c = client();
    let mut s = dir.start(&[
        "--workers",
        "1",
        "--shutdown-grace-s",
        "3",
        "--retry-after-s",
        "4",
    ]);
    let (_, a) = submit(&c, &s, &long(900));
    let a = a["id"].as_str().unwrap().to_string();
    wait_running(&c, &s, &a);
    s.signal_term();
    let t0 = std::time::Instant::now();
    let ready = loop {
        let (code, v) = get_json(&c, &s.url("/readyz"));
        if code == 503 {
            break v;
        }
        assert!(t0.elapsed() < Duration::from_secs(2), "still ready: {v}");
        std::thread::sleep(Duration::from_millis(10));
    };
    assert_eq!(ready["accepting_jobs"], false, "{ready}");
    assert!(
        ready["reasons"]
            .as_array()
            .unwrap()
            .contains(&serde_json::Value::from("shutting_down")),
        "{ready}"
    );
    let r = post_json(&c, &s.url("/v1/analyses"), &small(3, 6.0));
    assert_eq!(r.headers()["retry-after"], "4");
    let p = expect_problem(r, 503);
    assert_eq!(p["type"], "urn:boomcuf:problem:shutting-down", "{p}");
    let (code, v) = get_json(&c, &s.url(&format!("/v1/analyses/{a}")));
    assert_eq!((code, v["status"].as_str()), (200, Some("running")), "{v}");
    assert!(
        t0.elapsed() < Duration::from_secs(3),
        "the checks took too long"
    );

    let status = s.wait_exit(Duration::from_secs(30));
    assert!(status.success(), "{status:?}");
    // The drain took the grace period (the job could not finish in it), then the listener
    // closed.
    assert!(
        t0.elapsed() >= Duration::from_millis(2500),
        "{:?}",
        t0.elapsed()
    );
    assert!(std::net::TcpStream::connect(s.addr()).is_err());
    let s = dir.start(&["--workers", "1"]);
    let (_, v) = get_json(&c, &s.url(&format!("/v1/analyses/{a}")));
    assert!(v["status"] == "queued" || v["status"] == "running", "{v}");
}

/// A job survives four SIGKILLs of the server in a row, each while it runs, and then
/// finishes exactly once.
#[test]
fn a_job_survives_repeated_sigkill_and_finishes_once() {
    const KILLS: u32 = 4;
    let dir = TestDir::new();
    let c = client();
    let mut logs = String::new();
    let mut id = String::new();
    for round in 0..KILLS {
        let mut s = dir.start(&["--workers", "1"]);
        if round == 0 {
            let (code, v) = submit(&c, &s, &medium(2001));
            assert_eq!(code, 202, "{v}");
            id = v["id"].as_str().unwrap().to_string();
        }
        let v = wait_running(&c, &s, &id);
        assert_eq!(v["attempts"], round + 1, "round {round}: {v}");
        s.kill();
        logs.push_str(&s.log_text());
    }
    let s = dir.start(&["--workers", "1"]);
    let v = wait_status(&c, &s, &id, "succeeded", T);
    assert_eq!(v["attempts"], KILLS + 1, "{v}");
    let (_, result) = get_json(&c, &s.url(&format!("/v1/analyses/{id}/result")));
    assert_eq!(result["spin_points"].as_array().unwrap().len(), 2001);
    let (_, list) = get_json(&c, &s.url("/v1/analyses"));
    assert_eq!(list["items"].as_array().unwrap().len(), 1, "{list}");
    let text = c.get(s.url("/metrics")).send().unwrap().text().unwrap();
    assert!(
        text.contains("\nboomcuf_jobs{status=\"succeeded\"} 1\n"),
        "{text}"
    );
    assert!(
        text.contains("\nboomcuf_solve_duration_seconds_count 1\n"),
        "{text}"
    );
    logs.push_str(&s.log_text());
    let starts = logs.matches("job started").count();
    let successes = logs.matches("job succeeded").count();
    assert_eq!((starts, successes), (KILLS as usize + 1, 1), "{logs}");
}

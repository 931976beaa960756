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
    let (_, a) = submit(&c, &s, &medium(40));
    let a = a["id"].as_str().unwrap().to_string();
    wait_running(&c, &s, &a);
    let status = s.terminate(Duration::from_secs(60));
    assert!(status.success(), "{status:?}");

    let s = dir.start(&["--workers", "1"]);
    let (_, v) = get_json(&c, &s.url(&format!("/v1/analyses/{a}")));
    assert_eq!(v["status"], "succeeded", "{v}");
    assert_eq!(v["attempts"], 1);
}

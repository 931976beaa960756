//! Fairness between clients: a quota on each client's *queued* jobs (429 with Retry-After),
//! the client being the peer address without tokens; `/readyz` reports a full queue.

mod support;

use serde_json::Value;
use std::net::{IpAddr, Ipv4Addr};
use std::time::Duration;
use support::*;

/// A client whose connections come from `ip` (any 127.0.0.0/8 address is the loopback).
fn client_from(ip: Ipv4Addr) -> reqwest::blocking::Client {
    reqwest::blocking::Client::builder()
        .timeout(Duration::from_secs(60))
        .local_address(IpAddr::V4(ip))
        .build()
        .expect("client")
}

/// Defect: one client could fill the whole queue (70 quick submissions: 63 queued, then 503
/// for everybody). Now each client may have `--max-queued-per-client` (default 16) jobs
/// waiting; beyond that it gets 429, while another client is still served.
#[test]
fn one_client_cannot_fill_the_queue() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1", "--retry-after-s", "5"]);
    let greedy = client();
    let (code, first) = submit(&greedy, &s, &long(100));
    assert_eq!(code, 202, "{first}");
    let first = first["id"].as_str().unwrap().to_string();
    wait_running(&greedy, &s, &first);

    let mut accepted = Vec::new();
    let mut refused = Vec::new();
    for tag in 101..171 {
        let r = post_json(&greedy, &s.url("/v1/analyses"), &long(tag));
        match r.status().as_u16() {
            202 => {
                let v: Value = r.json().unwrap();
                accepted.push(v["id"].as_str().unwrap().to_string());
            }
            429 => {
                assert_eq!(r.headers()["retry-after"], "5");
                refused.push(expect_problem(r, 429));
            }
            other => panic!(
                "submission {tag}: unexpected {other}: {}",
                r.text().unwrap()
            ),
        }
    }
    assert_eq!(accepted.len(), 16, "the default quota is 16 queued jobs");
    assert_eq!(refused.len(), 70 - 16);
    let p = &refused[0];
    assert_eq!(p["type"], "urn:boomcuf:problem:quota-exceeded", "{p}");
    let detail = p["detail"].as_str().unwrap();
    assert!(detail.contains("16") && detail.contains("127.0.0.1"), "{p}");
    assert!(detail.contains("--max-queued-per-client"), "{p}");

    // An identical request is still answered with its (queued) job.
    let (code, again) = submit(&greedy, &s, &long(101));
    assert_eq!(
        (code, again["id"].as_str()),
        (202, Some(accepted[0].as_str()))
    );
    // Another client (another address) is served.
    let other = client_from(Ipv4Addr::new(127, 0, 0, 2));
    let (code, v) = submit(&other, &s, &long(200));
    assert_eq!(code, 202, "{v}");
    // A cancelled job frees a slot.
    cancel(&greedy, &s, &accepted[3]);
    let (code, v) = submit(&greedy, &s, &long(171));
    assert_eq!(code, 202, "{v}");

    let text = greedy
        .get(s.url("/metrics"))
        .send()
        .unwrap()
        .text()
        .unwrap();
    assert_eq!(
        metric(&text, "boomcuf_submissions_rejected_quota_total"),
        Some(54.0),
        "{text}"
    );
    assert_eq!(metric(&text, "boomcuf_max_queued_per_client"), Some(16.0));
    // The client is named in the log lines of its requests.
    assert!(s.log_text().contains("addr:127.0.0.2"), "{}", s.log_text());

    // The owner is stored with the job: after a restart the quota still holds.
    let mut s = s;
    s.kill();
    let s = dir.start(&["--workers", "1"]);
    let p = expect_problem(post_json(&greedy, &s.url("/v1/analyses"), &long(172)), 429);
    assert_eq!(p["type"], "urn:boomcuf:problem:quota-exceeded", "{p}");
    let (code, v) = submit(&other, &s, &long(201));
    assert_eq!(code, 202, "{v}");
}

#[test]
fn the_quota_is_configurable() {
    let dir = TestDir::new();
    let env = [("BOOMCUF_MAX_QUEUED_PER_CLIENT", "2")];
    let s = dir.start_env(&["--workers", "1"], &env);
    let c = client();
    let (_, a) = submit(&c, &s, &long(300));
    wait_running(&c, &s, a["id"].as_str().unwrap());
    assert_eq!(submit(&c, &s, &long(301)).0, 202);
    assert_eq!(submit(&c, &s, &long(302)).0, 202);
    let p = expect_problem(post_json(&c, &s.url("/v1/analyses"), &long(303)), 429);
    assert!(p["detail"].as_str().unwrap().contains("2 queued"), "{p}");
    drop(s);
    // The flag wins over the environment; 0 is refused with the allowed range.
    let (status, err) = dir.start_fails(&dir.data(), &["--max-queued-per-client", "0"]);
    assert!(!status.success());
    assert!(err.contains("--max-queued-per-client"), "{err}");
}

/// Defect: with the queue full `/readyz` still said it accepted jobs (200).
#[test]
fn readiness_reports_a_full_queue() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1", "--queue-capacity", "2"]);
    let c = client();
    let (code, ready) = get_json(&c, &s.url("/readyz"));
    assert_eq!(
        (code, ready["status"].as_str()),
        (200, Some("ready")),
        "{ready}"
    );
    let (_, a) = submit(&c, &s, &long(400));
    wait_running(&c, &s, a["id"].as_str().unwrap());
    submit(&c, &s, &long(401));
    submit(&c, &s, &long(402));
    let (code, ready) = get_json(&c, &s.url("/readyz"));
    assert_eq!(code, 503, "{ready}");
    assert_eq!(ready["status"], "not_ready");
    assert_eq!(
        ready["reasons"],
        serde_json::json!(["queue_full"]),
        "{ready}"
    );
    assert_eq!(ready["accepting_jobs"], false);
    assert_eq!(ready["store"], true);
    // Status calls are still answered; a cancellation makes room and it is ready again.
    let (_, list) = get_json(&c, &s.url("/v1/analyses?status=queued"));
    let queued = list["items"][0]["id"].as_str().unwrap().to_string();
    cancel(&c, &s, &queued);
    let (code, ready) = get_json(&c, &s.url("/readyz"));
    assert_eq!(code, 200, "{ready}");
    assert_eq!(ready["reasons"], serde_json::json!([]));
}

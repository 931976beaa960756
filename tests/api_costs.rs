//! Every request costs a bounded, cancellable amount (issue "Reliability"): the defects a
//! hostile tester found, each reproduced against the real server.
//!
//! * a mode-shape mesh at full resolution was accepted (14.5 min of CPU, 44.5 MB): refused;
//! * a client that disconnects left its mode-shape solve running, outside the worker bound and
//!   unseen by `/metrics`: the solve counts as a busy worker and stops when the client leaves;
//! * the largest request the limits took ran 483 s before its first spin point at 6.2 GB, and
//!   `DELETE` took effect only then: the cost model refuses it, and cancellation reaches inside
//!   the basis within one solver step;
//! * lenient parsing, missing content type, physically meaningless values accepted.

mod support;

use serde_json::Value;
use std::time::{Duration, Instant};
use support::*;

const T: Duration = Duration::from_secs(120);

/// A request whose analysis takes a few seconds, most of it before the first spin point
/// (40 modes: a 154-vector basis and its classifier), and whose mode-shape solve too.
/// Heavy in its reduced basis (40 modes on TE 8): a mode-shape solve of it takes about a
/// second, and its basis well over the 0.3 s the cancellation test waits. At TE 6 the block
/// Lanczos made the mode-shape solve about 0.5 s, as long as the impatient client waits, and
/// it finished before the test could see it running.
const BASIS_HEAVY: &str =
    r#"{"model":{"expansion":{"order":8}},"output":{"modes":40},"spin":{"values_rad_s":[0,10]}}"#;

fn metric(c: &reqwest::blocking::Client, s: &Server, name: &str) -> f64 {
    let text = c
        .get(s.url("/metrics"))
        .send()
        .and_then(|r| r.text())
        .unwrap_or_default();
    text.lines()
        .find_map(|l| {
            l.strip_prefix(&format!("{name} "))
                .and_then(|v| v.trim().parse().ok())
        })
        .unwrap_or(f64::NAN)
}

#[test]
fn a_full_resolution_mesh_is_refused_before_any_work() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1"]);
    let c = client();
    let (_, job) = submit(&c, &s, SMALL);
    let id = job["id"].as_str().expect("id").to_string();
    wait_status(&c, &s, &id, "succeeded", T);
    let t0 = Instant::now();
    let r = c
        .get(s.url(&format!(
            "/v1/analyses/{id}/modes/2?stations=1001&points=201"
        )))
        .send()
        .expect("GET");
    let p = expect_problem(r, 422);
    assert_eq!(pointers(&p), ["/query/stations"], "{p}");
    assert!(
        p["errors"][0]["message"]
            .as_str()
            .unwrap_or("")
            .contains("the limit is"),
        "{p}"
    );
    assert!(t0.elapsed() < Duration::from_secs(2), "refused at once");
    assert_eq!(metric(&c, &s, "boomcuf_mode_shape_solves_total"), 0.0);
}

#[test]
fn a_mode_shape_solve_counts_as_a_busy_worker_and_stops_when_its_client_leaves() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1"]);
    let c = client();
    let (_, job) = submit(&c, &s, BASIS_HEAVY);
    let id = job["id"].as_str().expect("id").to_string();
    wait_status(&c, &s, &id, "succeeded", T);
    // A client that gives up after 0.5 s.
    let impatient = reqwest::blocking::Client::builder()
        .timeout(Duration::from_millis(500))
        .build()
        .expect("client");
    let url = s.url(&format!("/v1/analyses/{id}/modes/1?spin=10"));
    let gone = impatient.get(&url).send();
    assert!(
        gone.is_err(),
        "the solve takes longer than the client waits"
    );
    // Right after, the solve holds the worker and shows in /metrics ...
    assert_eq!(metric(&c, &s, "boomcuf_workers_busy"), 1.0);
    assert_eq!(metric(&c, &s, "boomcuf_mode_shape_solves_running"), 1.0);
    // ... and stops within one solver step of the disconnect.
    let t0 = Instant::now();
    while metric(&c, &s, "boomcuf_workers_busy") != 0.0 {
        assert!(
            t0.elapsed() < Duration::from_secs(10),
            "the solve did not stop"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    assert_eq!(
        metric(&c, &s, "boomcuf_mode_shape_solves_cancelled_total"),
        1.0
    );
    assert_eq!(metric(&c, &s, "boomcuf_mode_shape_solves_total"), 0.0);
    // A patient client gets its mesh.
    let (code, set) = get_json(&c, &url);
    assert_eq!(code, 200, "{set}");
    assert_eq!(set["modes"].as_array().map(Vec::len), Some(1));
}

#[test]
fn cancellation_reaches_inside_the_basis_before_the_first_spin_point() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1"]);
    let c = client();
    let (_, job) = submit(&c, &s, BASIS_HEAVY);
    let id = job["id"].as_str().expect("id").to_string();
    wait_for(&c, &s, &id, T, "running", |v| v["status"] == "running");
    std::thread::sleep(Duration::from_millis(300));
    let t0 = Instant::now();
    let (code, v) = cancel(&c, &s, &id);
    assert!(code == 200 || code == 202, "{v}");
    let done = wait_status(&c, &s, &id, "cancelled", Duration::from_secs(10));
    let delay = t0.elapsed();
    assert_eq!(
        done["progress"]["points_done"], 0,
        "stopped before any spin point: {done}"
    );
    assert!(delay < Duration::from_secs(3), "cancelled after {delay:?}");
}

#[test]
fn the_largest_request_of_the_old_limits_is_refused_by_the_cost_model() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1"]);
    let c = client();
    let body = r#"{"model":{"expansion":{"order":10},"elements":{"count":101}},"output":{"modes":60,"mode_shapes":{"spins_rad_s":[0,5,10,15,20]}},"spin":{"from_rad_s":0,"to_rad_s":20,"steps":2001}}"#;
    let t0 = Instant::now();
    let p = expect_problem(post_json(&c, &s.url("/v1/analyses"), body), 422);
    assert!(t0.elapsed() < Duration::from_secs(2));
    let text = p.to_string();
    assert!(
        text.contains("GB of memory") && text.contains("limit"),
        "{p}"
    );
    assert!(
        pointers(&p).contains(&"/model/expansion/order".to_string()),
        "{p}"
    );
}

#[test]
fn the_parser_is_strict() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1"]);
    let c = client();
    let url = s.url("/v1/analyses");
    for (what, body, pointer) in [
        ("trailing garbage", format!("{SMALL} garbage"), "/"),
        ("two objects", format!("{SMALL}{SMALL}"), "/"),
        (
            "an array for spin",
            r#"{"spin":[0,20,21]}"#.to_string(),
            "/spin",
        ),
        (
            "an array for boom",
            r#"{"boom":[1.2]}"#.to_string(),
            "/boom",
        ),
        (
            "nulls in an array for spin",
            r#"{"spin":[null,null]}"#.to_string(),
            "/spin",
        ),
    ] {
        let p = expect_problem(post_json(&c, &url, &body), 400);
        assert_eq!(pointers(&p), [pointer], "{what}: {p}");
    }
    let r = c.post(&url).body(SMALL).send().expect("POST");
    let p = expect_problem(r, 415);
    assert!(
        p["detail"]
            .as_str()
            .unwrap_or("")
            .contains("no Content-Type"),
        "{p}"
    );
}

#[test]
fn physically_meaningless_values_are_refused_with_their_field_and_range() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1"]);
    let c = client();
    let url = s.url("/v1/analyses");
    for (body, pointer, words) in [
        (
            r#"{"material":{"poisson_ratio":0.4999999999}}"#,
            "/material/poisson_ratio",
            "allowed [-0.999, 0.4999]",
        ),
        (
            r#"{"boom":{"length_m":1e-300}}"#,
            "/boom/length_m",
            "allowed [0.001, 1000.0] m",
        ),
        (
            r#"{"boom":{"length_m":999.9}}"#,
            "/model/elements/count",
            "elements or more",
        ),
        (
            r#"{"boom":{"section":{"kind":"open_arc","radius_m":0.0133,"angle_rad":1e-12,"thickness_m":1e-4}}}"#,
            "/boom/section/angle_rad",
            "allowed [0.001",
        ),
        (
            r#"{"boom":{"section":{"kind":"open_arc","radius_m":0.0133,"angle_rad":1.85,"thickness_m":1e-30}}}"#,
            "/boom/section/thickness_m",
            "allowed [1e-7, 1.0] m",
        ),
        (
            r#"{"material":{"density_kg_m3":1e308}}"#,
            "/material/density_kg_m3",
            "1e308 is out of range",
        ),
        (
            r#"{"spin":{"values_rad_s":[9000]}}"#,
            "/spin",
            "centrifugal strain",
        ),
        (
            r#"{"model":{"expansion":{"order":4294967296}}}"#,
            "/model/expansion/order",
            "allowed 1..=10",
        ),
    ] {
        let p = expect_problem(post_json(&c, &url, body), 422);
        let hit: Vec<&Value> = p["errors"]
            .as_array()
            .map(|a| a.iter().filter(|e| e["pointer"] == pointer).collect())
            .unwrap_or_default();
        assert!(!hit.is_empty(), "{body}: no problem at {pointer}: {p}");
        let message = hit[0]["message"].as_str().unwrap_or("");
        assert!(
            message.contains(words),
            "{body}: `{message}` lacks `{words}`"
        );
        assert!(message.len() < 400, "a short message: {message}");
    }
}

#[test]
fn a_job_over_its_time_limit_stops_and_fails_naming_the_limit() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1", "--job-time-limit-s", "0.5"]);
    let c = client();
    let (_, job) = submit(&c, &s, BASIS_HEAVY);
    let id = job["id"].as_str().expect("id").to_string();
    let t0 = Instant::now();
    let done = wait_status(&c, &s, &id, "failed", T);
    assert!(
        t0.elapsed() < Duration::from_secs(5),
        "stopped {:?} after submission",
        t0.elapsed()
    );
    assert_eq!(done["error"]["kind"], "time-limit", "{done}");
    let message = done["error"]["message"].as_str().unwrap_or("");
    assert!(message.contains("--job-time-limit-s"), "{done}");
    assert_eq!(metric(&c, &s, "boomcuf_runs_timed_out_total"), 1.0);
    assert_eq!(metric(&c, &s, "boomcuf_workers_busy"), 0.0);
}

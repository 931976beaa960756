//! End-to-end tests of the job API against the real server (ephemeral port, temporary data
//! directory, real HTTP client).

mod support;

use serde_json::Value;
use std::io::{BufRead, BufReader};
use std::time::{Duration, Instant};
use support::*;

const T: Duration = Duration::from_secs(60);

#[test]
fn lifecycle_on_a_small_model() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1"]);
    let c = client();

    let (code, health) = get_json(&c, &s.url("/healthz"));
    assert_eq!((code, health["status"].as_str()), (200, Some("ok")));
    let (code, ready) = get_json(&c, &s.url("/readyz"));
    assert_eq!(code, 200, "{ready}");
    assert_eq!(ready["status"], "ready");
    assert_eq!(ready["workers_alive"], 1);

    // Submit: 202, Location, the request id echoed.
    let r = c
        .post(s.url("/v1/analyses"))
        .header("content-type", "application/json")
        .header("x-request-id", "test-lifecycle-1")
        .body(SMALL)
        .send()
        .unwrap();
    assert_eq!(r.status().as_u16(), 202);
    assert_eq!(r.headers()["x-request-id"], "test-lifecycle-1");
    let location = r.headers()["location"].to_str().unwrap().to_string();
    let job: Value = r.json().unwrap();
    let id = job["id"].as_str().unwrap().to_string();
    assert_eq!(location, format!("/v1/analyses/{id}"));
    assert!(job["status"] == "queued" || job["status"] == "running");
    assert_eq!(job["progress"]["points_total"], 5);
    assert!(job["created_at"].as_str().unwrap().ends_with('Z'));

    // Poll to the end.
    let done = wait_status(&c, &s, &id, "succeeded", T);
    assert_eq!(done["progress"]["points_done"], 5);
    assert_eq!(done["progress"]["fraction"], 1.0);
    assert_eq!(done["attempts"], 1);
    assert!(done["finished_at"].is_string() && done["started_at"].is_string());
    assert!(done["solve_seconds"].as_f64().unwrap() > 0.0);
    assert_eq!(done["links"]["result"], format!("/v1/analyses/{id}/result"));

    // Result: the CLI's format.
    let (code, result) = get_json(&c, &s.url(&format!("/v1/analyses/{id}/result")));
    assert_eq!(code, 200);
    assert!(result["solver_version"]
        .as_str()
        .unwrap()
        .starts_with("boomcuf "));
    assert_eq!(result["solver_version"], done["solver_version"]);
    assert_eq!(result["model"]["dofs"], 108);
    let points = result["spin_points"].as_array().unwrap();
    let spins: Vec<f64> = points
        .iter()
        .map(|p| p["spin_rad_s"].as_f64().unwrap())
        .collect();
    assert_eq!(spins, [0.0, 2.5, 5.0, 7.5, 10.0]);
    for p in points {
        let f: Vec<f64> = p["modes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| m["frequency_hz"].as_f64().unwrap())
            .collect();
        assert_eq!(f.len(), 3);
        assert!(f[0] > 0.0 && f.windows(2).all(|w| w[0] <= w[1]), "{f:?}");
    }

    // Input: the validated request with every default, which reproduces the job.
    let (code, input) = get_json(&c, &s.url(&format!("/v1/analyses/{id}/input")));
    assert_eq!(code, 200);
    assert_eq!(input["model"]["elements"]["kind"], "B4");
    assert_eq!(input["output"]["modes"], 3);

    // The identical request, spelled differently: the same job, finished, result embedded.
    let respelled = r#"{ "output": {"modes": 3},
        "spin": {"steps": 5, "to_rad_s": 10.0, "from_rad_s": 0.0},
        "model": {"elements": {"count": 4, "kind": "B4"}, "expansion": {"order": 1}},
        "boom": {"section": {"height_m": 5e-3, "width_m": 0.01, "kind": "rectangle"}, "length_m": 1}}"#;
    let r = post_json(&c, &s.url("/v1/analyses"), respelled);
    assert_eq!(r.status().as_u16(), 200);
    assert_eq!(r.headers()["location"].to_str().unwrap(), location);
    let again: Value = r.json().unwrap();
    assert_eq!(again["id"], id.as_str());
    assert_eq!(again["result"]["spin_points"], result["spin_points"]);

    // Listed; events of a finished job: one final status event.
    let (_, list) = get_json(&c, &s.url("/v1/analyses"));
    assert_eq!(list["items"].as_array().unwrap().len(), 1);
    assert_eq!(list["items"][0]["id"], id.as_str());
    let events = read_events(&c, &s.url(&format!("/v1/analyses/{id}/events")));
    assert_eq!(events.len(), 1, "{events:?}");
    assert_eq!(events[0].0, "status");
    assert_eq!(events[0].1["status"], "succeeded");

    // Metrics.
    let text = c.get(s.url("/metrics")).send().unwrap().text().unwrap();
    for line in [
        "boomcuf_jobs{status=\"succeeded\"} 1",
        "boomcuf_jobs_submitted_total 1",
        "boomcuf_jobs_reused_total 1",
        "boomcuf_solve_duration_seconds_count 1",
        "boomcuf_queue_depth 0",
        "boomcuf_workers 1",
    ] {
        assert!(
            text.lines().any(|l| l == line),
            "missing `{line}` in\n{text}"
        );
    }

    // Unknown jobs: 404 problems.
    expect_problem(
        c.get(s.url("/v1/analyses/0000000000000000"))
            .send()
            .unwrap(),
        404,
    );
    expect_problem(
        c.get(s.url("/v1/analyses/nope/result")).send().unwrap(),
        404,
    );
    // The request id is in the log.
    assert!(s.log_text().contains("test-lifecycle-1"));
}

/// Reads a server-sent event stream to its end: (event, data) pairs.
fn read_events(c: &reqwest::blocking::Client, url: &str) -> Vec<(String, Value)> {
    let r = c.get(url).send().unwrap();
    assert_eq!(r.status().as_u16(), 200);
    assert!(r.headers()["content-type"]
        .to_str()
        .unwrap()
        .starts_with("text/event-stream"));
    let mut out = Vec::new();
    let mut event = String::new();
    for line in BufReader::new(r).lines() {
        let line = line.unwrap();
        if let Some(e) = line.strip_prefix("event: ") {
            event = e.to_string();
        } else if let Some(d) = line.strip_prefix("data: ") {
            out.push((event.clone(), serde_json::from_str(d).unwrap()));
        }
    }
    out
}

#[test]
fn prefer_wait_returns_the_result() {
    let dir = TestDir::new();
    let s = dir.start(&[]);
    let c = client();
    let r = c
        .post(s.url("/v1/analyses"))
        .header("content-type", "application/json")
        .header("prefer", "wait=30")
        .body(small(4, 8.0))
        .send()
        .unwrap();
    assert_eq!(r.status().as_u16(), 200);
    assert_eq!(r.headers()["preference-applied"], "wait=30");
    let v: Value = r.json().unwrap();
    assert_eq!(v["status"], "succeeded");
    assert_eq!(v["result"]["spin_points"].as_array().unwrap().len(), 4);
}

#[test]
fn events_stream_progress_then_the_final_status() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1"]);
    let c = client();
    let (code, job) = submit(&c, &s, &medium(60));
    assert_eq!(code, 202);
    let id = job["id"].as_str().unwrap();
    let events = read_events(&c, &s.url(&format!("/v1/analyses/{id}/events")));
    let (first, last) = (&events[0], &events[events.len() - 1]);
    assert_eq!(first.0, "status");
    assert!(first.1["status"] == "queued" || first.1["status"] == "running");
    assert_eq!(last.0, "status");
    assert_eq!(last.1["status"], "succeeded");
    let progress: Vec<u64> = events
        .iter()
        .filter(|(e, _)| e == "progress")
        .map(|(_, d)| d["points_done"].as_u64().unwrap())
        .collect();
    assert!(
        progress.len() >= 2,
        "expected progress events (make the job longer?): {events:?}"
    );
    assert!(progress.windows(2).all(|w| w[0] <= w[1]), "{progress:?}");
    assert!(*progress.last().unwrap() <= 60);
}

#[test]
fn cancel_stops_a_running_sweep_and_removes_a_queued_job() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1"]);
    let c = client();
    let (_, a) = submit(&c, &s, &long(20));
    let a = a["id"].as_str().unwrap().to_string();
    wait_running(&c, &s, &a);
    let (code, b) = submit(&c, &s, &small(3, 1.0));
    assert_eq!(code, 202);
    let b = b["id"].as_str().unwrap().to_string();
    assert_eq!(b.len(), 16);

    // Queued: cancelled at once.
    let (code, v) = cancel(&c, &s, &b);
    assert_eq!(
        (code, v["status"].as_str()),
        (200, Some("cancelled")),
        "{v}"
    );
    // Running: stops at the next spin point.
    let t0 = Instant::now();
    let (code, v) = cancel(&c, &s, &a);
    assert!(code == 200 || code == 202, "{code} {v}");
    let v = wait_status(&c, &s, &a, "cancelled", T);
    assert!(t0.elapsed() < Duration::from_secs(30));
    let done = v["progress"]["points_done"].as_u64().unwrap();
    assert!((1..2001).contains(&done), "{v}");
    // Its finished spin points are kept as a partial result, marked as such; the queued job
    // that never ran has none (409).
    let (code, partial) = get_json(&c, &s.url(&format!("/v1/analyses/{a}/result")));
    assert_eq!(code, 200, "{partial}");
    assert_eq!(partial["partial"]["points_done"].as_u64(), Some(done));
    assert_eq!(partial["partial"]["points_total"].as_u64(), Some(2001));
    assert_eq!(
        partial["spin_points"].as_array().map(Vec::len),
        Some(done as usize)
    );
    assert!(!partial["branches"].as_array().expect("branches").is_empty());
    assert!(
        partial["notes"][0]
            .as_str()
            .is_some_and(|n| n.starts_with("partial result")),
        "{}",
        partial["notes"]
    );
    expect_problem(
        c.get(s.url(&format!("/v1/analyses/{b}/result")))
            .send()
            .unwrap(),
        409,
    );
    // The partial result is drawn, and its caption says so; the job without one: 409.
    let r = c
        .get(s.url(&format!("/v1/analyses/{a}/campbell.svg")))
        .send()
        .unwrap();
    assert_eq!(r.status().as_u16(), 200);
    let svg = r.text().unwrap();
    let said = format!("partial: cancelled after {done} of 2001 spin points");
    assert!(svg.contains(&said), "{}", &svg[..svg.len().min(2000)]);
    expect_problem(
        c.get(s.url(&format!("/v1/analyses/{b}/campbell.svg")))
            .send()
            .unwrap(),
        409,
    );
    // A second DELETE removes the cancelled job (204, then 404); unknown: 404.
    let r = c
        .delete(s.url(&format!("/v1/analyses/{a}")))
        .send()
        .unwrap();
    assert_eq!(r.status().as_u16(), 204);
    expect_problem(
        c.get(s.url(&format!("/v1/analyses/{a}"))).send().unwrap(),
        404,
    );
    expect_problem(
        c.delete(s.url("/v1/analyses/ffffffffffffffff"))
            .send()
            .unwrap(),
        404,
    );
    // The worker is free again: a new job runs.
    let (_, d) = submit(&c, &s, &small(3, 2.0));
    wait_status(&c, &s, d["id"].as_str().unwrap(), "succeeded", T);
    // A cancelled request is computed anew when submitted again.
    let (code, b2) = submit(&c, &s, &small(3, 1.0));
    assert!(code == 200 || code == 202);
    assert_ne!(b2["id"].as_str().unwrap(), b);
}

#[test]
fn a_full_queue_answers_503_with_retry_after() {
    let dir = TestDir::new();
    let s = dir.start(&[
        "--workers",
        "1",
        "--queue-capacity",
        "1",
        "--retry-after-s",
        "7",
    ]);
    let c = client();
    let (_, a) = submit(&c, &s, &long(21));
    let a = a["id"].as_str().unwrap().to_string();
    wait_running(&c, &s, &a);
    let (code, b) = submit(&c, &s, &long(22));
    assert_eq!(code, 202);
    let b = b["id"].as_str().unwrap().to_string();

    let r = post_json(&c, &s.url("/v1/analyses"), &long(23));
    assert_eq!(r.headers()["retry-after"], "7");
    let p = expect_problem(r, 503);
    assert_eq!(p["type"], "urn:boomcuf:problem:queue-full");
    // An identical request is still answered with its job.
    let (code, again) = submit(&c, &s, &long(22));
    assert_eq!((code, again["id"].as_str()), (202, Some(b.as_str())));
    let text = c.get(s.url("/metrics")).send().unwrap().text().unwrap();
    assert!(text.contains("\nboomcuf_queue_depth 1\n"), "{text}");
    assert!(text.contains("\nboomcuf_workers_busy 1\n"), "{text}");
    assert!(text.contains("\nboomcuf_submissions_rejected_full_total 1\n"));
    assert!(text.contains("\nboomcuf_jobs{status=\"running\"} 1\n"));
    cancel(&c, &s, &b);
    cancel(&c, &s, &a);
    wait_status(&c, &s, &a, "cancelled", T);
}

#[test]
fn status_calls_are_prompt_while_every_worker_is_busy() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "2"]);
    let c = client();
    let ids: Vec<String> = (30..32)
        .map(|t| {
            submit(&c, &s, &long(t)).1["id"]
                .as_str()
                .unwrap()
                .to_string()
        })
        .collect();
    for id in &ids {
        wait_running(&c, &s, id);
    }
    let mut slowest = Duration::ZERO;
    for i in 0..30 {
        let path = match i % 3 {
            0 => format!("/v1/analyses/{}", ids[i % 2]),
            1 => "/v1/analyses?status=running".to_string(),
            _ => "/readyz".to_string(),
        };
        let t0 = Instant::now();
        let r = c.get(s.url(&path)).send().unwrap();
        assert_eq!(r.status().as_u16(), 200, "{path}");
        let _ = r.bytes().unwrap();
        slowest = slowest.max(t0.elapsed());
    }
    assert!(
        slowest < Duration::from_secs(1),
        "slowest status call {slowest:?}"
    );
    let (_, v) = get_json(&c, &s.url(&format!("/v1/analyses/{}", ids[0])));
    assert_eq!(v["status"], "running", "{v}");
    for id in &ids {
        cancel(&c, &s, id);
    }
}

#[test]
fn list_filters_and_paginates_newest_first() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1"]);
    let c = client();
    let ids: Vec<String> = (1..=5)
        .map(|k| {
            let (code, v) = submit(&c, &s, &small(2, k as f64));
            assert_eq!(code, 202);
            v["id"].as_str().unwrap().to_string()
        })
        .collect();
    for id in &ids {
        wait_status(&c, &s, id, "succeeded", T);
    }
    let mut seen = Vec::new();
    let mut url = s.url("/v1/analyses?limit=2&status=succeeded");
    loop {
        let (code, page) = get_json(&c, &url);
        assert_eq!(code, 200, "{page}");
        let items = page["items"].as_array().unwrap();
        assert!(items.len() <= 2);
        seen.extend(items.iter().map(|j| j["id"].as_str().unwrap().to_string()));
        match page["next"].as_str() {
            Some(next) => {
                assert!(page["next_cursor"].is_string());
                url = s.url(next);
            }
            None => break,
        }
    }
    let newest_first: Vec<String> = ids.iter().rev().cloned().collect();
    assert_eq!(seen, newest_first);
    let (_, none) = get_json(&c, &s.url("/v1/analyses?status=failed,cancelled"));
    assert_eq!(none["items"].as_array().unwrap().len(), 0);
    assert!(none.get("next_cursor").is_none());
    for (query, name) in [
        ("status=done", "status"),
        ("limit=0", "limit"),
        ("limit=abc", "limit"),
        ("cursor=xyz", "cursor"),
        ("colour=red", "colour"),
    ] {
        let r = c
            .get(s.url(&format!("/v1/analyses?{query}")))
            .send()
            .unwrap();
        let p = expect_problem(r, 400);
        assert_eq!(pointers(&p), [format!("/query/{name}")], "{query}: {p}");
    }
}

#[test]
fn presets_docs_cors_and_body_limit() {
    let dir = TestDir::new();
    let s = dir.start(&[
        "--workers",
        "1",
        "--cors-origins",
        "https://dash.example.org",
        "--max-body-bytes",
        "4096",
    ]);
    let c = client();
    let (code, list) = get_json(&c, &s.url("/v1/presets"));
    assert_eq!(code, 200);
    assert_eq!(list[0]["name"], "paper");
    let (code, paper) = get_json(&c, &s.url("/v1/presets/paper"));
    assert_eq!(code, 200);
    // The same request the command line prints.
    let cli = std::process::Command::new(env!("CARGO_BIN_EXE_boomcuf"))
        .args(["preset", "paper"])
        .output()
        .unwrap();
    let cli: Value = serde_json::from_slice(&cli.stdout).unwrap();
    assert_eq!(paper, cli);
    expect_problem(c.get(s.url("/v1/presets/nope")).send().unwrap(), 404);

    // The preset is accepted as it is.
    let (code, job) = submit(&c, &s, &paper.to_string());
    assert_eq!(code, 202, "{job}");
    assert_eq!(job["progress"]["points_total"], 21);
    cancel(&c, &s, job["id"].as_str().unwrap());

    // Offline documentation UI and the OpenAPI document.
    let r = c.get(s.url("/docs/")).send().unwrap();
    assert_eq!(r.status().as_u16(), 200);
    assert!(r.text().unwrap().to_lowercase().contains("swagger"));
    let r = c.get(s.url("/docs/swagger-ui-bundle.js")).send().unwrap();
    assert_eq!(r.status().as_u16(), 200);
    assert!(r.bytes().unwrap().len() > 100_000);
    let (code, served) = get_json(&c, &s.url("/openapi.json"));
    assert_eq!(code, 200);
    let committed: Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/openapi/openapi.json"))
            .unwrap(),
    )
    .unwrap();
    assert_eq!(
        served, committed,
        "the served document differs from openapi/openapi.json"
    );

    // CORS: the configured origin is allowed, others are not.
    let r = c
        .request(reqwest::Method::OPTIONS, s.url("/v1/analyses"))
        .header("origin", "https://dash.example.org")
        .header("access-control-request-method", "POST")
        .header("access-control-request-headers", "content-type,prefer")
        .send()
        .unwrap();
    assert!(r.status().is_success());
    assert_eq!(
        r.headers()["access-control-allow-origin"],
        "https://dash.example.org"
    );
    let r = c
        .get(s.url("/healthz"))
        .header("origin", "https://elsewhere.example.com")
        .send()
        .unwrap();
    assert!(r.headers().get("access-control-allow-origin").is_none());
    let r = c
        .get(s.url("/healthz"))
        .header("origin", "https://dash.example.org")
        .send()
        .unwrap();
    assert_eq!(
        r.headers()["access-control-allow-origin"],
        "https://dash.example.org"
    );
    let exposed = r.headers()["access-control-expose-headers"]
        .to_str()
        .unwrap()
        .to_lowercase();
    assert!(exposed.contains("location") && exposed.contains("x-request-id"));

    // Body limit: 413 as a problem.
    let big = format!(
        r#"{{"spin":{{"values_rad_s":[{}]}}}}"#,
        (0..1500)
            .map(|i| i.to_string())
            .collect::<Vec<_>>()
            .join(",")
    );
    assert!(big.len() > 4096);
    let p = expect_problem(post_json(&c, &s.url("/v1/analyses"), &big), 413);
    assert!(p["detail"].as_str().unwrap().contains("4096"));
    // Unknown routes and methods: problems too.
    expect_problem(c.get(s.url("/v2/nothing")).send().unwrap(), 404);
    expect_problem(c.put(s.url("/v1/analyses")).send().unwrap(), 405);
}

/// Mode-shape meshes. Needs `analysis::mode_shapes_at`, implemented by the solver branch:
/// until that is merged this test fails with a 422 (the stub returns an error).
#[test]
fn mode_shape_of_mode_k_at_a_spin_rate_of_the_sweep() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1"]);
    let c = client();
    let (_, job) = submit(&c, &s, SMALL);
    let id = job["id"].as_str().unwrap().to_string();
    wait_status(&c, &s, &id, "succeeded", T);
    let base = s.url(&format!("/v1/analyses/{id}/modes"));

    // Parameter errors come first and need no solve.
    let p = expect_problem(c.get(format!("{base}/9")).send().unwrap(), 404);
    assert_eq!(pointers(&p), ["/path/k"]);
    let p = expect_problem(c.get(format!("{base}/1?spin=abc")).send().unwrap(), 400);
    assert_eq!(pointers(&p), ["/query/spin"]);
    let p = expect_problem(c.get(format!("{base}/1?stations=1")).send().unwrap(), 400);
    assert_eq!(pointers(&p), ["/query/stations"]);

    // 7 rad/s is nearest to the sweep point 7.5.
    let r = c
        .get(format!("{base}/2?spin=7&stations=11&points=5"))
        .send()
        .unwrap();
    let code = r.status().as_u16();
    let v: Value = r.json().unwrap();
    assert_eq!(code, 200, "{v}");
    assert_eq!(v["spin_rad_s"], 7.5);
    let modes = v["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 1);
    assert_eq!(modes[0]["index"], 2);
    let n = v["mesh"]["boom_points_m"].as_array().unwrap().len();
    assert_eq!(n, 11 * 5);
    assert_eq!(modes[0]["boom_re"].as_array().unwrap().len(), n);
    assert!(!v["mesh"]["boom_quads"].as_array().unwrap().is_empty());
    let (_, result) = get_json(&c, &s.url(&format!("/v1/analyses/{id}/result")));
    let f = result["spin_points"][3]["modes"][1]["frequency_hz"]
        .as_f64()
        .unwrap();
    let g = modes[0]["frequency_hz"].as_f64().unwrap();
    assert!((f / g - 1.0).abs() < 1e-6, "{f} vs {g}");
    // Second call: the cached mesh, the same answer.
    let (code, again) = get_json(&c, &format!("{base}/2?spin=7&stations=11&points=5"));
    assert_eq!(code, 200);
    assert_eq!(again, v);
}

#[test]
fn mode_shapes_of_an_unfinished_job_are_a_conflict() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1"]);
    let c = client();
    let (_, job) = submit(&c, &s, &long(40));
    let id = job["id"].as_str().unwrap().to_string();
    let p = expect_problem(
        c.get(s.url(&format!("/v1/analyses/{id}/modes/1")))
            .send()
            .unwrap(),
        409,
    );
    assert_eq!(p["type"], "urn:boomcuf:problem:not-finished");
    let r = c
        .get(s.url(&format!("/v1/analyses/{id}/result")))
        .send()
        .unwrap();
    assert!(r.headers().get("retry-after").is_some());
    expect_problem(r, 409);
    cancel(&c, &s, &id);
}

//! End-to-end tests of naming and tidying jobs against the real server (SQLite store): the
//! job `label` (submit, status, list, filter, its checks), `DELETE` of a finished job (its
//! result and mode shapes go, every path 404 afterwards; a study's point stays), the
//! retention (`--retain-days`, fractional days) and the identity of spellings of one request.

mod support;

use serde_json::{json, Value};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};
use support::*;

const T: Duration = Duration::from_secs(60);

/// `SMALL` with a `label` beside the request.
fn labelled(request: &str, label: &str) -> String {
    let mut v: Value = serde_json::from_str(request).unwrap();
    v["label"] = json!(label);
    v.to_string()
}

fn list(c: &reqwest::blocking::Client, s: &Server, query: &str) -> Value {
    let (code, v) = get_json(c, &s.url(&format!("/v1/analyses?{query}")));
    assert_eq!(code, 200, "{query}: {v}");
    v
}

fn ids(page: &Value) -> Vec<String> {
    page["items"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j["id"].as_str().unwrap().to_string())
        .collect()
}

fn code_of(c: &reqwest::blocking::Client, url: &str) -> u16 {
    c.get(url).send().unwrap().status().as_u16()
}

#[test]
fn labels_are_stored_listed_filtered_and_checked() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1"]);
    let c = client();

    let (code, a) = submit(&c, &s, &labelled(SMALL, "run A — Ω sweep"));
    assert_eq!(code, 202, "{a}");
    assert_eq!(a["label"], "run A — Ω sweep");
    let (_, b) = submit(&c, &s, &labelled(&small(5, 11.0), "run B"));
    let (_, a2) = submit(&c, &s, &labelled(&small(5, 12.0), "run A — Ω sweep"));
    let (_, none) = submit(&c, &s, &small(5, 13.0));
    assert!(none["label"].is_null(), "{none}");
    let id = |v: &Value| v["id"].as_str().unwrap().to_string();
    for j in [&a, &b, &a2, &none] {
        wait_status(&c, &s, &id(j), "succeeded", T);
    }
    let (_, status) = get_json(&c, &s.url(&format!("/v1/analyses/{}", id(&b))));
    assert_eq!(status["label"], "run B");

    // Exact match, newest first; the `next` link keeps the filter.
    let q = "label=run%20A%20%E2%80%94%20%CE%A9%20sweep";
    assert_eq!(ids(&list(&c, &s, q)), [id(&a2), id(&a)]);
    let first = list(&c, &s, &format!("{q}&limit=1"));
    assert_eq!(ids(&first), [id(&a2)]);
    let next = first["next"].as_str().unwrap().to_string();
    assert!(next.contains("label=run+A"), "{next}");
    let (_, second) = get_json(&c, &s.url(&next));
    assert_eq!(ids(&second), [id(&a)]);
    assert!(second["next"].is_null());
    assert!(
        ids(&list(&c, &s, "label=run")).is_empty(),
        "no prefix match"
    );
    assert!(
        ids(&list(&c, &s, "label=run%20b")).is_empty(),
        "case counts"
    );
    let with_status = list(&c, &s, "label=run%20B&status=succeeded");
    assert_eq!(ids(&with_status), [id(&b)]);
    assert_eq!(list(&c, &s, "")["items"].as_array().unwrap().len(), 4);

    // The label is no part of the identity: the same request again, another label, the same
    // job with its first label; the input has no label.
    let (code, again) = submit(&c, &s, &labelled(SMALL, "another name"));
    assert_eq!((code, id(&again)), (200, id(&a)));
    assert_eq!(again["label"], "run A — Ω sweep");
    let (code, again) = submit(&c, &s, SMALL);
    assert_eq!((code, id(&again)), (200, id(&a)));
    let (_, input) = get_json(&c, &s.url(&format!("/v1/analyses/{}/input", id(&a))));
    assert!(input.get("label").is_none(), "{input}");

    // Checks: the range (422, with the request's own range errors), the type (400).
    let url = s.url("/v1/analyses");
    let p = expect_problem(post_json(&c, &url, &labelled(SMALL, &"x".repeat(201))), 422);
    assert_eq!(pointers(&p), ["/label"]);
    let message = p["errors"][0]["message"].as_str().unwrap();
    assert!(
        message.contains("201 characters") && message.contains("1 to 200 characters"),
        "{message}"
    );
    let p = expect_problem(post_json(&c, &url, &labelled(SMALL, "tab\there")), 422);
    assert!(p["errors"][0]["message"]
        .as_str()
        .unwrap()
        .contains("U+0009 at character 4"));
    expect_problem(post_json(&c, &url, &labelled(SMALL, "")), 422);
    let bad_length = labelled(&SMALL.replace("\"length_m\":1.0", "\"length_m\":-1"), "");
    let p = expect_problem(post_json(&c, &url, &bad_length), 422);
    assert_eq!(pointers(&p), ["/label", "/boom/length_m"]);
    let mut not_text: Value = serde_json::from_str(SMALL).unwrap();
    not_text["label"] = json!(7);
    let p = expect_problem(post_json(&c, &url, &not_text.to_string()), 400);
    assert_eq!(pointers(&p), ["/label"]);
    // A nested `label` is an unknown field of the request, as before.
    let nested = SMALL.replace("\"output\":{", "\"output\":{\"label\":\"x\",");
    let p = expect_problem(post_json(&c, &url, &nested), 400);
    assert_eq!(pointers(&p), ["/output/label"]);
    // The filter is checked as a submission is.
    let r = c.get(s.url("/v1/analyses?label=a%07b")).send().unwrap();
    let p = expect_problem(r, 400);
    assert_eq!(pointers(&p), ["/query/label"]);
    let r = c.get(s.url("/v1/analyses?label=")).send().unwrap();
    expect_problem(r, 400);
}

#[test]
fn delete_removes_a_finished_job_and_cancels_a_running_one() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1"]);
    let c = client();
    let (_, job) = submit(&c, &s, SMALL);
    let id = job["id"].as_str().unwrap().to_string();
    wait_status(&c, &s, &id, "succeeded", T);
    let modes = s.url(&format!("/v1/analyses/{id}/modes/1?stations=5&points=3"));
    assert_eq!(code_of(&c, &modes), 200);

    let r = c
        .delete(s.url(&format!("/v1/analyses/{id}")))
        .send()
        .unwrap();
    assert_eq!(r.status().as_u16(), 204);
    assert!(r.text().unwrap().is_empty());
    for path in [
        "",
        "/result",
        "/input",
        "/modes/1",
        "/events",
        "/campbell.svg",
    ] {
        let url = s.url(&format!("/v1/analyses/{id}{path}"));
        assert_eq!(code_of(&c, &url), 404, "{path}");
    }
    let r = c
        .delete(s.url(&format!("/v1/analyses/{id}")))
        .send()
        .unwrap();
    expect_problem(r, 404);
    assert!(!ids(&list(&c, &s, "")).contains(&id));
    // The same request again is computed anew.
    let (code, fresh) = submit(&c, &s, SMALL);
    assert_eq!(code, 202, "{fresh}");
    assert_ne!(fresh["id"], id.as_str());
    let fresh_id = fresh["id"].as_str().unwrap().to_string();
    wait_status(&c, &s, &fresh_id, "succeeded", T);

    // Queued or running: DELETE cancels as before (the job stays, cancelled); once more
    // removes it.
    let (_, running) = submit(&c, &s, &long(1));
    let rid = running["id"].as_str().unwrap().to_string();
    wait_running(&c, &s, &rid);
    let (code, cancelled) = cancel(&c, &s, &rid);
    assert!(code == 200 || code == 202, "{code} {cancelled}");
    wait_status(&c, &s, &rid, "cancelled", T);
    let r = c
        .delete(s.url(&format!("/v1/analyses/{rid}")))
        .send()
        .unwrap();
    assert_eq!(r.status().as_u16(), 204);
    assert_eq!(code_of(&c, &s.url(&format!("/v1/analyses/{rid}"))), 404);

    // A study's point stays: 409 naming the study.
    let study = json!({
        "base": serde_json::from_str::<Value>(&small(3, 7.0)).unwrap(),
        "parameters": [{"name": "length_m", "pointer": "/boom/length_m"}],
        "points": [[1.0]],
        "outputs": {"frequencies_at_spin_rad_s": [0.0], "modes": 2}
    });
    let r = post_json(&c, &s.url("/v1/studies"), &study.to_string());
    assert_eq!(r.status().as_u16(), 201);
    let sid = r.json::<Value>().unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string();
    let (_, table) = get_json(&c, &s.url(&format!("/v1/studies/{sid}/table")));
    let pid = table["rows"][0]["job_id"].as_str().unwrap().to_string();
    wait_status(&c, &s, &pid, "succeeded", T);
    let r = c
        .delete(s.url(&format!("/v1/analyses/{pid}")))
        .send()
        .unwrap();
    let p = expect_problem(r, 409);
    assert!(p["detail"].as_str().unwrap().contains(&sid), "{p}");
    assert_eq!(
        code_of(&c, &s.url(&format!("/v1/studies/{sid}/table"))),
        200
    );

    let metrics = c.get(s.url("/metrics")).send().unwrap().text().unwrap();
    assert_eq!(
        metric(&metrics, "boomcuf_jobs_removed_deleted_total"),
        Some(2.0)
    );

    // In the file: no row of the removed jobs, no mode shape of theirs.
    let mut s = s;
    s.terminate(T);
    let db = rusqlite::Connection::open(dir.data().join("boomcuf.sqlite3")).unwrap();
    let count = |sql: &str| -> i64 { db.query_row(sql, [], |r| r.get(0)).unwrap() };
    assert_eq!(
        count(&format!(
            "SELECT COUNT(*) FROM jobs WHERE id IN ('{id}','{rid}')"
        )),
        0
    );
    assert_eq!(count("SELECT COUNT(*) FROM mode_shapes"), 0);
    assert_eq!(count("SELECT COUNT(*) FROM jobs"), 2);
}

/// Seconds since the epoch of an RFC 3339 UTC time as the store writes it
/// (`2026-12-24T12:34:56.789Z`).
fn epoch_s(t: &str) -> f64 {
    let num = |a: usize, b: usize| t[a..b].parse::<i64>().unwrap();
    let (y, m, d) = (num(0, 4), num(5, 7), num(8, 10));
    // Days from the civil date (Howard Hinnant's algorithm).
    let y = if m <= 2 { y - 1 } else { y };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let mp = (m + 9) % 12;
    let doy = (153 * mp + 2) / 5 + d - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    let days = era * 146_097 + doe - 719_468;
    let secs: f64 = t[17..t.len() - 1].parse().unwrap();
    (days * 86_400 + num(11, 13) * 3600 + num(14, 16) * 60) as f64 + secs
}

#[test]
fn retention_removes_finished_jobs_once_older_than_retain_days() {
    // 0.00005 days = 4.32 s.
    let retain_s = 0.00005 * 86_400.0;
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1", "--retain-days", "0.00005"]);
    let c = client();
    let (_, job) = submit(&c, &s, SMALL);
    let id = job["id"].as_str().unwrap().to_string();
    let done = wait_status(&c, &s, &id, "succeeded", T);
    let finished = epoch_s(done["finished_at"].as_str().unwrap());
    // A job still running is never removed, however old.
    let (_, running) = submit(&c, &s, &long(2));
    let rid = running["id"].as_str().unwrap().to_string();
    let t0 = Instant::now();
    loop {
        let code = code_of(&c, &s.url(&format!("/v1/analyses/{id}")));
        let now = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .unwrap()
            .as_secs_f64();
        if code == 404 {
            assert!(
                now - finished >= retain_s,
                "removed {:.2} s after it finished, before the retention of {retain_s} s",
                now - finished
            );
            break;
        }
        assert_eq!(code, 200);
        assert!(t0.elapsed() < T, "not removed within {T:?}");
        std::thread::sleep(Duration::from_millis(100));
    }
    let (_, r) = get_json(&c, &s.url(&format!("/v1/analyses/{rid}")));
    assert_eq!(r["status"], "running", "{r}");
    let (code, _) = cancel(&c, &s, &rid);
    assert!(code == 200 || code == 202);
    wait_status(&c, &s, &rid, "cancelled", T);
    let metrics = c.get(s.url("/metrics")).send().unwrap().text().unwrap();
    assert_eq!(
        metric(&metrics, "boomcuf_jobs_removed_retention_total"),
        Some(1.0)
    );
    let mut s = s;
    s.terminate(T);
    let log = s.log_text();
    assert!(
        log.contains("retention: removed finished jobs older than --retain-days"),
        "{log}"
    );
}

#[test]
fn retain_days_is_checked_at_start() {
    let dir = TestDir::new();
    for bad in ["0", "-1", "NaN", "40000"] {
        let flag = format!("--retain-days={bad}");
        let (status, err) = dir.start_fails(&dir.data(), &[&flag]);
        assert!(!status.success());
        assert!(err.contains("--retain-days"), "{bad}: {err}");
    }
}

#[test]
fn spellings_of_one_request_are_one_job_and_its_input_is_the_canonical_form() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1"]);
    let c = client();
    let (_, job) = submit(&c, &s, SMALL);
    let id = job["id"].as_str().unwrap().to_string();
    wait_status(&c, &s, &id, "succeeded", T);
    // The default base radius written out (as a ratio, in m), fields in another order,
    // numbers spelled otherwise.
    let spellings = [
        r#"{"hub":{"base_radius_ratio":0},"output":{"modes":3},"spin":{"steps":5,"to_rad_s":1e1,"from_rad_s":0},"model":{"elements":{"count":4},"expansion":{"order":1}},"boom":{"section":{"height_m":5e-3,"width_m":0.010,"kind":"rectangle"},"length_m":1}}"#,
        r#"{"boom":{"length_m":1.0,"section":{"kind":"rectangle","width_m":0.01,"height_m":0.005}},"hub":{"base_radius_m":0.0,"spin_axis":[1,0,-0.0]},"model":{"expansion":{"order":1},"elements":{"count":4}},"spin":{"from_rad_s":-0.0,"to_rad_s":10,"steps":5},"output":{"modes":3}}"#,
    ];
    for body in spellings {
        let (code, same) = submit(&c, &s, body);
        assert_eq!(
            (code, same["id"].as_str()),
            (200, Some(id.as_str())),
            "{body}"
        );
    }
    // The input is that canonical form: no base radius, every default written out; submitted
    // as it is, it is the same job again.
    let input = c
        .get(s.url(&format!("/v1/analyses/{id}/input")))
        .send()
        .unwrap()
        .text()
        .unwrap();
    let v: Value = serde_json::from_str(&input).unwrap();
    assert!(v["hub"].get("base_radius_ratio").is_none(), "{input}");
    assert!(v["hub"].get("base_radius_m").is_none(), "{input}");
    assert_eq!(v["hub"]["spin_axis"], json!([1.0, 0.0, 0.0]));
    assert_eq!(v["material"]["poisson_ratio"], json!(0.3), "{input}");
    assert!(!input.contains("-0.0"), "{input}");
    let (code, same) = submit(&c, &s, &input);
    assert_eq!((code, same["id"].as_str()), (200, Some(id.as_str())));
    // A base radius that is not zero is another analysis.
    let other = SMALL.replace("\"output\"", "\"hub\":{\"base_radius_ratio\":1},\"output\"");
    let (code, different) = submit(&c, &s, &other);
    assert_eq!(code, 202, "{different}");
    assert_ne!(different["id"].as_str(), Some(id.as_str()));
}

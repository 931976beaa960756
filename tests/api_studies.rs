//! End-to-end tests of trade studies (`/v1/studies`) against the real server, and of
//! `boomcuf study FILE` (the same table computed in process).

mod support;

use serde_json::{json, Value};
use std::time::{Duration, Instant};
use support::*;

const T: Duration = Duration::from_secs(120);

/// Two lengths (one repeated: two identical points, one job) by two tip masses on the small
/// model, frequencies at 0 and 10 rad/s.
fn grid_study() -> Value {
    json!({
        "base": serde_json::from_str::<Value>(SMALL).unwrap(),
        "parameters": [{"name": "length_m", "pointer": "/boom/length_m"},
                       {"name": "tip_mass_kg", "pointer": "/tip_load/mass_kg"}],
        "grid": [[1.0, 1.5, 1.0], [0.01, 0.02]],
        "outputs": {"frequencies_at_spin_rad_s": [0.0, 10.0], "modes": 2}
    })
}

fn post_study(
    c: &reqwest::blocking::Client,
    s: &Server,
    body: &Value,
) -> reqwest::blocking::Response {
    post_json(c, &s.url("/v1/studies"), &body.to_string())
}

/// Posts `body` (expecting 201) and returns the study's id.
fn posted_study(c: &reqwest::blocking::Client, s: &Server, body: &Value) -> String {
    let r = post_study(c, s, body);
    assert_eq!(r.status().as_u16(), 201);
    let v: Value = r.json().unwrap();
    v["id"].as_str().unwrap().to_string()
}

fn wait_study(c: &reqwest::blocking::Client, s: &Server, id: &str, timeout: Duration) -> Value {
    let t0 = Instant::now();
    loop {
        let (code, v) = get_json(c, &s.url(&format!("/v1/studies/{id}")));
        assert_eq!(code, 200, "{v}");
        if v["status"] != "running" {
            return v;
        }
        assert!(t0.elapsed() < timeout, "study {id} still running: {v}");
        std::thread::sleep(Duration::from_millis(100));
    }
}

#[test]
fn a_grid_study_runs_to_its_table_in_json_and_csv() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "2"]);
    let c = client();
    let r = post_study(&c, &s, &grid_study());
    assert_eq!(r.status().as_u16(), 201);
    let location = r.headers()["location"].to_str().unwrap().to_string();
    let st: Value = r.json().unwrap();
    let id = st["id"].as_str().unwrap().to_string();
    assert_eq!(location, format!("/v1/studies/{id}"));
    assert_eq!(st["points"]["total"], 6);
    let done = wait_study(&c, &s, &id, T);
    assert_eq!(done["status"], "succeeded", "{done}");
    assert_eq!(
        (
            done["points"]["succeeded"].as_u64(),
            done["fraction"].as_f64()
        ),
        (Some(6), Some(1.0))
    );

    let (code, table) = get_json(&c, &s.url(&format!("/v1/studies/{id}/table")));
    assert_eq!(code, 200, "{table}");
    assert_eq!(table["status"], "succeeded");
    assert_eq!(table["parameters"], json!(["length_m", "tip_mass_kg"]));
    let rows = table["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 6);
    // Points 0-1 and 4-5 are the same analyses (length 1.0 twice): the same jobs.
    assert_eq!(rows[0]["job_id"], rows[4]["job_id"]);
    assert_eq!(rows[1]["job_id"], rows[5]["job_id"]);
    assert_ne!(rows[0]["job_id"], rows[1]["job_id"]);
    let (_, jobs) = get_json(&c, &s.url("/v1/analyses?limit=100"));
    assert_eq!(
        jobs["items"].as_array().unwrap().len(),
        4,
        "four distinct analyses"
    );
    // Each row's frequencies are its job's result, the lowest two at the asked rates.
    for row in rows {
        let job = row["job_id"].as_str().unwrap();
        let (_, result) = get_json(&c, &s.url(&format!("/v1/analyses/{job}/result")));
        let out = &row["outputs"];
        for (k, w) in [0.0, 10.0].iter().enumerate() {
            let point = result["spin_points"]
                .as_array()
                .unwrap()
                .iter()
                .find(|p| p["spin_rad_s"] == json!(w))
                .unwrap();
            let mut f: Vec<f64> = point["modes"]
                .as_array()
                .unwrap()
                .iter()
                .map(|m| m["frequency_hz"].as_f64().unwrap())
                .collect();
            f.sort_by(f64::total_cmp);
            assert_eq!(out["frequencies"][k]["spin_rad_s"], json!(w));
            assert_eq!(out["frequencies"][k]["frequency_hz"], Value::Null);
            let got: Vec<f64> = out["frequencies"][k]["frequencies_hz"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            assert_eq!(got, f[..2].to_vec());
            // Each frequency's label: the class of the result's lowest mode there.
            let lowest = point["modes"]
                .as_array()
                .unwrap()
                .iter()
                .min_by(|a, b| {
                    a["frequency_hz"]
                        .as_f64()
                        .unwrap()
                        .total_cmp(&b["frequency_hz"].as_f64().unwrap())
                })
                .unwrap();
            assert_eq!(
                out["frequencies"][k]["labels"][0],
                json!(format!(
                    "{} {}",
                    lowest["class"]["dominant"].as_str().unwrap(),
                    lowest["class"]["ordinal"]
                )),
                "{out}"
            );
        }
        assert!(out["divergence_rad_s"].is_array(), "{out}");
        assert!(out["first_crossings"].is_array(), "{out}");
        // A crossing names its branch.
        for c in out["first_crossings"].as_array().unwrap() {
            assert_eq!(
                c["spin_rad_s"].is_f64(),
                c["branch_label"].is_string(),
                "{c}"
            );
        }
    }
    // Physics: the longer boom (row 2, 1.5 m) is lower than the shorter (row 0, 1 m), and a
    // heavier tip lowers the first frequency (row 1 below row 0).
    let f1 = |r: &Value| {
        r["outputs"]["frequencies"][0]["frequencies_hz"][0]
            .as_f64()
            .unwrap()
    };
    assert!(
        f1(&rows[2]) < f1(&rows[0]) && f1(&rows[1]) < f1(&rows[0]),
        "{rows:?}"
    );

    // CSV: by query and by Accept, the same cells as the JSON.
    let csv = c
        .get(s.url(&format!("/v1/studies/{id}/table?format=csv")))
        .send()
        .unwrap();
    assert_eq!(csv.status().as_u16(), 200);
    assert!(csv.headers()["content-type"]
        .to_str()
        .unwrap()
        .starts_with("text/csv"));
    let text = csv.text().unwrap();
    let by_accept = c
        .get(s.url(&format!("/v1/studies/{id}/table")))
        .header("accept", "text/csv")
        .send()
        .unwrap()
        .text()
        .unwrap();
    assert_eq!(text, by_accept);
    let lines: Vec<&str> = text.split("\r\n").filter(|l| !l.is_empty()).collect();
    assert_eq!(lines.len(), 7, "{text}");
    assert!(lines[0].starts_with(
        "index,length_m,tip_mass_kg,status,job_id,f1_hz_at_0_rad_s,f1_label_at_0_rad_s,f2_hz_at_0_rad_s,f2_label_at_0_rad_s,f1_hz_at_10_rad_s,f1_label_at_10_rad_s,f2_hz_at_10_rad_s,f2_label_at_10_rad_s,first_divergence_rad_s,divergence_count"
    ), "{}", lines[0]);
    let cells: Vec<&str> = lines[3].split(',').collect();
    assert_eq!(
        (cells[0], cells[1], cells[2], cells[3]),
        ("2", "1.5", "0.01", "succeeded")
    );
    // Six significant figures in the CSV, every digit in the JSON; the label beside.
    let csv_f1 = cells[5].parse::<f64>().unwrap();
    assert!(
        (csv_f1 - f1(&rows[2])).abs() <= 5e-6 * f1(&rows[2]),
        "{csv_f1}"
    );
    assert_eq!(
        json!(cells[6]),
        rows[2]["outputs"]["frequencies"][0]["labels"][0]
    );
    let r = c
        .get(s.url(&format!("/v1/studies/{id}/table?format=xml")))
        .send()
        .unwrap();
    assert_eq!(pointers(&expect_problem(r, 400)), ["/query/format"]);

    // The same study in process: the same table (job ids aside).
    let file = dir.root.path().join("study.json");
    std::fs::write(&file, grid_study().to_string()).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_boomcuf"))
        .args(["study", file.to_str().unwrap(), "--workers", "2"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("4/4 analyses done"),
        "progress bar: {stderr}"
    );
    let local: Value = serde_json::from_slice(&out.stdout).unwrap();
    for (a, b) in local["rows"].as_array().unwrap().iter().zip(rows) {
        assert_eq!(a["parameters"], b["parameters"]);
        assert_eq!(a["outputs"], b["outputs"]);
    }
    // Identical points in process are computed once too: rows 0 and 4 share an analysis.
    assert_eq!(local["rows"][0]["job_id"], local["rows"][4]["job_id"]);
}

#[test]
fn a_study_is_validated_as_a_whole() {
    let dir = TestDir::new();
    let s = dir.start(&[
        "--workers",
        "1",
        "--max-study-points",
        "6",
        "--study-queue-capacity",
        "6",
    ]);
    let c = client();
    // A negative length (second value of the first list: points 2 and 3) and a negative
    // mass (second value of the second list: points 1 and 3), each point named.
    let mut bad = grid_study();
    bad["grid"] = json!([[1.0, -1.0], [0.01, -0.02]]);
    let p = expect_problem(post_study(&c, &s, &bad), 422);
    let errors = p["errors"].as_array().unwrap();
    let at = |ptr: &str| -> Vec<String> {
        errors
            .iter()
            .filter(|e| e["pointer"] == ptr)
            .map(|e| e["message"].as_str().unwrap().to_string())
            .collect()
    };
    let length = at("/grid/0/1");
    assert_eq!(length.len(), 2, "{p}");
    assert!(
        length[0].starts_with("point 2 (length_m=-1.0, tip_mass_kg=0.01)"),
        "{}",
        length[0]
    );
    assert!(length[1].starts_with("point 3 "), "{}", length[1]);
    assert!(
        length[0].contains("(field /boom/length_m)"),
        "{}",
        length[0]
    );
    let mass = at("/grid/1/1");
    assert!(mass.len() >= 2 && mass[0].starts_with("point 1 "), "{p}");
    // A problem of the base names the base's field.
    let mut bad = grid_study();
    bad["base"]["output"]["modes"] = json!(0);
    let p = expect_problem(post_study(&c, &s, &bad), 422);
    assert!(
        pointers(&p).iter().all(|q| q == "/base/output/modes"),
        "{p}"
    );
    // A rate off the sweep, too many points, a wrong type, an unknown field.
    let mut bad = grid_study();
    bad["outputs"]["frequencies_at_spin_rad_s"] = json!([3.0]);
    let p = expect_problem(post_study(&c, &s, &bad), 422);
    assert_eq!(
        pointers(&p)[0],
        "/outputs/frequencies_at_spin_rad_s/0",
        "{p}"
    );
    let mut bad = grid_study();
    bad["grid"] = json!([[1.0, 1.1, 1.2, 1.3], [0.01, 0.02]]);
    let p = expect_problem(post_study(&c, &s, &bad), 422);
    assert_eq!(pointers(&p), ["/grid"], "{p}");
    assert!(p["errors"][0]["message"]
        .as_str()
        .unwrap()
        .contains("8 points: allowed 1..=6"));
    let mut bad = grid_study();
    bad["parameters"][0]["pointer"] = json!(3);
    assert_eq!(
        pointers(&expect_problem(post_study(&c, &s, &bad), 400)),
        ["/parameters/0/pointer"]
    );
    let mut bad = grid_study();
    bad["colour"] = json!("red");
    assert_eq!(expect_problem(post_study(&c, &s, &bad), 400)["status"], 400);
    let r = c.get(s.url("/v1/studies/nosuch")).send().unwrap();
    expect_problem(r, 404);
}

#[test]
fn cancelling_a_study_cancels_its_points() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1"]);
    let c = client();
    let study = json!({
        "base": serde_json::from_str::<Value>(&long(0)).unwrap(),
        "parameters": [{"name": "top_rad_s", "pointer": "/spin/to_rad_s"}],
        "points": [[100.001], [100.002], [100.003]],
    });
    let r = post_study(&c, &s, &study);
    assert_eq!(r.status().as_u16(), 201);
    let id = r.json::<Value>().unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string();
    // Wait for the first point to be running.
    let t0 = Instant::now();
    while get_json(&c, &s.url(&format!("/v1/studies/{id}"))).1["points"]["running"] != 1 {
        assert!(t0.elapsed() < T);
        std::thread::sleep(Duration::from_millis(50));
    }
    let r = c
        .delete(s.url(&format!("/v1/studies/{id}")))
        .send()
        .unwrap();
    assert!(matches!(r.status().as_u16(), 200 | 202));
    let v = wait_study(&c, &s, &id, T);
    assert_eq!(v["status"], "cancelled");
    let t0 = Instant::now();
    loop {
        let (_, v) = get_json(&c, &s.url(&format!("/v1/studies/{id}")));
        if v["points"]["cancelled"] == 3 {
            break;
        }
        assert!(t0.elapsed() < T, "{v}");
        std::thread::sleep(Duration::from_millis(50));
    }
    let r = c
        .delete(s.url(&format!("/v1/studies/{id}")))
        .send()
        .unwrap();
    expect_problem(r, 409);
    let (_, table) = get_json(&c, &s.url(&format!("/v1/studies/{id}/table")));
    assert_eq!(table["status"], "cancelled");
    assert!(table["rows"]
        .as_array()
        .unwrap()
        .iter()
        .all(|r| r["status"] == "cancelled"));
}

/// Defect: during any study larger than the queue, `/readyz` said 503 `queue_full` with
/// `accepting_jobs: false` while a POST still got 202. Readiness means "can take a job": the
/// study's points wait in a queue of their own, so it stays 200.
#[test]
fn readiness_stays_true_while_a_studys_points_wait() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1", "--queue-capacity", "2"]);
    let c = client();
    let study = json!({
        "base": serde_json::from_str::<Value>(&medium(1001)).unwrap(),
        "parameters": [{"name": "to_rad_s", "pointer": "/spin/to_rad_s"}],
        "points": [[10.0], [11.0], [12.0], [13.0], [14.0], [15.0], [16.0], [17.0]],
        "outputs": {"frequencies_at_spin_rad_s": [0.0], "modes": 2}
    });
    let id = posted_study(&c, &s, &study);
    let (code, ready) = get_json(&c, &s.url("/readyz"));
    let (_, st) = get_json(&c, &s.url(&format!("/v1/studies/{id}")));
    assert!(st["points"]["queued"].as_u64().unwrap() >= 3, "{st}");
    assert_eq!(code, 200, "{ready}");
    assert_eq!(ready["accepting_jobs"], true, "{ready}");
    assert_eq!(ready["queue_depth"], 0, "{ready}");
    let (code, job) = submit(&c, &s, SMALL);
    assert_eq!(code, 202, "{job}");
    let r = c
        .delete(s.url(&format!("/v1/studies/{id}")))
        .send()
        .unwrap();
    assert!(r.status().is_success(), "{}", r.status());
}

/// Defect: DELETE on a study whose points had all succeeded marked it `cancelled`. Now a
/// finished study is 409 `already-finished` and stays succeeded.
#[test]
fn a_finished_study_is_not_cancelled() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "2"]);
    let c = client();
    let id = posted_study(&c, &s, &grid_study());
    let done = wait_study(&c, &s, &id, T);
    assert_eq!(done["status"], "succeeded", "{done}");
    let r = c
        .delete(s.url(&format!("/v1/studies/{id}")))
        .send()
        .unwrap();
    let p = expect_problem(r, 409);
    assert_eq!(p["type"], "urn:boomcuf:problem:already-finished", "{p}");
    assert!(
        p["detail"].as_str().unwrap().contains("nothing to cancel"),
        "{p}"
    );
    let (_, st) = get_json(&c, &s.url(&format!("/v1/studies/{id}")));
    assert_eq!(st["status"], "succeeded", "{st}");
}

/// Defect: a 7.7 KB `POST /v1/studies` took 13 s of CPU before its 422. Now the checks of a
/// study's points stop at `--max-study-validation-s` with a 422 naming the flag.
#[test]
fn the_checks_of_a_study_are_bounded_in_time() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1", "--max-study-validation-s", "0.05"]);
    let c = client();
    let lengths: Vec<f64> = (0..1000).map(|i| 1.0 + f64::from(i) * 0.001).collect();
    let study = json!({
        "parameters": [{"name": "length_m", "pointer": "/boom/length_m"}],
        "grid": [lengths],
        "outputs": {"frequencies_at_spin_rad_s": [0.0], "modes": 2}
    });
    let body = study.to_string();
    let t0 = Instant::now();
    let r = post_json(&c, &s.url("/v1/studies"), &body);
    let took = t0.elapsed();
    let p = expect_problem(r, 422);
    assert!(p.to_string().contains("--max-study-validation-s"), "{p}");
    assert!(took < Duration::from_secs(3), "{took:?}");
    println!(
        "a {} B study of 1000 points: 422 after {:.2} s",
        body.len(),
        took.as_secs_f64()
    );
}

/// A client may submit `--max-submissions-per-minute` times a minute (analyses and studies
/// together); one more is 429 `rate-limited` with `Retry-After`.
#[test]
fn submissions_are_rate_limited_per_client() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1", "--max-submissions-per-minute", "3"]);
    let c = client();
    for n in 0..3 {
        let (code, job) = submit(&c, &s, &small(3, 1.0 + f64::from(n)));
        assert!(code == 202 || code == 200, "{job}");
    }
    let r = post_json(&c, &s.url("/v1/analyses"), &small(3, 9.0));
    let retry: u64 = r.headers()["retry-after"]
        .to_str()
        .unwrap()
        .parse()
        .unwrap();
    assert!((1..=20).contains(&retry), "{retry}");
    let p = expect_problem(r, 429);
    assert_eq!(p["type"], "urn:boomcuf:problem:rate-limited", "{p}");
    assert!(
        p["detail"]
            .as_str()
            .unwrap()
            .contains("--max-submissions-per-minute"),
        "{p}"
    );
    let p = expect_problem(post_study(&c, &s, &grid_study()), 429);
    assert_eq!(p["type"], "urn:boomcuf:problem:rate-limited", "{p}");
}

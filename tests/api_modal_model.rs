//! The satellite's modal model through the service and the command line
//! (`GET /v1/analyses/{id}/modal-model`, `boomcuf export modal`): the same JSON from both, the
//! frames and units as documented, and out-of-range arguments refused naming the field and its
//! range (docs/satellite.md section 13).

mod support;

use serde_json::Value;
use std::io::Write;
use std::process::{Command, Stdio};
use std::time::Duration;
use support::*;

const T: Duration = Duration::from_secs(120);

fn export_modal(request: &Value, args: &[&str]) -> (i32, Vec<u8>, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_boomcuf"))
        .args(["export", "modal", "-"])
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(request.to_string().as_bytes())
        .expect("write");
    let out = child.wait_with_output().expect("wait");
    (
        out.status.code().unwrap_or(-1),
        out.stdout,
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn the_cubesats_modal_model_through_the_service_equals_the_command_line() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1"]);
    let c = client();
    let (code, mut req) = get_json(&c, &s.url("/v1/presets/cubesat"));
    assert_eq!(code, 200, "{req}");
    req["spin"] = serde_json::json!({"values_rad_s": [10.0]});
    req["output"]["error_estimate"] = Value::Bool(false);
    let (code, job) = submit(&c, &s, &req.to_string());
    assert!(code == 202 || code == 200, "{job}");
    let id = job["id"].as_str().expect("id").to_string();
    wait_status(&c, &s, &id, "succeeded", T);

    let url = s.url(&format!(
        "/v1/analyses/{id}/modal-model?spin=10&modes=4&format=json"
    ));
    let (code, model) = get_json(&c, &url);
    assert_eq!(code, 200, "{model}");
    assert_eq!(model["format"], "boomcuf-modal-model/1");
    assert_eq!(model["normalization"], "unit modal mass");
    let booms = model["booms"].as_array().expect("booms");
    assert_eq!(booms.len(), 2);
    for b in booms {
        let modes = b["modes"].as_array().expect("modes");
        assert_eq!(modes.len(), 4);
        assert_eq!(b["coriolis_per_spin_kg"].as_array().map(Vec::len), Some(4));
        let mut previous = 0.0;
        for m in modes {
            let f = m["frequency_hz"].as_f64().expect("frequency");
            assert!(f > previous, "ascending frequencies");
            previous = f;
            assert_eq!(m["modal_mass_kg"], 1.0);
            // The modal damping of the preset (0.5 %) on the modes at rest, seen at 10 rad/s.
            let z = m["damping_ratio"].as_f64().expect("damping");
            assert!(z > 0.0 && z < 0.01, "{z}");
        }
    }
    // The rigid satellite's mass matrix about the centre of mass: m I and J.
    let total = model["total_mass_kg"].as_f64().expect("mass");
    assert_eq!(model["rigid_mass_matrix_kg_kg_m_kg_m2"][0][0], total);

    // The command line gives the same model.
    let (status, out, err) = export_modal(&req, &["--spin-rad-s", "10", "--modes", "4"]);
    assert_eq!(status, 0, "{err}");
    let cli: Value = serde_json::from_slice(&out).expect("json");
    assert_eq!(cli, model, "the service and the command line disagree");

    // The 42 simulator's file of the same model.
    let resp = c
        .get(s.url(&format!(
            "/v1/analyses/{id}/modal-model?spin=10&modes=4&format=42"
        )))
        .send()
        .expect("get");
    assert_eq!(resp.status().as_u16(), 200);
    assert!(resp
        .headers()
        .get("content-type")
        .and_then(|v| v.to_str().ok())
        .is_some_and(|v| v.starts_with("text/plain")));
    let text = resp.text().expect("text");
    assert!(
        text.starts_with("<<<<<<<<<<<<<<  Flexible Body Inputs for 42"),
        "{text}"
    );
    assert!(text.contains("8                                   ! Number of Flex Modes"));

    // Out of range: 422 naming the query field and its range.
    for (query, field) in [
        ("spin=-1", "/query/spin"),
        ("spin=20000", "/query/spin"),
        ("modes=0", "/query/modes"),
        ("modes=201", "/query/modes"),
        ("format=xml", "/query/format"),
    ] {
        let (code, p) = get_json(
            &c,
            &s.url(&format!("/v1/analyses/{id}/modal-model?{query}")),
        );
        assert_eq!(code, 422, "{query}: {p}");
        assert_eq!(p["errors"][0]["pointer"], field, "{p}");
        let message = p["errors"][0]["message"].as_str().unwrap_or("");
        assert!(
            message.contains("from") || message.contains("allowed"),
            "{p}"
        );
    }
    // An unknown key is refused as every query's is.
    let (code, p) = get_json(
        &c,
        &s.url(&format!("/v1/analyses/{id}/modal-model?speed=1")),
    );
    assert_eq!(code, 400, "{p}");
    // And the command line names its flag.
    let (status, _, err) = export_modal(&req, &["--spin-rad-s=-5"]);
    assert_eq!(status, 2);
    assert!(
        err.contains("--spin-rad-s") && err.contains("0 to"),
        "{err}"
    );
}

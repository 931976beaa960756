//! The satellite through the service: the `cubesat` preset listed and served, submitted and
//! answered with the same satellite section as the command line, and bad satellites refused
//! with the field named.

mod support;

use serde_json::Value;
use std::io::Write;
use std::process::{Command, Stdio};
use std::time::Duration;
use support::*;

const T: Duration = Duration::from_secs(120);

/// The CubeSat on three spin rates (a few seconds).
fn cubesat(c: &reqwest::blocking::Client, s: &Server) -> Value {
    let (code, mut req) = get_json(c, &s.url("/v1/presets/cubesat"));
    assert_eq!(code, 200, "{req}");
    req["spin"] = serde_json::json!({"values_rad_s": [0.0, 10.0, 20.0]});
    req
}

fn cli_result(request: &Value) -> Value {
    let mut child = Command::new(env!("CARGO_BIN_EXE_boomcuf"))
        .args(["analyze", "-"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("spawn");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(request.to_string().as_bytes())
        .expect("write");
    let out = child.wait_with_output().expect("wait");
    assert!(out.status.success());
    serde_json::from_slice(&out.stdout).expect("json")
}

/// Everything but the timings.
fn without_timings(mut sat: Value) -> Value {
    if let Some(o) = sat.as_object_mut() {
        o.remove("build_seconds");
        o.remove("sweep_seconds");
        if let Some(e) = o.get_mut("error_estimate").and_then(Value::as_object_mut) {
            e.remove("seconds");
        }
    }
    sat
}

#[test]
fn the_cubesat_through_the_service_equals_the_command_line() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1"]);
    let c = client();
    let (_, list) = get_json(&c, &s.url("/v1/presets"));
    let names: Vec<&str> = list
        .as_array()
        .expect("list")
        .iter()
        .filter_map(|p| p["name"].as_str())
        .collect();
    assert!(names.contains(&"cubesat"), "{names:?}");
    let req = cubesat(&c, &s);
    let (code, job) = submit(&c, &s, &req.to_string());
    assert!(code == 202 || code == 200, "{job}");
    let id = job["id"].as_str().expect("id").to_string();
    wait_status(&c, &s, &id, "succeeded", T);
    let (_, result) = get_json(&c, &s.url(&format!("/v1/analyses/{id}/result")));
    let sat = &result["satellite"];
    assert_eq!(sat["stability"]["verdict"], "stable");
    assert_eq!(sat["spin_axis_is"], "major");
    assert!(sat["spin_points"][1]["nutation"]["inertial_frequency_hz"].is_f64());
    // Every coupled mode says what each of the two booms' roots carries and how much the hub
    // moves; the two booms of the symmetric pattern carry equal amplitudes (1e-6).
    for point in sat["spin_points"].as_array().expect("points") {
        for mode in point["modes"].as_array().expect("modes") {
            let r = mode["boom_root_reactions"].as_array().expect("reactions");
            assert_eq!(r.len(), 2, "{mode}");
            for part in ["force_n_per_m", "moment_n_m_per_m"] {
                let pairs = r[0][part]
                    .as_array()
                    .into_iter()
                    .flatten()
                    .zip(r[1][part].as_array().into_iter().flatten());
                assert_eq!(pairs.clone().count(), 3, "{mode}");
                for (k, (a, b)) in pairs.enumerate() {
                    let (a, b) = (a.as_f64().expect("a"), b.as_f64().expect("b"));
                    let scale = a.abs().max(b.abs()).max(1e-9);
                    assert!((a - b).abs() < 1e-6 * scale, "{part}[{k}]: {a} vs {b}");
                }
            }
            assert_eq!(
                mode["hub_rotation_rad_per_m"].as_array().map(Vec::len),
                Some(3)
            );
        }
    }
    assert_eq!(
        without_timings(sat.clone()),
        without_timings(cli_result(&req)["satellite"].clone()),
        "the service and the command line disagree"
    );
    plots_show_the_satellite(&c, &s, &id, &result);
}

/// The Campbell SVG and CSV of a satellite job show the coupled satellite by default, say so,
/// label the rigid roots and the boom branches by class, and carry the verdict; the clamped
/// comparison and the inertial frame are there on request.
fn plots_show_the_satellite(c: &reqwest::blocking::Client, s: &Server, id: &str, result: &Value) {
    let text = |q: &str| -> (u16, String) {
        let r = c
            .get(s.url(&format!("/v1/analyses/{id}/{q}")))
            .send()
            .expect("get");
        (r.status().as_u16(), r.text().expect("text"))
    };
    let sat = &result["satellite"];
    let (code, svg) = text("campbell.svg");
    assert_eq!(code, 200, "{svg}");
    assert!(svg.contains("data-model=\"satellite\""), "{svg}");
    assert!(svg.contains("coupled satellite: hub and 2 booms, free spin"));
    let verdict = sat["stability"]["verdict"].as_str().expect("verdict");
    assert!(svg.contains("class=\"verdict\""), "no verdict line");
    assert!(
        svg.contains(&format!(">{verdict} (")),
        "the verdict {verdict} is not shown"
    );
    // One curve per coupled branch, the rigid roots among them, boom branches by class.
    let branches = sat["branches"].as_array().expect("branches");
    assert_eq!(svg.matches("class=\"branch\"").count(), branches.len());
    assert!(svg.contains(">nutation · hub "), "no nutation label");
    assert!(svg.contains(">tilt · hub "), "no tilt label");
    assert!(
        svg.contains(">bending-"),
        "no boom branch labelled by class"
    );
    // The CSV: the same model, one row per point and branch, the coupled frequencies.
    let (code, csv) = text("campbell.csv");
    assert_eq!(code, 200);
    let lines: Vec<&str> = csv.split("\r\n").filter(|l| !l.is_empty()).collect();
    assert!(
        lines[0].ends_with(",model,frame,hub_share,whirl"),
        "{}",
        lines[0]
    );
    let points = sat["spin_points"].as_array().expect("points").len();
    assert_eq!(lines.len(), 1 + points * branches.len());
    assert!(lines[1..]
        .iter()
        .all(|l| l.contains(",satellite,rotating,")));
    let f0: f64 = lines[1]
        .split(',')
        .nth(6)
        .expect("f")
        .parse()
        .expect("number");
    assert_eq!(Some(f0), sat["branches"][0]["frequency_hz"][0].as_f64());
    // The comparison section and the inertial frame.
    let (code, clamped) = text("campbell.svg?model=clamped");
    assert_eq!(code, 200);
    assert!(clamped.contains("data-model=\"clamped\""));
    assert!(clamped.contains("clamped comparison"));
    let (code, inertial) = text("campbell.svg?frame=inertial");
    assert_eq!(code, 200, "{inertial}");
    assert!(inertial.contains("frequency, inertial frame [Hz]"));
    let (code, clamped_inertial) = text("campbell.svg?model=clamped&frame=inertial");
    assert_eq!(code, 200, "{clamped_inertial}");
    assert!(clamped_inertial.contains("clamped comparison"));
    assert!(clamped_inertial.contains("inertial frame"));

    // The coupled mode shapes: hub and both booms, a boom mode and the nutation, JSON and VTK.
    let (code, shape) = get_json(
        c,
        &s.url(&format!(
            "/v1/analyses/{id}/satellite/modes/1?spin=10&stations=11&points=5"
        )),
    );
    assert_eq!(code, 200, "{shape}");
    assert_eq!(shape["model"], "satellite");
    assert_eq!(shape["spin_rad_s"], 10.0);
    assert_eq!(
        shape["mesh"]["hub_points_m"].as_array().map(Vec::len),
        Some(8)
    );
    assert_eq!(
        shape["mesh"]["boom_points_m"].as_array().map(Vec::len),
        Some(2 * 11 * 5)
    );
    let f = shape["modes"][0]["frequency_hz"].as_f64().expect("f");
    let f_sweep = sat["spin_points"][1]["modes"][0]["frequency_hz"]
        .as_f64()
        .expect("f");
    assert!((f / f_sweep - 1.0).abs() < 1e-6, "{f} vs {f_sweep}");
    let (code, nutation) = get_json(
        c,
        &s.url(&format!(
            "/v1/analyses/{id}/satellite/modes/nutation?spin=10&stations=11&points=5"
        )),
    );
    assert_eq!(code, 200, "{nutation}");
    assert!(nutation["modes"][0]["label"]
        .as_str()
        .unwrap_or("")
        .starts_with("nutation"));
    let f_nut = sat["spin_points"][1]["nutation"]["frequency_hz"]
        .as_f64()
        .expect("f");
    let f = nutation["modes"][0]["frequency_hz"].as_f64().expect("f");
    assert!((f / f_nut - 1.0).abs() < 1e-6, "{f} vs {f_nut}");
    let (code, vtu) = text("satellite/modes/1.vtu?spin=10&stations=11&points=5");
    assert_eq!(code, 200);
    assert!(vtu.contains("Name=\"boom\""), "no boom cell array");
    assert!(vtu.contains("Name=\"coupled_satellite\" NumberOfTuples=\"1\" format=\"ascii\">1<"));
    let (code, _) = text("satellite/modes/99");
    assert_eq!(code, 404);
    // At rest there is no nutation.
    let (code, _) = text("satellite/modes/nutation?spin=0");
    assert_eq!(code, 404);
}

#[test]
fn bad_satellites_are_refused_naming_the_field() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1"]);
    let c = client();
    let base = cubesat(&c, &s);
    let cases: [(&str, Value, &str); 4] = [
        (
            "/satellite/hub/inertia_kg_m2/0/1",
            serde_json::json!(0.01),
            "/satellite/hub/inertia_kg_m2",
        ),
        (
            "/satellite/hub/centre_of_mass_m",
            serde_json::json!([0.02, 0.02, 0.0]),
            "/satellite/spin_axis",
        ),
        (
            "/satellite/boom_pattern/first_direction",
            serde_json::json!([1.0, 1.0, 0.0]),
            "/satellite/boom_pattern/first_direction",
        ),
        (
            "/satellite/damping/modal_ratio",
            serde_json::json!(-0.1),
            "/satellite/damping/modal_ratio",
        ),
    ];
    for (at, value, expected) in cases {
        let mut req = base.clone();
        *req.pointer_mut(at).expect(at) = value;
        let r = post_json(&c, &s.url("/v1/analyses"), &req.to_string());
        let problem = expect_problem(r, 422);
        assert_eq!(pointers(&problem), vec![expected.to_string()], "{problem}");
    }
    // An unknown field of the satellite is a 400/422 naming it, like any other.
    let mut req = base.clone();
    req["satellite"]["hub"]["colour"] = "red".into();
    let r = post_json(&c, &s.url("/v1/analyses"), &req.to_string());
    assert!(r.status().is_client_error());
}

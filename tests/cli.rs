//! The `boomcuf` binary end to end: preset -> analyze, and clear errors with exit status 2.

use std::io::Write;
use std::process::{Command, Stdio};

fn boomcuf() -> Command {
    Command::new(env!("CARGO_BIN_EXE_boomcuf"))
}

fn analyze_stdin(input: &str) -> std::process::Output {
    let mut child = boomcuf()
        .args(["analyze", "-"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn boomcuf");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(input.as_bytes())
        .expect("write request");
    child.wait_with_output().expect("wait")
}

#[test]
fn preset_output_is_a_request_that_analyze_accepts() {
    let out = boomcuf()
        .args(["preset", "paper"])
        .output()
        .expect("run preset");
    assert!(out.status.success());
    let mut request: serde_json::Value = serde_json::from_slice(&out.stdout).expect("preset JSON");
    assert_eq!(request["boom"]["section"]["kind"], "open_arc");
    // A smaller model of the same boom keeps the test quick.
    request["model"]["expansion"]["order"] = 5.into();
    request["model"]["elements"]["count"] = 8.into();
    request["output"]["modes"] = 5.into();
    let out = analyze_stdin(&request.to_string());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let result: serde_json::Value = serde_json::from_slice(&out.stdout).expect("result JSON");
    assert_eq!(result["model"]["dofs"], 8 * 3 * 21 * 3);
    let modes = result["spin_points"][0]["modes"].as_array().expect("modes");
    assert_eq!(modes.len(), 5);
    let f1 = modes[0]["frequency_hz"].as_f64().expect("f1");
    assert!((f1 - 3.13).abs() < 0.02, "f1 = {f1}");
    assert_eq!(modes[0]["class"]["dominant"], "bending-z");
    let mass = result["model"]["boom_mass_kg"].as_f64().expect("mass");
    assert!((mass - 0.0232).abs() < 1e-4);
}

#[test]
fn invalid_input_names_the_field_and_exits_with_2() {
    let cases = [
        (r#"{"boom":{"length_m":-1}}"#, "/boom/length_m"),
        (
            r#"{"boom":{"section":{"kind":"open_arc","radius_m":0.01,"angle_rad":6.3,"thickness_m":1e-4}}}"#,
            "/boom/section/angle_rad",
        ),
        (
            r#"{"material":{"poisson_ratio":0.5}}"#,
            "/material/poisson_ratio",
        ),
        (
            r#"{"material":{"density_kg_m3":"heavy"}}"#,
            "/material/density_kg_m3",
        ),
        (
            r#"{"model":{"expansion":{"order":40}}}"#,
            "/model/expansion/order",
        ),
        (r#"{"output":{"modes":0}}"#, "/output/modes"),
        (r#"{"boom":{"lenght_m":1.0}}"#, "lenght_m"),
        (
            r#"{"model":{"eigen_solver":"dense","elements":{"count":100}}}"#,
            "/model/eigen_solver",
        ),
        ("not json", "/"),
    ];
    for (input, field) in cases {
        let out = analyze_stdin(input);
        assert_eq!(out.status.code(), Some(2), "{input}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(field), "{input}: {err}");
        assert!(!err.contains("panicked"), "{input}: {err}");
    }
}

#[test]
fn preset_what_if_overrides_reach_the_request() {
    let out = boomcuf()
        .args([
            "preset",
            "paper",
            "--tip-mass-ratio",
            "1",
            "--tip-size",
            "0.01,0.03,0.02",
            "--base-radius-ratio",
            "2",
            "--spin",
            "0:20:201",
        ])
        .output()
        .expect("run");
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(v["tip_load"]["mass_ratio"], 1.0);
    assert_eq!(v["tip_load"]["size"]["along_x_m"], 0.03);
    assert_eq!(v["hub"]["base_radius_ratio"], 2.0);
    assert_eq!(v["spin"]["steps"], 201);
    let list = boomcuf()
        .args(["preset", "paper", "--spin", "0,5,10"])
        .output()
        .expect("run");
    let v: serde_json::Value = serde_json::from_slice(&list.stdout).expect("json");
    assert_eq!(
        v["spin"]["values_rad_s"],
        serde_json::json!([0.0, 5.0, 10.0])
    );
}

/// `--tip-mass-ratio 0` is the bare boom, in either order with `--tip-size` (it used to
/// become a ratio of 1 when a size was given: a sweep over the ratio started at the wrong boom).
#[test]
fn tip_mass_ratio_zero_means_no_tip_load_even_with_a_size() {
    for args in [
        ["--tip-mass-ratio", "0", "--tip-size", "0.03,0.03,0.015"],
        ["--tip-size", "0.03,0.03,0.015", "--tip-mass-ratio", "0"],
    ] {
        let out = boomcuf()
            .args(["preset", "paper"])
            .args(args)
            .output()
            .expect("run");
        assert!(out.status.success(), "{args:?}");
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
        assert!(v.get("tip_load").is_none(), "{args:?}: {v}");
    }
    // A size alone adds the documented default mass (ratio 1); a negative ratio is refused.
    let out = boomcuf()
        .args(["preset", "paper", "--tip-size", "0.03,0.03,0.015"])
        .output()
        .expect("run");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(v["tip_load"]["mass_ratio"], 1.0);
    assert_eq!(v["tip_load"]["size"]["along_z_m"], 0.015);
    let out = boomcuf()
        .args(["preset", "paper", "--tip-mass-ratio=-1"])
        .output()
        .expect("run");
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("/tip_load/mass_ratio"), "{err}");
}

#[test]
fn an_invalid_override_is_refused_with_the_field() {
    let out = boomcuf()
        .args(["preset", "paper", "--spin", "0:-5:3"])
        .output()
        .expect("run");
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("/spin/to_rad_s"), "{err}");
}

/// The README's configuration table is the user's reference: every flag of `serve --help`
/// has a row, with its environment variable.
#[test]
fn readme_lists_every_serve_flag() {
    let out = boomcuf().args(["serve", "--help"]).output().expect("run");
    let help = String::from_utf8_lossy(&out.stdout);
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md"))
        .expect("README.md");
    let flags: Vec<&str> = help
        .lines()
        .filter_map(|l| l.trim_start().strip_prefix("--"))
        .filter_map(|l| l.split([' ', '=']).next())
        .filter(|f| *f != "help")
        .collect();
    assert!(flags.len() > 20, "serve --help lists its flags: {help}");
    let missing: Vec<&&str> = flags
        .iter()
        .filter(|f| !readme.contains(&format!("| `--{f}` | `BOOMCUF_")))
        .collect();
    assert!(
        missing.is_empty(),
        "README configuration table lacks {missing:?}"
    );
}

/// `boomcuf ARGS` that must succeed: its standard output as JSON.
fn json_of(args: &[&str], input: Option<&str>) -> serde_json::Value {
    let out = match input {
        Some(text) => analyze_stdin(text),
        None => boomcuf().args(args).output().expect("run boomcuf"),
    };
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON")
}

/// `boomcuf preset cubesat | boomcuf analyze -` (the satellite's first example, shortened to three spin
/// rates by the what-if): the satellite section with its nutation and verdict; the what-if
/// overrides of the hub and the boom count; satellite overrides on a preset without one
/// refused with exit status 2.
#[test]
fn cubesat_preset_pipes_into_analyze_with_its_what_ifs() {
    let request = json_of(&["preset", "cubesat", "--spin", "0,10,20"], None);
    let result = json_of(&[], Some(&request.to_string()));
    let sat = &result["satellite"];
    assert_eq!(sat["spin"], "free");
    assert_eq!(sat["booms"], 2);
    assert_eq!(sat["stability"]["verdict"], "stable");
    assert_eq!(sat["stability"]["rule"], "energy_sink");
    let nutation = sat["spin_points"][1]["nutation"]["frequency_hz"]
        .as_f64()
        .expect("nutation at 10 rad/s");
    // The rigid CubeSat's 1.4204 Hz, moved 0.09 % by the booms (tests/validation_satellite_request.rs).
    assert!((nutation - 1.4204).abs() < 0.005, "nutation {nutation} Hz");
    assert_eq!(result["spin_points"].as_array().map(Vec::len), Some(3));

    let what_if = json_of(
        &[
            "preset",
            "cubesat",
            "--booms",
            "4",
            "--hub-mass-kg",
            "6",
            "--hub-inertia-kg-m2",
            "0.06,0.06,0.01",
            "--spin-model",
            "prescribed",
        ],
        None,
    );
    let s = &what_if["satellite"];
    assert_eq!(s["boom_pattern"]["count"], 4);
    assert_eq!(s["hub"]["mass_kg"], 6.0);
    assert_eq!(s["hub"]["inertia_kg_m2"][2][2], 0.01);
    assert_eq!(s["spin"], "prescribed");

    for (args, says) in [
        (&["preset", "paper", "--booms", "4"][..], "cubesat"),
        (
            &["preset", "cubesat", "--hub-mass-kg=-1"][..],
            "/satellite/hub/mass_kg",
        ),
    ] {
        let out = boomcuf().args(args).output().expect("run preset");
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(
            String::from_utf8_lossy(&out.stderr).contains(says),
            "{args:?}"
        );
    }
}

/// A trade study over the satellite (`boomcuf study --csv`): the hub's inertia tensor as the
/// parameter, a major-axis and a minor-axis hub (long along the spin axis), both damped.
/// The table has the satellite's columns: the first stable by the energy-sink rule with the
/// CubeSat's nutation (1.419 Hz at 10 rad/s, docs/satellite.md section 8, to 1e-3 Hz), the
/// second unstable by the same rule from 10 rad/s.
#[test]
fn a_satellite_trade_study_reports_each_points_verdict_and_nutation() {
    let mut base = json_of(&["preset", "cubesat", "--spin", "0,10,20"], None);
    base["output"]["modes"] = 4.into();
    base["output"]["error_estimate"] = false.into();
    let major = serde_json::json!([
        [0.04186666666666667, 0, 0],
        [0, 0.04186666666666667, 0],
        [0, 0, 0.006666666666666668]
    ]);
    let minor = serde_json::json!([[1.0, 0, 0], [0, 0.01, 0], [0, 0, 1.0]]);
    let study = serde_json::json!({
        "base": base,
        "parameters": [{"name": "hub_inertia", "pointer": "/satellite/hub/inertia_kg_m2"}],
        "points": [[major], [minor]],
        "outputs": {"frequencies_at_spin_rad_s": [10.0], "modes": 2}
    });
    let dir = std::env::temp_dir().join(format!("boomcuf-sat-study-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let file = dir.join("study.json");
    std::fs::write(&file, study.to_string()).expect("write");
    let out = boomcuf()
        .args([
            "study",
            file.to_str().expect("path"),
            "--csv",
            "--workers",
            "2",
        ])
        .output()
        .expect("run study");
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).expect("utf-8");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
    };
    let rows: Vec<Vec<String>> = lines
        .map(|l| {
            // The inertia parameter is a quoted JSON array: split outside the quotes.
            let mut cells = vec![String::new()];
            let mut quoted = false;
            for ch in l.chars() {
                match ch {
                    '"' => quoted = !quoted,
                    ',' if !quoted => cells.push(String::new()),
                    c => cells.last_mut().expect("cell").push(c),
                }
            }
            cells
        })
        .collect();
    assert_eq!(rows.len(), 2, "{text}");
    let (v, r) = (col("satellite_verdict"), col("satellite_rule"));
    assert_eq!(
        (rows[0][v].as_str(), rows[0][r].as_str()),
        ("stable", "energy_sink")
    );
    assert_eq!(
        (rows[1][v].as_str(), rows[1][r].as_str()),
        ("unstable", "energy_sink")
    );
    assert_eq!(rows[1][col("satellite_first_unstable_rad_s")], "10");
    let nutation: f64 = rows[0][col("nutation_hz_at_10_rad_s")]
        .parse()
        .expect("nutation");
    assert!((nutation - 1.419).abs() < 1e-3, "nutation {nutation} Hz");
    let growth: f64 = rows[1][col("nutation_re_per_s_at_10_rad_s")]
        .parse()
        .expect("Re");
    assert!(growth > 0.0);
    assert!(rows[0][col("satellite_f2_hz_at_10_rad_s")]
        .parse::<f64>()
        .is_ok());
}

/// `boomcuf preset cubesat --axial-boom-length-m 1` writes the pattern out as `booms` and adds
/// a third boom along the spin axis (its root on the axis at the hub's face); the request
/// runs, and a long axial boom makes the spin axis the intermediate one (it adds to the
/// transverse moments only: docs/satellite.md section 11).
#[test]
fn cubesat_preset_takes_an_axial_boom() {
    let request = json_of(
        &[
            "preset",
            "cubesat",
            "--axial-boom-length-m",
            "1.2",
            "--spin",
            "0,10",
        ],
        None,
    );
    let booms = request["satellite"]["booms"].as_array().expect("booms");
    assert_eq!(booms.len(), 3);
    assert_eq!(booms[2]["direction"], request["satellite"]["spin_axis"]);
    assert_eq!(booms[2]["boom"]["length_m"], 1.2);
    assert!(request["satellite"]["boom_pattern"].is_null());
    let result = json_of(&[], Some(&request.to_string()));
    assert_eq!(result["satellite"]["booms"], 3);
    assert_eq!(result["satellite"]["spin_axis_is"], "intermediate");
    let out = boomcuf()
        .args(["preset", "paper", "--axial-boom-length-m", "1"])
        .output()
        .expect("run preset");
    assert_eq!(out.status.code(), Some(2));
}

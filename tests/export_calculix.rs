//! `boomcuf export calculix`: decks for the paper preset and a rectangle; with `ccx` installed,
//! a coarse rectangle cantilever runs and its first bending frequency matches Euler-Bernoulli.

use boomcuf::analysis::paper_preset;
use boomcuf::analysis::request::TipLoadInput;
use boomcuf::analysis::request::{SectionInput, SpinInput};
use boomcuf::export::calculix::{write_deck, DeckOptions, ElementFamily};
use boomcuf::export::ccx_run::{find_ccx, run_deck, run_deck_two_pass};
use std::f64::consts::PI;
use std::io::Write;
use std::process::{Command, Stdio};

fn boomcuf() -> Command {
    Command::new(env!("CARGO_BIN_EXE_boomcuf"))
}

fn export_stdin(input: &str, args: &[&str]) -> std::process::Output {
    let mut child = boomcuf()
        .args(["export", "calculix", "-"])
        .args(args)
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
fn cli_writes_one_deck_per_spin_rate_for_the_paper_preset() {
    let dir = tempfile::tempdir().expect("tempdir");
    let request = serde_json::to_string(&paper_preset()).expect("json");
    let out_dir = dir.path().join("decks");
    let out = export_stdin(
        &request,
        &[
            "--out",
            out_dir.to_str().expect("utf-8 path"),
            "--spin",
            "0,10,20",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("S8R"), "{stdout}");
    for (k, spin) in ["0", "10", "20"].iter().enumerate() {
        let inp = std::fs::read_to_string(out_dir.join(format!("boom_{k}.inp"))).expect("deck");
        assert!(inp.contains(&format!("spin rate {spin} rad/s")));
        assert!(inp.contains("*ELEMENT, TYPE=S8R, ELSET=BOOM"));
        assert!(inp.contains("*SHELL SECTION"));
        assert_eq!(inp.contains("*COMPLEX FREQUENCY, CORIOLIS"), k > 0);
        assert_eq!(inp.contains("CENTRIF"), k > 0);
    }
    assert!(!out_dir.join("boom_3.inp").exists());
}

#[test]
fn cli_writes_a_solid_rectangle_deck_and_refuses_shells_for_it() {
    let dir = tempfile::tempdir().expect("tempdir");
    let request = r#"{"boom":{"length_m":0.5,"section":{"kind":"rectangle","width_m":0.02,"height_m":0.004}}}"#;
    let d = dir.path().to_str().expect("utf-8 path");
    let out = export_stdin(request, &["--out", d, "--element", "solid"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let inp = std::fs::read_to_string(dir.path().join("boom_0.inp")).expect("deck");
    assert!(inp.contains("*ELEMENT, TYPE=C3D20R, ELSET=BOOM"));
    assert!(inp.contains("*SOLID SECTION, ELSET=BOOM"));
    let out = export_stdin(request, &["--out", d]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("/boom/section/kind"));
}

#[test]
fn cli_names_the_invalid_field_and_exits_with_2() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path().to_str().expect("utf-8 path");
    for (input, field) in [
        (r#"{"boom":{"length_m":-1}}"#, "/boom/length_m"),
        (
            r#"{"material":{"poisson_ratio":0.7}}"#,
            "/material/poisson_ratio",
        ),
        (r#"{"boom":{"lenght_m":1}}"#, "lenght_m"),
    ] {
        let out = export_stdin(input, &["--out", d]);
        assert_eq!(out.status.code(), Some(2), "{input}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(field), "{input}: {err}");
    }
}

/// Euler-Bernoulli: `f1 = (1.8751^2 / 2 pi) sqrt(E I / (rho A L^4))`.
#[test]
fn coarse_rectangle_cantilever_in_ccx_matches_euler_bernoulli() {
    let Some(ccx) = ccx_or_skip() else {
        return;
    };
    let (l, b, h) = (0.5, 0.02, 0.004);
    let mut req = paper_preset();
    req.boom.length_m = l;
    req.boom.section = SectionInput::Rectangle {
        width_m: b,
        height_m: h,
        rotation_rad: 0.0,
    };
    req.spin = SpinInput {
        values_rad_s: Some(vec![0.0]),
        ..SpinInput::default()
    };
    let opts = DeckOptions {
        element: ElementFamily::Solid,
        elements_along: Some(20),
        elements_across: Some(2),
        elements_through: Some(1),
        root_grading_exponent: 1.0,
        modes: Some(2),
        basis_modes: Some(4),
        ..DeckOptions::default()
    };
    let deck = write_deck(&req, &opts).expect("deck");
    let dir = tempfile::tempdir().expect("tempdir");
    let r = run_deck(&ccx, dir.path(), &deck.files[0], 1).expect("ccx run");
    let (e, rho) = (req.material.youngs_modulus_pa, req.material.density_kg_m3);
    let i = b * h.powi(3) / 12.0;
    let f_eb = 1.875104f64.powi(2) / (2.0 * PI) * (e * i / (rho * b * h * l.powi(4))).sqrt();
    // The first two modes bend about the thin (z) and the wide (x) direction.
    let f_eb_strong = f_eb * b / h;
    let f = &r.frequencies.undamped_hz;
    // 20 x 2 x 1 C3D20R is stiff by about 0.7 % (40 x 4 x 2: +0.3 %, converging to about
    // +0.2 %, the clamp's restraint of the anticlastic curvature): a 1.5 % tolerance.
    for (got, want) in [(f[0], f_eb), (f[1], f_eb_strong)] {
        assert!(
            ((got - want) / want).abs() < 0.015,
            "ccx {got} Hz, Euler-Bernoulli {want} Hz"
        );
    }
}

/// The two-pass run (static pass, joint forces, springs) goes through ccx for a tip body.
#[test]
fn two_pass_run_with_a_tip_body_goes_through_ccx() {
    let Some(ccx) = ccx_or_skip() else {
        return;
    };
    let mut req = paper_preset();
    req.boom.length_m = 0.5;
    req.boom.section = SectionInput::Rectangle {
        width_m: 0.02,
        height_m: 0.004,
        rotation_rad: 0.2,
    };
    req.tip_load = Some(TipLoadInput::default());
    req.spin = SpinInput {
        values_rad_s: Some(vec![10.0]),
        ..SpinInput::default()
    };
    let opts = DeckOptions {
        element: ElementFamily::Solid,
        elements_along: Some(8),
        elements_across: Some(2),
        elements_through: Some(1),
        modes: Some(3),
        basis_modes: Some(6),
        ..DeckOptions::default()
    };
    let deck = write_deck(&req, &opts).expect("deck");
    let dir = tempfile::tempdir().expect("tempdir");
    let one = run_deck(&ccx, dir.path(), &deck.files[0], 1).expect("one pass");
    let two = run_deck_two_pass(&ccx, dir.path(), &deck.files[0], 1).expect("two passes");
    let k = two.joint_stiffness.expect("joint stiffness");
    assert!(k.iter().flatten().all(|v| v.is_finite()));
    assert_eq!(two.frequencies.gyroscopic_hz.len(), 3);
    // The joint correction is small for a solid strip; the modes stay put to 5 %.
    for (a, b) in one
        .frequencies
        .best_hz()
        .iter()
        .zip(two.frequencies.best_hz())
    {
        assert!(((a - b) / a).abs() < 0.05, "{a} {b}");
    }
}

/// `ccx`, or `None` (the run is skipped) where it is not installed; `.ci/run` installs it and
/// sets `BOOMCUF_REQUIRE_CCX`, so there a missing `ccx` fails the test instead.
fn ccx_or_skip() -> Option<std::path::PathBuf> {
    let ccx = find_ccx();
    if ccx.is_none() {
        assert!(
            std::env::var_os("BOOMCUF_REQUIRE_CCX").is_none(),
            "BOOMCUF_REQUIRE_CCX is set but ccx is not installed (apt-get install calculix-ccx)"
        );
        println!("ccx is not installed: skipping the CalculiX run (apt-get install calculix-ccx)");
    }
    ccx
}

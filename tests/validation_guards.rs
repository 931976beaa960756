//! The guards of the linearization and the model's flags: the static deflection under the centrifugal load
//! against Euler-Bernoulli beam theory, the root reactions against the whole centrifugal load
//! (exact equilibrium), the open-arc torsion order flag, the spin axis normal to the boom or along it, the
//! axis-aware tip-load note and the linearization warning.

use boomcuf::analysis::result::StaticResponse;
use boomcuf::analysis::{parse_request, run, validate, AnalysisResult, Limits};

fn solve(json: &str) -> AnalysisResult {
    let req = parse_request(json).expect("parses");
    validate(&req, &Limits::default()).expect("valid");
    run(&req).expect("runs")
}

fn statics(r: &AnalysisResult) -> &StaticResponse {
    r.static_response.as_ref().expect("static response")
}

/// A steel rectangle (20 mm along x, 5 mm along z), 1 m long on a hub of radius 0.5 m spun
/// about x, with a 0.1 kg tip cube (10 mm) offset by `d` = 10 mm along z: the body's
/// centrifugal force `m Omega^2 (0, R + l/2, d)` (R = r0 + L) acts at the tip centroid with the
/// moment `M_x = -m Omega^2 d R` about it, and the boom's own load is self-balanced across
/// each section. Euler-Bernoulli: `w(L) = m d Omega^2 (L^3 / 3 - R L^2 / 2) / (E I)`,
/// `I = b h^3 / 12`.
fn rectangle(top_rad_s: f64) -> String {
    format!(
        r#"{{"boom":{{"length_m":1.0,"section":{{"kind":"rectangle","width_m":0.02,"height_m":0.005}}}},
            "model":{{"expansion":{{"order":3}},"elements":{{"count":20}}}},
            "tip_load":{{"mass_kg":0.1,"size":{{"along_y_m":0.01,"along_x_m":0.01,"along_z_m":0.01}},"offset_m":[0,0,0.01]}},
            "hub":{{"base_radius_m":0.5}},
            "spin":{{"values_rad_s":[0,{top_rad_s}]}},
            "output":{{"modes":3}}}}"#
    )
}

#[test]
fn tip_deflection_is_the_euler_bernoulli_value_and_scales_with_omega_squared() {
    let (e, b, h, l, r0, m, d): (f64, f64, f64, f64, f64, f64, f64) =
        (200e9, 0.02, 0.005, 1.0, 0.5, 0.1, 0.01);
    let ei = e * b * h * h * h / 12.0;
    let tip_radius = r0 + l;
    for omega in [5.0f64, 10.0] {
        let r = solve(&rectangle(omega));
        let s = statics(&r);
        assert_eq!(s.spin_rad_s, omega);
        let w = m * d * omega * omega * (l.powi(3) / 3.0 - tip_radius * l * l / 2.0) / ei;
        let got = s.tip_deflection_m[2];
        // 1 %: shear deformation and the section's own in-plane load are far below it.
        assert!(
            (got / w - 1.0).abs() < 1e-2,
            "Omega = {omega}: w(L) = {got:e} m, Euler-Bernoulli {w:e} m"
        );
        assert!(s.tip_deflection_m[0].abs() < 1e-9 * got.abs());
        assert_eq!(s.tip_deflection_transverse_m, got.abs());
    }
    // Linear in Omega^2 (the solve is linear about the undeformed boom): exactly 4 times.
    let (a, b) = (solve(&rectangle(5.0)), solve(&rectangle(10.0)));
    for k in 0..3 {
        let (sa, sb) = (statics(&a), statics(&b));
        let ratio = sb.tip_deflection_m[k] / sa.tip_deflection_m[k];
        if sa.tip_deflection_m[k].abs() > 1e-12 {
            assert!((ratio - 4.0).abs() < 1e-8, "component {k}: {ratio}");
        }
    }
}

/// The tension `m Omega^2 R` against the bending stiffness, `T L^2 / EI`, is about 0.36 at
/// 10 rad/s here: including `Omega^2 K_2` changes the deflection far beyond 10 %, and the
/// result says so.
#[test]
fn an_eccentric_tip_under_strong_tension_is_flagged_as_doubtful() {
    let r = solve(&rectangle(10.0));
    let s = statics(&r);
    assert!(s.linearization_doubtful, "{s:?}");
    let stiff = s
        .tip_deflection_stiffened_m
        .expect("K(Omega) positive definite");
    assert!(stiff[2].abs() < 0.9 * s.tip_deflection_m[2].abs(), "{s:?}");
    assert!(
        r.notes
            .iter()
            .any(|n| n.contains("linearization about the undeformed boom is doubtful")),
        "{:?}",
        r.notes
    );
}

/// The paper's bare boom: the centrifugal load is symmetric, its transverse tip deflection is
/// round-off and section distortion (below a micrometre), and nothing is flagged.
#[test]
fn the_paper_boom_is_not_flagged() {
    let r = solve(
        r#"{"model":{"expansion":{"order":5},"elements":{"count":8}},
            "spin":{"values_rad_s":[0,20]},"output":{"modes":3}}"#,
    );
    let s = statics(&r);
    assert!(!s.linearization_doubtful);
    assert!(s.tip_deflection_transverse_m < 1e-6, "{s:?}");
    assert!(!r.notes.iter().any(|n| n.contains("doubtful")));
}

/// The hub's reaction balances the whole centrifugal load: force `-Omega^2 (I - n n^T) sum m
/// r_cm` and moment `-Omega^2 int rho r x (I - n n^T) R dV` about the root centroid, which for
/// a body offset normal to the boom is `r0 m_t Omega^2 (offset x n)`-like (worked out per axis
/// below). Exact equilibrium: to round-off (1e-9 of the force).
#[test]
fn root_reactions_balance_the_centrifugal_load() {
    let (l, r0, omega, ly, off) = (1.2, 1.2, 15.0, 0.02, 0.004);
    // Axis x with the body offset along z; axis z with it offset along x.
    for (axis, offset, radial) in [
        ([1.0, 0.0, 0.0], [0.0, 0.0, off], 2),
        ([0.0, 0.0, 1.0], [off, 0.0, 0.0], 0),
    ] {
        let json = format!(
            r#"{{"model":{{"expansion":{{"order":5}},"elements":{{"count":8}}}},
                "tip_load":{{"mass_ratio":2,"offset_m":{offset:?}}},
                "hub":{{"base_radius_m":{r0},"spin_axis":{axis:?}}},
                "spin":{{"values_rad_s":[0,{omega}]}},"output":{{"modes":3}}}}"#
        );
        let r = solve(&json);
        let s = statics(&r);
        let mb = r.model.boom_mass_kg;
        let mt = 2.0 * mb;
        let w2 = omega * omega;
        let fy = w2 * (mb * (r0 + 0.5 * l) + mt * (r0 + l + 0.5 * ly));
        let f_off = w2 * mt * off;
        let scale = fy;
        let f = s.root_reaction_force_n;
        assert!((f[1] + fy).abs() < 1e-9 * scale, "{axis:?}: {f:?} vs {fy}");
        assert!((f[radial] + f_off).abs() < 1e-9 * scale, "{axis:?}: {f:?}");
        assert!(f[2 - radial].abs() < 1e-9 * scale, "{axis:?}: {f:?}");
        // Moment about the root centroid: the boom's load is radial through the centroid
        // line; the body's moment is -r0 m_t Omega^2 off about x (axis x, offset z) and
        // +r0 m_t Omega^2 off about z (axis z, offset x); the reaction is its negative.
        let mo = s.root_reaction_moment_n_m;
        let expected = if radial == 2 {
            [r0 * f_off, 0.0, 0.0]
        } else {
            [0.0, 0.0, -r0 * f_off]
        };
        for k in 0..3 {
            assert!(
                (mo[k] - expected[k]).abs() < 1e-9 * scale * l,
                "{axis:?}: moment {mo:?} vs {expected:?}"
            );
        }
    }
}

/// Radial (normal to the boom) and axial (along it, root on the axis) spin axes are accepted;
/// an oblique one is refused because its straight boom is no equilibrium, and an axial one
/// with a base radius because an axial boom's root is on the axis (docs/theory.md 1, 4.8).
#[test]
fn oblique_spin_axes_are_refused_radial_and_axial_ones_accepted() {
    for axis in ["[0.6,0.1,0.8]", "[1,1e-6,0]", "[1e-6,1,0]"] {
        let req = parse_request(&format!(r#"{{"hub":{{"spin_axis":{axis}}}}}"#)).expect("parses");
        let errors = validate(&req, &Limits::default()).expect_err("refused");
        assert_eq!(errors.len(), 1, "{errors:?}");
        assert_eq!(errors[0].pointer, "/hub/spin_axis");
        let m = &errors[0].message;
        assert!(
            m.contains("perpendicular to the boom (y) or along it")
                && m.contains("<= 1e-9")
                && m.contains("not an equilibrium"),
            "{m}"
        );
    }
    for axis in [
        "[1,0,0]",
        "[0,0,1]",
        "[0.6,0,0.8]",
        "[2,1e-10,0]",
        "[0,1,0]",
        "[0,-3,0]",
        "[1e-10,1,0]",
    ] {
        let req = parse_request(&format!(r#"{{"hub":{{"spin_axis":{axis}}}}}"#)).expect("parses");
        assert!(validate(&req, &Limits::default()).is_ok(), "{axis}");
    }
    for (hub, pointer) in [
        (r#""base_radius_m":0.1"#, "/hub/base_radius_m"),
        (r#""base_radius_ratio":1"#, "/hub/base_radius_ratio"),
    ] {
        let req =
            parse_request(&format!(r#"{{"hub":{{{hub},"spin_axis":[0,1,0]}}}}"#)).expect("parses");
        let errors = validate(&req, &Limits::default()).expect_err("refused");
        assert_eq!(errors.len(), 1, "{errors:?}");
        assert_eq!(errors[0].pointer, pointer);
        assert!(
            errors[0]
                .message
                .contains("must be 0 with the spin axis along the boom"),
            "{}",
            errors[0].message
        );
    }
}

/// Orders below 5 on an open arc run (every request valid before stays valid) but say that
/// torsion is not resolved; order 5 does not; rectangles and tubes are not under the rule.
#[test]
fn low_orders_on_an_open_arc_are_flagged_not_refused() {
    let arc = |n: usize| {
        solve(&format!(
            r#"{{"model":{{"expansion":{{"order":{n}}},"elements":{{"count":4}}}},"output":{{"modes":3}}}}"#
        ))
    };
    for n in [2, 4] {
        let r = arc(n);
        assert!(!r.model.expansion.torsion_resolved);
        assert_eq!(r.model.expansion.torsion_min_order, 5);
        assert!(
            r.notes
                .iter()
                .any(|s| s.contains("does not resolve open-section torsion")),
            "{:?}",
            r.notes
        );
    }
    let r = arc(5);
    assert!(r.model.expansion.torsion_resolved);
    assert!(!r.notes.iter().any(|s| s.contains("open-section torsion")));
    let rect = solve(
        r#"{"boom":{"length_m":1.0,"section":{"kind":"rectangle","width_m":0.02,"height_m":0.005}},
            "model":{"expansion":{"order":2},"elements":{"count":4}},"output":{"modes":3}}"#,
    );
    assert!(rect.model.expansion.torsion_resolved);
    assert_eq!(rect.model.expansion.torsion_min_order, 1);
}

/// With the spin axis along z the tip body's extent along the axis is its z edge: a box long
/// along z softens torsion, `m (h^2 - w^2) / 12 < 0` with `w = l_z`, `h = l_x`.
#[test]
fn the_tip_load_note_uses_the_actual_spin_axis() {
    let r = solve(
        r#"{"model":{"expansion":{"order":5},"elements":{"count":4}},
            "tip_load":{"mass_kg":0.012,"size":{"along_y_m":0.01,"along_x_m":0.01,"along_z_m":0.1}},
            "hub":{"spin_axis":[0,0,1]},"output":{"modes":3}}"#,
    );
    let note = r
        .notes
        .iter()
        .find(|n| n.starts_with("Tip load"))
        .expect("tip note");
    let expected = 0.012 * (0.01f64.powi(2) - 0.1f64.powi(2)) / 12.0;
    assert!(
        note.contains(&format!("{expected:.3e}")) && note.contains("w = 1.0000e-1 m"),
        "{note} (expected {expected:.3e})"
    );
}

/// Valid requests that failed or crashed inside an eigen-solve: 60 modes of the paper's boom at
/// rest ("shifted stiffness ... not positive definite (sigma = 0)": the reduced basis of 224
/// vectors was not `M`-orthonormal) and a tiny model forced to the sparse solver (faer's
/// Krylov-Schur panicked below its space's size). Both run now; the 60 frequencies rise.
#[test]
fn many_modes_at_rest_and_tiny_sparse_models_run() {
    let r = solve(r#"{"spin":{"values_rad_s":[0]},"output":{"modes":60}}"#);
    let f: Vec<f64> = r.spin_points[0]
        .modes
        .iter()
        .map(|m| m.frequency_hz)
        .collect();
    assert_eq!(f.len(), 60);
    assert!(f.windows(2).all(|w| w[0] <= w[1]), "{f:?}");
    assert!((f[0] - 3.1302).abs() < 1e-3, "{}", f[0]);
    for (count, kind, order) in [(2, "B2", 1), (1, "B3", 1), (3, "B2", 2)] {
        let r = solve(&format!(
            r#"{{"model":{{"eigen_solver":"sparse","elements":{{"count":{count},"kind":"{kind}"}},"expansion":{{"order":{order}}}}}}}"#
        ));
        assert!(!r.spin_points[0].modes.is_empty());
    }
}

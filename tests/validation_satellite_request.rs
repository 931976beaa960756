//! The satellite through the request (docs/satellite.md): the CubeSat preset and its what-ifs
//! run by `analysis::run`, judged against the rigid satellite's theory and against the
//! clamped analysis of the same result. Each check states its tolerance.

use boomcuf::analysis::request::{SpinInput, SpinModelInput};
use boomcuf::analysis::result::ModeShapeModel;
use boomcuf::analysis::{cubesat_preset, run, validate, AnalysisRequest, Limits, Stability};
use std::f64::consts::PI;

/// The CubeSat at 0, 10 and 20 rad/s with four boom modes (a few seconds).
fn small(mut r: AnalysisRequest) -> AnalysisRequest {
    r.spin = SpinInput {
        values_rad_s: Some(vec![0.0, 10.0, 20.0]),
        ..SpinInput::default()
    };
    r.output.modes = 4;
    r.output.error_estimate = false;
    r
}

fn with_hub_inertia(inertia: [f64; 3]) -> AnalysisRequest {
    let mut r = small(cubesat_preset());
    if let Some(s) = r.satellite.as_mut() {
        s.hub.inertia_kg_m2 = [
            [inertia[0], 0.0, 0.0],
            [0.0, inertia[1], 0.0],
            [0.0, 0.0, inertia[2]],
        ];
    }
    r
}

fn solve(r: &AnalysisRequest) -> boomcuf::analysis::result::SatelliteResult {
    validate(r, &Limits::default()).expect("valid");
    run(r).expect("run").satellite.expect("satellite section")
}

/// The major-axis CubeSat: the nutation in the spinning frame is the rigid satellite's,
/// `Omega sqrt((I3 - I1)(I3 - I2)/(I1 I2))`, moved by the booms' flexibility by less than
/// 0.5 % (measured 0.086 % at 10 rad/s and 0.35 % at 20 rad/s, where the nutation, 2.8 Hz,
/// is above the first boom modes, 1.9 Hz); forward, seen
/// from inertial space at `w + Omega` (1e-12); with 0.5 % modal damping it decays, and the
/// verdict is the energy-sink rule's.
#[test]
fn the_cubesat_is_a_stable_major_axis_spinner_with_the_rigid_nutation() {
    let s = solve(&small(cubesat_preset()));
    assert_eq!(s.spin_axis_is, "major");
    assert_eq!((s.booms, s.distinct_booms), (2, 1));
    let ratio = s.rigid_nutation_ratio.expect("ratio");
    for p in &s.spin_points[1..] {
        let nut = p.nutation.as_ref().expect("nutation");
        let rigid_hz = ratio * p.spin_rad_s / (2.0 * PI);
        let rel = (nut.frequency_hz - rigid_hz).abs() / rigid_hz;
        println!(
            "{} rad/s: nutation {:.6} Hz, rigid {rigid_hz:.6} Hz ({rel:.2e}); damped Re {:?}",
            p.spin_rad_s, nut.frequency_hz, p.damped_nutation_real_part_per_s
        );
        assert!(
            rel < 5e-3,
            "nutation {} vs rigid {rigid_hz}",
            nut.frequency_hz
        );
        assert_eq!(nut.whirl, "forward");
        let inertial = nut.inertial_frequency_hz.expect("inertial");
        let expected = nut.frequency_hz + p.spin_rad_s / (2.0 * PI);
        assert!((inertial - expected).abs() < 1e-12 * expected);
        let tilt = p.tilt.as_ref().expect("tilt");
        assert!((tilt.frequency_hz * 2.0 * PI - p.spin_rad_s).abs() < 1e-6 * p.spin_rad_s);
        assert!(p.damped_nutation_real_part_per_s.expect("damped") < 0.0);
        assert!(p.undamped_stable);
        // Every boom mode is damped by the booms' 0.5 %, by less where the hub moves.
        for m in &p.modes {
            let zeta = m.damping_ratio.expect("damping ratio");
            assert!(zeta > 0.0 && zeta < 0.01, "{} Hz: {zeta}", m.frequency_hz);
        }
    }
    assert_eq!(s.spin_points[0].nutation, None, "no nutation at rest");
    assert_eq!(
        (s.stability.verdict.as_str(), s.stability.rule.as_str()),
        ("stable", "energy_sink")
    );
}

/// A hub long along the spin axis (a pencil spun about its long axis, Explorer 1's mistake):
/// the minor axis. Undamped it is stable (gyroscopic); with the booms' damping the nutation
/// grows, and the energy-sink rule says so.
#[test]
fn a_minor_axis_spinner_with_damped_booms_is_flagged_by_the_energy_sink_rule() {
    let r = with_hub_inertia([1.0, 0.01, 1.0]);
    let s = solve(&r);
    assert_eq!(s.spin_axis_is, "minor");
    for p in &s.spin_points[1..] {
        println!(
            "{} rad/s: nutation {:?}, damped Re {:?}, estimate {:?}",
            p.spin_rad_s,
            p.nutation.as_ref().map(|n| n.frequency_hz),
            p.damped_nutation_real_part_per_s,
            p.energy_sink_estimate_per_s
        );
        assert!(
            p.undamped_stable,
            "undamped minor-axis spin is gyroscopically stable"
        );
        assert!(p.damped_nutation_real_part_per_s.expect("damped") > 0.0);
    }
    assert_eq!(
        (s.stability.verdict.as_str(), s.stability.rule.as_str()),
        ("unstable", "energy_sink")
    );
    assert_eq!(s.stability.first_unstable_spin_rad_s, Some(10.0));
    // The instability range: the nutation's, over every spinning point; no onset bisected,
    // since there is no nutation at rest to be stable.
    let nutation = s
        .branches
        .iter()
        .position(|b| b.label == "nutation")
        .expect("nutation branch");
    assert_eq!(s.instability_ranges.len(), 1, "{:?}", s.instability_ranges);
    let range = &s.instability_ranges[0];
    assert_eq!(range.branch, nutation);
    assert_eq!((range.from_rad_s, range.to_rad_s), (10.0, 20.0));
    assert_eq!((range.onset_rad_s, range.end_rad_s), (None, None));
    // Without damping the verdict is the undamped one, with the warning.
    let mut undamped = r.clone();
    if let Some(sat) = undamped.satellite.as_mut() {
        sat.damping = None;
    }
    let u = solve(&undamped);
    assert_eq!(
        (u.stability.verdict.as_str(), u.stability.rule.as_str()),
        ("stable", "undamped")
    );
    assert!(
        u.stability.explanation.contains("minor axis"),
        "{}",
        u.stability.explanation
    );
}

/// The spin axis between the other two principal moments: the rigid spin diverges, a real
/// nutation root, found by the undamped rule whatever the damping.
#[test]
fn an_intermediate_axis_spin_is_unstable_by_the_undamped_rule() {
    let s = solve(&with_hub_inertia([0.05, 0.1, 0.12]));
    assert_eq!(s.spin_axis_is, "intermediate");
    assert_eq!(s.rigid_nutation_ratio, None);
    assert!(s.spin_points[1..].iter().all(|p| !p.undamped_stable));
    assert_eq!(
        (s.stability.verdict.as_str(), s.stability.rule.as_str()),
        ("unstable", "undamped")
    );
    assert_eq!(s.stability.first_unstable_spin_rad_s, Some(10.0));
    // A real nutation root: a divergent range of the nutation branch.
    assert!(
        s.instability_ranges
            .iter()
            .any(|r| r.kind == Stability::Divergent
                && s.branches[r.branch].label == "nutation"
                && r.from_rad_s == 10.0),
        "{:?}",
        s.instability_ranges
    );
}

/// A boom that diverges on the satellite: the paper's boom with a heavy tip box reaching
/// back along the boom (`tests/validation_divergence.rs`: its clamped divergence speeds are
/// exact by the inertia count, the lowest 4.35 rad/s, torsion), one boom on a hub of 1e6 kg
/// m^2, swept at 0 to 6 rad/s in steps of 1. The coupled model finds the same instability by
/// itself: a divergent range of its torsion branch from 5 rad/s, its onset bisected between 4
/// and 5 rad/s on the coupled model (eight halvings: to 1/512 of the step either side) and
/// equal to the clamped comparison's exact speed within that (measured 4.3535 against 4.3522
/// rad/s), both with the hub's spin prescribed and free (the huge hub barely turns).
#[test]
fn a_divergence_of_the_boom_on_the_satellite_has_its_onset_bisected_on_the_coupled_model() {
    use boomcuf::analysis::request::{GradingInput, TipLoadInput, TipSizeInput};
    let mut r = boomcuf::analysis::paper_preset();
    r.model.expansion.order = 3;
    r.model.elements.count = 6;
    r.model.elements.grading = GradingInput::Root;
    r.output.modes = 4;
    r.output.error_estimate = false;
    r.tip_load = Some(TipLoadInput {
        mass_ratio: Some(5.0),
        size: TipSizeInput {
            along_y_m: 0.01,
            along_x_m: 0.2,
            along_z_m: 0.01,
        },
        offset_m: [0.0, -0.3, 0.0],
        ..TipLoadInput::default()
    });
    r.spin = SpinInput {
        from_rad_s: Some(0.0),
        to_rad_s: Some(6.0),
        steps: Some(7),
        values_rad_s: None,
    };
    for spin in ["prescribed", "free"] {
        let mut q = r.clone();
        q.satellite = Some(
            serde_json::from_value(serde_json::json!({
                "spin": spin,
                "hub": {"mass_kg": 1e6, "inertia_kg_m2": [[1e6, 0, 0], [0, 1e6, 0], [0, 0, 2e6]]},
                "spin_axis": [0, 0, 1],
                "boom_pattern": {"count": 1, "radius_m": 1.2, "first_direction": [1, 0, 0]}
            }))
            .expect("the satellite parses"),
        );
        validate(&q, &Limits::default()).expect("valid");
        let result = run(&q).expect("run");
        let exact = result.critical_speeds.divergence[0].spin_rad_s;
        assert!((exact - 4.352).abs() < 1e-3, "the clamped speed {exact}");
        let s = result.satellite.expect("satellite");
        let range = s
            .instability_ranges
            .iter()
            .find(|x| x.kind == Stability::Divergent && s.branches[x.branch].class == "torsion 1")
            .unwrap_or_else(|| {
                panic!(
                    "{spin}: no divergent torsion range: {:?}",
                    s.instability_ranges
                )
            });
        assert_eq!((range.from_rad_s, range.to_rad_s), (5.0, 6.0));
        let onset = range.onset_rad_s.expect("the onset bisected");
        println!("{spin}: coupled onset {onset} rad/s, clamped exact {exact} rad/s");
        assert!((4.0..5.0).contains(&onset));
        assert!(
            (onset - exact).abs() < 1.0 / 256.0,
            "{spin}: onset {onset} against {exact}"
        );
        assert_eq!(range.end_rad_s, None, "it diverges to the top of the sweep");
    }
}

/// `spin: prescribed`: the coupled model's boom modes are the clamped boom's, each once per
/// boom, and they equal the clamped analysis of the same result (the first boom at its mount)
/// to 1e-6 relative: the satellite stage and the driver's own sweep agree (different bases:
/// the satellite's adds the root responses, the driver's is enriched by its residual checks).
#[test]
fn a_prescribed_spin_gives_the_clamped_modes_twice() {
    let mut r = small(cubesat_preset());
    if let Some(s) = r.satellite.as_mut() {
        s.spin = SpinModelInput::Prescribed;
    }
    r.output.modes = 6;
    validate(&r, &Limits::default()).expect("valid");
    let result = run(&r).expect("run");
    let s = result.satellite.as_ref().expect("satellite");
    for (p, clamped) in s.spin_points.iter().zip(&result.spin_points) {
        assert!(p.nutation.is_none() && p.tilt.is_none());
        for k in 0..3 {
            let f = clamped.modes[k].frequency_hz;
            for twin in [&p.modes[2 * k], &p.modes[2 * k + 1]] {
                let rel = (twin.frequency_hz - f).abs() / f;
                assert!(
                    rel < 1e-6,
                    "{} rad/s mode {k}: satellite {} vs clamped {f} Hz",
                    p.spin_rad_s,
                    twin.frequency_hz
                );
                assert_eq!(twin.hub_share, 0.0);
            }
        }
    }
}

/// Four equal booms instead of two (the `--booms` what-if): a symmetric pattern keeps the
/// spin axis principal; the cyclic family `2` (no hub participation) appears, at the clamped
/// frequencies (1e-6) with no hub share (1e-9).
#[test]
fn four_booms_have_a_family_without_the_hub_at_the_clamped_frequencies() {
    let mut r = small(cubesat_preset());
    if let Some(p) = r.satellite.as_mut().and_then(|s| s.boom_pattern.as_mut()) {
        p.count = 4;
    }
    r.output.modes = 8;
    validate(&r, &Limits::default()).expect("valid");
    let result = run(&r).expect("run");
    let s = result.satellite.as_ref().expect("satellite");
    assert_eq!((s.booms, s.distinct_booms), (4, 1));
    let clamped: Vec<f64> = result.spin_points[1]
        .modes
        .iter()
        .map(|m| m.frequency_hz)
        .collect();
    let family2: Vec<_> = s.spin_points[1]
        .modes
        .iter()
        .filter(|m| m.symmetry_family == Some(2))
        .collect();
    assert!(
        !family2.is_empty(),
        "no family-2 mode among {:?}",
        s.spin_points[1].modes
    );
    for m in family2 {
        let nearest = clamped
            .iter()
            .copied()
            .min_by(|a, b| {
                (a - m.frequency_hz)
                    .abs()
                    .total_cmp(&(b - m.frequency_hz).abs())
            })
            .expect("clamped");
        assert!(
            (m.frequency_hz - nearest).abs() < 1e-6 * nearest,
            "family 2 at {} Hz, clamped {nearest}",
            m.frequency_hz
        );
        assert!(m.hub_share < 1e-9, "hub share {}", m.hub_share);
    }
}

/// `boomcuf preset cubesat --booms 4 --hub-inertia-kg-m2 1,0.8,1 --spin 8,10`: a minor-axis
/// spinner whose nutation (0.10 Hz) is far below the booms (1.4 Hz). The root called the
/// nutation was a boom mode (hub share 0, damped `Re < 0`) and the satellite was reported
/// stable; the nutation is the root with the rigid motion (rigid share near 1, hub share 0.91,
/// backward), the boom modes have none (below 1e-3), and with the booms' damping it grows:
/// unstable by the energy-sink rule, as the rigid-body rule says.
#[test]
fn a_slow_minor_axis_nutation_is_not_taken_for_a_boom_mode() {
    let mut r = with_hub_inertia([1.0, 0.8, 1.0]);
    if let Some(p) = r.satellite.as_mut().and_then(|s| s.boom_pattern.as_mut()) {
        p.count = 4;
    }
    r.spin = SpinInput {
        values_rad_s: Some(vec![8.0, 10.0]),
        ..SpinInput::default()
    };
    let s = solve(&r);
    assert_eq!(s.spin_axis_is, "minor");
    for p in &s.spin_points {
        let nut = p.nutation.as_ref().expect("nutation");
        println!(
            "{} rad/s: nutation {:.5} Hz (rigid share {:.4}, hub share {:.3}, {}), Euler {:?} Hz, damped Re {:?}",
            p.spin_rad_s, nut.frequency_hz, nut.rigid_share, nut.hub_share, nut.whirl,
            p.rigid_nutation_hz, p.damped_nutation_real_part_per_s
        );
        assert!(nut.frequency_hz < 0.2, "the nutation is the slow root");
        assert!(nut.rigid_share > 0.99 && nut.hub_share > 0.8);
        assert_eq!(nut.whirl, "backward");
        assert!(p.modes.iter().all(|m| m.rigid_share < 1e-3));
        assert!(p.damped_nutation_real_part_per_s.expect("damped") > 0.0);
        // The first-order estimate has the damped root's sign and size (20 %).
        let (re, est) = (
            p.damped_nutation_real_part_per_s.unwrap_or(0.0),
            p.energy_sink_estimate_per_s.expect("estimate"),
        );
        assert!((est - re).abs() < 0.2 * re.abs(), "{est} vs {re}");
    }
    assert_eq!(
        (s.stability.verdict.as_str(), s.stability.rule.as_str()),
        ("unstable", "energy_sink")
    );
    assert_eq!(s.stability.decided_by.as_deref(), Some("nutation"));
    assert!(s.stability.rigid_body_rule.starts_with("unstable"));
    assert!(s.stability.nutation_time_constant_s.expect("time constant") > 0.0);
    // A growing nutation: negative damping ratio and log decrement, each the other's by
    // delta = 2 pi zeta / sqrt(1 - zeta^2) (to round-off), from the decisive point's root.
    let zeta = s.stability.nutation_damping_ratio.expect("damping ratio");
    let delta = s.stability.nutation_log_decrement.expect("log decrement");
    assert!(zeta < 0.0 && delta < 0.0, "{zeta} {delta}");
    let from_zeta = 2.0 * std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt();
    assert!(
        (delta - from_zeta).abs() < 1e-12 * delta.abs().max(1.0),
        "{delta} vs {from_zeta}"
    );
    let at = s
        .spin_points
        .iter()
        .find(|p| Some(p.spin_rad_s) == s.stability.at_spin_rad_s)
        .expect("the decisive point");
    let (re, f) = (
        at.damped_nutation_real_part_per_s.expect("Re"),
        at.damped_nutation_frequency_hz.expect("f"),
    );
    assert!(
        (delta + re / f).abs() < 1e-12 * delta.abs(),
        "{delta} vs {re} / {f}"
    );
}

/// Two booms on an isotropic hub of 100 and 1000 kg m^2: the coupled list shrank to 6 modes,
/// then to 1, with `nutation: null` (the inverted solve about zero dropped every boom mode as
/// unresolved next to the slow nutation). Every asked mode is there now, and the nutation is
/// the real root of the (barely) intermediate axis with the rigid motion (rigid share above
/// 0.99). The axis is intermediate by 1.85e-6 kg m^2 (the booms' section), and the steel
/// booms' deformation under spin moves that difference: the root departs from Euler's
/// `Omega sqrt(-p)` by a fraction that grows as `Omega^2` (measured at 100 kg m^2: 4.6 % at
/// 10 rad/s, 13.7 % at 20 rad/s, a ratio of 2.97; checked: below 10 % at 10 rad/s, and the ratio
/// between 2.5 and 4.5). The stiff booms of `tests/validation_satellite_property.rs`
/// agree with Euler to 1e-3.
#[test]
fn a_huge_isotropic_hub_keeps_every_mode_and_its_nutation() {
    for j in [100.0, 1000.0] {
        let s = solve(&with_hub_inertia([j, j, j]));
        let [i1, i2, i3] = s.principal_inertias_kg_m2;
        let p_rigid = (i3 - i1) * (i3 - i2) / (i1 * i2);
        let mut departure = Vec::new();
        for p in &s.spin_points {
            assert_eq!(p.modes.len(), 4, "J = {j}, {} rad/s", p.spin_rad_s);
            if p.spin_rad_s == 0.0 {
                continue;
            }
            let nut = p.nutation.as_ref().expect("nutation");
            assert!(
                nut.rigid_share > 0.99 && nut.real_part_rad_s > 0.0,
                "{nut:?}"
            );
            let euler = p.spin_rad_s * p_rigid.abs().sqrt();
            let got = if p_rigid < 0.0 {
                nut.real_part_rad_s
            } else {
                nut.frequency_hz * 2.0 * PI
            };
            println!(
                "J = {j}: {} rad/s nutation {got:.4e} rad/s, Euler {euler:.4e}",
                p.spin_rad_s
            );
            departure.push((got - euler).abs() / euler);
        }
        println!("J = {j}: departures from Euler at 10 and 20 rad/s {departure:?}");
        assert!(departure[0] < 0.1, "{departure:?}");
        let growth = departure[1] / departure[0];
        assert!((2.5..4.5).contains(&growth), "{departure:?}");
        assert!(s.notes.is_empty(), "{:?}", s.notes);
    }
}

/// An intermediate axis with damping: the real nutation root and its first-order damping
/// estimate. With `y^H` in place of the left vector the estimate had the wrong sign; with the
/// left vector it has the damped root's shift to 20 %.
#[test]
fn the_energy_sink_estimate_of_a_real_root_has_the_damped_roots_sign() {
    let s = solve(&with_hub_inertia([0.05, 0.1, 0.12]));
    assert_eq!(s.spin_axis_is, "intermediate");
    for p in &s.spin_points[1..] {
        let nut = p.nutation.as_ref().expect("nutation");
        let damped = p.damped_nutation_real_part_per_s.expect("damped");
        let shift = damped - nut.real_part_rad_s;
        let est = p.energy_sink_estimate_per_s.expect("estimate");
        println!(
            "{} rad/s: real root {:.6e}, damped {damped:.6e} (shift {shift:.3e}), estimate {est:.3e}",
            p.spin_rad_s, nut.real_part_rad_s
        );
        assert!(
            est * shift > 0.0 && (est - shift).abs() < 0.2 * shift.abs(),
            "{est} vs {shift}"
        );
    }
}

/// The coupled modes followed through the sweep by MAC: the CubeSat at 0-20 rad/s in 11
/// points. Every boom branch joins with MAC at least 0.5 and keeps its symmetry family; the
/// nutation and the tilt have branches of their own at every spinning point (the tilt at
/// `Omega`); each crossing names a branch reported on both sides of it, at the engine-order
/// line's frequency.
#[test]
fn the_coupled_modes_are_tracked_as_branches() {
    let mut r = cubesat_preset();
    r.spin = SpinInput {
        from_rad_s: Some(0.0),
        to_rad_s: Some(20.0),
        steps: Some(11),
        ..SpinInput::default()
    };
    r.output.modes = 6;
    r.output.error_estimate = false;
    let s = solve(&r);
    let tilt = s.branches.iter().find(|b| b.label == "tilt").expect("tilt");
    let nut = s
        .branches
        .iter()
        .find(|b| b.label == "nutation")
        .expect("nutation");
    for (p, point) in s.spin_points.iter().enumerate() {
        assert_eq!(tilt.frequency_hz[p].is_some(), point.spin_rad_s > 0.0);
        assert_eq!(nut.frequency_hz[p].is_some(), point.spin_rad_s > 0.0);
        if let Some(f) = tilt.frequency_hz[p] {
            assert!((f * 2.0 * PI - point.spin_rad_s).abs() < 1e-6 * point.spin_rad_s);
        }
        for m in &point.modes {
            let b = &s.branches[m.branch];
            assert_eq!(b.frequency_hz[p], Some(m.frequency_hz));
            assert!(b.label.starts_with("coupled branch"), "{}", b.label);
        }
    }
    for b in s.branches.iter().filter(|b| b.label.starts_with("coupled")) {
        if let Some(mac) = b.min_mac {
            assert!(mac >= 0.5, "{}: {mac}", b.label);
        }
    }
    assert!(!s.crossings.is_empty());
    for c in &s.crossings {
        let b = &s.branches[c.branch];
        assert_eq!(b.label, c.branch_label);
        let p = s
            .spin_points
            .iter()
            .position(|p| p.spin_rad_s >= c.spin_rad_s)
            .expect("inside the sweep");
        assert!(p > 0 && b.frequency_hz[p].is_some() && b.frequency_hz[p - 1].is_some());
        let line = c.engine_order as f64 * c.spin_rad_s / (2.0 * PI);
        assert!((c.frequency_hz - line).abs() < 1e-12 * line.max(1.0));
    }
    println!(
        "{} branches: {:?}",
        s.branches.len(),
        s.branches
            .iter()
            .map(|b| b.label.as_str())
            .collect::<Vec<_>>()
    );
}

/// The coupled mode shapes (hub box and every boom, satellite frame) show the physics of
/// their roots: the tilt moves the whole satellite as one rigid body (an affine field
/// `A p + b` fitted to the hub's eight corners predicts every boom point to 1e-8 of the
/// largest displacement; measured 1.4e-14: the tilt at `Omega` is an exact rigid rotation),
/// and with four equal booms the family-2 boom mode leaves the hub at rest (its corners
/// below 1e-9 of the largest displacement; measured 1.7e-14, the hub share being 1e-29). Each shape's frequency is the sweep's to 1e-6 (the shapes
/// are solved on a basis anchored at their spin rate).
#[test]
fn the_coupled_mode_shapes_move_hub_and_booms_as_their_roots_do() {
    use boomcuf::analysis::request::ModeShapeOutput;
    use boomcuf::analysis::{satellite_shapes_at, RunSettings};
    let mut r = small(cubesat_preset());
    if let Some(s) = r.satellite.as_mut() {
        if let Some(p) = s.boom_pattern.as_mut() {
            p.count = 4;
        }
    }
    let sweep = solve(&r);
    let output = ModeShapeOutput {
        spins_rad_s: vec![10.0],
        stations_along_boom: 11,
        points_across_section: 5,
    };
    let set = satellite_shapes_at(&r, 10.0, &output, &RunSettings::default()).expect("shapes");
    assert_eq!(set.model, Some(ModeShapeModel::Satellite));
    assert_eq!(set.mesh.hub_points_m.len(), 8);
    assert_eq!(set.mesh.boom_points_m.len(), 4 * 11 * 5);
    let point = &sweep.spin_points[1];
    for (shape, m) in set.modes.iter().zip(&point.modes) {
        let rel = (shape.frequency_hz / m.frequency_hz - 1.0).abs();
        assert!(
            rel < 1e-6,
            "{}: {} vs {} Hz",
            shape.label,
            shape.frequency_hz,
            m.frequency_hz
        );
    }

    // The tilt: an affine field through the hub's corners, for the real and imaginary parts.
    let tilt = set
        .modes
        .iter()
        .find(|m| m.label.starts_with("tilt"))
        .expect("the tilt's shape");
    let fit = |d: &[[f64; 3]]| -> nalgebra::Matrix3x4<f64> {
        // Least squares of d = [A | b] [p; 1] over the corners.
        let x = nalgebra::DMatrix::from_fn(8, 4, |i, j| {
            if j < 3 {
                set.mesh.hub_points_m[i][j]
            } else {
                1.0
            }
        });
        let y = nalgebra::DMatrix::from_fn(8, 3, |i, j| d[i][j]);
        let sol = x.svd(true, true).solve(&y, 1e-12).expect("least squares");
        nalgebra::Matrix3x4::from_fn(|i, j| sol[(j, i)])
    };
    let (fre, fim) = (fit(&tilt.hub_re), fit(&tilt.hub_im));
    let mut worst = 0.0f64;
    for (k, p) in set.mesh.boom_points_m.iter().enumerate() {
        let ph = nalgebra::Vector4::new(p[0], p[1], p[2], 1.0);
        let (pre, pim) = (fre * ph, fim * ph);
        for c in 0..3 {
            worst = worst
                .max((pre[c] - tilt.boom_re[k][c]).abs())
                .max((pim[c] - tilt.boom_im[k][c]).abs());
        }
    }
    println!("tilt: largest departure of a boom point from the hub's rigid motion {worst:.2e}");
    assert!(worst < 1e-8, "the tilt bends the booms: {worst}");

    // The family-2 boom mode: the hub at rest.
    let (k, _) = point
        .modes
        .iter()
        .enumerate()
        .find(|(_, m)| m.symmetry_family == Some(2))
        .expect("a family-2 mode");
    let hub_max = set.modes[k]
        .hub_re
        .iter()
        .chain(&set.modes[k].hub_im)
        .flat_map(|v| v.iter())
        .fold(0.0f64, |a, v| a.max(v.abs()));
    println!("family 2: largest hub displacement {hub_max:.2e}");
    assert!(hub_max < 1e-9, "{hub_max}");
}

/// Sixteen booms with eight modes asked (`boomcuf preset cubesat --booms 16 --spin 0,10,20`
/// with `"modes": 8`): the lowest pairs are the hub-free families' copies of the first boom
/// modes, and the root called the nutation was one of them (rigid share 0, its damping the
/// verdict's). The rigid roots are searched for beyond the lowest pairs now: the nutation is
/// the root with the rigid motion (rigid share above 0.5), the same root as with 48 modes
/// asked (frequency to 1e-9: the same coupled problem, more pairs kept), within 5 % of Euler's
/// rigid formula, and the tilt is at the spin rate (1e-6). The reported modes are still the
/// eight lowest boom modes.
#[test]
fn sixteen_booms_with_few_modes_keep_their_nutation() {
    let with_modes = |modes: usize| {
        let mut r = small(cubesat_preset());
        if let Some(p) = r.satellite.as_mut().and_then(|s| s.boom_pattern.as_mut()) {
            p.count = 16;
        }
        r.output.modes = modes;
        solve(&r)
    };
    let few = with_modes(8);
    let many = with_modes(48);
    let ratio = few.rigid_nutation_ratio.expect("ratio");
    for (p, q) in few.spin_points.iter().zip(&many.spin_points).skip(1) {
        let nut = p.nutation.as_ref().expect("nutation");
        let reference = q.nutation.as_ref().expect("nutation with 48 modes");
        let euler_hz = ratio * p.spin_rad_s / (2.0 * PI);
        println!(
            "{} rad/s: nutation {:.6} Hz (rigid share {:.3}), with 48 modes {:.6} Hz, Euler \
             {euler_hz:.6} Hz; lowest boom mode {:.4} Hz",
            p.spin_rad_s,
            nut.frequency_hz,
            nut.rigid_share,
            reference.frequency_hz,
            p.modes[0].frequency_hz
        );
        assert_eq!(p.modes.len(), 8);
        assert!(nut.rigid_share > 0.5, "{nut:?}");
        assert!(
            (nut.frequency_hz - reference.frequency_hz).abs() < 1e-9 * reference.frequency_hz,
            "{} vs {}",
            nut.frequency_hz,
            reference.frequency_hz
        );
        assert!((nut.frequency_hz - euler_hz).abs() < 0.05 * euler_hz);
        let tilt = p.tilt.as_ref().expect("tilt");
        assert!((tilt.frequency_hz * 2.0 * PI - p.spin_rad_s).abs() < 1e-6 * p.spin_rad_s);
        assert!(p.modes.iter().all(|m| m.rigid_share < 0.5));
    }
    assert_eq!(few.stability.verdict, many.stability.verdict);
    assert_eq!(few.stability.rule, many.stability.rule);
}

/// The coupled error estimate against a converged satellite: the CubeSat (two booms with
/// their 30 g tip sensors, 0.5 % modal damping) at 0, 10 and 20 rad/s, four boom modes, the
/// default boom model (TE 6 on 20 B4) against TE 10 on 40 B4 graded at both ends (within
/// 0.01 % of TE 10 on 80 for the clamped boom, docs/validation.md; 80 elements would take
/// 7.5 GB here). Every boom mode's
/// and the nutation's frequency must lie within its `error_estimate` of the converged one,
/// and the estimate must not be vacuous (below 1 %). Printed: the table of docs/satellite.md,
/// "The error estimate of the coupled modes".
#[test]
fn the_coupled_error_estimate_bounds_the_error_against_a_converged_satellite() {
    use boomcuf::analysis::request::GradingInput;
    let mut r = small(cubesat_preset());
    r.output.error_estimate = true;
    let default = solve(&r);
    let mut c = r.clone();
    c.model.expansion.order = 10;
    c.model.elements.count = 40;
    c.model.elements.grading = GradingInput::Ends;
    c.output.error_estimate = false;
    // Beyond the service's memory limit (its estimate is for the worst case): run directly.
    let converged = run(&c)
        .expect("converged run")
        .satellite
        .expect("satellite section");
    let facts = default.error_estimate.as_ref().expect("estimate facts");
    assert_eq!(facts.check_spins_rad_s, vec![0.0, 20.0]);
    assert_eq!(facts.lower_order, Some(5));
    assert_eq!(facts.coarser_elements, Some(10));
    assert!(converged.error_estimate.is_none());
    println!("| spin [rad/s] | mode | default [Hz] | converged [Hz] | error | estimate (order + mesh) | estimate / error |");
    println!("|---|---|---|---|---|---|---|");
    let mut failures = Vec::new();
    let mut largest: f64 = 0.0;
    for (p, q) in default.spin_points.iter().zip(&converged.spin_points) {
        let mut rows: Vec<(
            String,
            f64,
            f64,
            Option<&boomcuf::analysis::result::ErrorEstimate>,
        )> = p
            .modes
            .iter()
            .zip(&q.modes)
            .map(|(m, n)| {
                (
                    m.class_label.clone().unwrap_or_default(),
                    m.frequency_hz,
                    n.frequency_hz,
                    m.error_estimate.as_ref(),
                )
            })
            .collect();
        if let (Some(n), Some(nc)) = (&p.nutation, &q.nutation) {
            rows.push((
                "nutation".to_string(),
                n.frequency_hz,
                nc.frequency_hz,
                n.error_estimate.as_ref(),
            ));
        }
        for (label, f, fc, e) in rows {
            let e = e.expect("every mode has an estimate");
            let error = (f - fc).abs() / fc;
            largest = largest.max(e.relative);
            println!(
                "| {} | {label} | {f:.6} | {fc:.6} | {error:.2e} | {:.2e} ({:.1e} + {:.1e}) | {:.1} |",
                p.spin_rad_s,
                e.relative,
                e.order_relative.unwrap_or(0.0),
                e.mesh_relative.unwrap_or(0.0),
                e.relative / error.max(1e-300)
            );
            if error > e.relative {
                failures.push(format!(
                    "{} rad/s {label}: error {error:.3e} above the estimate {:.3e}",
                    p.spin_rad_s, e.relative
                ));
            }
        }
    }
    println!("largest estimate {largest:.3e} ({:.3e} s)", facts.seconds);
    assert!(largest < 1e-2, "a vacuous estimate: {largest}");
    assert!(failures.is_empty(), "{failures:#?}");
}

use super::*;
use crate::analysis::request::SpinInput;
use crate::analysis::{cubesat_preset, run};
use crate::export::campbell::branch_selected;

/// The CubeSat at 0, 10, 20 rad/s, three boom modes (about a second).
fn cubesat() -> AnalysisResult {
    let mut r = cubesat_preset();
    r.spin = SpinInput {
        values_rad_s: Some(vec![0.0, 10.0, 20.0]),
        ..SpinInput::default()
    };
    r.output.modes = 3;
    r.output.error_estimate = false;
    run(&r).expect("the cubesat solves")
}

#[test]
fn the_coupled_view_is_the_satellite_section_in_the_clamped_shape() {
    let r = cubesat();
    let sat = r.satellite.as_ref().expect("satellite");
    let options = CampbellOptions {
        engine_orders: vec![1, 2, 3],
        ..CampbellOptions::default()
    };
    let v = view(&r, &options).expect("view");
    assert_eq!((v.model, v.frame), (Model::Satellite, Frame::Rotating));
    assert!(v
        .caption
        .starts_with("coupled satellite: hub and 2 booms, free spin"));
    assert!(v
        .verdict
        .as_deref()
        .is_some_and(|t| t.starts_with("stable (energy_sink rule")));
    assert_eq!(v.result.branches.len(), sat.branches.len());
    // Every coupled mode at its branch and point, with its frequency.
    for (p, point) in sat.spin_points.iter().enumerate() {
        for m in &point.modes {
            assert_eq!(v.result.branches[m.branch].frequency_hz[p], m.frequency_hz);
            assert_eq!(v.result.branches[m.branch].mode_index[p], m.index);
        }
    }
    // The rigid roots on their own branches, always drawn.
    let nutation = sat
        .branches
        .iter()
        .position(|b| b.label == "nutation")
        .expect("nutation");
    let b = &v.result.branches[nutation];
    assert!(b.label.starts_with("nutation · hub "), "{}", b.label);
    assert!(b.frequency_hz[0].is_nan(), "no nutation at rest");
    assert_eq!(
        b.frequency_hz[2],
        sat.spin_points[2]
            .nutation
            .as_ref()
            .expect("nutation")
            .frequency_hz
    );
    let one = CampbellOptions {
        modes: Some(1),
        ..options.clone()
    };
    assert!(branch_selected(b, &one));
    // The crossings are the satellite section's (the same rule).
    let mine: Vec<(u32, usize, f64)> = v
        .result
        .critical_speeds
        .resonances
        .iter()
        .map(|c| (c.engine_order, c.branch, c.spin_rad_s))
        .collect();
    let theirs: Vec<(u32, usize, f64)> = sat
        .crossings
        .iter()
        .map(|c| (c.engine_order, c.branch, c.spin_rad_s))
        .collect();
    assert_eq!(mine, theirs);
}

#[test]
fn the_inertial_view_draws_the_whirling_modes_seen_from_space() {
    let r = cubesat();
    let sat = r.satellite.as_ref().expect("satellite");
    let options = CampbellOptions {
        frame: Frame::Inertial,
        ..CampbellOptions::default()
    };
    let v = view(&r, &options).expect("view");
    let top = &sat.spin_points[2];
    let tilt = sat
        .branches
        .iter()
        .position(|b| b.label == "tilt")
        .expect("tilt");
    // The angular momentum is fixed in space: the tilt is at 0 Hz there.
    assert!(v.result.branches[tilt].frequency_hz[2].abs() < 1e-9);
    let nutation = sat
        .branches
        .iter()
        .position(|b| b.label == "nutation")
        .expect("nutation");
    let n = top.nutation.as_ref().expect("nutation");
    assert_eq!(
        Some(v.result.branches[nutation].frequency_hz[2]),
        n.inertial_frequency_hz
    );
    // A mode without a whirl is a gap in this frame.
    for m in &top.modes {
        let f = v.result.branches[m.branch].frequency_hz[2];
        match m.inertial_frequency_hz {
            Some(fi) => assert_eq!(f, fi),
            None => assert!(f.is_nan()),
        }
    }
}

#[test]
fn the_clamped_model_in_the_inertial_frame_draws_each_part_of_a_mode_where_it_is_seen() {
    let r = crate::export::campbell::fixture::result();
    let inertial = CampbellOptions {
        frame: Frame::Inertial,
        ..CampbellOptions::default()
    };
    let v = view(&r, &inertial).expect("the clamped model's inertial frame");
    assert_eq!((v.model, v.frame), (Model::Clamped, Frame::Inertial));
    assert!(v.caption.contains("inertial frame"), "{}", v.caption);
    let (mut lag, mut flap) = (0, 0);
    for (p, point) in r.spin_points.iter().enumerate() {
        let spin_hz = point.spin_rad_s / (2.0 * std::f64::consts::PI);
        for m in &point.modes {
            let w = m
                .whirl
                .as_ref()
                .expect("every mode of the boom has a whirl");
            let sum = w.forward_share + w.backward_share + w.along_axis_share;
            assert!((sum - 1.0).abs() < 1e-12, "{w:?}");
            assert!((w.forward_frequency_hz - (m.frequency_hz + spin_hz)).abs() < 1e-12);
            // Each part of a tenth or more is drawn at its frequency, with its name.
            for (share, f, name) in [
                (w.forward_share, w.forward_frequency_hz, "forward"),
                (w.backward_share, w.backward_frequency_hz, "backward"),
                (w.along_axis_share, m.frequency_hz, "along axis"),
            ] {
                let drawn = v.result.spin_points[p].modes.iter().any(|d| {
                    d.index == m.index && d.frequency_hz == f && d.class.label.contains(name)
                });
                assert_eq!(drawn, share >= INERTIAL_DRAW_SHARE, "{name} of {m:?}");
            }
            if point.spin_rad_s > 0.0 && m.class.dominant == "bending-z" {
                // Lag (in the rotation plane, planar): half forward, half backward, no
                // single inertial frequency.
                assert!(w.forward_share > 0.4 && w.backward_share > 0.4, "{w:?}");
                assert_eq!(
                    (w.dominant.as_str(), w.inertial_frequency_hz),
                    ("mixed", None)
                );
                lag += 1;
            }
            if m.class.dominant == "bending-x" {
                // Flap (along the spin axis): seen at its own frequency.
                assert!(w.along_axis_share > 0.99, "{w:?}");
                assert_eq!(w.inertial_frequency_hz, Some(m.frequency_hz));
                flap += 1;
            }
        }
    }
    assert!(lag > 0 && flap > 0, "lag {lag}, flap {flap}");
    // Branches numbered as drawn, every drawn mode on its own.
    for (id, b) in v.result.branches.iter().enumerate() {
        assert_eq!(b.id, id);
    }
    for (p, point) in v.result.spin_points.iter().enumerate() {
        for m in &point.modes {
            assert_eq!(v.result.branches[m.branch].frequency_hz[p], m.frequency_hz);
        }
    }
    // A result made before the whirl was reported is refused in that frame, naming it.
    let mut old = r.clone();
    for m in old.spin_points.iter_mut().flat_map(|p| p.modes.iter_mut()) {
        m.whirl = None;
    }
    let e = view(&old, &inertial).expect_err("refused");
    assert_eq!((e.field, e.conflicts), ("frame", true));
}

#[test]
fn a_result_without_a_satellite_has_only_the_clamped_model() {
    let r = crate::export::campbell::fixture::result();
    let sat = CampbellOptions {
        model: Some(Model::Satellite),
        ..CampbellOptions::default()
    };
    assert_eq!(view(&r, &sat).expect_err("refused").field, "model");
    let v = view(&r, &CampbellOptions::default()).expect("clamped");
    assert_eq!(v.model, Model::Clamped);
    assert!(v.verdict.is_none());
}

#[test]
fn times_have_four_figures() {
    assert_eq!(short(1312.71), "1313");
    assert_eq!(short(12.345), "12.35");
    assert_eq!(short(0.5), "0.5000");
    assert_eq!(short(1.014e7), "1.014e7");
}

use super::*;
use crate::analysis::request::SpinInput;
use crate::solver::EigenOptions;
use std::f64::consts::PI;

fn small() -> AnalysisRequest {
    let mut r = crate::analysis::paper_preset();
    r.model.expansion.order = 2;
    r.model.elements.count = 4;
    r.output.modes = 3;
    r.spin = SpinInput {
        from_rad_s: Some(0.0),
        to_rad_s: Some(20.0),
        steps: Some(11),
        values_rad_s: None,
    };
    r
}

#[test]
fn progress_is_reported_per_point_and_cancel_stops_the_sweep() {
    let mut seen = Vec::new();
    let out = run_with(&small(), &RunSettings::default(), &mut |p| {
        if p.phase == Phase::Sweep {
            seen.push(p.points_done);
        }
        if p.points_done == 3 {
            Control::Cancel
        } else {
            Control::Continue
        }
    });
    assert!(matches!(
        out,
        Err(RunError::Cancelled {
            points_done: 3,
            points_total: 11,
            ..
        })
    ));
    assert_eq!(seen, vec![1, 2, 3]);
    let mut count = 0;
    let mut phases = Vec::new();
    let mut left = Vec::new();
    let full = run_with(&small(), &RunSettings::default(), &mut |p| {
        if p.phase == Phase::Sweep {
            count += 1;
        }
        if phases.last() != Some(&p.phase) {
            phases.push(p.phase);
        }
        left.push(p.seconds_left.expect("an estimate of the time left"));
        Control::Continue
    })
    .expect("run");
    assert_eq!(count, 11);
    // Each phase entered once, in order; the time left is never negative and ends below
    // where it started.
    assert!(phases.windows(2).all(|w| w[0] < w[1]), "{phases:?}");
    assert_eq!(phases[..3], [Phase::Model, Phase::Basis, Phase::Sweep]);
    assert!(phases.contains(&Phase::CriticalSpeeds));
    assert!(left.iter().all(|s| *s >= 0.0));
    assert!(left.last() < left.first(), "{left:?}");
    assert_eq!(full.spin_points.len(), 11);
    assert_eq!(full.branches.len(), 3);
}

#[test]
fn coriolis_off_gives_the_undamped_frequencies() {
    let mut r = small();
    r.model.coriolis = false;
    let a = run(&r).expect("run");
    let plan = Plan::new(&r, &RunSettings::default());
    let (model, _) = build_model(&plan, None).expect("model");
    let sys = spinning_system(&plan, &model.model).expect("system");
    let modes = sys
        .undamped_modes(20.0, &EigenOptions::default().with_modes(3))
        .expect("modes");
    for k in 0..3 {
        let f = modes.omega2[k].sqrt() / (2.0 * PI);
        let g = a.spin_points[10].modes[k].frequency_hz;
        assert!((f - g).abs() < 1e-8 * f, "mode {k}: {f} vs {g}");
    }
}

#[test]
fn a_rest_share_gives_every_run_the_unshared_answer_bit_for_bit() {
    use crate::analysis::request::{EigenSolverChoice, TipLoadInput};
    let share = Arc::new(RestShare::new(4));
    let shared = RunSettings {
        rest: Some(share.clone()),
        ..RunSettings::default()
    };
    // (tip-mass ratio, base-radius ratio): the first two share `K_e` and `M`.
    for (omega, delta) in [(1.0, 0.0), (1.0, 2.0), (5.0, 0.0), (1.0, 3.0)] {
        let mut r = small();
        // The modes at rest by Lanczos (the path whose modes the share holds).
        r.model.eigen_solver = EigenSolverChoice::Sparse;
        r.tip_load = Some(TipLoadInput {
            mass_ratio: Some(omega),
            ..TipLoadInput::default()
        });
        r.hub.base_radius_ratio = Some(delta);
        let alone = run(&r).expect("run");
        let with = run_with(&r, &shared, &mut |_| Control::Continue).expect("run");
        let json = |a: &AnalysisResult| {
            serde_json::to_string(&(&a.spin_points, &a.critical_speeds)).expect("json")
        };
        assert!(
            json(&alone) == json(&with),
            "omega {omega}, delta {delta}: the shared run differs"
        );
        assert!(with.spin_points[0].modes[0].error_estimate.is_some());
    }
    assert_eq!(share.len(), 2, "one entry per tip mass");
    assert_eq!(share.models(), 1, "one model for every run");
}

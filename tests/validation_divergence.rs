//! The exact inertia count of the divergence search (docs/theory.md section 7.3) on a
//! configuration with three divergence speeds: two below the top of the sweep and one just
//! above it.
//!
//! The configuration: the paper's boom at base radius ratio 1 with a heavy tip box (mass ratio
//! 5), 0.2 m along the spin axis (its own centrifugal torsional stiffness
//! `-Omega^2 m (w_x^2 - w_z^2) / 12` is negative: torsion diverges), whose centre sits 0.3 m
//! inboard of the tip section (a mass on a bracket reaching back along the boom). A body centred
//! a distance `d` inboard of its attachment at radius `R` is an inverted centrifugal pendulum:
//! its in-plane rotation has the stiffness `-Omega^2 m R d`, which softens in-plane modes past
//! zero. At TE 3 / 6 elements the three lowest speeds are 4.35, 7.94 and 31.75 rad/s; the sweep
//! ends at 31.5 rad/s, 0.8 % below the third (the old search ran Newton on Ritz estimates up to
//! 5 % above the top and found only the lowest root by bisection).
//!
//! Independent check: the speeds `sqrt(-1 / nu)` of the dense generalized problem
//! `K_2 y = nu K_e y` (dense Cholesky of `K_e`, dense symmetric eigen-solve), and the dense
//! eigenvalues of `K(Omega)` for the counts; neither uses the sparse Bunch-Kaufman factor,
//! the bisection or Newton.

use boomcuf::analysis::inspect;
use boomcuf::analysis::inspect::{
    divergence_search, model_spec, negative_eigenvalues, reduced_system,
};
use boomcuf::analysis::request::{AnalysisRequest, GradingInput, SpinInput};
use boomcuf::analysis::{paper_preset, run, RunSettings, Stability};
use boomcuf::solver::{BeamModel, EigenOptions, SpinningSystem};
use faer::linalg::triangular_solve::solve_lower_triangular_in_place;
use faer::{Mat, Par, Side};

/// Top of the sweep [rad/s]: between the second and the third speed, 0.8 % below the third.
const MAX_SPIN_RAD_S: f64 = 31.5;

fn three_divergence_request() -> AnalysisRequest {
    let mut r = paper_preset();
    r.model.expansion.order = 3;
    r.model.elements.count = 6;
    // The configuration was constructed on the root-graded mesh (the default before `auto`,
    // which grades both ends when a tip body is attached): graded at both ends the three
    // speeds are 4.31, 7.79 and 31.03 rad/s, and the third falls below the top of the sweep.
    r.model.elements.grading = GradingInput::Root;
    // Without Coriolis every zero of K(Omega) is a divergence on the sweep too (no gyroscopic
    // stabilization), so the sweep can cross-check the count.
    r.model.coriolis = false;
    r.output.modes = 4;
    r.hub.base_radius_ratio = Some(1.0);
    r.tip_load = Some(inspect::three_divergence_tip_load());
    r.spin = SpinInput {
        from_rad_s: Some(0.0),
        to_rad_s: Some(MAX_SPIN_RAD_S),
        steps: Some(64),
        values_rad_s: None,
    };
    r
}

/// Every `sqrt(-1 / nu)` of `K_2 y = nu K_e y` for `nu < 0`, ascending (dense).
fn dense_divergence_speeds(sys: &SpinningSystem<'_>) -> Vec<f64> {
    let ke = sys.stiffness.to_dense();
    let k2 = sys.k2.to_dense();
    let llt = ke.llt(Side::Lower).expect("K_e is positive definite");
    let l = llt.L().to_owned();
    // C = L^-1 K_2 L^-T.
    let mut x = k2.clone();
    solve_lower_triangular_in_place(l.as_ref(), x.as_mut(), Par::Seq);
    let mut y = x.transpose().to_owned();
    solve_lower_triangular_in_place(l.as_ref(), y.as_mut(), Par::Seq);
    let c = Mat::<f64>::from_fn(y.nrows(), y.ncols(), |i, j| 0.5 * (y[(i, j)] + y[(j, i)]));
    let evd = c.self_adjoint_eigen(Side::Lower).expect("dense eigen");
    let mut out: Vec<f64> = evd
        .S()
        .column_vector()
        .iter()
        .filter(|nu| **nu < 0.0)
        .map(|nu| (-1.0 / nu).sqrt())
        .collect();
    out.sort_by(f64::total_cmp);
    out
}

/// Negative eigenvalues of the dense `K(Omega)`, Jacobi-scaled: `S K S` with
/// `S = diag(K)^-1/2` has the same inertia (a congruence) and a unit diagonal. Why scaled: the
/// unscaled `K` spans about 13 decades, and its dense eigen-solve put a spurious negative
/// eigenvalue at 1 rad/s (measured), where the pencil has no speed below 4.35 rad/s.
fn dense_negative_count(sys: &SpinningSystem<'_>, spin_rad_s: f64) -> usize {
    let k = sys.stiffness_at(spin_rad_s).expect("K(Omega)").to_dense();
    let s: Vec<f64> = (0..k.nrows())
        .map(|i| 1.0 / k[(i, i)].abs().sqrt())
        .collect();
    let k = Mat::<f64>::from_fn(k.nrows(), k.ncols(), |i, j| s[i] * k[(i, j)] * s[j]);
    let evd = k.self_adjoint_eigen(Side::Lower).expect("dense eigen");
    evd.S().column_vector().iter().filter(|l| **l < 0.0).count()
}

#[test]
fn every_divergence_below_the_top_is_found_and_the_one_just_above_is_not() {
    let req = three_divergence_request();
    let model = BeamModel::build(&model_spec(&req)).expect("model");
    let solved = reduced_system(&req, &model, &RunSettings::default()).expect("system");
    let sys = &solved.sys;

    let dense = dense_divergence_speeds(sys);
    assert!(dense.len() >= 3, "{dense:?}");
    // The constructed configuration: two speeds below the top, the third within 2 % above.
    assert!(
        dense[1] < MAX_SPIN_RAD_S && dense[2] > MAX_SPIN_RAD_S,
        "{dense:?}"
    );
    assert!(dense[2] < 1.02 * MAX_SPIN_RAD_S, "{dense:?}");

    // The count at the top, against the dense eigenvalues of K(Omega_max).
    let at_max = negative_eigenvalues(sys, MAX_SPIN_RAD_S, Par::Seq).expect("count");
    assert_eq!(at_max, 2);
    assert_eq!(dense_negative_count(sys, MAX_SPIN_RAD_S), 2);

    // The count on a grid straddling each speed by 1e-4 (relative), against the dense count.
    for &w in &dense[..3] {
        for spin in [w * (1.0 - 1e-4), w * (1.0 + 1e-4)] {
            assert_eq!(
                negative_eigenvalues(sys, spin, Par::Seq).expect("count"),
                dense_negative_count(sys, spin),
                "at {spin} rad/s"
            );
        }
    }

    // The search: both speeds below the top, to 1e-6 relative of the dense ones (Newton stops
    // at 1e-8 relative in Omega^2; the dense reference is good to round-off).
    let (speeds, count, counts) =
        divergence_search(sys, MAX_SPIN_RAD_S, &EigenOptions::default()).expect("search");
    eprintln!(
        "dense speeds {:?} rad/s; search {speeds:?} rad/s, count at {MAX_SPIN_RAD_S} rad/s \
         {count}, {counts} inertia counts",
        &dense[..3]
    );
    assert_eq!(count, 2);
    assert_eq!(speeds.len(), 2, "{speeds:?}");
    for (got, want) in speeds.iter().zip(&dense) {
        assert!((got - want).abs() < 1e-6 * want, "{got} vs dense {want}");
    }
    // Bisection to a 1e-3 bracket from [0, 31.5] rad/s is about a dozen counts per speed, plus
    // the counts at the top, at 0 and around each root.
    assert!(counts < 40, "{counts} inertia counts");

    // Searched up to the third speed, the search finds it too.
    let (speeds3, count3, _) =
        divergence_search(sys, 1.05 * MAX_SPIN_RAD_S, &EigenOptions::default()).expect("search");
    assert_eq!(count3, 3);
    assert_eq!(speeds3.len(), 3, "{speeds3:?}");
    eprintln!(
        "searched to {} rad/s: {speeds3:?} rad/s",
        1.05 * MAX_SPIN_RAD_S
    );
    assert!((speeds3[2] - dense[2]).abs() < 1e-6 * dense[2]);
}

#[test]
fn the_run_reports_both_speeds_the_count_and_the_sweep_agrees() {
    let req = three_divergence_request();
    let result = run(&req).expect("run");
    let cs = &result.critical_speeds;
    assert_eq!(cs.divergent_modes_at_max_spin, 2);
    assert_eq!(cs.divergence.len(), 2, "{:?}", cs.divergence);
    assert!(cs.divergence.iter().all(|d| d.spin_rad_s <= MAX_SPIN_RAD_S));
    // The sweep, without Coriolis: at the last point exactly two modes are divergent, and a
    // divergent range starts at the first sweep point above each speed.
    let last = result.spin_points.last().expect("points");
    let divergent = last
        .modes
        .iter()
        .filter(|m| m.stability == Stability::Divergent)
        .count();
    assert_eq!(divergent, 2);
    let rates: Vec<f64> = result.spin_points.iter().map(|p| p.spin_rad_s).collect();
    for d in &cs.divergence {
        let next = rates
            .iter()
            .copied()
            .find(|r| *r > d.spin_rad_s)
            .expect("a point above");
        assert!(
            cs.instability_ranges
                .iter()
                .any(|r| r.kind == Stability::Divergent && r.from_rad_s == next),
            "no divergent range from {next} for {} ({:?})",
            d.spin_rad_s,
            cs.instability_ranges
        );
    }
    assert!(
        !result
            .notes
            .iter()
            .any(|n| n.contains("no divergent range")),
        "{:?}",
        result.notes
    );
}

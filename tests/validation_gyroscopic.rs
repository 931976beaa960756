#![allow(clippy::needless_range_loop)]
//! The gyroscopic eigenproblem: the reduced-basis solve against dense full-order solves of the
//! same matrices (small models), the structure-preserving stability verdict, and divergence.

mod common;
use boomcuf::solver::EigenOptions;
use boomcuf::solver::Grading;
use boomcuf::solver::TipBody;
use boomcuf::solver::{
    dense_full_order, dense_inverted_linearization, full_order_qep, verdict, ReducedBasis, Verdict,
};
use boomcuf::solver::{BeamModel, ModelSpec};
use boomcuf::solver::{Hub, Prestress, SpinSetup, SpinningSystem};

fn small_paper_boom(order: usize, elements: usize) -> BeamModel {
    BeamModel::build(&ModelSpec::paper_boom(order, elements, Grading::Root)).expect("model")
}

fn setup(model: &BeamModel, ratio: f64, size: [f64; 3], delta: f64) -> SpinSetup {
    SpinSetup {
        hub: Hub {
            base_radius_m: delta * model.spec.length_m,
            ..Hub::default()
        },
        tip: (ratio > 0.0).then(|| TipBody::cuboid(ratio * model.boom_mass_kg(), size, [0.0; 3])),
        prestress: Prestress::Consistent,
    }
}

#[test]
fn reduced_basis_matches_dense_full_order_with_coriolis() {
    let model = small_paper_boom(2, 4);
    let s = setup(&model, 1.0, [0.02, 0.02, 0.02], 1.0);
    let sys = SpinningSystem::assemble(&model, &s, faer::Par::Seq).expect("system");
    let rb = ReducedBasis::build(&sys, &[0.0, 10.0, 20.0], 15, true, &EigenOptions::default())
        .expect("basis");
    for spin in [0.0, 7.0, 15.0, 20.0] {
        let (full, tol_full) = dense_full_order(&sys, spin, true).expect("dense");
        let (red, tol) = rb.solve(spin, true).expect("reduced");
        for k in 0..6 {
            let (a, b) = (red[k].omega(), full[k].omega());
            assert!((a - b).abs() < 1e-7 * b, "spin {spin} mode {k}: {a} vs {b}");
            assert_eq!(verdict(red[k].lambda, tol), Verdict::Stable);
            assert_eq!(verdict(full[k].lambda, tol_full), Verdict::Stable);
            // Energy-norm residual: the frequency error is of the order of its square.
            let res = rb.residual(spin, true, &red[k]);
            assert!(res < 1e-3, "spin {spin} mode {k}: residual {res}");
        }
    }
}

#[test]
fn arnoldi_full_order_matches_dense_full_order() {
    let model = small_paper_boom(2, 4);
    let s = setup(&model, 1.0, [0.02, 0.02, 0.02], 0.0);
    let sys = SpinningSystem::assemble(&model, &s, faer::Par::Seq).expect("system");
    let spin = 8.0;
    let (dense, _) = dense_full_order(&sys, spin, true).expect("dense");
    let arnoldi = full_order_qep(&sys, spin, true, 6, faer::Par::Seq).expect("arnoldi");
    for k in 0..6 {
        let (a, b) = (arnoldi[k].0.im, dense[k].omega());
        assert!((a - b).abs() < 1e-7 * b, "mode {k}: {a} vs {b}");
    }
}

/// A tip box much wider along the spin axis (x) than in the rotation plane has a negative
/// centrifugal torsional stiffness `Omega^2 m (h^2 - w^2) / 12` (docs/theory.md section 5): the
/// torsion mode diverges. Beyond that speed the solve must report a real pair, not fail, and
/// the other modes must still match the dense full-order solve.
#[test]
fn beyond_torsional_divergence_a_real_pair_is_reported_and_the_rest_is_stable() {
    let model = small_paper_boom(3, 4);
    let s = setup(&model, 1.0, [0.01, 0.2, 0.01], 0.0);
    let sys = SpinningSystem::assemble(&model, &s, faer::Par::Seq).expect("system");
    let rb =
        ReducedBasis::build(&sys, &[0.0, 20.0], 15, true, &EigenOptions::default()).expect("basis");
    let spin = 20.0;
    let (red, tol) = rb.solve(spin, true).expect("reduced");
    let full = dense_inverted_linearization(&sys, spin, true).expect("dense");
    let verdicts: Vec<Verdict> = red.iter().take(6).map(|m| verdict(m.lambda, tol)).collect();
    assert_eq!(
        verdicts[0],
        Verdict::Divergent,
        "{verdicts:?} {:?}",
        red[0].lambda
    );
    assert!(
        verdicts[1..].iter().all(|v| *v == Verdict::Stable),
        "{verdicts:?}"
    );
    assert!(full[0].im == 0.0 && full[0].re > 0.0, "{:?}", full[0]);
    assert!(
        full[1..6].iter().all(|l| l.re.abs() < 1e-6 * l.im),
        "{:?}",
        &full[..6]
    );
    let (a, b) = (red[0].lambda.re, full[0].re);
    assert!((a - b).abs() < 1e-4 * b, "divergence rate {a} vs {b}");
    for k in 1..6 {
        let (a, b) = (red[k].omega(), full[k].im);
        assert!((a - b).abs() < 1e-4 * b, "mode {k}: {a} vs {b}");
    }
}

//! The paper's tape boom, non-rotating, and numerical checks of the solver itself.
#![allow(clippy::needless_range_loop)]

mod common;
use boomcuf::solver::EigenMethod;
use boomcuf::solver::Grading;
use boomcuf::solver::MotionClass;
use common::*;

/// Seed paper, static first five frequencies [Hz].
const PAPER: [f64; 5] = [3.134, 5.535, 14.09, 18.01, 19.67];

#[test]
fn tape_boom_matches_the_papers_static_frequencies() {
    let s = solve(
        &spec(paper_section(), steel(), 1.2, 6, 20, Grading::Root),
        10,
        None,
    );
    for (k, p) in PAPER.iter().enumerate() {
        // Tolerance 1 %; measured differences are below 0.4 %.
        assert!(
            rel(s.freqs_hz[k], *p) < 1e-2,
            "mode {}: {} vs {p}",
            k + 1,
            s.freqs_hz[k]
        );
    }
    let expected = ["bending-z", "torsion", "bending-x", "torsion", "bending-z"];
    for (k, name) in expected.iter().enumerate() {
        assert_eq!(s.classes[k].dominant_name(), *name, "mode {}", k + 1);
    }
    // Torsion of the open arc is coupled with strong-axis bending (offset shear centre).
    assert!(s.classes[1].shares[MotionClass::BendingX] > 0.1);
    // Section shares add to one.
    for c in &s.classes {
        assert!((c.shares.iter().map(|(_, share)| share).sum::<f64>() - 1.0).abs() < 1e-9);
    }
    // Boom mass rho r1 theta h L.
    let m = 7850.0 * 13.3e-3 * 1.85 * 0.1e-3 * 1.2;
    assert!(rel(s.model.boom_mass_kg(), m) < 1e-12);
}

#[test]
fn sparse_solver_agrees_with_dense_inverted_pencil() {
    // Small model (540 DOFs) solved both ways; relative agreement 1e-8 on ten modes.
    let sp = spec(paper_section(), steel(), 1.2, 3, 6, Grading::Root);
    let sparse = solve(&sp, 10, Some(EigenMethod::SparseShiftInvertLanczos));
    let dense = solve(&sp, 10, Some(EigenMethod::DenseInvertedPencil));
    for k in 0..10 {
        assert!(
            rel(sparse.freqs_hz[k], dense.freqs_hz[k]) < 1e-8,
            "mode {}: {} vs {}",
            k + 1,
            sparse.freqs_hz[k],
            dense.freqs_hz[k]
        );
        assert!(
            sparse.residuals[k] < 1e-6,
            "residual {}",
            sparse.residuals[k]
        );
    }
}

#[test]
fn frequencies_decrease_with_order_and_with_nested_mesh_refinement() {
    // Nested spaces (TE N inside TE N+1; each uniform mesh inside its halving) can only lower
    // Rayleigh quotients; allow 1e-9 relative for round-off.
    let mut previous: Option<Vec<f64>> = None;
    for order in 2..=6 {
        let s = solve(
            &spec(paper_section(), steel(), 1.2, order, 6, Grading::Uniform),
            5,
            None,
        );
        if let Some(p) = &previous {
            for k in 0..5 {
                assert!(
                    s.freqs_hz[k] <= p[k] * (1.0 + 1e-9),
                    "N={order} mode {}",
                    k + 1
                );
            }
        }
        previous = Some(s.freqs_hz);
    }
    let mut previous: Option<Vec<f64>> = None;
    for elements in [3, 6, 12] {
        let s = solve(
            &spec(paper_section(), steel(), 1.2, 4, elements, Grading::Uniform),
            5,
            None,
        );
        if let Some(p) = &previous {
            for k in 0..5 {
                assert!(
                    s.freqs_hz[k] <= p[k] * (1.0 + 1e-9),
                    "ne={elements} mode {}",
                    k + 1
                );
            }
        }
        previous = Some(s.freqs_hz);
    }
}

#[test]
fn more_section_quadrature_points_change_nothing() {
    let sp = spec(paper_section(), steel(), 1.2, 5, 6, Grading::Root);
    let mut finer = sp.clone();
    finer.quadrature_refinement = 4;
    let a = solve(&sp, 6, None);
    let b = solve(&finer, 6, None);
    for k in 0..6 {
        // The round-off floor of the torsion modes is ~3e-8 (K's condition is ~1e15).
        assert!(
            rel(a.freqs_hz[k], b.freqs_hz[k]) < 1e-7,
            "mode {}: {} vs {}",
            k + 1,
            a.freqs_hz[k],
            b.freqs_hz[k]
        );
    }
}

#[test]
fn too_high_an_order_is_refused_with_a_clear_error() {
    let sp = spec(paper_section(), steel(), 1.2, 16, 2, Grading::Root);
    let err = boomcuf::solver::BeamModel::build(&sp).expect_err("must refuse");
    assert!(err.to_string().contains("numerically unreliable"), "{err}");
}

#[test]
fn lower_order_elements_converge_to_the_same_frequencies() {
    use boomcuf::solver::ElementKind;
    // B3 on 1.5x the elements (the same node count) matches B4 within 0.2 %.
    let reference = solve(
        &spec(paper_section(), steel(), 1.2, 5, 12, Grading::Root),
        3,
        None,
    );
    for (kind, elements, tol) in [(ElementKind::B3, 18, 2e-3)] {
        let mut sp = spec(paper_section(), steel(), 1.2, 5, elements, Grading::Root);
        sp.element_kind = kind;
        let s = solve(&sp, 3, None);
        for k in 0..3 {
            assert!(
                rel(s.freqs_hz[k], reference.freqs_hz[k]) < tol,
                "{kind:?} mode {}: {} vs B4 {}",
                k + 1,
                s.freqs_hz[k],
                reference.freqs_hz[k]
            );
        }
    }
}

#[test]
fn linear_b2_elements_lock_in_bending_but_converge_from_above() {
    use boomcuf::solver::ElementKind;
    // Measured: weak-axis bending 5.55 / 4.10 / 3.45 Hz on 60 / 120 / 240 B2 (B4: 3.13 Hz).
    // Shear locking of linear elements on a slender boom; the result carries a warning.
    let b4 = solve(
        &spec(paper_section(), steel(), 1.2, 5, 12, Grading::Root),
        3,
        None,
    );
    let mut last = f64::INFINITY;
    for elements in [60, 120] {
        let mut sp = spec(paper_section(), steel(), 1.2, 5, elements, Grading::Root);
        sp.element_kind = ElementKind::B2;
        let f = solve(&sp, 3, None).of_class("bending-z")[0];
        assert!(
            f > b4.of_class("bending-z")[0] && f < last,
            "B2 x {elements}: {f}"
        );
        last = f;
    }
}

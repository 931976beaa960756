use super::*;
use crate::solver::discretization::element::Grading;
use crate::solver::discretization::model::{BeamModel, ModelSpec};
use crate::solver::spinning::rigid_body::TipBody;
use crate::solver::spinning::system::{Hub, Prestress, SpinSetup};

fn setup(tip: bool, prestress: Prestress) -> SpinSetup {
    SpinSetup {
        hub: Hub {
            base_radius_m: 0.6,
            ..Hub::default()
        },
        tip: tip.then(|| TipBody::cuboid(0.02, [0.02, 0.02, 0.02], [0.0; 3])),
        prestress,
    }
}

fn frequencies(modes: &crate::solver::linalg::pencil::Modes) -> Vec<f64> {
    modes.omega2.iter().map(|w| w.sqrt()).collect()
}

/// The Galerkin restrictions are the coarser models themselves: the same frequencies as
/// TE N-1 (on TE N's section quadrature) and as the merged mesh assembled from scratch
/// (root grading keeps every other end: `(2e / 2n)^2 = (e / n)^2`), with and without a
/// tip body, at rest and spinning. The analytic prestress is the same field on every
/// model; the consistent one is the finer model's static solve (not the coarser one's), so
/// there only the bounds are checked. Equal to the eigen-solver's tolerance: the sparse
/// Krylov-Schur solve of these 432-DOF models (above the dense limit) leaves 1e-9 (measured
/// 1.04e-9 at 15 rad/s).
#[test]
fn restrictions_equal_the_coarser_models_assembled() {
    let opts = crate::solver::linalg::pencil::EigenOptions::default().with_modes(6);
    let fine = BeamModel::build(&ModelSpec::paper_boom(3, 8, Grading::Root)).unwrap();
    let mut te2 = ModelSpec::paper_boom(2, 8, Grading::Root);
    te2.quadrature_refinement = 1;
    let te2 = BeamModel::build(&te2).unwrap();
    let half = BeamModel::build(&ModelSpec::paper_boom(3, 4, Grading::Root)).unwrap();
    for tip in [false, true] {
        let s = setup(tip, Prestress::Analytic);
        let sys = SpinningSystem::assemble(&fine, &s, Par::Seq).unwrap();
        let lower = CoarseSystem::lower_order(&sys).unwrap().unwrap();
        let merged = CoarseSystem::coarser_mesh(&sys).unwrap().unwrap();
        let te2_sys = SpinningSystem::assemble(&te2, &s, Par::Seq).unwrap();
        let half_sys = SpinningSystem::assemble(&half, &s, Par::Seq).unwrap();
        assert_eq!(lower.dim(), te2_sys.dim());
        assert_eq!(merged.dim(), half_sys.dim());
        for spin in [0.0, 15.0] {
            let pairs = [
                (
                    lower.undamped_modes(spin, &opts),
                    te2_sys.undamped_modes(spin, &opts),
                ),
                (
                    merged.undamped_modes(spin, &opts),
                    half_sys.undamped_modes(spin, &opts),
                ),
            ];
            for (a, b) in pairs {
                let (a, b) = (frequencies(&a.unwrap()), frequencies(&b.unwrap()));
                for (x, y) in a.iter().zip(&b) {
                    assert!(
                        (x - y).abs() < 1e-8 * y,
                        "tip {tip}, {spin} rad/s: {x} vs {y}"
                    );
                }
            }
        }
    }
    // Upper bounds of the system's frequencies, index by index (consistent prestress).
    for tip in [false, true] {
        let sys =
            SpinningSystem::assemble(&fine, &setup(tip, Prestress::Consistent), Par::Seq).unwrap();
        let f = frequencies(&sys.undamped_modes(15.0, &opts).unwrap());
        let fine_modes = sys.undamped_modes(15.0, &opts).unwrap();
        let mass_modes = symmetric_times(&sys.mass, fine_modes.vectors.as_ref(), Par::Seq);
        for c in [
            CoarseSystem::lower_order(&sys).unwrap().unwrap(),
            CoarseSystem::coarser_mesh(&sys).unwrap().unwrap(),
        ] {
            let g = frequencies(&c.undamped_modes(15.0, &opts).unwrap());
            // The projected Ritz values: above the coarser model's (to the eigen-solver's
            // 1e-9), and for the merged mesh close to them (within a tenth of its distance
            // from the system's). Not for TE 2 against TE 3: on the open arc TE 2 has no
            // low torsion (docs/validation.md, open-section torsion), its modes are not the
            // system's, and the projections of the system's modes then only bound its
            // frequencies (measured: 1903 against 689 rad/s) -- the estimate is then large,
            // as it should be below the order that resolves torsion.
            let projected = c
                .projected_omega2(15.0, mass_modes.as_ref(), Par::Seq)
                .unwrap();
            for ((x, y), p) in g.iter().zip(&f).zip(&projected) {
                assert!(*x >= *y * (1.0 - 1e-8), "{:?}: {x} < {y}", c.coarsening);
                let p = p.sqrt();
                assert!(p >= *x * (1.0 - 1e-8), "{:?}: {p} < {x}", c.coarsening);
                if matches!(c.coarsening, Coarsening::Mesh { .. }) {
                    assert!(
                        p - x <= 0.1 * (x - y) + 1e-8 * x,
                        "{:?}: projected {p}, coarser {x}, system {y}",
                        c.coarsening
                    );
                }
            }
        }
    }
}

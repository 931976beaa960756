use super::*;
use crate::solver::discretization::element::Grading;
use crate::solver::discretization::model::ModelSpec;
use crate::solver::linalg::cholesky::SparseCholesky;
use crate::solver::linalg::pencil::EigenOptions;
use crate::solver::post::reduced_classifier::ReducedClassifier;
use crate::solver::qep::reduced::ReducedBasis;
use crate::solver::spinning::condense::TipCondensation;
use crate::solver::spinning::rigid_body::TipBody;
use crate::solver::spinning::system::{Hub, Prestress, SpinSetup};
use faer::Par;

/// Thin-walled open circular arc of mid-surface radius `r` and half-angle `a`: the shear
/// centre's distance from the centre of curvature, on the arc's side.
fn thin_wall_shear_centre(r: f64, a: f64) -> f64 {
    2.0 * r * (a.sin() - a * a.cos()) / (a - a.sin() * a.cos())
}

/// The shear centre from the CUF model itself (3-D elasticity on the section, clamped
/// root, rigid tip section): a force along x at the tip centroid twists the boom by
/// `theta_F`, a unit torque by `theta_T`; a force at the shear centre does not twist it, so
/// the shear centre is `z_s = -theta_F / theta_T` from the centroid (the force at the
/// centroid is the force at the shear centre plus the couple `-z_s F` about y).
#[test]
fn the_arcs_shear_centre_from_the_cuf_model_matches_the_thin_wall_formula() {
    let model = BeamModel::build(&ModelSpec::paper_boom(6, 10, Grading::Uniform)).expect("model");
    let tip = TipCondensation::new(&model);
    let k = tip.condense(&model.stiffness, None, true);
    let chol = SparseCholesky::new(&k, Par::Seq).expect("definite");
    let n = k.nrows();
    let twist = |master: usize| {
        let mut f = vec![0.0; n];
        f[n - 6 + master] = 1.0;
        chol.solve(&f)[n - 6 + 4]
    };
    let z_s = -twist(0) / twist(4);
    let (r, a): (f64, f64) = (13.3e-3, 0.5 * 1.85);
    let centroid = r * a.sin() / a;
    let expected = thin_wall_shear_centre(r, a) - centroid;
    eprintln!(
        "shear centre beyond the centroid: CUF {:.4} mm, thin-wall formula {:.4} mm",
        1e3 * z_s,
        1e3 * expected
    );
    // 2 %: the formula is for the mid-surface of a wall of zero thickness, the CUF model
    // a 3-D wall of h / r = 0.0075 with restrained warping at both ends.
    assert!(
        (z_s - expected).abs() < 0.02 * expected,
        "{z_s} vs {expected}"
    );
}

/// A pure twist about the shear centre, classified about the mass centre (the choice of
/// this module): the bending-x share is the shear-centre offset's `A z_s^2 / I_p,s`
/// exactly, the rest torsion.
#[test]
fn a_twist_about_the_shear_centre_shows_the_offset_as_bending_x() {
    let model = BeamModel::build(&ModelSpec::paper_boom(6, 2, Grading::Uniform)).expect("model");
    let rigid = RigidFields::new(&model.basis, &model.integrals.mass);
    let (r, a): (f64, f64) = (13.3e-3, 0.5 * 1.85);
    let z_s = thin_wall_shear_centre(r, a) - r * a.sin() / a;
    let ux = model.basis.coefficients_of_linear_field(-z_s, 0.0, 1.0);
    let uz = model.basis.coefficients_of_linear_field(0.0, -1.0, 0.0);
    let m = model.basis.len;
    let mut u = vec![0.0; 3 * m];
    for tau in 0..m {
        u[tau * 3] = ux[tau];
        u[tau * 3 + 2] = uz[tau];
    }
    let stations = Stations {
        weights: vec![1.0],
        coefficients: vec![u],
    };
    let class = classify(&rigid, &[stations]);
    let p = model.properties;
    let ip_c = p.second_moment_x_m4 + p.second_moment_z_m4;
    let offset = p.area_m2 * z_s * z_s / (ip_c + p.area_m2 * z_s * z_s);
    eprintln!(
        "twist about the shear centre: {:.4} bending-x, {:.4} torsion (offset share {offset:.4})",
        class.shares[MotionClass::BendingX],
        class.shares[MotionClass::Torsion]
    );
    assert!((class.shares[MotionClass::BendingX] - offset).abs() < 1e-9);
    assert!((class.shares[MotionClass::Torsion] - (1.0 - offset)).abs() < 1e-9);
}

/// With a tip body both classifiers add its kinetic energy the same way, the shares add
/// up to one, and a heavy box turns the twist mode's body energy into torsion.
#[test]
fn the_tip_bodys_energy_is_in_both_classifiers() {
    let model = BeamModel::build(&ModelSpec::paper_boom(5, 4, Grading::Root)).expect("model");
    let body = TipBody::cuboid(0.1, [0.02, 0.06, 0.01], [0.0; 3]);
    let setup = SpinSetup {
        hub: Hub::default(),
        tip: Some(body),
        prestress: Prestress::Consistent,
    };
    let sys = SpinningSystem::assemble(&model, &setup, Par::Seq).expect("system");
    let opts = EigenOptions::default().with_modes(6);
    let rb = ReducedBasis::build(&sys, &[0.0], 8, false, &opts).expect("basis");
    let rigid = RigidFields::new(&model.basis, &model.integrals.mass);
    let reduced = ReducedClassifier::for_basis(&sys, &rb, &rigid).expect("classifier");
    let (modes, _) = rb.solve(0.0, false).expect("modes");
    let mut torsion_seen = false;
    let batch = reduced.classify_modes(&modes[..6]);
    for (mode, batched) in modes.iter().take(6).zip(&batch) {
        let a = reduced.classify_mode(mode);
        // The batched forms are the per-mode ones up to the order of the sums.
        assert_eq!(a.dominant, batched.dominant);
        for ((_, x), (_, y)) in a.shares.iter().zip(batched.shares.iter()) {
            assert!((x - y).abs() < 1e-12, "batched {y} vs {x}");
        }
        let (re, im) = rb.lift(&mode.vector);
        let scale = re.iter().chain(&im).fold(0.0f64, |s, v| s.max(v.abs()));
        let v: Vec<f64> = if re.iter().any(|x| x.abs() > 1e-6 * scale) {
            re
        } else {
            im
        };
        let b = rigid.classify_system_vector(&sys, &v);
        let sum: f64 = a.shares.iter().map(|(_, s)| s).sum();
        assert!((sum - 1.0).abs() < 1e-9, "{sum}");
        for ((c, x), (_, y)) in a.shares.iter().zip(b.shares.iter()) {
            assert!((x - y).abs() < 1e-6, "{c:?}: {x} vs {y}");
        }
        torsion_seen |= a.dominant == MotionClass::Torsion;
    }
    assert!(torsion_seen);
}

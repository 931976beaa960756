//! The static response to the centrifugal load (docs/theory.md section 4, "static
//! deflection and root reactions"): the tip deflection and the root reactions of the linear
//! static solve about the undeformed boom that the consistent prestress rests on, and the
//! same deflection with the spin-dependent stiffness `Omega^2 K_2` of that spin rate (the
//! first correction for the deformed shape, which tells whether the linearization holds).
//!
//! The solve is on the system's DOFs (with a tip body, the rigid end section carries the
//! body's centrifugal force and moment on its masters): `K_e q = Omega^2 f`. The root
//! reactions are the clamped node's equations of the first element, `R = K_0 q_0 - Omega^2
//! f_0`, reduced to a force and a moment about the root-section centroid through the rigid
//! section map (`W = T_r^T R`): they balance the whole centrifugal load exactly (up to
//! round-off), which `tests/validation_statics.rs` checks against `m Omega^2 r_cm`.

use super::prestress::{element_centrifugal_load, section_load_moments};
use super::rigid_body::rigid_section_map;
use super::system::SpinningSystem;
use crate::solver::discretization::assembly::element_stiffness;
use crate::solver::discretization::element::AxialIntegrals;
use crate::solver::discretization::model::BeamModel;
use crate::solver::linalg::cholesky::SparseCholesky;
use crate::solver::linalg::pencil::EigenError;
use faer::Par;
use nalgebra::Vector3;

/// The static response at one spin rate, in the boom frame (`y` along the boom from the
/// root, `x`, `z` about the section's centroid).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CentrifugalStatics {
    /// The spin rate [rad/s].
    pub spin_rad_s: f64,
    /// Mean displacement of the tip section, `K_e q = Omega^2 f` [m] (with a tip body: the
    /// translation of the rigid end section's centroid).
    pub tip_displacement_m: Vector3<f64>,
    /// The same from `K(Omega) q = Omega^2 f` [m]; `None` when `K(Omega)` is not positive
    /// definite (beyond a divergence speed: no stable state near the undeformed boom).
    pub stiffened_tip_displacement_m: Option<Vector3<f64>>,
    /// Force of the hub on the boom at the clamp [N].
    pub root_force_n: Vector3<f64>,
    /// Moment of the hub on the boom about the root-section centroid [N m].
    pub root_moment_n_m: Vector3<f64>,
}

impl CentrifugalStatics {
    /// `|(u_x, u_z)|` of a tip displacement: the part normal to the boom [m].
    pub fn transverse_m(u: &Vector3<f64>) -> f64 {
        u.x.hypot(u.z)
    }
}

/// The centrifugal load per `Omega^2` on the system's DOFs: the boom's, and with a tip body
/// the tip node's share restricted onto the masters plus the body's own force and moment.
fn system_load_per_omega2(sys: &SpinningSystem<'_>) -> Vec<f64> {
    let model = sys.model;
    let axis = sys.setup.hub.unit_axis();
    let r0 = sys.setup.hub.base_radius_m;
    let boom = super::prestress::centrifugal_load_per_omega2(model, &axis, r0);
    match (&sys.tip, &sys.setup.tip) {
        (Some(t), Some(body)) => {
            let mut f = t.restrict(&boom);
            let fb = body.centrifugal_load_per_omega2(&axis, r0 + model.spec.length_m);
            let first = f.len() - 6;
            for k in 0..6 {
                f[first + k] += fb[k];
            }
            f
        }
        _ => boom,
    }
}

/// The static response at `spin_rad_s` (two sparse Cholesky factorizations: `K_e`, shared
/// with the reduced basis, and `K(Omega)`).
pub fn centrifugal_statics(
    sys: &SpinningSystem<'_>,
    spin_rad_s: f64,
    par: Par,
) -> Result<CentrifugalStatics, EigenError> {
    let omega2 = spin_rad_s * spin_rad_s;
    let load: Vec<f64> = system_load_per_omega2(sys)
        .iter()
        .map(|f| f * omega2)
        .collect();
    crate::solver::cancel::checkpoint()?;
    let q = sys.stiffness_factor(par)?.solve(&load);
    let model_q = sys.expand(&q);
    let tip_displacement_m = tip_mean_displacement(sys.model, &model_q);
    crate::solver::cancel::checkpoint()?;
    let stiffened_tip_displacement_m = match SparseCholesky::on_pattern(
        sys.cholesky_pattern()?,
        &sys.stiffness_at(spin_rad_s)?,
        par,
    ) {
        Ok(chol) => Some(tip_mean_displacement(
            sys.model,
            &sys.expand(&chol.solve(&load)),
        )),
        Err(EigenError::NotPositiveDefinite { .. }) => None,
        Err(e) => return Err(e),
    };
    let (root_force_n, root_moment_n_m) = root_reactions(sys, &model_q, omega2);
    Ok(CentrifugalStatics {
        spin_rad_s,
        tip_displacement_m,
        stiffened_tip_displacement_m,
        root_force_n,
        root_moment_n_m,
    })
}

/// The tip section's area-weighted mean displacement of a vector on the model's free DOFs.
fn tip_mean_displacement(model: &BeamModel, q: &[f64]) -> Vector3<f64> {
    let basis = &model.basis;
    let quad = &model.quadrature;
    let m = basis.len;
    let area: f64 = quad.w.iter().sum();
    let tip = model.mesh.nodes() - 1;
    let mut u = Vector3::zeros();
    for tau in 0..m {
        let mean: f64 = (0..quad.len())
            .map(|p| quad.w[p] * basis.values[p * m + tau])
            .sum::<f64>()
            / area;
        for comp in 0..3 {
            if let Some(d) = model.dofs.dof(tip, tau, comp) {
                u[comp] += mean * q[d];
            }
        }
    }
    u
}

/// Force and moment (about the root-section centroid) of the hub on the boom: the clamped
/// node's rows of the first element, `K_0 q_0 - Omega^2 f_0`, through `T_r^T`.
fn root_reactions(
    sys: &SpinningSystem<'_>,
    q: &[f64],
    omega2: f64,
) -> (Vector3<f64>, Vector3<f64>) {
    let model = sys.model;
    let axis = sys.setup.hub.unit_axis();
    let r0 = sys.setup.hub.base_radius_m;
    let kind = model.spec.element_kind;
    let k0 = element_stiffness(
        &model.integrals,
        &AxialIntegrals::new(kind, model.mesh.element_length(0)),
    );
    let f0 = element_centrifugal_load(model, &section_load_moments(model), &axis, r0, 0);
    let map = model.dofs.element_map(&model.mesh, 0);
    let u: Vec<f64> = map.iter().map(|d| d.map_or(0.0, |d| q[d])).collect();
    let t = rigid_section_map(&model.basis);
    // The root node is the element's first: local rows 0 .. 3M.
    let root_rows = 3 * model.basis.len;
    let mut wrench = [0.0; 6];
    for r in 0..root_rows {
        let ku: f64 = (0..u.len()).map(|j| k0[(r, j)] * u[j]).sum();
        let reaction = ku - omega2 * f0[r];
        for (k, w) in wrench.iter_mut().enumerate() {
            *w += t[(r, k)] * reaction;
        }
    }
    (
        Vector3::new(wrench[0], wrench[1], wrench[2]),
        Vector3::new(wrench[3], wrench[4], wrench[5]),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::discretization::element::Grading;
    use crate::solver::discretization::model::ModelSpec;
    use crate::solver::spinning::{Hub, Prestress, SpinSetup, TipBody};

    fn system(model: &BeamModel, tip: Option<TipBody>, r0: f64) -> SpinningSystem<'_> {
        let setup = SpinSetup {
            hub: Hub {
                base_radius_m: r0,
                ..Hub::default()
            },
            tip,
            prestress: Prestress::Analytic,
        };
        SpinningSystem::assemble(model, &setup, Par::Seq).expect("system")
    }

    /// The reactions balance the boom's centrifugal force `m_B Omega^2 (r0 + L / 2)` along
    /// the boom, and scale with `Omega^2`.
    #[test]
    fn bare_boom_reaction_is_the_centrifugal_force() {
        let model = BeamModel::build(&ModelSpec::paper_boom(3, 6, Grading::Root)).expect("model");
        let (r0, l) = (0.4, model.spec.length_m);
        let sys = system(&model, None, r0);
        let s = centrifugal_statics(&sys, 10.0, Par::Seq).expect("statics");
        let expected = model.boom_mass_kg() * 100.0 * (r0 + 0.5 * l);
        assert!(
            (s.root_force_n.y + expected).abs() < 1e-9 * expected,
            "{:?} vs {expected}",
            s.root_force_n
        );
        let s2 = centrifugal_statics(&sys, 20.0, Par::Seq).expect("statics");
        let ratio = s2.tip_displacement_m.y / s.tip_displacement_m.y;
        assert!((ratio - 4.0).abs() < 1e-9, "{ratio}");
        assert!(s.tip_displacement_m.y > 0.0);
        // K(Omega) is stiffer than K_e along the boom too, never softer by much.
        assert!(s.stiffened_tip_displacement_m.is_some());
    }
}

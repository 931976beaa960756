//! The root reaction of a clamped boom's mode (docs/theory.md section 7.11): the force and
//! moment the clamp applies to the boom while it moves in the mode, what a hub or a root
//! fitting has to carry per unit of the mode's amplitude.
//!
//! The clamp holds the root section's six rigid motions `X` (translations along the boom
//! frame's `x, y, z`, rotations about them through the root-section centroid) at zero, so its
//! reaction is the generalized force on `X` of the boom's motion `w`: the rows of the free
//! satellite's equations that belong to its root (docs/satellite.md section 3),
//!
//! ```text
//! W = (lambda^2 C_M^T - lambda Omega C_G^T + Omega^2 C_K^T) w,
//! ```
//!
//! with `C_M = J^T M T_X` (the mass coupling), `C_G` the Coriolis coupling and `C_K` the
//! softening with the rotated prestress load (`satellite::BoomCoupling`). At rest it is the
//! boom's inertia force `-w^2 R^T M phi` (every internal force cancels in the total); under
//! spin the Coriolis force and the change of the centrifugal load with the deflection enter
//! too, which the at-rest formula leaves out. The coupled satellite that uses the same three
//! couplings agrees with a solid-element model of the whole free satellite within 0.1 %
//! (docs/satellite.md section 8).
//!
//! Amplitude: the mode is scaled so that its mass-weighted RMS displacement is 1 m, `phi^H M
//! phi = m` (the boom's and tip body's mass): the reaction is per metre of that. Complex
//! modes give complex reactions; their amplitudes (moduli) are reported.

use super::participation::modal_masses;
use super::reduced_classifier::real_imaginary_columns;
use faer::linalg::matmul::matmul;
use faer::{c64, Accum, Mat, MatRef, Par};

/// A mode's root reaction amplitudes per metre of its mass-weighted RMS displacement.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RootReaction {
    /// Force along the boom frame's `x, y, z` [N/m].
    pub force_n_per_m: [f64; 3],
    /// Moment about `x, y, z` through the root-section centroid [N m/m].
    pub moment_n_m_per_m: [f64; 3],
}

/// The couplings of [`RootReaction`] in a reduced basis `V`: `V^T C` of each (`r x 6`).
pub struct ReducedRootReaction {
    mass: Mat<f64>,
    coriolis: Mat<f64>,
    spin: Mat<f64>,
    /// `V^T M V`.
    reduced_mass: Mat<f64>,
    /// The mass the modes are scaled to (boom and tip body) [kg].
    mass_kg: f64,
}

impl ReducedRootReaction {
    /// From `V^T C_M`, `V^T C_G`, `V^T C_K`, the reduced mass and the boom's (and tip
    /// body's) mass [kg].
    pub fn new(
        mass: Mat<f64>,
        coriolis: Mat<f64>,
        spin: Mat<f64>,
        reduced_mass: MatRef<'_, f64>,
        mass_kg: f64,
    ) -> Self {
        ReducedRootReaction {
            mass,
            coriolis,
            spin,
            reduced_mass: reduced_mass.to_owned(),
            mass_kg,
        }
    }

    /// The reactions of the modes `(lambda, y)` (`V y`) at the spin rate `spin_rad_s`;
    /// `None` for a vector of another size or without a positive modal mass.
    pub fn of_all(&self, spin_rad_s: f64, modes: &[(c64, &[c64])]) -> Vec<Option<RootReaction>> {
        let (r, m) = (self.reduced_mass.nrows(), modes.len());
        let sizes_fit = [&self.mass, &self.coriolis, &self.spin]
            .iter()
            .all(|c| c.nrows() == r && c.ncols() == 6);
        if m == 0 || !sizes_fit || modes.iter().any(|(_, y)| y.len() != r) {
            return vec![None; m];
        }
        let ys: Vec<&[c64]> = modes.iter().map(|(_, y)| *y).collect();
        let y = real_imaginary_columns(r, &ys);
        let product = |a: MatRef<'_, f64>| {
            let mut out = Mat::<f64>::zeros(y.ncols(), a.ncols());
            matmul(
                out.as_mut(),
                Accum::Replace,
                y.as_ref().transpose(),
                a,
                1.0,
                Par::Seq,
            );
            out
        };
        let mus = modal_masses(self.reduced_mass.as_ref(), &y);
        // Rows k (real parts) and m + k (imaginary parts) of `Y^T C`: `C^T y` of mode k.
        let (cm, cg, ck) = (
            product(self.mass.as_ref()),
            product(self.coriolis.as_ref()),
            product(self.spin.as_ref()),
        );
        let omega2 = spin_rad_s * spin_rad_s;
        modes
            .iter()
            .enumerate()
            .map(|(k, (lambda, _))| {
                let mu = mus[k];
                if mu.is_nan() || mu <= 0.0 {
                    return None;
                }
                let scale = (self.mass_kg / mu).sqrt();
                let at = |c: &Mat<f64>, j: usize| c64::new(c[(k, j)], c[(m + k, j)]);
                let w = |j: usize| {
                    (*lambda * *lambda * at(&cm, j) - *lambda * spin_rad_s * at(&cg, j)
                        + at(&ck, j) * omega2)
                        .norm()
                        * scale
                };
                Some(RootReaction {
                    force_n_per_m: [w(0), w(1), w(2)],
                    moment_n_m_per_m: [w(3), w(4), w(5)],
                })
            })
            .collect()
    }
}

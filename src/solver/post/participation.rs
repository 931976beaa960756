//! Modal participation of a clamped boom's modes (docs/theory.md section 7.10): which modes a
//! motion of the root (the hub's) drives, as the modal effective mass of each of the root
//! section's six rigid motions.
//!
//! With `R` the six rigid motions of the root section on the system's DOFs (translations along
//! the boom frame's `x, y, z`, rotations about them through the root-section centroid; the tip
//! body moving with them), `L = phi^H M R` the mode's participation and `mu = phi^H M phi` its
//! modal mass, the effective mass of motion `k` is `|L_k|^2 / mu` [kg for a translation, kg m^2
//! for a rotation]. For the undamped modes (at rest) the modes are `M`-orthogonal and the
//! effective masses of all the modes add up to `R_k^T M R_k`: the mass (or the moment of inertia
//! about the root) of everything not clamped; the fraction of the boom's and tip body's total
//! that the reported modes hold says how many modes a base-excitation analysis needs. Under
//! spin the gyroscopic modes are not `M`-orthogonal: the same formula on the complex mode, no
//! longer a partition of the mass.
//!
//! In reduced coordinates `phi = V y`: `L = y^H (V^T M R)`, `mu = y^H (V^T M V) y`, with
//! `V^T M R` formed once per basis.

use super::reduced_classifier::real_imaginary_columns;
use faer::linalg::matmul::matmul;
use faer::{c64, Accum, Mat, MatRef, Par};

/// A mode's effective masses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Participation {
    /// Of the root's translations along `x, y, z` [kg].
    pub effective_mass_kg: [f64; 3],
    /// Of its rotations about `x, y, z` through the root-section centroid [kg m^2].
    pub effective_inertia_kg_m2: [f64; 3],
}

/// The forms of [`Participation`] in a reduced basis.
pub struct ReducedParticipation {
    /// `V^T M R` (`r x 6`).
    coupling: Mat<f64>,
    /// `V^T M V` (`r x r`).
    mass: Mat<f64>,
}

impl ReducedParticipation {
    /// From `V^T M R` and the reduced mass `V^T M V`.
    pub fn new(coupling: Mat<f64>, mass: MatRef<'_, f64>) -> Self {
        ReducedParticipation {
            coupling,
            mass: mass.to_owned(),
        }
    }

    /// The effective masses of the mode `V y`; `None` when `y` is not of the basis' size or
    /// its modal mass is not positive.
    #[cfg(test)]
    pub fn of(&self, y: &[c64]) -> Option<Participation> {
        self.of_all(&[y]).pop().flatten()
    }

    /// [`ReducedParticipation::of`] of every vector at once (two dense products).
    pub fn of_all(&self, ys: &[&[c64]]) -> Vec<Option<Participation>> {
        let (r, m) = (self.mass.nrows(), ys.len());
        if m == 0 || self.coupling.nrows() != r || ys.iter().any(|y| y.len() != r) {
            return vec![None; m];
        }
        let y = real_imaginary_columns(r, ys);
        let mus = modal_masses(self.mass.as_ref(), &y);
        // `Y^T C`: row k the real parts' `L`, row m + k the imaginary parts'.
        let mut l = Mat::<f64>::zeros(2 * m, 6);
        matmul(
            l.as_mut(),
            Accum::Replace,
            y.as_ref().transpose(),
            self.coupling.as_ref(),
            1.0,
            Par::Seq,
        );
        (0..m)
            .map(|k| {
                let mu = mus[k];
                if mu.is_nan() || mu <= 0.0 {
                    return None;
                }
                // |y^H c|^2 = (y_r . c)^2 + (y_i . c)^2.
                let effective = |j: usize| (l[(k, j)].powi(2) + l[(m + k, j)].powi(2)) / mu;
                Some(Participation {
                    effective_mass_kg: [effective(0), effective(1), effective(2)],
                    effective_inertia_kg_m2: [effective(3), effective(4), effective(5)],
                })
            })
            .collect()
    }
}

/// `y_k^H M y_k` of the modes whose real parts are the first half of `y`'s columns and their
/// imaginary parts the second (`real_imaginary_columns`), `M` the reduced mass.
pub(super) fn modal_masses(mass: MatRef<'_, f64>, y: &Mat<f64>) -> Vec<f64> {
    let (r, m) = (y.nrows(), y.ncols() / 2);
    let mut my = Mat::<f64>::zeros(r, 2 * m);
    matmul(my.as_mut(), Accum::Replace, mass, y.as_ref(), 1.0, Par::Seq);
    (0..m)
        .map(|k| {
            (0..r)
                .map(|i| y[(i, k)] * my[(i, k)] + y[(i, m + k)] * my[(i, m + k)])
                .sum()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_complete_orthogonal_basis_partitions_the_rigid_mass() {
        // Two DOFs of a diagonal mass, the rigid motion along x moving both by 1: the two
        // eigenvectors of any symmetric stiffness split `R^T M R = 3 kg` between them.
        let mass = Mat::from_fn(2, 2, |i, j| if i == j { [1.0, 2.0][i] } else { 0.0 });
        let coupling = Mat::from_fn(2, 6, |i, k| if k == 0 { [1.0, 2.0][i] } else { 0.0 });
        let p = ReducedParticipation::new(coupling, mass.as_ref());
        // M-orthogonal pair: (1, 1) and (2, -1) (1*2*1 + 2*1*(-1) = 0).
        let a = p
            .of(&[c64::new(1.0, 0.0), c64::new(1.0, 0.0)])
            .expect("mode");
        let b = p
            .of(&[c64::new(0.0, 2.0), c64::new(0.0, -1.0)])
            .expect("mode");
        let sum = a.effective_mass_kg[0] + b.effective_mass_kg[0];
        assert!((sum - 3.0).abs() < 1e-14, "{sum}");
        assert!((a.effective_mass_kg[0] - 3.0).abs() < 1e-14);
        assert_eq!(a.effective_inertia_kg_m2, [0.0; 3]);
        assert!(p.of(&[c64::new(0.0, 0.0); 2]).is_none());
        assert!(p.of(&[c64::new(1.0, 0.0)]).is_none());
    }
}

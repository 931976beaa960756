//! Fundamental nuclei, section part (docs/theory.md section 3).
//!
//! For a prismatic beam every element matrix is a sum of *section integrals* times *axial
//! integrals*. The section integrals are computed once per model here, with the material
//! inside the integral (so a laminate or multi-material section costs nothing extra):
//!
//! `S[(a, alpha, tau), (b, beta, s)] = sum_{p,q} < C_pq  E^{a alpha}_p(F_tau)  E^{b beta}_q(F_s) >`
//!
//! where `E^{a alpha}_p(F)` collects the terms of strain `p` that act on displacement
//! component `a` with axial derivative order `alpha` (0 or d/dy), e.g. `g_xy` contributes
//! `F` to `(x, d/dy)` and `dF/dx` to `(y, -)`. The element stiffness is then
//! `K[(i,tau,a),(j,s,b)] = sum_{alpha,beta} S[(a,alpha,tau),(b,beta,s)] I^{alpha beta}_{ij}`.

use super::expansion::SectionBasis;
use super::material::Stiffness;
use super::section::SectionQuadrature;
use crate::solver::linalg::congruence::symmetric_part;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, Par};

/// Which section operator acts on `F`: the value, `d/dx` or `d/dz`.
#[derive(Clone, Copy)]
enum SectionOp {
    Value,
    DX,
    DZ,
}

/// `(strain index, displacement component, axial derivative order, section operator)`,
/// Voigt order `xx, yy, zz, xy, xz, yz` with engineering shears (docs/theory.md section 3 table).
const STRAIN_TERMS: [(usize, usize, usize, SectionOp); 9] = [
    (0, 0, 0, SectionOp::DX),
    (1, 1, 1, SectionOp::Value),
    (2, 2, 0, SectionOp::DZ),
    (3, 0, 1, SectionOp::Value),
    (3, 1, 0, SectionOp::DX),
    (4, 0, 0, SectionOp::DZ),
    (4, 2, 0, SectionOp::DX),
    (5, 1, 0, SectionOp::DZ),
    (5, 2, 1, SectionOp::Value),
];

/// Section integrals of one model.
#[derive(Clone, Debug)]
pub struct SectionIntegrals {
    /// Number of expansion functions M.
    pub m: usize,
    /// Stiffness section integrals, a `6M x 6M` matrix indexed by `(a * 2 + alpha) * M + tau`.
    pub stiffness: Mat<f64>,
    /// `<rho F_tau F_s>` [kg/m], `M x M`.
    pub mass: Mat<f64>,
    /// `<F_tau F_s>` [m^2], `M x M` (for the axial-prestress geometric stiffness).
    pub area: Mat<f64>,
    /// Mass per unit length [kg/m].
    pub mass_per_length_kg_m: f64,
}

/// Index of the generalized row `(component, axial derivative)` for expansion function `tau`.
pub fn generalized_index(m: usize, component: usize, axial: usize, tau: usize) -> usize {
    (component * 2 + axial) * m + tau
}

impl SectionIntegrals {
    /// `stiffness_at(p)` and `density_at(p)` give the material at quadrature point `p`.
    pub fn new(
        basis: &SectionBasis,
        quad: &SectionQuadrature,
        stiffness_at: &dyn Fn(usize) -> Stiffness,
        density_at: &dyn Fn(usize) -> f64,
    ) -> Self {
        let m = basis.len;
        let npts = quad.len();
        let width = 6 * m;
        // B: rows (point, strain), columns generalized (a, alpha, tau). CB = w C B row-blocks.
        let mut b = Mat::<f64>::zeros(6 * npts, width);
        let mut cb = Mat::<f64>::zeros(6 * npts, width);
        for p in 0..npts {
            for &(strain, comp, axial, op) in &STRAIN_TERMS {
                let src = match op {
                    SectionOp::Value => &basis.values,
                    SectionOp::DX => &basis.d_dx,
                    SectionOp::DZ => &basis.d_dz,
                };
                for tau in 0..m {
                    b[(6 * p + strain, generalized_index(m, comp, axial, tau))] += src[p * m + tau];
                }
            }
            let c = stiffness_at(p);
            let w = quad.w[p];
            for i in 0..6 {
                for k in 0..6 {
                    let cik = w * c[i][k];
                    if cik == 0.0 {
                        continue;
                    }
                    for col in 0..width {
                        let v = b[(6 * p + k, col)];
                        if v != 0.0 {
                            cb[(6 * p + i, col)] += cik * v;
                        }
                    }
                }
            }
        }
        let mut stiffness = Mat::<f64>::zeros(width, width);
        matmul(
            stiffness.as_mut(),
            Accum::Replace,
            b.transpose(),
            cb.as_ref(),
            1.0,
            Par::Seq,
        );
        let stiffness = symmetric_part(stiffness.as_ref());

        let mut mass = Mat::<f64>::zeros(m, m);
        let mut area = Mat::<f64>::zeros(m, m);
        let mut mass_per_length = 0.0;
        for p in 0..npts {
            let w = quad.w[p];
            let rho = density_at(p);
            mass_per_length += w * rho;
            let f = &basis.values[p * m..(p + 1) * m];
            for t in 0..m {
                for s in 0..m {
                    let g = w * f[t] * f[s];
                    area[(t, s)] += g;
                    mass[(t, s)] += rho * g;
                }
            }
        }
        SectionIntegrals {
            m,
            stiffness,
            mass,
            area,
            mass_per_length_kg_m: mass_per_length,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::discretization::material::Isotropic;
    use crate::solver::discretization::section::{QuadratureDensity, Section, SectionShape};

    #[test]
    fn axial_stiffness_and_mass_of_the_constant_term() {
        let sec = Section {
            shape: SectionShape::Rectangle {
                width_m: 0.1,
                height_m: 0.05,
            },
            rotation_rad: 0.0,
        };
        let q = sec.quadrature(QuadratureDensity::for_order(2));
        let basis = SectionBasis::new(2, &q).unwrap();
        let mat = Isotropic {
            youngs_modulus_pa: 1.0e9,
            poisson_ratio: 0.25,
            density_kg_m3: 1000.0,
        };
        let c = mat.stiffness();
        let si = SectionIntegrals::new(&basis, &q, &|_| c, &|_| 1000.0);
        let area = 0.005;
        assert!((si.mass_per_length_kg_m - 5.0).abs() < 1e-12);
        // F_0 = 1: <rho F0 F0> = rho A; (y, d/dy) x (y, d/dy) picks C_yy,yy A.
        assert!((si.mass[(0, 0)] - 5.0).abs() < 1e-12);
        let i = generalized_index(si.m, 1, 1, 0);
        assert!((si.stiffness[(i, i)] / (c[1][1] * area) - 1.0).abs() < 1e-12);
        // Orthonormal basis: the area Gram matrix is A times the identity.
        assert!((si.area[(1, 1)] - area).abs() < 1e-14 && si.area[(1, 2)].abs() < 1e-16);
    }
}

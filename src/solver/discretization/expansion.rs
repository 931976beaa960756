//! Taylor expansions of the section displacement field (docs/theory.md section 2).
//!
//! `u(x, y, z) = F_tau(x, z) u_tau(y)`, the `F_tau` spanning all monomials of degree `<= N` in
//! the normalized coordinates `(x / l_ref, z / l_ref)`, ordered by degree as in the paper
//! (1; x, z; x^2, xz, z^2; ...).
//!
//! Why not the monomials themselves: on a thin arc they are nearly linearly dependent (Gram
//! condition 3e13 at N = 6, 4e22 at N = 10). We therefore use the *hierarchical orthonormal*
//! basis of the same span: `F~ = L^-1 m` with `G = L L^T` the Gram matrix of the monomials under
//! the section's area measure, factored in double-double arithmetic (`extended`) and only then
//! rounded to `f64`. The span, and hence every frequency, is the one of TE N; `F~_0` is the
//! constant 1 so the first generalized DOFs are the section's mean displacement.
//! If even double-double cannot separate the functions, construction fails with
//! [`BasisError::IllConditioned`] instead of producing silently wrong frequencies.

use super::extended::Dd;
use super::section::SectionQuadrature;

/// Largest Gram condition number accepted in double-double (32 digits): leaves at least six
/// correct digits in the orthonormal functions before they are rounded to double.
pub const MAX_GRAM_CONDITION: f64 = 1e26;
/// After rounding to double, the basis must be orthonormal to this accuracy.
pub const ORTHONORMALITY_TOLERANCE: f64 = 1e-9;

/// Why an expansion basis was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BasisError {
    /// Order 0 has no section deformation at all.
    #[error("Taylor order must be at least 1 (got {0})")]
    OrderTooLow(usize),
    /// The orthonormal basis cannot be trusted in double precision.
    #[error(
        "Taylor order {order} is numerically unreliable on this section: the Gram matrix of the \
         expansion has condition {condition:.1e} (limit {limit:.0e}); use a lower order"
    )]
    IllConditioned {
        /// The order asked for.
        order: usize,
        /// Condition number of the monomial Gram matrix.
        condition: f64,
        /// The largest condition accepted.
        limit: f64,
    },
}

/// Exponents `(a, b)` of `x^a z^b` in the paper's order, degree by degree.
pub fn taylor_exponents(order: usize) -> Vec<(usize, usize)> {
    let mut out = Vec::with_capacity((order + 1) * (order + 2) / 2);
    for degree in 0..=order {
        for b in 0..=degree {
            out.push((degree - b, b));
        }
    }
    out
}

/// The orthonormalized Taylor basis of order N on one section, tabulated at its quadrature
/// points (values and x/z derivatives), plus what is needed to evaluate it anywhere.
#[derive(Clone, Debug)]
pub struct SectionBasis {
    /// Number of expansion functions `M = (N + 1)(N + 2) / 2`.
    pub len: usize,
    /// Normalizing length: largest distance of the section from its centroid [m].
    pub l_ref_m: f64,
    /// `F_tau` at point `p` is `values[p * len + tau]` (dimensionless).
    pub values: Vec<f64>,
    /// `dF_tau / dx` [1/m], same layout.
    pub d_dx: Vec<f64>,
    /// `dF_tau / dz` [1/m], same layout.
    pub d_dz: Vec<f64>,
    /// Estimated condition number of the monomial Gram matrix (ratio of Cholesky pivots).
    pub gram_condition: f64,
    exponents: Vec<(usize, usize)>,
    /// Lower-triangular `L` of `G = L L^T` (row-major, double-double).
    chol: Vec<Dd>,
    /// Lower-triangular `L^-1` (row-major, double-double): `F~_tau = sum_b inv[tau][b] m_b`.
    inv: Vec<Dd>,
}

impl SectionBasis {
    pub fn new(order: usize, quad: &SectionQuadrature) -> Result<SectionBasis, BasisError> {
        if order < 1 {
            return Err(BasisError::OrderTooLow(order));
        }
        let exponents = taylor_exponents(order);
        let m = exponents.len();
        let l_ref = quad
            .x
            .iter()
            .zip(&quad.z)
            .map(|(x, z)| x.hypot(*z))
            .fold(0.0, f64::max);
        let area: f64 = quad.w.iter().sum();
        let npts = quad.len();

        let monomials: Vec<Vec<Dd>> = (0..npts)
            .map(|p| monomials_dd(&exponents, quad.x[p] / l_ref, quad.z[p] / l_ref).0)
            .collect();
        let mut gram = vec![Dd::ZERO; m * m];
        for (p, mono) in monomials.iter().enumerate() {
            let w = Dd::from_f64(quad.w[p] / area);
            for a in 0..m {
                let wa = w * mono[a];
                for b in 0..=a {
                    gram[a * m + b] = gram[a * m + b] + wa * mono[b];
                }
            }
        }
        let (chol, condition) = cholesky_dd(&gram, m);
        if !(condition.is_finite() && condition < MAX_GRAM_CONDITION) {
            return Err(BasisError::IllConditioned {
                order,
                condition,
                limit: MAX_GRAM_CONDITION,
            });
        }
        let inv = lower_inverse_dd(&chol, m);

        let mut values = Vec::with_capacity(npts * m);
        let mut d_dx = Vec::with_capacity(npts * m);
        let mut d_dz = Vec::with_capacity(npts * m);
        for p in 0..npts {
            let (f, fx, fz) = orthonormal_at(&exponents, &inv, l_ref, quad.x[p], quad.z[p]);
            values.extend(f);
            d_dx.extend(fx);
            d_dz.extend(fz);
        }
        let basis = SectionBasis {
            len: m,
            l_ref_m: l_ref,
            values,
            d_dx,
            d_dz,
            gram_condition: condition,
            exponents,
            chol,
            inv,
        };
        let deviation = basis.orthonormality_defect(quad);
        if deviation > ORTHONORMALITY_TOLERANCE {
            return Err(BasisError::IllConditioned {
                order,
                condition,
                limit: MAX_GRAM_CONDITION,
            });
        }
        Ok(basis)
    }

    /// Largest entry of `|<F_a F_b>/A - delta_ab|` in double precision.
    pub fn orthonormality_defect(&self, quad: &SectionQuadrature) -> f64 {
        let m = self.len;
        let area: f64 = quad.w.iter().sum();
        let mut worst: f64 = 0.0;
        for a in 0..m {
            for b in 0..=a {
                let g: f64 = (0..quad.len())
                    .map(|p| quad.w[p] * self.values[p * m + a] * self.values[p * m + b])
                    .sum::<f64>()
                    / area;
                let target = if a == b { 1.0 } else { 0.0 };
                worst = worst.max((g - target).abs());
            }
        }
        worst
    }

    /// `F_tau(x, z)` and its derivatives `[1/m]` at any point of the section plane.
    pub fn evaluate(&self, x_m: f64, z_m: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        orthonormal_at(&self.exponents, &self.inv, self.l_ref_m, x_m, z_m)
    }

    /// Expansion coefficients `q_tau` of the field `c0 + cx x + cz z` (x, z in metres):
    /// the monomial coefficients mapped through `q = L^T a` (docs/theory.md section 5).
    pub fn coefficients_of_linear_field(&self, c0: f64, cx: f64, cz: f64) -> Vec<f64> {
        let m = self.len;
        let mut a = vec![Dd::ZERO; m];
        a[0] = Dd::from_f64(c0);
        a[1] = Dd::from_f64(cx * self.l_ref_m);
        a[2] = Dd::from_f64(cz * self.l_ref_m);
        (0..m)
            .map(|tau| {
                let mut s = Dd::ZERO;
                for b in tau..m.min(3) {
                    s = s + self.chol[b * m + tau] * a[b];
                }
                s.to_f64()
            })
            .collect()
    }
}

/// `F~_tau = sum_b inv[tau][b] m_b` and its x/z derivatives [1/m] at `(x, z)` [m], summed in
/// double-double (the coefficients are large and cancel) and rounded to double at the end.
fn orthonormal_at(
    exponents: &[(usize, usize)],
    inv: &[Dd],
    l_ref: f64,
    x_m: f64,
    z_m: f64,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let m = exponents.len();
    let (v, dxi, dzeta) = monomials_dd(exponents, x_m / l_ref, z_m / l_ref);
    let mut f = vec![0.0; m];
    let mut fx = vec![0.0; m];
    let mut fz = vec![0.0; m];
    for tau in 0..m {
        let (mut a, mut b, mut c) = (Dd::ZERO, Dd::ZERO, Dd::ZERO);
        for k in 0..=tau {
            let coef = inv[tau * m + k];
            a = a + coef * v[k];
            b = b + coef * dxi[k];
            c = c + coef * dzeta[k];
        }
        f[tau] = a.to_f64();
        fx[tau] = b.to_f64() / l_ref;
        fz[tau] = c.to_f64() / l_ref;
    }
    (f, fx, fz)
}

/// Monomials `xi^a zeta^b` and their derivatives with respect to `xi` and `zeta`.
fn monomials_dd(exponents: &[(usize, usize)], xi: f64, zeta: f64) -> (Vec<Dd>, Vec<Dd>, Vec<Dd>) {
    let max = exponents
        .iter()
        .map(|(a, b)| a.max(b))
        .copied()
        .max()
        .unwrap_or(0);
    let mut px = vec![Dd::ONE; max + 1];
    let mut pz = vec![Dd::ONE; max + 1];
    for k in 1..=max {
        px[k] = px[k - 1] * Dd::from_f64(xi);
        pz[k] = pz[k - 1] * Dd::from_f64(zeta);
    }
    let mut v = Vec::with_capacity(exponents.len());
    let mut dxi = Vec::with_capacity(exponents.len());
    let mut dzeta = Vec::with_capacity(exponents.len());
    for &(a, b) in exponents {
        v.push(px[a] * pz[b]);
        dxi.push(if a == 0 {
            Dd::ZERO
        } else {
            Dd::from_f64(a as f64) * px[a - 1] * pz[b]
        });
        dzeta.push(if b == 0 {
            Dd::ZERO
        } else {
            Dd::from_f64(b as f64) * px[a] * pz[b - 1]
        });
    }
    (v, dxi, dzeta)
}

/// Cholesky `G = L L^T` of a symmetric matrix given by its lower triangle (row-major).
/// Returns `L` and the ratio of the largest to the smallest pivot `L_kk^2` (infinite when a
/// pivot is not positive), an estimate of the condition number.
fn cholesky_dd(g: &[Dd], m: usize) -> (Vec<Dd>, f64) {
    let mut l = vec![Dd::ZERO; m * m];
    let mut max_pivot: f64 = 0.0;
    let mut min_pivot = f64::INFINITY;
    for j in 0..m {
        let mut d = g[j * m + j];
        for k in 0..j {
            d = d - l[j * m + k] * l[j * m + k];
        }
        if d.hi <= 0.0 {
            return (l, f64::INFINITY);
        }
        max_pivot = max_pivot.max(d.hi);
        min_pivot = min_pivot.min(d.hi);
        let ljj = d.sqrt();
        l[j * m + j] = ljj;
        for i in (j + 1)..m {
            let mut s = g[i * m + j];
            for k in 0..j {
                s = s - l[i * m + k] * l[j * m + k];
            }
            l[i * m + j] = s / ljj;
        }
    }
    (l, max_pivot / min_pivot)
}

fn lower_inverse_dd(l: &[Dd], m: usize) -> Vec<Dd> {
    let mut inv = vec![Dd::ZERO; m * m];
    for col in 0..m {
        for i in col..m {
            let mut s = if i == col { Dd::ONE } else { Dd::ZERO };
            for k in col..i {
                s = s - l[i * m + k] * inv[k * m + col];
            }
            inv[i * m + col] = s / l[i * m + i];
        }
    }
    inv
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::discretization::section::{QuadratureDensity, Section};

    fn paper_quadrature(order: usize) -> SectionQuadrature {
        Section::paper_tape().quadrature(QuadratureDensity::for_order(order))
    }

    #[test]
    fn exponents_follow_the_papers_table() {
        assert_eq!(
            taylor_exponents(2),
            vec![(0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2)]
        );
        assert_eq!(taylor_exponents(6).len(), 28);
    }

    #[test]
    fn basis_is_orthonormal_up_to_order_ten_on_the_thin_arc() {
        for order in [1, 2, 6, 10] {
            let q = paper_quadrature(order);
            let b = SectionBasis::new(order, &q).expect("basis");
            let d = b.orthonormality_defect(&q);
            assert!(d < ORTHONORMALITY_TOLERANCE, "order {order}: {d:e}");
        }
    }

    #[test]
    fn conditioning_grows_as_theory_measured() {
        // docs/theory.md section 2: ~3e4 at N = 2, ~3e13 at N = 6 (within an order of magnitude).
        let c2 = SectionBasis::new(2, &paper_quadrature(2))
            .unwrap()
            .gram_condition;
        let c6 = SectionBasis::new(6, &paper_quadrature(6))
            .unwrap()
            .gram_condition;
        assert!(c2 > 3e3 && c2 < 3e5, "{c2:e}");
        assert!(c6 > 3e12 && c6 < 3e14, "{c6:e}");
    }

    #[test]
    fn absurd_orders_are_refused_not_answered() {
        let q = paper_quadrature(16);
        match SectionBasis::new(16, &q) {
            Err(BasisError::IllConditioned { .. }) => {}
            other => panic!(
                "expected refusal, got {:?}",
                other.map(|b| b.gram_condition)
            ),
        }
    }

    #[test]
    fn linear_fields_are_represented_exactly() {
        let q = paper_quadrature(4);
        let b = SectionBasis::new(4, &q).unwrap();
        let c = b.coefficients_of_linear_field(0.3, -2.0, 5.0);
        for p in [0, q.len() / 2, q.len() - 1] {
            let u: f64 = (0..b.len).map(|t| c[t] * b.values[p * b.len + t]).sum();
            let exact = 0.3 - 2.0 * q.x[p] + 5.0 * q.z[p];
            assert!((u - exact).abs() < 1e-12, "{u} vs {exact}");
            let (f, fx, _) = b.evaluate(q.x[p], q.z[p]);
            let u2: f64 = (0..b.len).map(|t| c[t] * f[t]).sum();
            let dudx: f64 = (0..b.len).map(|t| c[t] * fx[t]).sum();
            assert!((u2 - exact).abs() < 1e-12);
            assert!((dudx + 2.0).abs() < 1e-8);
        }
    }
}

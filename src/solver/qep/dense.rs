//! The small dense gyroscopic QEP, solved so that it cannot invent instability
//! (docs/theory.md section 6).
//!
//! With `M = L L^T` and `K' = L^-1 K L^-T = Q Lambda Q^T`, the state
//! `z = [Lambda^1/2 Q^T L^T phi; lambda Q^T L^T phi]` turns the problem into `H z = lambda z`
//! with `H = [[0, S], [-S, -G'']]`, `S = Lambda^1/2`, `G'' = Q^T L^-1 G L^-T Q`. While `K` is
//! positive definite `H` is real skew-symmetric: its eigenvalues `+-i sigma` come from a real
//! reduction (`skew.rs`) with `sigma` exactly real, so every `lambda` is exactly imaginary. Plain QZ on the
//! companion form gives spurious `Re(lambda)` of a few percent of `|lambda|` on these
//! matrices (docs/theory.md section 6). On the definite (inverted) path any factor of the
//! congruent matrix serves in place of `Q Lambda^1/2`: its Cholesky factor `R` gives
//! `H = [[0, R^T], [-R, -G']]`, orthogonally similar, without the eigen-decomposition
//! ([`definite_pairs`]). Beyond divergence (`K` indefinite) `H` loses its
//! symmetry and is solved by a general dense eigen-solver; its entries are then of size `w`,
//! not `w^2`, so round-off in `Re(lambda)` is of order `eps * w_max` and is judged against
//! [`STABILITY_TOLERANCE`].

use super::skew::largest_skew_pairs;
use crate::solver::linalg::congruence::{
    congruence, lower_transpose_solve_complex, skew_part, symmetric_part,
};
use crate::solver::linalg::general;
use crate::solver::linalg::pencil::EigenError;
use crate::solver::linalg::sparse::dense_transpose_times;
use faer::linalg::matmul::matmul;
use faer::{c64, Accum, Mat, MatRef, Par, Side};

/// `|Re(lambda)|` below this fraction of the problem's frequency scale is round-off. The scale
/// is `max(1 rad/s, w_max)` on the inverted (definite) path and `max(1, max S_i, |G''|_inf)`
/// on the general (indefinite) path: the size of the state-space matrix's entries.
pub const STABILITY_TOLERANCE: f64 = 1e-9;

/// Modal stiffnesses below this fraction of the largest are floored before their square root
/// is taken (`S = Lambda^1/2`), so that a (numerically) singular `K` gives finite entries.
const MODAL_STIFFNESS_FLOOR: f64 = 1e-14;

/// One eigenvalue pair of the QEP.
#[derive(Clone, Debug)]
pub struct QepMode {
    /// `lambda = re + i im` with `im >= 0`; a divergent (real) pair is reported as `+a`.
    pub lambda: c64,
    /// Eigenvector in the coordinates of the problem solved (complex).
    pub vector: Vec<c64>,
}

impl QepMode {
    /// Frequency in the rotating frame [rad/s].
    pub fn omega(&self) -> f64 {
        self.lambda.im
    }
}

/// Verdict on one pair, given the tolerance `tol` [rad/s] on `Re(lambda)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Verdict {
    /// `Re(lambda)` within the tolerance: an undamped oscillation.
    Stable,
    /// A real pair: static divergence.
    Divergent,
    /// A complex pair with `Re(lambda) > 0`: flutter.
    Flutter,
}

/// The verdict on `lambda` with the tolerance `tol` [rad/s] on `Re(lambda)`.
pub fn verdict(lambda: c64, tol: f64) -> Verdict {
    if lambda.re <= tol {
        Verdict::Stable
    } else if lambda.im <= tol {
        Verdict::Divergent
    } else {
        Verdict::Flutter
    }
}

/// Dense QEP with `M` SPD (or the identity when `None`), `G` skew, `K` symmetric. Returns all
/// `n` pairs, ordered by frequency `Im(lambda)` (divergent pairs, frequency 0, first), and the
/// absolute tolerance on `Re(lambda)` [rad/s] that separates round-off from instability.
///
/// While `K` is positive definite the problem is solved inverted, in `mu = 1 / lambda`
/// (`(mu^2 K + mu G + M) phi = 0`, congruence by the Cholesky factor of `K`): the low modes
/// are then the large, well-resolved eigenvalues even when `K` spans 15 orders of magnitude
/// (a full-order model). An indefinite `K` is handled in `lambda` with `M`'s factor.
pub fn solve_dense_qep(
    k: MatRef<'_, f64>,
    g: MatRef<'_, f64>,
    m: Option<MatRef<'_, f64>>,
) -> Result<(Vec<QepMode>, f64), EigenError> {
    solve_dense_qep_lowest(k, g, m, usize::MAX)
}

/// [`solve_dense_qep`] keeping only the `count` lowest pairs (all of them on the indefinite
/// path, which sorts divergent pairs first): while `K` is positive definite only their
/// eigenvectors are formed. The tolerance is the same as with every pair.
pub fn solve_dense_qep_lowest(
    k: MatRef<'_, f64>,
    g: MatRef<'_, f64>,
    m: Option<MatRef<'_, f64>>,
    count: usize,
) -> Result<(Vec<QepMode>, f64), EigenError> {
    let n = k.nrows();
    let identity = Mat::<f64>::identity(n, n);
    let m = m.unwrap_or(identity.as_ref());
    let ks = symmetric_part(k);
    if let Ok(llt) = ks.llt(Side::Lower) {
        let l = llt.L().to_owned();
        // The lowest frequencies are the largest inverted ones.
        let (inverted, smallest_inverted) = definite_pairs(l.as_ref(), m, g, count)?;
        let mut modes: Vec<QepMode> = inverted
            .into_iter()
            .filter(|mode| mode.lambda.im > 0.0)
            .map(|mode| QepMode {
                // mu = i w'  ->  lambda = -i / w', whose conjugate pair is +i / w'.
                lambda: c64::new(0.0, 1.0 / mode.lambda.im),
                vector: mode.vector.iter().map(|v| v.conj()).collect(),
            })
            .collect();
        sort_by_frequency(&mut modes);
        // The highest frequency of all the pairs, kept or not: the smallest inverted one.
        let w_max = smallest_inverted
            .filter(|w| *w > 0.0)
            .map_or(1.0, |w| 1.0 / w);
        return Ok((modes, STABILITY_TOLERANCE * w_max.max(1.0)));
    }
    let mm = symmetric_part(m);
    let l = mm
        .llt(Side::Lower)
        .map_err(|_| EigenError::NotPositiveDefinite { shift: 0.0 })?
        .L()
        .to_owned();
    let (mut modes, tol, _) = structured_pairs(l.as_ref(), ks.as_ref(), g, usize::MAX)?;
    sort_by_frequency(&mut modes);
    Ok((modes, tol))
}

fn sort_by_frequency(modes: &mut [QepMode]) {
    modes.sort_by(|a, b| {
        a.lambda
            .im
            .total_cmp(&b.lambda.im)
            .then(b.lambda.re.total_cmp(&a.lambda.re))
    });
}

/// The QEP `(x^2 A + x G + B) phi = 0` with `A = L L^T` and `B` both SPD, `G` skew: the
/// `largest` pairs of largest `|x|` and the smallest `Im(x)` of all the pairs.
///
/// With `B' = L^-1 B L^-T = R R^T` (its Cholesky factor) and `psi = L^T phi`, the state
/// `z = [R^T psi; x psi]` gives `H z = x z` with `H = [[0, R^T], [-R, -G']]`,
/// `G' = L^-1 G L^-T`: real skew-symmetric for any factor of `B'`, so the eigen-decomposition
/// `B' = Q Lambda Q^T` of [`structured_pairs`] (whose `Q Lambda^1/2` is another factor,
/// `H` orthogonally similar) is not needed. It and its two products with `Q` were a third of
/// each sweep point's solve (docs/performance.md). A `B'` whose
/// Cholesky factorization fails in round-off (a condition number near `1 / eps`) goes the
/// eigen-decomposition's way, whose floor on `Lambda` keeps it finite.
fn definite_pairs(
    l: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    g: MatRef<'_, f64>,
    largest: usize,
) -> Result<(Vec<QepMode>, Option<f64>), EigenError> {
    let n = b.nrows();
    let bs = symmetric_part(congruence(l, b, Par::Seq).as_ref());
    let Ok(llt) = bs.llt(Side::Lower) else {
        let (modes, _, smallest) = structured_pairs(l, b, g, largest)?;
        return Ok((modes, smallest));
    };
    let r = llt.L();
    let gp = skew_part(congruence(l, g, Par::Seq).as_ref());
    // Only the strictly lower triangle of `H` is read: `-R` and `-G'` below the diagonal.
    let h = Mat::<f64>::from_fn(2 * n, 2 * n, |row, col| match (row < n, col < n) {
        (false, true) if col <= row - n => -r[(row - n, col)],
        (false, false) if col < row => -gp[(row - n, col - n)],
        _ => 0.0,
    });
    let (smallest, pairs) = largest_skew_pairs(&h, largest)?;
    let modes = pairs
        .into_iter()
        .map(|(w, z)| back_to_phi(l, None, c64::new(0.0, w), &z))
        .collect();
    Ok((modes, Some(smallest)))
}

/// The mode of state `z` (order `2n`) and eigenvalue `x`: `psi = z_2 / x` (`z_1` at `x = 0`),
/// rotated by `Q` when the state is in `Q`'s coordinates, then `phi = L^-T psi`.
fn back_to_phi(l: MatRef<'_, f64>, q: Option<&Mat<f64>>, x: c64, z: &[c64]) -> QepMode {
    let n = z.len() / 2;
    let psi: Vec<c64> = (0..n)
        .map(|i| if x.norm() > 0.0 { z[n + i] / x } else { z[i] })
        .collect();
    let mut phi = match q {
        Some(q) => (0..n)
            .map(|r| (0..n).fold(c64::new(0.0, 0.0), |acc, c| acc + psi[c] * q[(r, c)]))
            .collect(),
        None => psi,
    };
    lower_transpose_solve_complex(l, &mut phi);
    QepMode {
        lambda: x,
        vector: phi,
    }
}

/// The QEP `(x^2 A + x G + B) phi = 0` with `A = L L^T` (SPD), `G` skew, `B` symmetric:
/// congruence by `L`, eigen-decomposition `L^-1 B L^-T = Q Lambda Q^T`, then the state-space
/// matrix `H` (see the module doc). Returns the pairs in `x` and the tolerance on `Re(x)`;
/// while `B` is positive definite only the `largest` pairs of largest `|x|`, and also the
/// smallest `Im(x)` of all the pairs (`None` on the indefinite path).
fn structured_pairs(
    l: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    g: MatRef<'_, f64>,
    largest: usize,
) -> Result<(Vec<QepMode>, f64, Option<f64>), EigenError> {
    let n = b.nrows();
    let bs = symmetric_part(congruence(l, b, Par::Seq).as_ref());
    let gp = congruence(l, g, Par::Seq);
    let evd = bs
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| EigenError::Dense)?;
    let q = evd.U().to_owned();
    let lam: Vec<f64> = (0..n).map(|i| evd.S().column_vector()[i]).collect();
    let lam_max = lam.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    // G'' = Q^T G' Q, made exactly skew.
    let mut gq = Mat::<f64>::zeros(n, n);
    matmul(
        gq.as_mut(),
        Accum::Replace,
        gp.as_ref(),
        q.as_ref(),
        1.0,
        Par::Seq,
    );
    let g2 = skew_part(dense_transpose_times(q.as_ref(), gq.as_ref(), Par::Seq).as_ref());
    let floor = MODAL_STIFFNESS_FLOOR * lam_max.max(f64::MIN_POSITIVE);
    let s: Vec<f64> = lam.iter().map(|v| v.abs().max(floor).sqrt()).collect();
    let g_norm = (0..n)
        .map(|i| (0..n).map(|j| g2[(i, j)].abs()).sum::<f64>())
        .fold(0.0f64, f64::max);
    let scale = s.iter().fold(0.0f64, |a, v| a.max(*v)).max(g_norm);
    let tol = STABILITY_TOLERANCE * scale.max(1.0);
    let positive_definite = lam.iter().all(|v| *v > 0.0);
    let (pairs, smallest): (Vec<(c64, Vec<c64>)>, Option<f64>) = if positive_definite {
        let h = state_matrix(&s, &s.iter().map(|v| -v).collect::<Vec<_>>(), &g2);
        let (smallest, pairs) = largest_skew_pairs(&h, largest)?;
        let pairs = pairs
            .into_iter()
            .map(|(w, z)| (c64::new(0.0, w), z))
            .collect();
        (pairs, Some(smallest))
    } else {
        (general_pairs(&lam, &s, &g2)?, None)
    };
    // Back to phi: psi = z2 / x (rotated), phi = L^-T Q psi.
    let modes = pairs
        .into_iter()
        .map(|(x, z)| back_to_phi(l, Some(&q), x, &z))
        .collect();
    Ok((modes, tol, smallest))
}

/// `H = [[0, diag(upper)], [diag(lower), -G'']]`, the state-space matrix of the module doc.
fn state_matrix(upper: &[f64], lower: &[f64], g2: &Mat<f64>) -> Mat<f64> {
    let n = upper.len();
    Mat::<f64>::from_fn(2 * n, 2 * n, |r, c| match (r < n, c < n) {
        (true, true) => 0.0,
        (true, false) if c - n == r => upper[r],
        (false, true) if r - n == c => lower[c],
        (false, false) => -g2[(r - n, c - n)],
        _ => 0.0,
    })
}

/// `K` indefinite: general eigen-solve of `H = [[0, S], [-Lambda S^-1, -G'']]`.
fn general_pairs(
    lam: &[f64],
    s: &[f64],
    g2: &Mat<f64>,
) -> Result<Vec<(c64, Vec<c64>)>, EigenError> {
    let n = s.len();
    let lower: Vec<f64> = (0..n).map(|i| -lam[i] / s[i]).collect();
    let h = state_matrix(s, &lower, g2);
    let (vals, u) = general::eigen(h.as_ref()).map_err(|_| EigenError::Dense)?;
    let scale = vals.iter().fold(0.0f64, |a, v| a.max(v.norm())).max(1.0);
    let tiny = STABILITY_TOLERANCE * scale;
    // Each pair is two eigenvalues: keep Im > 0, and for real pairs the one with Re > 0.
    let mut chosen: Vec<usize> = (0..2 * n).filter(|&i| vals[i].im > tiny).collect();
    let mut real: Vec<usize> = (0..2 * n).filter(|&i| vals[i].im.abs() <= tiny).collect();
    real.sort_by(|&a, &b| vals[b].re.total_cmp(&vals[a].re));
    chosen.extend(real.into_iter().take(n.saturating_sub(chosen.len())));
    Ok(chosen
        .into_iter()
        .map(|i| {
            let z: Vec<c64> = (0..2 * n).map(|r| u[(r, i)]).collect();
            let lambda = if vals[i].im.abs() <= tiny {
                c64::new(vals[i].re, 0.0)
            } else {
                vals[i]
            };
            (lambda, z)
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A gyroscopic QEP with a spread of stiffnesses: `K` SPD, `M` SPD (not diagonal),
    /// `G` skew.
    fn problem(n: usize) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
        let k = Mat::<f64>::from_fn(n, n, |i, j| {
            if i == j {
                10f64.powi(i as i32 % 5) * (1.0 + i as f64)
            } else {
                0.1 / (1.0 + (i + j) as f64)
            }
        });
        let m = Mat::<f64>::from_fn(n, n, |i, j| {
            if i == j {
                2.0
            } else {
                0.3 / (1.0 + i.abs_diff(j) as f64)
            }
        });
        let g = Mat::<f64>::from_fn(n, n, |i, j| {
            ((i * 3 + j * 7) % 5) as f64 - ((j * 3 + i * 7) % 5) as f64
        });
        (k, m, g)
    }

    fn qep_residual(k: &Mat<f64>, g: &Mat<f64>, m: &Mat<f64>, mode: &QepMode) -> f64 {
        let n = k.nrows();
        let l = mode.lambda;
        let (mut r, mut scale) = (0.0f64, 0.0f64);
        for i in 0..n {
            let mut s = c64::new(0.0, 0.0);
            for j in 0..n {
                s +=
                    (l * l * m[(i, j)] + l * g[(i, j)] + c64::new(k[(i, j)], 0.0)) * mode.vector[j];
            }
            r = r.max(s.norm());
            scale = scale.max(mode.vector[i].norm());
        }
        r / (scale * (k.norm_max() + l.norm() * g.norm_max() + l.norm() * l.norm() * m.norm_max()))
    }

    #[test]
    fn the_factored_state_matrix_gives_the_eigen_decompositions_pairs() {
        let n = 12;
        let (k, m, g) = problem(n);
        let l = k.llt(Side::Lower).expect("K is SPD").L().to_owned();
        // Inverted: (mu^2 K + mu G + M) phi = 0, the path of `solve_dense_qep_lowest`.
        let (factored, smallest) =
            definite_pairs(l.as_ref(), m.as_ref(), g.as_ref(), n).expect("pairs");
        let (reference, _, smallest_reference) =
            structured_pairs(l.as_ref(), m.as_ref(), g.as_ref(), n).expect("pairs");
        assert_eq!(factored.len(), n);
        let (a, b) = (
            smallest.expect("definite"),
            smallest_reference.expect("definite"),
        );
        assert!((a - b).abs() <= 1e-12 * b, "{a} vs {b}");
        for (f, r) in factored.iter().zip(&reference) {
            assert_eq!(f.lambda.re, 0.0);
            let (x, y) = (f.lambda.im, r.lambda.im);
            assert!((x - y).abs() <= 1e-12 * y, "{x} vs {y}");
            // An eigenvector of the inverted QEP (mu^2 K + mu G + M), whatever its phase.
            let res = qep_residual(&m, &g, &k, f);
            assert!(res < 1e-12, "residual {res:e}");
        }
        // And the public solve: the same lowest frequencies as the eigen-decomposition's way.
        let (modes, _) =
            solve_dense_qep_lowest(k.as_ref(), g.as_ref(), Some(m.as_ref()), 4).expect("modes");
        for (mode, r) in modes.iter().zip(reference.iter()) {
            let w = 1.0 / r.lambda.im;
            assert!(
                (mode.lambda.im - w).abs() <= 1e-12 * w,
                "{} vs {w}",
                mode.lambda.im
            );
            assert!(qep_residual(&k, &g, &m, mode) < 1e-12);
        }
    }
}

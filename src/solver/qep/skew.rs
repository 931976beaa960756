//! Eigenpairs of a real skew-symmetric matrix in real arithmetic (Ward and Gray, "Eigensystem
//! computation for skew-symmetric matrices and a class of symmetric matrices", ACM TOMS 4,
//! 1978): the state-space matrix `H` of the definite gyroscopic QEP (`dense.rs`).
//!
//! 1. Householder reflections `P_k = I - beta_k v_k v_k^T` reduce `H` to a skew tridiagonal
//!    `T = Q^T H Q` (`Q = P_0 P_1 ...`). For skew `A`, `P A P = A + beta (v w^T - w v^T)` with
//!    `w = A v` (since `v^T A v = 0`): a rank-2 update that keeps `A` skew.
//! 2. With `D = diag(1, i, i^2, ...)`, `D^-1 T D = -i S`, `S` real symmetric tridiagonal with
//!    a zero diagonal and `T`'s subdiagonal `t_k` beside it. Reordered even indices first, `S`
//!    is `[[0, B], [B^T, 0]]` with `B` lower bidiagonal (`B[j][j] = t_2j`,
//!    `B[j+1][j] = t_2j+1`): its eigenvalues are `+-sigma`, the singular values of `B`.
//! 3. `B v = sigma u` gives `S y = -sigma y` for `y = [u; -v] / sqrt 2` (even; odd entries),
//!    so `H z = i sigma z` for `z = Q D y`.
//!
//! Every eigenvalue comes out exactly imaginary (a singular value, real by construction), as
//! with the complex Hermitian `i H` it replaces, at a quarter of the arithmetic: the real
//! reduction of a `2n` matrix and the SVD of an `n` one instead of the complex Hermitian
//! eigen-decomposition of the `2n` one, and eigenvectors only for the pairs kept. Measured in
//! docs/performance.md.

use crate::solver::linalg::pencil::EigenError;
use faer::{c64, Mat};

/// The `n` values `sigma >= 0` of the pairs `H z = i sigma z` of the real skew-symmetric `h`
/// (order `2n`; its strictly lower triangle is read), in decreasing order, and the pairs
/// `(sigma, z)` of the `keep` largest, `z` of unit norm.
pub(crate) type SkewPairs = (Vec<f64>, Vec<(f64, Vec<c64>)>);

/// See [`SkewPairs`].
pub(crate) fn largest_skew_pairs(h: &Mat<f64>, keep: usize) -> Result<SkewPairs, EigenError> {
    let big_n = h.nrows();
    if !big_n.is_multiple_of(2) || h.ncols() != big_n {
        return Err(EigenError::Dense);
    }
    let n = big_n / 2;
    let (sub, reflectors) = tridiagonalize(h);
    // B: lower bidiagonal, diag t_0, t_2, ..., subdiagonal t_1, t_3, ...
    let b = Mat::<f64>::from_fn(n, n, |r, c| {
        if r == c {
            sub[2 * c]
        } else if r == c + 1 {
            sub[2 * c + 1]
        } else {
            0.0
        }
    });
    let svd = b.svd().map_err(|_| EigenError::Dense)?;
    let sigma: Vec<f64> = (0..n).map(|i| svd.S().column_vector()[i]).collect();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| sigma[j].total_cmp(&sigma[i]));
    let all: Vec<f64> = order.iter().map(|&i| sigma[i].max(0.0)).collect();
    order.truncate(keep.min(n));
    let (u, v) = (svd.U(), svd.V());
    let half = std::f64::consts::FRAC_1_SQRT_2;
    // D = diag(i^k): 1, i, -1, -i, ...
    let phase = |k: usize| match k % 4 {
        0 => c64::new(1.0, 0.0),
        1 => c64::new(0.0, 1.0),
        2 => c64::new(-1.0, 0.0),
        _ => c64::new(0.0, -1.0),
    };
    let pairs = order
        .into_iter()
        .map(|j| {
            let mut z: Vec<c64> = (0..big_n)
                .map(|k| {
                    let y = if k % 2 == 0 {
                        u[(k / 2, j)]
                    } else {
                        -v[(k / 2, j)]
                    };
                    phase(k) * (half * y)
                })
                .collect();
            reflectors.apply(&mut z);
            (sigma[j].max(0.0), z)
        })
        .collect();
    Ok((all, pairs))
}

/// The Householder reflections of the reduction, `P_k` acting on indices `k + 1..`.
struct Reflectors {
    /// `(beta_k, v_k)`; `beta_k = 0` for a column that was already reduced.
    steps: Vec<(f64, Vec<f64>)>,
}

impl Reflectors {
    /// `x <- Q x = P_0 P_1 ... x`.
    fn apply(&self, x: &mut [c64]) {
        for (k, (beta, v)) in self.steps.iter().enumerate().rev() {
            if *beta == 0.0 {
                continue;
            }
            let tail = &mut x[k + 1..];
            let dot: c64 = v.iter().zip(tail.iter()).map(|(a, b)| *b * *a).sum();
            let s = dot * *beta;
            for (xi, vi) in tail.iter_mut().zip(v) {
                *xi -= s * *vi;
            }
        }
    }
}

/// The subdiagonal `t_k = T[k + 1][k]` of `T = Q^T H Q` and `Q`'s reflections. On a plain
/// column-major buffer: the products run down contiguous columns.
fn tridiagonalize(h: &Mat<f64>) -> (Vec<f64>, Reflectors) {
    let big_n = h.nrows();
    // Exactly skew, from the strictly lower triangle; `a[c * big_n + r]` is entry (r, c).
    let mut a = vec![0.0; big_n * big_n];
    for c in 0..big_n {
        for r in c + 1..big_n {
            a[c * big_n + r] = h[(r, c)];
            a[r * big_n + c] = -h[(r, c)];
        }
    }
    let mut steps = Vec::with_capacity(big_n.saturating_sub(2));
    let mut w = vec![0.0; big_n];
    for k in 0..big_n.saturating_sub(2) {
        let (lo, m) = (k + 1, big_n - k - 1);
        let x = a[k * big_n + lo..(k + 1) * big_n].to_vec();
        let tail = x[1..].iter().map(|v| v * v).sum::<f64>();
        if tail == 0.0 {
            steps.push((0.0, Vec::new()));
            continue;
        }
        let norm = (x[0] * x[0] + tail).sqrt();
        let alpha = if x[0] > 0.0 { -norm } else { norm };
        let mut v = x;
        v[0] -= alpha;
        let beta = 2.0 / v.iter().map(|e| e * e).sum::<f64>();
        // Column k and row k: the reflection maps x to alpha e_1.
        for i in 0..m {
            let value = if i == 0 { alpha } else { 0.0 };
            a[k * big_n + lo + i] = value;
            a[(lo + i) * big_n + k] = -value;
        }
        // Trailing block A22 <- A22 + beta (v w^T - w v^T), w = A22 v (by columns).
        let w = &mut w[..m];
        w.fill(0.0);
        for (j, &vj) in v.iter().enumerate() {
            let col = &a[(lo + j) * big_n + lo..(lo + j + 1) * big_n];
            for (wi, aij) in w.iter_mut().zip(col) {
                *wi += aij * vj;
            }
        }
        for c in 0..m {
            let (vc, wc) = (beta * v[c], beta * w[c]);
            let col = &mut a[(lo + c) * big_n + lo..(lo + c + 1) * big_n];
            for ((e, vr), wr) in col.iter_mut().zip(&v).zip(w.iter()) {
                *e += vr * wc - wr * vc;
            }
        }
        steps.push((beta, v));
    }
    let sub = (0..big_n.saturating_sub(1))
        .map(|k| a[k * big_n + k + 1])
        .collect();
    (sub, Reflectors { steps })
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Side;

    fn random_skew(big_n: usize, seed: u64) -> Mat<f64> {
        let mut s = seed;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let mut h = Mat::<f64>::zeros(big_n, big_n);
        for c in 0..big_n {
            for r in c + 1..big_n {
                let v = next() * 10f64.powf(3.0 * next());
                h[(r, c)] = v;
                h[(c, r)] = -v;
            }
        }
        h
    }

    /// Against the complex Hermitian eigen-decomposition of `i H`: the same frequencies, and
    /// every vector an eigenvector of unit norm (residual at round-off of `|H|`), on random
    /// skew matrices, on one with exactly double eigenvalues (two uncoupled equal blocks) and
    /// on the state-space form `[[0, S], [-S, 0]]` of an undamped system (`G = 0`).
    #[test]
    fn the_real_reduction_matches_the_hermitian_solve() {
        let mut cases = vec![random_skew(12, 1), random_skew(40, 7), random_skew(2, 3)];
        let block = random_skew(6, 11);
        cases.push(Mat::<f64>::from_fn(12, 12, |r, c| {
            if (r < 6) == (c < 6) {
                block[(r % 6, c % 6)]
            } else {
                0.0
            }
        }));
        let s = [3.0, 1.0, 1.0, 7.5];
        cases.push(Mat::<f64>::from_fn(8, 8, |r, c| match (r < 4, c < 4) {
            (true, false) if c - 4 == r => s[r],
            (false, true) if r - 4 == c => -s[c],
            _ => 0.0,
        }));
        for h in cases {
            let big_n = h.nrows();
            let n = big_n / 2;
            let ih = Mat::<c64>::from_fn(big_n, big_n, |r, c| c64::new(0.0, h[(r, c)]));
            let mut reference: Vec<f64> = ih
                .self_adjoint_eigenvalues(Side::Lower)
                .unwrap()
                .into_iter()
                .filter(|v| *v > 0.0)
                .collect();
            reference.sort_by(|a, b| b.total_cmp(a));
            let scale = h.norm_max() * big_n as f64;
            let (all, pairs) = largest_skew_pairs(&h, n).unwrap();
            assert_eq!(all.len(), n);
            assert_eq!(pairs.len(), n);
            for (k, (sigma, z)) in pairs.iter().enumerate() {
                if k < reference.len() {
                    assert!(
                        (sigma - reference[k]).abs() <= 1e-13 * scale,
                        "{k}: {sigma} vs {}",
                        reference[k]
                    );
                }
                let norm: f64 = z.iter().map(|v| v.norm_sqr()).sum::<f64>().sqrt();
                assert!((norm - 1.0).abs() < 1e-12);
                for r in 0..big_n {
                    let hz: c64 = (0..big_n).map(|c| z[c] * h[(r, c)]).sum();
                    let res = (hz - c64::new(0.0, *sigma) * z[r]).norm();
                    assert!(res <= 1e-13 * scale, "residual {res} at row {r}");
                }
            }
            // Equal frequencies get independent vectors.
            for i in 0..n {
                for j in 0..i {
                    let dot: c64 = pairs[i]
                        .1
                        .iter()
                        .zip(&pairs[j].1)
                        .map(|(a, b)| a.conj() * *b)
                        .sum();
                    if (pairs[i].0 - pairs[j].0).abs() <= 1e-10 * scale {
                        assert!(dot.norm() < 1e-8, "pairs {i}, {j} not independent");
                    }
                }
            }
        }
    }
}

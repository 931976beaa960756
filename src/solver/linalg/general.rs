//! The eigenvalues (and right eigenvectors) of a general dense real matrix, by a QR iteration
//! that always stops.
//!
//! Why not `Mat::eigen`: faer's multishift QR (matrices of 75 rows and more) sorts its
//! aggressive-early-deflation window with a bubble sort of `schur_swap`s that has no iteration
//! bound, and it looped without end on state matrices this crate builds: the CubeSat's damped
//! satellite (before it was balanced) and, from `tests/validation_inputs.rs`'s random
//! satellites, a 50 t hub spun about its minor axis on four 4.6 mm booms (the inverted
//! linearization, 236 rows, finite entries: more than 15 minutes in
//! `real_schur::aggressive_early_deflation`). faer's small-bulge double-shift QR (`lahqr`,
//! LAPACK's `dlahqr` with its exceptional shifts) stops after `30 max(10, n)` iterations and
//! then reports no convergence: that is what is used here, for every size, by setting the
//! blocking threshold above any dimension. It costs more than the multishift code on large
//! matrices; the general eigenproblems of this crate are the indefinite (unstable) paths and
//! the damped nutation, a few hundred rows.
//!
//! Invariant: depends on faer only.

use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{self, ComputeEigenvectors, EvdParams};
use faer::{c64, Mat, MatRef, Par};

/// No convergence, or an entry that is not finite.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GeneralEigenError;

/// The parameters: always the unblocked double-shift QR (see the module's comment).
fn params() -> EvdParams {
    let mut p: EvdParams = faer::Auto::<f64>::auto();
    p.schur.blocking_threshold = usize::MAX;
    p
}

/// Eigenvalues and right eigenvectors (column `j` belongs to value `j`, unit 2-norm as faer
/// returns them) of the square matrix `a`. Single-threaded: the callers are workers of a pool
/// that already uses every core.
pub fn eigen(a: MatRef<'_, f64>) -> Result<(Vec<c64>, Mat<c64>), GeneralEigenError> {
    run(a, true).map(|(s, u)| (s, u.unwrap_or_else(|| Mat::zeros(0, 0))))
}

/// Eigenvalues only of the square matrix `a`.
pub fn eigenvalues(a: MatRef<'_, f64>) -> Result<Vec<c64>, GeneralEigenError> {
    run(a, false).map(|(s, _)| s)
}

fn run(
    a: MatRef<'_, f64>,
    vectors: bool,
) -> Result<(Vec<c64>, Option<Mat<c64>>), GeneralEigenError> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(GeneralEigenError);
    }
    if n == 0 {
        return Ok((Vec::new(), vectors.then(|| Mat::zeros(0, 0))));
    }
    if !(0..n).all(|j| (0..n).all(|i| a[(i, j)].is_finite())) {
        return Err(GeneralEigenError);
    }
    let par = Par::Seq;
    let want = if vectors {
        ComputeEigenvectors::Yes
    } else {
        ComputeEigenvectors::No
    };
    let mut u_real = Mat::<f64>::zeros(if vectors { n } else { 0 }, if vectors { n } else { 0 });
    let mut s_re = Diag::<f64>::zeros(n);
    let mut s_im = Diag::<f64>::zeros(n);
    let mut buf = MemBuffer::new(evd::evd_scratch::<f64>(
        n,
        ComputeEigenvectors::No,
        want,
        par,
        params().into(),
    ));
    evd::evd_real(
        a,
        s_re.as_mut(),
        s_im.as_mut(),
        None,
        vectors.then_some(u_real.as_mut()),
        par,
        MemStack::new(&mut buf),
        params().into(),
    )
    .map_err(|_| GeneralEigenError)?;
    let (re, im) = (s_re.column_vector(), s_im.column_vector());
    let values: Vec<c64> = (0..n).map(|j| c64::new(re[j], im[j])).collect();
    if !vectors {
        return Ok((values, None));
    }
    // faer's (LAPACK's) packing: a complex pair (j, j+1) keeps the real part of the vector of
    // value j in column j and its imaginary part in column j+1; value j+1 is the conjugate.
    let mut u = Mat::<c64>::zeros(n, n);
    let mut j = 0;
    while j < n {
        if im[j] == 0.0 || j + 1 == n {
            for i in 0..n {
                u[(i, j)] = c64::new(u_real[(i, j)], 0.0);
            }
            j += 1;
        } else {
            for i in 0..n {
                let (x, y) = (u_real[(i, j)], u_real[(i, j + 1)]);
                u[(i, j)] = c64::new(x, y);
                u[(i, j + 1)] = c64::new(x, -y);
            }
            j += 2;
        }
    }
    Ok((values, Some(u)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A rotation block, a real pair and a defective-free upper triangle: values and
    /// `A u = lambda u` to round-off.
    #[test]
    fn values_and_vectors_of_a_small_matrix() {
        let a = Mat::<f64>::from_fn(4, 4, |i, j| match (i, j) {
            (0, 1) => 2.0,
            (1, 0) => -2.0,
            (2, 2) => 3.0,
            (2, 3) => 1.0,
            (3, 3) => -1.0,
            (0, 2) => 0.5,
            _ => 0.0,
        });
        let (s, u) = eigen(a.as_ref()).expect("converges");
        let mut got: Vec<(f64, f64)> = s.iter().map(|v| (v.re, v.im)).collect();
        got.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.total_cmp(&y.1)));
        let want = [(-1.0, 0.0), (0.0, -2.0), (0.0, 2.0), (3.0, 0.0)];
        for (g, w) in got.iter().zip(want) {
            assert!(
                (g.0 - w.0).abs() < 1e-12 && (g.1 - w.1).abs() < 1e-12,
                "{g:?} vs {w:?}"
            );
        }
        for (j, lambda) in s.iter().enumerate() {
            for i in 0..4 {
                let av: c64 = (0..4).map(|k| u[(k, j)] * a[(i, k)]).sum();
                assert!((av - *lambda * u[(i, j)]).norm() < 1e-12);
            }
        }
        let only = eigenvalues(a.as_ref()).expect("converges");
        assert_eq!(only.len(), 4);
    }

    /// Not finite: refused, not iterated.
    #[test]
    fn a_nan_is_refused() {
        let a = Mat::<f64>::from_fn(3, 3, |i, j| if i == j { f64::NAN } else { 1.0 });
        assert_eq!(eigenvalues(a.as_ref()), Err(GeneralEigenError));
    }

    /// Above faer's blocking threshold (75 rows), where `Mat::eigen` would take the multishift
    /// code: a companion-like matrix of 120 rows with known values `1..=120`.
    #[test]
    fn a_large_matrix_with_known_values() {
        let n = 120;
        // Q diag(1..n) Q^T with Q a product of Givens rotations: values 1..n exactly.
        let mut a = Mat::<f64>::from_fn(n, n, |i, j| if i == j { (i + 1) as f64 } else { 0.0 });
        for k in 0..n - 1 {
            let (c, s) = (0.8f64, 0.6f64);
            for j in 0..n {
                let (x, y) = (a[(k, j)], a[(k + 1, j)]);
                a[(k, j)] = c * x - s * y;
                a[(k + 1, j)] = s * x + c * y;
            }
            for i in 0..n {
                let (x, y) = (a[(i, k)], a[(i, k + 1)]);
                a[(i, k)] = c * x - s * y;
                a[(i, k + 1)] = s * x + c * y;
            }
        }
        let mut s: Vec<f64> = eigenvalues(a.as_ref())
            .expect("converges")
            .iter()
            .map(|v| v.re)
            .collect();
        s.sort_by(f64::total_cmp);
        for (i, v) in s.iter().enumerate() {
            assert!((v - (i + 1) as f64).abs() < 1e-9 * n as f64, "{i}: {v}");
        }
    }
}

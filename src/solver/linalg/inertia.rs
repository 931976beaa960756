//! The inertia of a sparse symmetric matrix (how many eigenvalues are negative, zero,
//! positive) from a supernodal Bunch-Kaufman factorization `A = P L B L^T P^T`: `L` unit
//! lower triangular, `B` block diagonal with 1x1 and 2x2 pivots. By Sylvester's law of inertia
//! `A` and `B` have the same inertia, and `B`'s is read off its blocks (docs/theory.md
//! section 7.3).
//!
//! The symbolic structure is computed once per pattern ([`InertiaCounter::new`]); every count
//! on that pattern is one numeric factorization, so a bisection on `K(Omega)` (whose pattern is
//! `K_e`'s at every rate) never repeats the symbolic step.

use super::cholesky::{banded_symbolic, CholeskyPattern};
use super::error::EigenError;
use super::sparse::Csc;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::{SymbolicCholesky, SymbolicCholeskyRaw};
use faer::{Par, Side};
use std::sync::Arc;

/// The inertia of a symmetric matrix.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Inertia {
    /// Eigenvalues below zero.
    pub negative: usize,
    /// Eigenvalues exactly zero (a pivot, or a 2x2 pivot's determinant, that is exactly 0).
    pub zero: usize,
    /// Eigenvalues above zero.
    pub positive: usize,
    /// How many 2x2 pivots the factorization chose (a diagnostic: 0 for a definite matrix).
    pub two_by_two_pivots: usize,
}

impl Inertia {
    /// The inertia of the 1x1 pivot `d`.
    fn add_one(&mut self, d: f64) {
        if d < 0.0 {
            self.negative += 1;
        } else if d > 0.0 {
            self.positive += 1;
        } else {
            self.zero += 1;
        }
    }

    /// The inertia of the 2x2 pivot `[[a, b], [b, c]]`: a negative determinant means one
    /// eigenvalue of each sign; a positive one, two of the trace's sign; a zero one, one zero
    /// eigenvalue and one of the trace's sign.
    fn add_two(&mut self, a: f64, b: f64, c: f64) {
        self.two_by_two_pivots += 1;
        let det = a * c - b * b;
        let trace = a + c;
        if det < 0.0 {
            self.negative += 1;
            self.positive += 1;
        } else if det > 0.0 {
            self.add_one(trace);
            self.add_one(trace);
        } else {
            self.zero += 1;
            self.add_one(trace);
        }
    }
}

/// The symbolic Bunch-Kaufman structure of one pattern, reused for every matrix on it.
pub struct InertiaCounter {
    symbolic: Arc<SymbolicCholesky<usize>>,
    n: usize,
}

impl std::fmt::Debug for InertiaCounter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "InertiaCounter(n = {})", self.n)
    }
}

impl InertiaCounter {
    /// The symbolic factorization of `pattern`'s structure (its lower triangle is read).
    pub fn new(pattern: &Csc) -> Result<Self, EigenError> {
        let n = pattern.nrows();
        if pattern.ncols() != n {
            return Err(EigenError::Factorization(format!(
                "inertia of a {n} x {} matrix",
                pattern.ncols()
            )));
        }
        let symbolic = Arc::new(banded_symbolic(pattern)?);
        Ok(InertiaCounter { symbolic, n })
    }

    /// A counter on a symbolic factorization made already (the system's, shared with its
    /// Cholesky factors: `SpinningSystem::cholesky_pattern`).
    pub fn on_pattern(pattern: &CholeskyPattern) -> Self {
        InertiaCounter {
            symbolic: Arc::clone(pattern.symbolic()),
            n: pattern.dim(),
        }
    }

    /// The inertia of `a`, which must have the pattern given to [`InertiaCounter::new`] (or a
    /// pattern inside it). Non-finite entries are an error, not a count.
    pub fn count(&self, a: &Csc, par: Par) -> Result<Inertia, EigenError> {
        if a.nrows() != self.n || a.ncols() != self.n {
            return Err(EigenError::Factorization(format!(
                "inertia of a {} x {} matrix on a pattern of order {}",
                a.nrows(),
                a.ncols(),
                self.n
            )));
        }
        if a.val().iter().any(|v| !v.is_finite()) {
            return Err(EigenError::Factorization(
                "non-finite entry in a matrix whose inertia is counted".into(),
            ));
        }
        let SymbolicCholeskyRaw::Supernodal(sn) = self.symbolic.raw() else {
            return Err(EigenError::Factorization(
                "the Bunch-Kaufman factorization is not supernodal".into(),
            ));
        };
        let n = self.n;
        let mut values = vec![0.0; self.symbolic.len_val()];
        let mut subdiag = vec![0.0; n];
        let mut perm_fwd = vec![0usize; n];
        let mut perm_inv = vec![0usize; n];
        let mut mem = MemBuffer::new(
            self.symbolic
                .factorize_numeric_intranode_lblt_scratch::<f64>(par, Default::default()),
        );
        self.symbolic.factorize_numeric_intranode_lblt(
            &mut values,
            &mut subdiag,
            &mut perm_fwd,
            &mut perm_inv,
            a.as_ref(),
            Side::Lower,
            par,
            MemStack::new(&mut mem),
            Default::default(),
        );
        // B's diagonal sits on the diagonal of each supernode's leading block (L's unit
        // diagonal is implicit); a 2x2 pivot starting at column j has its off-diagonal entry in
        // subdiag[j] (and 0 in subdiag[j + 1]). Pivots never straddle supernodes (intranodal).
        let mut inertia = Inertia::default();
        let col_ptr = sn.col_ptr_for_val();
        let begin = sn.supernode_begin();
        let end = sn.supernode_end();
        for s in 0..sn.n_supernodes() {
            let (s_start, s_end) = (begin[s], end[s]);
            let ncols = s_end - s_start;
            let nrows = sn.supernode(s).pattern().len() + ncols;
            let block = &values[col_ptr[s]..col_ptr[s + 1]];
            let diag = |j: usize| block[j * nrows + j];
            let mut j = 0;
            while j < ncols {
                let b = subdiag[s_start + j];
                if b == 0.0 || j + 1 == ncols {
                    inertia.add_one(diag(j));
                    j += 1;
                } else {
                    inertia.add_two(diag(j), b, diag(j + 1));
                    j += 2;
                }
            }
        }
        if inertia.negative + inertia.zero + inertia.positive != n
            || values.iter().any(|v| !v.is_finite())
        {
            return Err(EigenError::Factorization(
                "the Bunch-Kaufman factorization broke down".into(),
            ));
        }
        Ok(inertia)
    }
}

/// The inertia of `a` (a symbolic and a numeric factorization; reuse an [`InertiaCounter`]
/// for several matrices on one pattern).
#[cfg(test)]
pub fn inertia(a: &Csc, par: Par) -> Result<Inertia, EigenError> {
    InertiaCounter::new(a)?.count(a, par)
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::sparse::{SparseColMat, Triplet};
    use faer::Mat;

    /// Deterministic pseudo-random numbers in (-1, 1) (no dependency needed for a test).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        }
    }

    fn sparse_of(a: &Mat<f64>) -> Csc {
        let mut t = Vec::new();
        for j in 0..a.ncols() {
            for i in 0..a.nrows() {
                if a[(i, j)] != 0.0 || i == j {
                    t.push(Triplet::new(i, j, a[(i, j)]));
                }
            }
        }
        SparseColMat::try_new_from_triplets(a.nrows(), a.ncols(), &t).unwrap()
    }

    /// `Q diag(lambda) Q^T` with `Q` from a QR of a random matrix.
    fn with_spectrum(lambda: &[f64], rng: &mut Lcg) -> Mat<f64> {
        let n = lambda.len();
        let g = Mat::<f64>::from_fn(n, n, |_, _| rng.next());
        let q = g.qr().compute_Q();
        let d = Mat::<f64>::from_fn(n, n, |i, j| if i == j { lambda[i] } else { 0.0 });
        let a = &q * &d * q.transpose();
        Mat::from_fn(n, n, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]))
    }

    fn dense_negative(a: &Mat<f64>) -> usize {
        let evd = a.self_adjoint_eigen(Side::Lower).unwrap();
        evd.S().column_vector().iter().filter(|l| **l < 0.0).count()
    }

    #[test]
    fn a_prescribed_spectrum_is_counted() {
        let mut rng = Lcg(7);
        let lambda = [-3.0, 2.0, -0.5, 1.0, 4.0, -1e-3, 7.0, -20.0, 0.25, 3.0];
        let a = with_spectrum(&lambda, &mut rng);
        let got = inertia(&sparse_of(&a), Par::Seq).unwrap();
        assert_eq!(got.negative, 4);
        assert_eq!(got.positive, 6);
        assert_eq!(got.zero, 0);
        assert_eq!(dense_negative(&a), 4);
    }

    #[test]
    fn a_zero_diagonal_needs_two_by_two_pivots() {
        // [[0, 1], [1, 0]] blocks coupled along a band: no 1x1 pivot is acceptable at the
        // start, so Bunch-Kaufman must take 2x2 ones. Eigenvalues of [[0,1],[1,0]]: -1, +1.
        let n = 12;
        let a = Mat::<f64>::from_fn(n, n, |i, j| {
            let (lo, hi) = (i.min(j), i.max(j));
            if hi == lo + 1 && lo % 2 == 0 {
                1.0
            } else if hi == lo + 2 {
                0.1
            } else {
                0.0
            }
        });
        let got = inertia(&sparse_of(&a), Par::Seq).unwrap();
        assert!(got.two_by_two_pivots > 0, "{got:?}");
        assert_eq!(got.negative, dense_negative(&a));
        assert_eq!(got.negative + got.positive, n);
    }

    #[test]
    fn two_by_two_pivots_are_counted_by_determinant_and_trace() {
        // [[a, b], [b, c]]: eigenvalues (a + c)/2 -+ sqrt(((a - c)/2)^2 + b^2).
        let cases = [
            ((0.0, 1.0, 0.0), (1, 0, 1)),   // det < 0
            ((-1.0, 0.5, -2.0), (2, 0, 0)), // det > 0, trace < 0
            ((1.0, 0.5, 2.0), (0, 0, 2)),   // det > 0, trace > 0
            ((1.0, 1.0, 1.0), (0, 1, 1)),   // det = 0, trace > 0
            ((-2.0, 2.0, -2.0), (1, 1, 0)), // det = 0, trace < 0
        ];
        for ((a, b, c), (neg, zero, pos)) in cases {
            let mut i = Inertia::default();
            i.add_two(a, b, c);
            assert_eq!(
                (i.negative, i.zero, i.positive),
                (neg, zero, pos),
                "{a} {b} {c}"
            );
            let m = Mat::<f64>::from_fn(2, 2, |r, s| match (r, s) {
                (0, 0) => a,
                (1, 1) => c,
                _ => b,
            });
            assert_eq!(dense_negative(&m), neg);
        }
    }

    #[test]
    fn mostly_negative_spectra_are_counted() {
        let mut rng = Lcg(11);
        for trial in 0..20 {
            let n = 9;
            let lambda: Vec<f64> = (0..n)
                .map(|i| if (i + trial) % 3 == 0 { 1.0 } else { -1.0 } * (1.0 + i as f64))
                .collect();
            let a = with_spectrum(&lambda, &mut rng);
            let want = lambda.iter().filter(|l| **l < 0.0).count();
            let got = inertia(&sparse_of(&a), Par::Seq).unwrap();
            assert_eq!(got.negative, want, "trial {trial}: {got:?}");
            assert_eq!(got.negative, dense_negative(&a));
        }
    }

    #[test]
    fn random_sparse_indefinite_matrices_agree_with_the_dense_eigen_decomposition() {
        // Banded like the boom's stiffness (bandwidth 5), diagonal shifted so that some
        // eigenvalues are negative; many 2x2 pivots occur (counted below).
        let mut rng = Lcg(3);
        let mut two_by_two = 0;
        for trial in 0..30 {
            let n = 40;
            let mut a = Mat::<f64>::zeros(n, n);
            for i in 0..n {
                for j in i..(i + 6).min(n) {
                    let v = rng.next();
                    a[(i, j)] = v;
                    a[(j, i)] = v;
                }
            }
            for i in 0..n {
                a[(i, i)] += 0.5 * rng.next() + 0.1 * (trial as f64 - 15.0);
            }
            let got = inertia(&sparse_of(&a), Par::Seq).unwrap();
            two_by_two += got.two_by_two_pivots;
            assert_eq!(got.negative, dense_negative(&a), "trial {trial}");
            assert_eq!(got.negative + got.positive + got.zero, n);
        }
        assert!(two_by_two > 0);
    }

    #[test]
    fn one_counter_serves_every_matrix_on_its_pattern() {
        // K(s) = K_e + s K_2 with K_e SPD: the count of negative eigenvalues is the number of
        // nu < -1/s of K_2 y = nu K_e y (docs/theory.md section 7.3).
        let mut rng = Lcg(5);
        let n = 8;
        let ke = with_spectrum(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0], &mut rng);
        let k2 = with_spectrum(&[-4.0, -2.0, -1.0, -0.5, 0.0, 1.0, 2.0, 3.0], &mut rng);
        let counter = InertiaCounter::new(&sparse_of(&ke)).unwrap();
        for s in [0.0, 0.1, 0.3, 0.7, 1.5, 3.0, 10.0, 100.0] {
            let k = Mat::<f64>::from_fn(n, n, |i, j| ke[(i, j)] + s * k2[(i, j)]);
            let got = counter.count(&sparse_of(&k), Par::Seq).unwrap();
            assert_eq!(got.negative, dense_negative(&k), "s = {s}");
        }
    }

    #[test]
    fn a_non_finite_entry_is_an_error() {
        let mut a = Mat::<f64>::identity(3, 3);
        a[(1, 1)] = f64::NAN;
        assert!(inertia(&sparse_of(&a), Par::Seq).is_err());
    }
}

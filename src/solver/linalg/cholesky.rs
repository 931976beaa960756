//! The supernodal sparse Cholesky factor `A = P^T L L^T P` of a symmetric positive definite
//! matrix, and the solves built on it.

use super::pencil::EigenError;
use super::sparse::Csc;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, supernodal::SupernodalLltRef, CholeskySymbolicParams,
    SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::{Conj, Mat, MatMut, Par, Side};
use std::sync::Arc;

/// A factored symmetric positive definite matrix that can apply `L^-1`, `L^-T` and the
/// permutation.
pub struct SparseCholesky {
    symbolic: Arc<SymbolicCholesky<usize>>,
    values: Vec<f64>,
    /// `fwd[i]`: the original index of permuted index `i`; `None` for the identity (the
    /// banded order of [`banded_symbolic`]), whose permutations are plain copies.
    fwd: Option<Vec<usize>>,
    n: usize,
}

impl std::fmt::Debug for SparseCholesky {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "SparseCholesky(n = {})", self.n)
    }
}

/// The supernodal symbolic factorization of `a`'s lower triangle in its own order, shared by
/// the Cholesky factor and the inertia count: the node-by-node numbering is already banded,
/// and AMD only adds fill on this 1-D chain (measured: 82 ms vs 34 ms for the paper's boom
/// at TE 6 / 20 B4). Supernodal always: faer's simplicial LBL^T is an unpivoted,
/// regularized LDL^T, which can neither be trusted on an indefinite matrix nor report 2x2
/// pivots.
pub(crate) fn banded_symbolic(a: &Csc) -> Result<SymbolicCholesky<usize>, EigenError> {
    factorize_symbolic_cholesky(
        a.symbolic(),
        Side::Lower,
        SymmetricOrdering::Identity,
        CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
            ..Default::default()
        },
    )
    .map_err(|e| EigenError::Factorization(format!("{e:?}")))
}

/// The symbolic factorization of one pattern, shared by the Cholesky factors of every
/// matrix on it (or on a pattern inside it): `K_e + Omega^2 K_2 - sigma M` keeps `K_e`'s
/// pattern at every spin rate and shift (`sparse::combine`).
#[derive(Clone)]
pub struct CholeskyPattern {
    symbolic: Arc<SymbolicCholesky<usize>>,
}

impl std::fmt::Debug for CholeskyPattern {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "CholeskyPattern(n = {})", self.symbolic.nrows())
    }
}

impl CholeskyPattern {
    /// The symbolic factorization of `a`'s pattern (its lower triangle).
    pub fn new(a: &Csc) -> Result<Self, EigenError> {
        Ok(CholeskyPattern {
            symbolic: Arc::new(banded_symbolic(a)?),
        })
    }

    /// The shared symbolic factorization (the inertia count's Bunch-Kaufman structure is the
    /// same supernodal one).
    pub(crate) fn symbolic(&self) -> &Arc<SymbolicCholesky<usize>> {
        &self.symbolic
    }

    /// Order of the pattern.
    pub fn dim(&self) -> usize {
        self.symbolic.nrows()
    }
}

impl SparseCholesky {
    /// Factors `a`; [`EigenError::NotPositiveDefinite`] (with a NaN shift: the caller knows
    /// the shift) when a pivot is not positive.
    pub fn new(a: &Csc, par: Par) -> Result<Self, EigenError> {
        Self::on_pattern(&CholeskyPattern::new(a)?, a, par)
    }

    /// Factors `a`, whose pattern is the one `pattern` was made from (or inside it), without
    /// a new symbolic factorization; errors as [`SparseCholesky::new`].
    pub fn on_pattern(pattern: &CholeskyPattern, a: &Csc, par: Par) -> Result<Self, EigenError> {
        let n = a.nrows();
        if n != pattern.symbolic.nrows() || a.ncols() != n {
            return Err(EigenError::Factorization(format!(
                "a {n} x {} matrix on a pattern of order {}",
                a.ncols(),
                pattern.symbolic.nrows()
            )));
        }
        let symbolic = Arc::clone(&pattern.symbolic);
        let mut values = vec![0.0; symbolic.len_val()];
        {
            let mut mem = MemBuffer::new(
                symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default()),
            );
            symbolic
                .factorize_numeric_llt(
                    &mut values,
                    a.as_ref(),
                    Side::Lower,
                    Default::default(),
                    par,
                    MemStack::new(&mut mem),
                    Default::default(),
                )
                .map_err(|_| EigenError::NotPositiveDefinite { shift: f64::NAN })?;
        }
        let fwd = symbolic.perm().map(|p| p.arrays().0.to_vec());
        Ok(SparseCholesky {
            symbolic,
            values,
            fwd,
            n,
        })
    }

    /// Order of the factored matrix.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// Bytes of the factor's numeric values (the symbolic structure, shared, aside).
    pub(crate) fn value_bytes(&self) -> usize {
        self.values.len() * std::mem::size_of::<f64>()
    }

    fn supernodal(&self) -> SupernodalLltRef<'_, usize, f64> {
        match self.symbolic.raw() {
            SymbolicCholeskyRaw::Supernodal(s) => SupernodalLltRef::new(s, &self.values),
            SymbolicCholeskyRaw::Simplicial(_) => {
                unreachable!("factorization is forced supernodal")
            }
        }
    }

    /// Scratch space of a solve with `ncols` right-hand sides.
    pub fn scratch(&self, ncols: usize) -> StackReq {
        match self.symbolic.raw() {
            SymbolicCholeskyRaw::Supernodal(s) => s.solve_in_place_scratch::<f64>(ncols, Par::Seq),
            SymbolicCholeskyRaw::Simplicial(s) => s.solve_in_place_scratch::<f64>(ncols),
        }
    }

    /// `x <- L^-1 x` (permuted space).
    pub fn l_solve(&self, x: MatMut<'_, f64>, par: Par, stack: &mut MemStack) {
        self.supernodal().l_solve_with_conj(Conj::No, x, par, stack);
    }

    /// `x <- L^-T x` (permuted space).
    pub fn lt_solve(&self, x: MatMut<'_, f64>, par: Par, stack: &mut MemStack) {
        self.supernodal()
            .l_transpose_solve_with_conj(Conj::No, x, par, stack);
    }

    /// `P b` for the columns of `b` (original to permuted order).
    pub fn permute(&self, b: &Mat<f64>) -> Mat<f64> {
        match &self.fwd {
            None => b.clone(),
            Some(fwd) => Mat::<f64>::from_fn(self.n, b.ncols(), |i, j| b[(fwd[i], j)]),
        }
    }

    /// `P^T x` for the columns of `x` (permuted to original order).
    pub fn unpermute(&self, x: &Mat<f64>) -> Mat<f64> {
        let Some(fwd) = &self.fwd else {
            return x.clone();
        };
        let mut out = Mat::<f64>::zeros(self.n, x.ncols());
        for j in 0..x.ncols() {
            for (i, &f) in fwd.iter().enumerate() {
                out[(f, j)] = x[(i, j)];
            }
        }
        out
    }

    /// `L^-1 P B` for the columns of `B`: `|L^-1 P b|^2 = b^T A^-1 b`, the squared `A^-1`-norm.
    pub fn l_solve_columns(&self, b: &Mat<f64>, par: Par) -> Mat<f64> {
        let mut x = self.permute(b);
        let mut mem = MemBuffer::new(self.scratch(b.ncols()));
        self.l_solve(x.as_mut(), par, MemStack::new(&mut mem));
        x
    }

    /// `A^-1 B` for the columns of `B`, in the original ordering.
    pub fn solve_columns(&self, b: &Mat<f64>, par: Par) -> Mat<f64> {
        let mut x = self.permute(b);
        let mut mem = MemBuffer::new(self.scratch(b.ncols()));
        let stack = MemStack::new(&mut mem);
        self.l_solve(x.as_mut(), par, stack);
        self.lt_solve(x.as_mut(), par, stack);
        self.unpermute(&x)
    }

    /// `A^-1 b` for one vector, in the original ordering.
    pub fn solve(&self, b: &[f64]) -> Vec<f64> {
        let x = self.solve_columns(&Mat::from_fn(self.n, 1, |i, _| b[i]), Par::Seq);
        x.col(0).iter().copied().collect()
    }
}

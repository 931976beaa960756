//! The supernodal sparse Cholesky factor `A = P^T L L^T P` of a symmetric positive definite
//! matrix, and the solves built on it.

use super::error::EigenError;
use super::sparse::Csc;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, supernodal::SupernodalLltRef, CholeskySymbolicParams,
    SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SymbolicSparseColMat, SymbolicSparseColMatRef};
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
///
/// The analysis runs on [`envelope_skeleton`]'s pattern when `a` has an envelope (the
/// factor's structure is then the same, checked entry by entry in the tests): two entries a
/// column instead of the paper boom's 1.06 million in its upper triangle, 6.0 -> 3.8 ms for
/// the symbolic factorization (a temporary timing test, 15 repeats: 1.6-1.9 ms finding the
/// envelope, 2.1 ms in faer's analysis, which walks the factor's 1.68 million entries).
pub(crate) fn banded_symbolic(a: &Csc) -> Result<SymbolicCholesky<usize>, EigenError> {
    match envelope_skeleton(a) {
        Some(skeleton) => symbolic_of(skeleton.as_ref()),
        None => symbolic_of(a.symbolic()),
    }
}

/// The supernodal symbolic factorization of `pattern`'s lower triangle in its own order.
fn symbolic_of(
    pattern: SymbolicSparseColMatRef<'_, usize>,
) -> Result<SymbolicCholesky<usize>, EigenError> {
    factorize_symbolic_cholesky(
        pattern,
        Side::Lower,
        SymmetricOrdering::Identity,
        CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
            ..Default::default()
        },
    )
    .map_err(|e| EigenError::Factorization(format!("{e:?}")))
}

/// An upper-triangular pattern whose Cholesky factor has the structure of `a`'s lower
/// triangle's (the one the numeric factorization reads), with at most two entries a column,
/// when `a` has an envelope: `f_i`, the column of row `i`'s first entry on or below the
/// diagonal, never decreasing with `i` (a banded matrix numbered along the beam). `None`
/// otherwise (then the analysis needs the whole pattern).
///
/// Why the same structure: with `f` non-decreasing, row `i` of the factor is exactly
/// `f_i..=i` for both patterns. A row's structure is the union of the elimination-tree paths
/// from its entries up to `i`; the parent of column `k - 1` is `k` whenever `f_k <= k - 1`
/// (row `k` of the factor holds `f_k..=k`, by induction on `k`), which holds for every `k` in
/// `f_i + 1..=i` because `f_k <= f_i`; so the path from `f_i` alone covers `f_i..=i`, and the
/// other entries of row `i`, all in that range, add nothing. The skeleton keeps row `i`'s
/// entries `(i, f_i)` and `(i, i)`, transposed.
fn envelope_skeleton(a: &Csc) -> Option<SymbolicSparseColMat<usize>> {
    let n = a.nrows();
    if a.ncols() != n {
        return None;
    }
    let pattern = a.symbolic();
    // First lower entry of each row: columns are visited in ascending order, so the first
    // column to reach row `i` is `f_i`.
    let mut first = vec![usize::MAX; n];
    for j in 0..n {
        for i in pattern.row_idx_of_col(j) {
            if i >= j && first[i] == usize::MAX {
                first[i] = j;
            }
        }
    }
    let mut previous = 0;
    for (i, f) in first.iter_mut().enumerate() {
        // A row without a diagonal entry or anything below it: its own diagonal, as the
        // factor has.
        if *f == usize::MAX {
            *f = i;
        }
        if *f < previous {
            return None;
        }
        previous = *f;
    }
    // faer analyses the upper triangle (whatever the side, in the identity order): row `i`
    // of the lower triangle is column `i` of the upper one, `f_i` and `i`.
    let mut col_ptr = Vec::with_capacity(n + 1);
    let mut row_idx = Vec::with_capacity(2 * n);
    col_ptr.push(0);
    for (i, &f) in first.iter().enumerate() {
        if f < i {
            row_idx.push(f);
        }
        row_idx.push(i);
        col_ptr.push(row_idx.len());
    }
    Some(SymbolicSparseColMat::new_checked(
        n, n, col_ptr, None, row_idx,
    ))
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

    /// Whether the factor's order is not the matrix's own (never, in the banded order of
    /// [`banded_symbolic`]): then [`Self::permute`] and [`Self::unpermute`] are copies.
    pub fn is_permuted(&self) -> bool {
        self.fwd.is_some()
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::spinning::system::{Hub, Prestress, SpinSetup, SpinningSystem};
    use crate::solver::{BeamModel, Grading, ModelSpec, TipBody};
    use faer::sparse::Triplet;

    /// The supernodal structure of `a`'s factor, as faer lays it out.
    fn structure(symbolic: &SymbolicCholesky<usize>) -> [Vec<usize>; 4] {
        let SymbolicCholeskyRaw::Supernodal(s) = symbolic.raw() else {
            panic!("forced supernodal");
        };
        [
            s.supernode_begin().to_vec(),
            s.col_ptr_for_row_idx().to_vec(),
            s.col_ptr_for_val().to_vec(),
            s.row_idx().to_vec(),
        ]
    }

    /// The skeleton's analysis gives the whole pattern's structure, and the factor on it is
    /// the same bit for bit.
    fn assert_skeleton_is_exact(a: &Csc) {
        let skeleton = envelope_skeleton(a).expect("an envelope");
        assert!(skeleton.row_idx().len() <= 2 * a.nrows());
        let fast = symbolic_of(skeleton.as_ref()).expect("symbolic");
        let full = symbolic_of(a.symbolic()).expect("symbolic");
        assert_eq!(structure(&fast), structure(&full));
        let on = |s: SymbolicCholesky<usize>| {
            let pattern = CholeskyPattern {
                symbolic: Arc::new(s),
            };
            SparseCholesky::on_pattern(&pattern, a, Par::Seq)
                .expect("factor")
                .values
        };
        assert_eq!(on(fast), on(full));
    }

    /// A symmetric positive definite matrix with the lower pattern `(i, j)` for `j` in
    /// `first[i]..=i`, some entries of the envelope left out (holes the factor fills).
    fn enveloped(first: &[usize]) -> Csc {
        let n = first.len();
        let mut t = Vec::new();
        for (i, &f) in first.iter().enumerate() {
            for j in f..i {
                if j == f || (i * 7 + j * 3) % 5 != 0 {
                    let v = -1.0 / (1.0 + (i - j) as f64);
                    t.push(Triplet::new(i, j, v));
                    t.push(Triplet::new(j, i, v));
                }
            }
            t.push(Triplet::new(i, i, 2.0 * n as f64));
        }
        Csc::try_new_from_triplets(n, n, &t).expect("triplets")
    }

    #[test]
    fn the_envelope_skeleton_gives_the_whole_patterns_factor() {
        // A variable band, a row with nothing below the diagonal (a disconnected block) and
        // a long reach back.
        let first = [0, 0, 1, 1, 1, 5, 5, 5, 6, 6, 6, 7, 11, 11, 11];
        assert_skeleton_is_exact(&enveloped(&first));
        let model = BeamModel::build(&ModelSpec::paper_boom(4, 6, Grading::Root)).expect("model");
        assert_skeleton_is_exact(&model.stiffness);
        // The tip body's masters couple to the last node only: still an envelope.
        let setup = SpinSetup {
            hub: Hub::default(),
            tip: Some(TipBody::cuboid(0.05, [0.02, 0.04, 0.01], [0.0; 3])),
            prestress: Prestress::Consistent,
        };
        let sys = SpinningSystem::assemble(&model, &setup, Par::Seq).expect("system");
        assert_skeleton_is_exact(&sys.stiffness);
    }

    #[test]
    fn a_matrix_without_an_envelope_is_analysed_whole() {
        // Row 3 reaches back to column 0 after row 2 started at column 1.
        let t = [
            (0, 0, 4.0),
            (1, 1, 4.0),
            (2, 2, 4.0),
            (3, 3, 4.0),
            (2, 1, -1.0),
            (1, 2, -1.0),
            (3, 0, -1.0),
            (0, 3, -1.0),
        ]
        .map(|(i, j, v)| Triplet::new(i, j, v));
        let a = Csc::try_new_from_triplets(4, 4, &t).expect("triplets");
        assert!(envelope_skeleton(&a).is_none());
        let chol = SparseCholesky::new(&a, Par::Seq).expect("factor");
        let x = chol.solve(&[1.0, 2.0, 3.0, 4.0]);
        let ax = crate::solver::linalg::sparse::sparse_times_vec(&a, &x);
        for (got, want) in ax.iter().zip([1.0, 2.0, 3.0, 4.0]) {
            assert!((got - want).abs() < 1e-12);
        }
    }
}

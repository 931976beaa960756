//! Sparse helpers: products with dense blocks at an explicit parallelism, and linear
//! combinations on a fixed pattern.

use faer::linalg::matmul::matmul;
use faer::sparse::linalg::matmul::sparse_dense_matmul;
use faer::sparse::SparseColMat;
use faer::{Accum, Mat, MatRef, Par};

/// A sparse matrix in compressed-column form with `usize` indices.
pub type Csc = SparseColMat<usize, f64>;

/// The pattern of `B` is not inside the pattern of `A` in [`combine`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("a matrix pattern is not contained in the stiffness pattern")]
pub struct PatternMismatch;

/// `A B` for a sparse `A` and a dense block `B`.
///
/// faer's `*` operator uses the global parallelism (all cores by default); the solver calls
/// this instead so that a single-threaded job stays single-threaded.
///
/// For blocks of [`ROW_MAJOR_MIN_COLUMNS`] columns or more, `A` is read once per
/// [`ROW_MAJOR_COLUMNS`] columns instead of once per column: `B` and the product are copied
/// to row-major order, and each entry `a_ij` adds `a_ij B[j, :]` to row `i` (a contiguous,
/// vectorized run). faer's product (0.24) streams all of `A` once per column of `B` with a
/// scalar loop; it was 20 % of the paper study's CPU (`perf`). Each entry of the product
/// sums the same terms in the same order (`j` ascending) as faer's: the result is
/// bit-identical.
pub fn sparse_times(a: &Csc, b: MatRef<'_, f64>, par: Par) -> Mat<f64> {
    let (m, k, r) = (a.nrows(), a.ncols(), b.ncols());
    let mut out = Mat::<f64>::zeros(m, r);
    if r < ROW_MAJOR_MIN_COLUMNS {
        sparse_dense_matmul(out.as_mut(), Accum::Replace, a.as_ref(), b, 1.0, par);
        return out;
    }
    let mut c0 = 0;
    while c0 < r {
        let w = ROW_MAJOR_COLUMNS.min(r - c0);
        let mut bt = vec![0.0; k * w];
        for c in 0..w {
            for (j, &v) in b.col(c0 + c).iter().enumerate() {
                bt[j * w + c] = v;
            }
        }
        let mut ot = vec![0.0; m * w];
        for j in 0..k {
            let bj = &bt[j * w..(j + 1) * w];
            for (i, &aij) in a.symbolic().row_idx_of_col(j).zip(a.val_of_col(j)) {
                for (o, &x) in ot[i * w..(i + 1) * w].iter_mut().zip(bj) {
                    *o += aij * x;
                }
            }
        }
        for c in 0..w {
            for (i, o) in out.col_mut(c0 + c).iter_mut().enumerate() {
                *o = ot[i * w + c];
            }
        }
        c0 += w;
    }
    out
}

/// Below this many columns [`sparse_times`] uses faer's column-by-column product (the
/// copies to row-major order do not pay for one or two vectors; on one vector the product is
/// bound by reading `A`: a loop on slices without faer's two-dimensional indexing measured
/// the same).
const ROW_MAJOR_MIN_COLUMNS: usize = 3;

/// Columns of `B` per pass of [`sparse_times`] over `A`: the two row-major copies of 32
/// columns are 1.3 MB each on the paper's 5,040-DOF model. Measured against 8, 16, 24 and 64
/// on the paper study (docs/performance.md, fourth session of issue 10): 32 and 64 fastest,
/// within the noise of each other; 8 was 0.85 s slower over the study's reduced bases.
const ROW_MAJOR_COLUMNS: usize = 32;

/// `A x` for one vector.
pub fn sparse_times_vec(a: &Csc, x: &[f64]) -> Vec<f64> {
    let y = sparse_times(a, MatRef::from_column_major_slice(x, x.len(), 1), Par::Seq);
    y.col(0).iter().copied().collect()
}

/// `x^T A y` for one pair of vectors.
pub fn bilinear(a: &Csc, x: &[f64], y: &[f64]) -> f64 {
    dot(x, &sparse_times_vec(a, y))
}

/// `A^T B` for dense blocks (projections onto a basis).
pub fn dense_transpose_times(a: MatRef<'_, f64>, b: MatRef<'_, f64>, par: Par) -> Mat<f64> {
    let mut out = Mat::<f64>::zeros(a.ncols(), b.ncols());
    matmul(out.as_mut(), Accum::Replace, a.transpose(), b, 1.0, par);
    out
}

/// Euclidean inner product.
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `A + sum_i c_i B_i`, stored on the pattern of `A` (each `B_i`'s pattern must lie inside it,
/// which holds for everything assembled on one banded pattern; `A`'s rows sorted within each
/// column, as faer's constructors and our assembly leave them).
///
/// Each column of `B_i` is merged into `A`'s by one forward walk (both sorted), with a
/// binary search only for a row behind the walk (an unsorted `B_i`). A binary search per entry
/// was 3 % of the paper study's CPU (`perf`; `K(Omega) = K_e + Omega^2 K_2` is formed at every
/// static and critical-speed factorization).
pub fn combine(a: &Csc, terms: &[(f64, &Csc)]) -> Result<Csc, PatternMismatch> {
    let (col_ptr, row_idx) = (a.symbolic().col_ptr(), a.symbolic().row_idx());
    let mut out = a.clone();
    let values = out.val_mut();
    for (scale, b) in terms {
        if *scale == 0.0 {
            continue;
        }
        let (bs, bv) = b.parts();
        if bs.ncols() != a.ncols() || bs.nrows() != a.nrows() {
            return Err(PatternMismatch);
        }
        for c in 0..bs.ncols() {
            let start = col_ptr[c];
            let rows = &row_idx[start..col_ptr[c + 1]];
            let mut pos = 0;
            for p in bs.col_ptr()[c]..bs.col_ptr()[c + 1] {
                let r = bs.row_idx()[p];
                while pos < rows.len() && rows[pos] < r {
                    pos += 1;
                }
                if pos == rows.len() || rows[pos] != r {
                    pos = rows.binary_search(&r).map_err(|_| PatternMismatch)?;
                }
                values[start + pos] += scale * bv[p];
            }
        }
    }
    Ok(out)
}

/// Column `j` of a dense matrix as a vector.
pub fn column(a: MatRef<'_, f64>, j: usize) -> Vec<f64> {
    a.col(j).iter().copied().collect()
}

/// A dense vector that remembers which entries were touched since it was last cleared: the
/// accumulator of a sparse column built from scattered contributions.
pub(crate) struct Accumulator {
    values: Vec<f64>,
    marked: Vec<bool>,
    touched: Vec<usize>,
}

impl Accumulator {
    /// An accumulator of length `n`, all entries untouched.
    pub(crate) fn new(n: usize) -> Self {
        Accumulator {
            values: vec![0.0; n],
            marked: vec![false; n],
            touched: Vec::new(),
        }
    }

    /// Adds `v` to entry `i` (touching it: the entry is kept even if it sums to zero).
    pub(crate) fn add(&mut self, i: usize, v: f64) {
        if !self.marked[i] {
            self.marked[i] = true;
            self.touched.push(i);
            self.values[i] = 0.0;
        }
        self.values[i] += v;
    }

    /// The touched entries `(index, value)`, in the order first touched.
    pub(crate) fn entries(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.touched.iter().map(|&i| (i, self.values[i]))
    }

    /// Untouches every entry.
    pub(crate) fn clear(&mut self) {
        for &i in &self.touched {
            self.marked[i] = false;
        }
        self.touched.clear();
    }

    /// Appends the touched entries to a column (`rows`, `values`) by increasing index, then
    /// clears.
    pub(crate) fn drain_sorted(&mut self, rows: &mut Vec<usize>, values: &mut Vec<f64>) {
        self.touched.sort_unstable();
        for &i in &self.touched {
            rows.push(i);
            values.push(self.values[i]);
        }
        self.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::sparse::Triplet;

    fn small() -> Csc {
        let t = [
            Triplet::new(0, 0, 2.0),
            Triplet::new(1, 0, -1.0),
            Triplet::new(0, 1, -1.0),
            Triplet::new(1, 1, 3.0),
        ];
        Csc::try_new_from_triplets(2, 2, &t).expect("matrix")
    }

    #[test]
    fn products_and_combinations_agree_with_dense_algebra() {
        let a = small();
        let y = sparse_times_vec(&a, &[1.0, 2.0]);
        assert_eq!(y, vec![0.0, 5.0]);
        assert_eq!(bilinear(&a, &[1.0, 2.0], &[1.0, 2.0]), 10.0);
        let c = combine(&a, &[(2.0, &a)]).expect("same pattern");
        assert_eq!(c.to_dense()[(1, 1)], 9.0);
        let diag = Csc::try_new_from_triplets(2, 2, &[Triplet::new(0, 1, 1.0)]).expect("matrix");
        assert!(combine(&diag, &[(1.0, &a)]).is_err());
    }

    /// `combine` against dense algebra on a pattern with gaps, with a term whose rows run
    /// backwards within each column (the walk falls back to a search) and one not inside.
    #[test]
    fn combinations_merge_sorted_and_unsorted_terms() {
        use faer::sparse::SymbolicSparseColMat;
        let n = 6;
        let full: Vec<Triplet<usize, usize, f64>> = (0..n)
            .flat_map(|c| {
                (0..n)
                    .filter(move |r| (r + 2 * c) % 3 != 1)
                    .map(move |r| Triplet::new(r, c, (1 + r + 10 * c) as f64))
            })
            .collect();
        let a = Csc::try_new_from_triplets(n, n, &full).expect("matrix");
        let sorted = Csc::try_new_from_triplets(n, n, &full[..full.len() / 2]).expect("matrix");
        // Every column of `a` with its rows reversed.
        let (sym, vals) = a.parts();
        let (mut rows, mut values) = (Vec::new(), Vec::new());
        for c in 0..n {
            let range = sym.col_ptr()[c]..sym.col_ptr()[c + 1];
            rows.extend(sym.row_idx()[range.clone()].iter().rev());
            values.extend(vals[range].iter().rev().map(|v| 0.5 * v));
        }
        let pattern =
            SymbolicSparseColMat::new_unsorted_checked(n, n, sym.col_ptr().to_vec(), None, rows);
        let reversed = Csc::new(pattern, values);
        let c = combine(&a, &[(2.0, &sorted), (-3.0, &reversed)]).expect("inside");
        let expected = a.to_dense() + sorted.to_dense() * 2.0 - reversed.to_dense() * 3.0;
        assert_eq!(c.to_dense(), expected);
        let outside = Csc::try_new_from_triplets(n, n, &[Triplet::new(1, 0, 1.0)]).expect("matrix");
        assert!(combine(&a, &[(1.0, &outside)]).is_err());
    }

    /// The row-major product is faer's, bit for bit, on a random pattern with rows out of
    /// order within columns and a block wider than one pass.
    #[test]
    fn the_blocked_product_is_faers_bit_for_bit() {
        let (m, k, r) = (57, 43, ROW_MAJOR_COLUMNS + 9);
        let mut seed = 12345u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let mut t = Vec::new();
        for j in 0..k {
            for i in (0..m).rev() {
                if next() > 0.2 {
                    t.push(Triplet::new(i, j, next()));
                }
            }
        }
        let a = Csc::try_new_from_triplets(m, k, &t).expect("matrix");
        let b = Mat::<f64>::from_fn(k, r, |_, _| next());
        let mut reference = Mat::<f64>::zeros(m, r);
        sparse_dense_matmul(
            reference.as_mut(),
            Accum::Replace,
            a.as_ref(),
            b.as_ref(),
            1.0,
            Par::Seq,
        );
        assert_eq!(sparse_times(&a, b.as_ref(), Par::Seq), reference);
        let narrow = b.as_ref().subcols(0, 2);
        let mut reference = Mat::<f64>::zeros(m, 2);
        sparse_dense_matmul(
            reference.as_mut(),
            Accum::Replace,
            a.as_ref(),
            narrow,
            1.0,
            Par::Seq,
        );
        assert_eq!(sparse_times(&a, narrow, Par::Seq), reference);
    }
}

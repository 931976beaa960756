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
pub fn sparse_times(a: &Csc, b: MatRef<'_, f64>, par: Par) -> Mat<f64> {
    let mut out = Mat::<f64>::zeros(a.nrows(), b.ncols());
    sparse_dense_matmul(out.as_mut(), Accum::Replace, a.as_ref(), b, 1.0, par);
    out
}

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
/// which holds for everything assembled on one banded pattern).
pub fn combine(a: &Csc, terms: &[(f64, &Csc)]) -> Result<Csc, PatternMismatch> {
    let mut out = a.clone();
    let (col_ptr, row_idx) = {
        let s = a.symbolic();
        (s.col_ptr().to_vec(), s.row_idx().to_vec())
    };
    let values = out.val_mut();
    for (scale, b) in terms {
        if *scale == 0.0 {
            continue;
        }
        let (bs, bv) = b.parts();
        for c in 0..bs.ncols() {
            let rows = &row_idx[col_ptr[c]..col_ptr[c + 1]];
            for p in bs.col_ptr()[c]..bs.col_ptr()[c + 1] {
                let pos = rows
                    .binary_search(&bs.row_idx()[p])
                    .map_err(|_| PatternMismatch)?;
                values[col_ptr[c] + pos] += scale * bv[p];
            }
        }
    }
    Ok(out)
}

/// Column `j` of a dense matrix as a vector.
pub fn column(a: MatRef<'_, f64>, j: usize) -> Vec<f64> {
    a.col(j).iter().copied().collect()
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
}

//! Sparse helpers: products with dense blocks at an explicit parallelism, and linear
//! combinations on a fixed pattern.

use faer::linalg::matmul::matmul;
use faer::reborrow::ReborrowMut;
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
/// bit-identical. A symmetric `A` has the faster [`symmetric_times`].
pub fn sparse_times(a: &Csc, b: MatRef<'_, f64>, par: Par) -> Mat<f64> {
    if b.ncols() < ROW_MAJOR_MIN_COLUMNS {
        let mut out = Mat::<f64>::zeros(a.nrows(), b.ncols());
        sparse_dense_matmul(out.as_mut(), Accum::Replace, a.as_ref(), b, 1.0, par);
        return out;
    }
    in_row_major_passes(
        b,
        a.nrows(),
        |left| (left, left),
        |bt, ot, w| pulp::Arch::new().dispatch(Scatter { a, bt, ot, w }),
    )
}

/// `A^T B` for a sparse `A` and a dense block `B`, at the parallelism `par` (as
/// [`sparse_times`]).
///
/// Column `j` of `A` is row `j` of `A^T`, so each row of the product is one sum over a column
/// of `A` of `a_ij B[i, :]`, kept in vector registers (row-major blocks of at most 32
/// columns, padded with zero columns to a multiple of 8: [`gather_width`]) and stored once:
/// half the memory operations of [`sparse_times`]' scatter, which reads and writes a row of
/// the product per entry. Measured on the paper's boom (5,040 DOFs, `K` 2.07 M entries, `M`
/// 0.69 M): `K` by 32 columns 7.7 ms against 14.5 ms for the scatter, `M` by 8 columns 0.86
/// against 1.38 ms. Each entry sums its terms in ascending `i`.
pub fn transpose_times(a: &Csc, b: MatRef<'_, f64>, par: Par) -> Mat<f64> {
    if b.ncols() < ROW_MAJOR_MIN_COLUMNS {
        let mut out = Mat::<f64>::zeros(a.ncols(), b.ncols());
        sparse_dense_matmul(
            out.as_mut(),
            Accum::Replace,
            a.as_ref().transpose(),
            b,
            1.0,
            par,
        );
        return out;
    }
    in_row_major_passes(b, a.ncols(), gather_width, |bt, ot, width| {
        let arch = pulp::Arch::new();
        match width {
            32 => arch.dispatch(Gather::<32> { a, bt, ot }),
            24 => arch.dispatch(Gather::<24> { a, bt, ot }),
            16 => arch.dispatch(Gather::<16> { a, bt, ot }),
            _ => arch.dispatch(Gather::<8> { a, bt, ot }),
        }
    })
}

/// Columns and row length of a pass of [`transpose_times`] with `left` columns to go: at
/// most 32 columns, in rows of whole vectors (8, 16, 24 or 32 lanes), the last pass padded
/// with zero columns. One pass over `A` for up to 32 columns: a zero column costs its
/// multiply-adds, a second pass reading `A` again cost more (measured on the paper's `K`, a
/// temporary timing test, median of 15: 10 columns 5.65 -> 4.45 ms against a pass of 8 and
/// one of 2 padded to 8; 49 columns 14.9 -> 12.8 ms against passes of 32, 16 and 1).
fn gather_width(left: usize) -> (usize, usize) {
    let w = left.min(ROW_MAJOR_COLUMNS);
    (w, w.div_ceil(8) * 8)
}

/// `A B` for a symmetric sparse `A` (stored whole), by [`transpose_times`]: `A^T B = A B`.
/// An assembled matrix is symmetric to round-off, not bit for bit (the paper's `K`: entries
/// `|a_ij - a_ji|` up to 4e-17 of its largest), so the result differs from [`sparse_times`]'
/// in the last bits.
pub fn symmetric_times(a: &Csc, b: MatRef<'_, f64>, par: Par) -> Mat<f64> {
    transpose_times(a, b, par)
}

/// `A B` for a symmetric `A` (stored whole) that couples only equal components of
/// three-component DOFs, `A[3p + a, 3q + b] = delta_ab S[p, q]` (the beam's consistent mass),
/// from `S` alone: in row-major order the three components of a scalar DOF `q` are one row
/// of `3 w` values, so the product is [`transpose_times`]' gather on `S` with rows three times
/// as long. The same sums as [`symmetric_times`] on `A`, bit for bit from three columns on
/// (each entry sums column `3q + b` of `A`, which is column `q` of `S` at rows `3r + b`, in
/// ascending rows), reading a third of the entries: the paper boom's `M` (688 thousand
/// entries, `S` 229 thousand) by eight columns 1.60-2.03 -> 0.90-1.11 ms (a temporary timing
/// test, 8 repeats, bit-identity asserted, on a busy host).
pub fn component_diagonal_times(scalar: &Csc, b: MatRef<'_, f64>) -> Mat<f64> {
    // Passes of at most 16 columns, in rows of 8 or 16: scalar rows of 24 or 48 values.
    let widths = |left: usize| gather_width(left.min(16));
    in_row_major_passes(b, 3 * scalar.ncols(), widths, |bt, ot, width| {
        let arch = pulp::Arch::new();
        match width {
            16 => arch.dispatch(Gather::<48> { a: scalar, bt, ot }),
            _ => arch.dispatch(Gather::<24> { a: scalar, bt, ot }),
        }
    })
}

/// The product of [`sparse_times`] or [`transpose_times`] with `out_rows` rows, by passes
/// over blocks of at most [`ROW_MAJOR_COLUMNS`] columns of `b`: `widths(left)` gives a pass'
/// columns and its row length (at least as many; zero columns pad), `pass(bt, ot, width)`
/// fills the row-major product `ot` from the row-major block `bt`.
fn in_row_major_passes(
    b: MatRef<'_, f64>,
    out_rows: usize,
    widths: impl Fn(usize) -> (usize, usize),
    mut pass: impl FnMut(&[f64], &mut [f64], usize),
) -> Mat<f64> {
    let r = b.ncols();
    let mut out = Mat::<f64>::zeros(out_rows, r);
    let mut c0 = 0;
    while c0 < r {
        let (w, width) = widths(ROW_MAJOR_COLUMNS.min(r - c0));
        let bt = row_major(b, c0, w, width);
        let mut ot = vec![0.0; out_rows * width];
        pass(&bt, &mut ot, width);
        from_row_major(&ot, width, out.as_mut().subcols_mut(c0, w));
        c0 += w;
    }
    out
}

/// Columns `c0..c0 + w` of `b` in row-major order, each row `width >= w` long (zeros beyond
/// `w`).
fn row_major(b: MatRef<'_, f64>, c0: usize, w: usize, width: usize) -> Vec<f64> {
    let mut bt = vec![0.0; b.nrows() * width];
    for c in 0..w {
        for (j, &v) in b.col(c0 + c).iter().enumerate() {
            bt[j * width + c] = v;
        }
    }
    bt
}

/// The first `out.ncols()` columns of the row-major `ot` (rows `width` long) into `out`.
fn from_row_major(ot: &[f64], width: usize, mut out: faer::MatMut<'_, f64>) {
    for c in 0..out.ncols() {
        for (i, o) in out.rb_mut().col_mut(c).iter_mut().enumerate() {
            *o = ot[i * width + c];
        }
    }
}

/// The scatter of [`sparse_times`], `ot += A bt` with rows `w` long. Dispatched by
/// [`pulp::Arch`] so that the loop is compiled for the CPU's widest vectors (AVX2 here; the
/// build's baseline is SSE2): K by 32 columns 21.5 -> 14.5 ms.
struct Scatter<'a> {
    a: &'a Csc,
    bt: &'a [f64],
    ot: &'a mut [f64],
    w: usize,
}

impl pulp::WithSimd for Scatter<'_> {
    type Output = ();
    /// `o <- o + a_ij x` lane by lane: a product, then a sum (no fused multiply-add), the
    /// very operations of the scalar loop.
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) {
        let Scatter { a, bt, ot, w } = self;
        for j in 0..a.ncols() {
            let (bh, btail) = S::as_simd_f64s(&bt[j * w..(j + 1) * w]);
            for (&i, &aij) in a
                .symbolic()
                .row_idx_of_col_raw(j)
                .iter()
                .zip(a.val_of_col(j))
            {
                let (oh, otail) = S::as_mut_simd_f64s(&mut ot[i * w..(i + 1) * w]);
                let s = simd.splat_f64s(aij);
                for (o, &x) in oh.iter_mut().zip(bh) {
                    *o = simd.add_f64s(*o, simd.mul_f64s(s, x));
                }
                for (o, &x) in otail.iter_mut().zip(btail) {
                    *o += aij * x;
                }
            }
        }
    }
}

/// The gather of [`transpose_times`]: row `j` of `ot` is `sum_i a_ij bt[i, :]` over column
/// `j` of `A`, rows `W` long (a multiple of 8: whole vectors on every CPU pulp targets).
struct Gather<'a, const W: usize> {
    a: &'a Csc,
    bt: &'a [f64],
    ot: &'a mut [f64],
}

impl<const W: usize> pulp::WithSimd for Gather<'_, W> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) {
        let Gather { a, bt, ot } = self;
        let (bt, _) = bt.as_chunks::<W>();
        let (ot, _) = ot.as_chunks_mut::<W>();
        for (j, oj) in ot.iter_mut().enumerate() {
            let mut sum = [0.0f64; W];
            let (acc, _) = S::as_mut_simd_f64s(&mut sum);
            for (&i, &aij) in a
                .symbolic()
                .row_idx_of_col_raw(j)
                .iter()
                .zip(a.val_of_col(j))
            {
                let (x, _) = S::as_simd_f64s(&bt[i]);
                let s = simd.splat_f64s(aij);
                for (o, &x) in acc.iter_mut().zip(x) {
                    *o = simd.add_f64s(*o, simd.mul_f64s(s, x));
                }
            }
            *oj = sum;
        }
    }
}

/// Below this many columns [`sparse_times`] uses faer's column-by-column product (the
/// copies to row-major order do not pay for one or two vectors; on one vector the product is
/// bound by reading `A`: a loop on slices without faer's two-dimensional indexing measured
/// the same).
pub(crate) const ROW_MAJOR_MIN_COLUMNS: usize = 3;

/// Columns of `B` per pass of [`sparse_times`] over `A`: the two row-major copies of 32
/// columns are 1.3 MB each on the paper's 5,040-DOF model. Measured against 8, 16, 24 and 64
/// on the paper study (docs/performance.md): 32 and 64 fastest,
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

    /// Draining gives the touched entries by increasing index, whether close together or
    /// scattered, zero sums kept, and leaves the accumulator clear.
    #[test]
    fn an_accumulator_drains_sorted_dense_or_scattered() {
        let mut acc = Accumulator::new(1000);
        for (touch, want) in [
            // Close together, touched out of order.
            (
                vec![(12, 1.0), (10, 2.0), (11, 0.5), (10, -2.0), (14, 3.0)],
                vec![(10, 0.0), (11, 0.5), (12, 1.0), (14, 3.0)],
            ),
            // Two entries 900 apart.
            (vec![(950, 4.0), (50, -1.0)], vec![(50, -1.0), (950, 4.0)]),
        ] {
            for _round in 0..2 {
                for &(i, v) in &touch {
                    acc.add(i, v);
                }
                let (mut rows, mut values) = (vec![], vec![]);
                acc.drain_sorted(&mut rows, &mut values);
                let got: Vec<(usize, f64)> = rows.into_iter().zip(values).collect();
                assert_eq!(got, want);
            }
        }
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

    /// Uniform numbers in `[-0.5, 0.5)` from a linear congruential generator.
    fn generator(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        }
    }

    /// A random sparse matrix (about 60 % of its entries) and the generator, to go on with.
    fn random_sparse(m: usize, k: usize, seed: u64) -> (Csc, impl FnMut() -> f64) {
        let mut next = generator(seed);
        let mut t = Vec::new();
        for j in 0..k {
            for i in 0..m {
                if next() > -0.1 {
                    t.push(Triplet::new(i, j, next()));
                }
            }
        }
        (Csc::try_new_from_triplets(m, k, &t).expect("matrix"), next)
    }

    /// `B + B^T` for a random sparse `B` on the full pattern: symmetric bit for bit (a sum
    /// commutes); and the generator, to go on with.
    fn random_symmetric(k: usize, seed: u64) -> (Csc, impl FnMut() -> f64) {
        let (b, next) = random_sparse(k, k, seed);
        let bt = b.as_ref().transpose().to_col_major().expect("transpose");
        let full: Vec<Triplet<usize, usize, f64>> = (0..k)
            .flat_map(|i| (0..k).map(move |j| Triplet::new(i, j, 0.0)))
            .collect();
        let zero = Csc::try_new_from_triplets(k, k, &full).expect("full");
        let sym = combine(&zero, &[(1.0, &b), (1.0, &bt)]).expect("inside the full pattern");
        (sym, next)
    }

    /// `A^T B` by the gather against a plain loop summing each column of `A` in its stored
    /// order, bit for bit, at every width a pass or the padded last pass can have; and a
    /// symmetric product equal to the scatter's where `A` is symmetric bit for bit.
    #[test]
    fn the_gather_is_the_transposed_product_at_every_width() {
        let (m, k) = (41, 37);
        let (a, mut next) = random_sparse(m, k, 777);
        for r in [
            1, 2, 3, 7, 8, 9, 15, 16, 17, 24, 25, 31, 32, 33, 40, 52, 59, 70,
        ] {
            let b = Mat::<f64>::from_fn(m, r, |_, _| next());
            let got = transpose_times(&a, b.as_ref(), Par::Seq);
            assert_eq!((got.nrows(), got.ncols()), (k, r));
            for j in 0..k {
                for c in 0..r {
                    let mut sum = 0.0;
                    let rows = a.symbolic().row_idx_of_col_raw(j);
                    for (&i, &v) in rows.iter().zip(a.val_of_col(j)) {
                        sum += v * b[(i, c)];
                    }
                    if r >= ROW_MAJOR_MIN_COLUMNS {
                        assert_eq!(got[(j, c)].to_bits(), sum.to_bits(), "r = {r}, ({j}, {c})");
                    } else {
                        assert!((got[(j, c)] - sum).abs() <= 1e-14, "r = {r}, ({j}, {c})");
                    }
                }
            }
        }
        let (sym, _) = random_symmetric(k, 99);
        let x = Mat::<f64>::from_fn(k, 45, |i, j| ((i * 7 + j * 3) % 11) as f64 - 5.0);
        assert_eq!(
            symmetric_times(&sym, x.as_ref(), Par::Seq),
            sparse_times(&sym, x.as_ref(), Par::Seq)
        );
    }

    /// The product from the scalar matrix is the whole matrix's, bit for bit, at every width
    /// from three columns on.
    #[test]
    fn the_component_diagonal_product_is_the_whole_matrixs() {
        let p = 23;
        let (scalar, mut next) = random_symmetric(p, 4242);
        let mut t = Vec::new();
        for q in 0..p {
            for (r, v) in scalar
                .symbolic()
                .row_idx_of_col(q)
                .zip(scalar.val_of_col(q))
            {
                for a in 0..3 {
                    t.push(Triplet::new(3 * r + a, 3 * q + a, *v));
                }
            }
        }
        let whole = Csc::try_new_from_triplets(3 * p, 3 * p, &t).expect("whole");
        for r in [3, 5, 8, 9, 14, 16, 17, 30, 33] {
            let b = Mat::<f64>::from_fn(3 * p, r, |_, _| next());
            let want = symmetric_times(&whole, b.as_ref(), Par::Seq);
            let got = component_diagonal_times(&scalar, b.as_ref());
            assert_eq!((got.nrows(), got.ncols()), (3 * p, r));
            for j in 0..r {
                for i in 0..3 * p {
                    assert_eq!(got[(i, j)].to_bits(), want[(i, j)].to_bits(), "r = {r}");
                }
            }
        }
    }

    /// The row-major product is faer's, bit for bit, on a random pattern with rows out of
    /// order within columns and a block wider than one pass.
    #[test]
    fn the_blocked_product_is_faers_bit_for_bit() {
        let (m, k, r) = (57, 43, ROW_MAJOR_COLUMNS + 9);
        let mut next = generator(12345);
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

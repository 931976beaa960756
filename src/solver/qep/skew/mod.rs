//! Eigenpairs of a real skew-symmetric matrix in real arithmetic (Ward and Gray, "Eigensystem
//! computation for skew-symmetric matrices and a class of symmetric matrices", ACM TOMS 4,
//! 1978): the state-space matrix `H` of the definite gyroscopic QEP (`dense.rs`).
//!
//! 1. Householder reflections `P_k = I - beta_k v_k v_k^T` reduce `H` to a skew tridiagonal
//!    `T = Q^T H Q` (`Q = P_0 P_1 ...`). For skew `A`, `P A P = A + beta (v w^T - w v^T)` with
//!    `w = A v` (since `v^T A v = 0`): a rank-2 update that keeps `A` skew, so only its strictly
//!    lower triangle is stored and updated.
//! 2. With `D = diag(1, i, i^2, ...)`, `D^-1 T D = -i S`, `S` real symmetric tridiagonal with
//!    a zero diagonal and `T`'s subdiagonal `t_k` beside it. Its eigenvalues come in pairs
//!    `+-sigma` (reordered even indices first `S` is `[[0, B], [B^T, 0]]`, `B` bidiagonal:
//!    `sigma` are `B`'s singular values). faer's tridiagonal QR gives them all without vectors.
//! 3. `S y = -sigma y` gives `H z = i sigma z` for `z = Q D y`. `y` comes from inverse
//!    iteration on `S + sigma I` (LAPACK's `dstein`: a pivoted tridiagonal LU, a few solves,
//!    vectors of close eigenvalues orthogonalized against each other), for the kept pairs
//!    only.
//!
//! Every eigenvalue comes out exactly imaginary (an eigenvalue of a real symmetric matrix), as
//! with the complex Hermitian `i H` it replaces, at a fraction of the arithmetic: the real
//! reduction of the `2n` matrix, `O(n^2)` for the values and `O(n)` per kept vector before its
//! reflections. (At first the values and vectors came from faer's
//! dense SVD of `B`, which forms every singular vector: 5 % of the paper study's CPU.)
//! Measured in docs/performance.md.

use crate::solver::linalg::pencil::EigenError;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::evd::tridiagonal_self_adjoint_evd;
use faer::{c64, ColRef, Mat, Par};

/// The smallest `sigma >= 0` of the pairs `H z = i sigma z` of the real skew-symmetric `h`
/// (order `2n`; its strictly lower triangle is read), and the pairs `(sigma, z)` of the
/// `keep` largest, in decreasing order of `sigma`, `z` of unit norm.
pub(crate) type SkewPairs = (f64, Vec<(f64, Vec<c64>)>);

/// See [`SkewPairs`].
pub(crate) fn largest_skew_pairs(h: &Mat<f64>, keep: usize) -> Result<SkewPairs, EigenError> {
    let big_n = h.nrows();
    if !big_n.is_multiple_of(2) || h.ncols() != big_n {
        return Err(EigenError::Dense);
    }
    let n = big_n / 2;
    if n == 0 {
        return Ok((0.0, Vec::new()));
    }
    let (sub, reflectors) = tridiagonalize(h);
    // The kept sigma^2 from B^T B (accurate to round-off of sigma_max^2, enough for the
    // shifts of the inverse iteration; each sigma is then the Rayleigh quotient of its vector).
    let squares = squared_singular_values(&sub)?;
    let shifts: Vec<f64> = squares
        .iter()
        .rev()
        .take(keep.min(n))
        .map(|v| -v.max(0.0).sqrt())
        .collect();
    let vectors = tridiagonal_eigenvectors(&sub, &shifts);
    // D = diag(i^k): 1, i, -1, -i, ...
    let phase = |k: usize| match k % 4 {
        0 => c64::new(1.0, 0.0),
        1 => c64::new(0.0, 1.0),
        2 => c64::new(-1.0, 0.0),
        _ => c64::new(0.0, -1.0),
    };
    let mut zs: Vec<Vec<c64>> = vectors
        .iter()
        .map(|y| y.iter().enumerate().map(|(k, &v)| phase(k) * v).collect())
        .collect();
    reflectors.apply_all(&mut zs);
    let mut pairs: Vec<(f64, Vec<c64>)> = vectors
        .iter()
        .zip(zs)
        .map(|(y, z)| ((-rayleigh_quotient(&sub, y)).max(0.0), z))
        .collect();
    pairs.sort_by(|a, b| b.0.total_cmp(&a.0));
    Ok((smallest_singular_value(&sub, squares[0]), pairs))
}

/// Eigenvalues, ascending, of `B^T B` (order `n`, tridiagonal) for the bidiagonal `B` of `S`
/// (`B_jj = t_2j`, `B_j+1,j = t_2j+1`): the squares of its singular values, by faer's
/// tridiagonal QR without vectors. (QR on `S` itself, order `2n` with a zero diagonal, took
/// 7 % of the paper study's CPU, four times as much: `perf`.)
fn squared_singular_values(t: &[f64]) -> Result<Vec<f64>, EigenError> {
    let n = t.len().div_ceil(2);
    let d = |j: usize| t[2 * j];
    let f = |j: usize| t.get(2 * j + 1).copied().unwrap_or(0.0);
    let diag: Vec<f64> = (0..n).map(|j| d(j) * d(j) + f(j) * f(j)).collect();
    let off: Vec<f64> = (0..n)
        .map(|j| if j + 1 < n { f(j) * d(j + 1) } else { 0.0 })
        .collect();
    let mut values = vec![0.0; n];
    let scratch = StackReq::all_of(&[faer::linalg::temp_mat_scratch::<f64>(n, 1); 2]);
    let mut mem = MemBuffer::new(scratch);
    tridiagonal_self_adjoint_evd(
        ColRef::from_slice(&diag).as_diagonal(),
        ColRef::from_slice(&off).as_diagonal(),
        faer::diag::DiagMut::from_slice_mut(&mut values),
        None,
        Par::Seq,
        MemStack::new(&mut mem),
        Default::default(),
    )
    .map_err(|_| EigenError::Dense)?;
    values.sort_by(f64::total_cmp);
    Ok(values)
}

/// `y^T S y` for the zero-diagonal tridiagonal `S` with off-diagonal `e`.
fn rayleigh_quotient(e: &[f64], y: &[f64]) -> f64 {
    2.0 * e
        .iter()
        .enumerate()
        .map(|(i, v)| v * y[i] * y[i + 1])
        .sum::<f64>()
}

/// Number of eigenvalues of the zero-diagonal tridiagonal `S` (off-diagonal `e`) below `x`:
/// the negative pivots of `S - x I` (Sturm), a pivot of exactly zero taken as `-pivmin`.
fn eigenvalues_below(e: &[f64], x: f64, pivmin: f64) -> usize {
    let mut q = -x;
    let mut count = 0;
    for k in 0..=e.len() {
        if k > 0 {
            q = -x - e[k - 1] * e[k - 1] / q;
        }
        if q.abs() < pivmin {
            q = -pivmin;
        }
        if q < 0.0 {
            count += 1;
        }
    }
    count
}

/// The smallest singular value of `B`: `-mu` for the largest negative eigenvalue `mu` of `S`
/// (order `2n`, `n` of them below zero), by bisection on the Sturm count, which on this
/// zero-diagonal form resolves small values to high relative accuracy (Demmel and Kahan
/// 1990) where `B^T B` (its estimate `square`) loses them below `eps sigma_max^2`. It sets
/// the stability tolerance (the highest frequency of the problem).
fn smallest_singular_value(e: &[f64], square: f64) -> f64 {
    let n = e.len().div_ceil(2);
    let e_max = e.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    if e_max == 0.0 {
        return 0.0;
    }
    let pivmin = f64::MIN_POSITIVE * e_max * e_max;
    // count(lo) < n <= count(hi).
    let (mut lo, mut hi) = (-2.0 * e_max, 0.0);
    let guess = square.max(0.0).sqrt();
    if guess > 0.0 {
        let near = -2.0 * guess - pivmin;
        if eigenvalues_below(e, near, pivmin) < n {
            lo = lo.max(near);
        }
        let inner = -0.5 * guess;
        if eigenvalues_below(e, inner, pivmin) >= n {
            hi = inner;
        }
    }
    if eigenvalues_below(e, hi, pivmin) < n {
        // Zero is an eigenvalue (B singular to round-off).
        return 0.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi || hi - lo <= 2.0 * f64::EPSILON * hi.abs() {
            break;
        }
        if eigenvalues_below(e, mid, pivmin) >= n {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    -0.5 * (lo + hi)
}

/// Eigenvalues this close (relative to `|S|_1`) are one cluster for inverse iteration: their
/// vectors are orthogonalized against each other (LAPACK `dstein`'s `ORTOL`).
const CLUSTER_TOLERANCE: f64 = 1e-3;
/// Inverse iterations per vector at most (`dstein`'s `MAXITS`); the residual test below ends
/// them earlier (two solves on the paper's boom).
const MAX_INVERSE_ITERATIONS: usize = 5;

/// Unit eigenvectors of the symmetric tridiagonal `S` (zero diagonal, off-diagonal `e`) for
/// the eigenvalues near `mu` (ascending; from `B^T B`, within `eps sigma_max^2 / sigma` of
/// them, which is what a shift needs), by inverse iteration: each from a
/// fixed pseudo-random start, solved with `S - mu I` until the residual `|S y - mu y|` is at
/// round-off of `|S|_1` (at least twice, at most [`MAX_INVERSE_ITERATIONS`]), orthogonalized
/// after each solve against the vectors of the same cluster ([`CLUSTER_TOLERANCE`]).
fn tridiagonal_eigenvectors(e: &[f64], mu: &[f64]) -> Vec<Vec<f64>> {
    let order = e.len() + 1;
    let norm = (0..order)
        .map(|i| {
            let left = if i > 0 { e[i - 1].abs() } else { 0.0 };
            left + e.get(i).map_or(0.0, |v| v.abs())
        })
        .fold(0.0f64, f64::max);
    let mut vectors: Vec<Vec<f64>> = Vec::with_capacity(mu.len());
    if norm == 0.0 {
        // S = 0: the unit vectors.
        return (0..mu.len())
            .map(|j| (0..order).map(|i| if i == j { 1.0 } else { 0.0 }).collect())
            .collect();
    }
    let residual_target = 16.0 * f64::EPSILON * norm * (order as f64).sqrt();
    let mut cluster_start = 0;
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    for (j, &m) in mu.iter().enumerate() {
        if j > 0 && m - mu[j - 1] > CLUSTER_TOLERANCE * norm {
            cluster_start = j;
        }
        let lu = ShiftedTridiagonalLu::new(e, m, f64::EPSILON * norm);
        let mut y: Vec<f64> = (0..order)
            .map(|_| {
                seed ^= seed << 13;
                seed ^= seed >> 7;
                seed ^= seed << 17;
                // In [-1, -0.5) or [0.5, 1): every entry of the start is non-zero.
                let u = (seed >> 11) as f64 / (1u64 << 53) as f64;
                if u < 0.5 {
                    u - 1.0
                } else {
                    u
                }
            })
            .collect();
        normalize(&mut y);
        for iteration in 0..MAX_INVERSE_ITERATIONS {
            lu.solve(&mut y);
            for _pass in 0..2 {
                for v in &vectors[cluster_start..j] {
                    let d: f64 = v.iter().zip(&y).map(|(a, b)| a * b).sum();
                    for (yi, vi) in y.iter_mut().zip(v) {
                        *yi -= d * vi;
                    }
                }
            }
            normalize(&mut y);
            if iteration >= 1 && tridiagonal_residual(e, m, &y) <= residual_target {
                break;
            }
        }
        vectors.push(y);
    }
    vectors
}

fn normalize(y: &mut [f64]) {
    let s = y.iter().map(|v| v * v).sum::<f64>().sqrt();
    if s > 0.0 && s.is_finite() {
        for v in y.iter_mut() {
            *v /= s;
        }
    }
}

/// `|S y - mu y|` for the zero-diagonal tridiagonal `S` with off-diagonal `e`.
fn tridiagonal_residual(e: &[f64], mu: f64, y: &[f64]) -> f64 {
    (0..y.len())
        .map(|i| {
            let mut r = -mu * y[i];
            if i > 0 {
                r += e[i - 1] * y[i - 1];
            }
            if let Some(ei) = e.get(i) {
                r += ei * y[i + 1];
            }
            r * r
        })
        .sum::<f64>()
        .sqrt()
}

/// `P (S - mu I) = L U` for the zero-diagonal tridiagonal `S` (off-diagonal `e`) by Gaussian
/// elimination with partial pivoting (LAPACK `dlagtf`): `U` has two super-diagonals, `L` one
/// multiplier per step. Pivots smaller than `tiny` are replaced by `tiny` (`mu` is an
/// eigenvalue: `S - mu I` is singular to round-off, which is what makes the solves grow along
/// its eigenvector).
struct ShiftedTridiagonalLu {
    u0: Vec<f64>,
    u1: Vec<f64>,
    u2: Vec<f64>,
    multiplier: Vec<f64>,
    swapped: Vec<bool>,
}

impl ShiftedTridiagonalLu {
    fn new(e: &[f64], mu: f64, tiny: f64) -> Self {
        let order = e.len() + 1;
        let (mut u0, mut u1, mut u2) = (vec![0.0; order], vec![0.0; order], vec![0.0; order]);
        let mut multiplier = vec![0.0; order];
        let mut swapped = vec![false; order];
        // The row still to be eliminated, at columns i and i + 1.
        let (mut a, mut b) = (-mu, e.first().copied().unwrap_or(0.0));
        for i in 0..order - 1 {
            // Row i + 1 of S - mu I at columns i, i + 1, i + 2.
            let (c, d, f) = (e[i], -mu, e.get(i + 1).copied().unwrap_or(0.0));
            if a.abs() >= c.abs() {
                let m = if a == 0.0 { 0.0 } else { c / a };
                (u0[i], u1[i], u2[i]) = (a, b, 0.0);
                multiplier[i] = m;
                (a, b) = (d - m * b, f);
            } else {
                let m = a / c;
                (u0[i], u1[i], u2[i]) = (c, d, f);
                multiplier[i] = m;
                swapped[i] = true;
                (a, b) = (b - m * d, -m * f);
            }
        }
        u0[order - 1] = a;
        for p in &mut u0 {
            if p.abs() < tiny {
                *p = if *p < 0.0 { -tiny } else { tiny };
            }
        }
        ShiftedTridiagonalLu {
            u0,
            u1,
            u2,
            multiplier,
            swapped,
        }
    }

    /// `y <- (S - mu I)^-1 y`.
    fn solve(&self, y: &mut [f64]) {
        let order = y.len();
        for i in 0..order - 1 {
            if self.swapped[i] {
                y.swap(i, i + 1);
            }
            y[i + 1] -= self.multiplier[i] * y[i];
        }
        for i in (0..order).rev() {
            let mut v = y[i];
            if i + 1 < order {
                v -= self.u1[i] * y[i + 1];
            }
            if i + 2 < order {
                v -= self.u2[i] * y[i + 2];
            }
            y[i] = v / self.u0[i];
        }
    }
}

/// The Householder reflections of the reduction, `P_k` acting on indices `k + 1..`.
struct Reflectors {
    /// `(beta_k, v_k)`; `beta_k = 0` for a column that was already reduced.
    steps: Vec<(f64, Vec<f64>)>,
}

impl Reflectors {
    /// `x <- Q x` for every `x` in `xs` (all of length `2n`), as [`Reflectors::apply`] bit
    /// for bit (each entry's sums in the same order), on one row-major real block of the
    /// vectors' real and imaginary parts: each reflection's dot products and updates run
    /// along a row of the block in vector registers ([`pulp::Arch::dispatch`]), where one
    /// complex vector at a time was a chain of dependent scalar additions.
    fn apply_all(&self, xs: &mut [Vec<c64>]) {
        let big_n = self.steps.len() + 2;
        let width = 2 * xs.len();
        if xs.is_empty() || xs.iter().any(|x| x.len() != big_n) {
            xs.iter_mut().for_each(|x| self.apply(x));
            return;
        }
        let mut block = vec![0.0; big_n * width];
        for (c, x) in xs.iter().enumerate() {
            for (i, z) in x.iter().enumerate() {
                block[i * width + 2 * c] = z.re;
                block[i * width + 2 * c + 1] = z.im;
            }
        }
        pulp::Arch::new().dispatch(ApplyReflectors {
            steps: &self.steps,
            block: &mut block,
            width,
        });
        for (c, x) in xs.iter_mut().enumerate() {
            for (i, z) in x.iter_mut().enumerate() {
                *z = c64::new(block[i * width + 2 * c], block[i * width + 2 * c + 1]);
            }
        }
    }

    /// `x <- Q x = P_0 P_1 ... x`, one vector (the reference [`Reflectors::apply_all`] is
    /// tested against, and its fallback for vectors of another length).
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

/// The reflections of [`Reflectors::apply_all`] on a row-major block, rows `width` long.
struct ApplyReflectors<'a> {
    steps: &'a [(f64, Vec<f64>)],
    block: &'a mut [f64],
    width: usize,
}

impl pulp::WithSimd for ApplyReflectors<'_> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        let ApplyReflectors {
            steps,
            block,
            width,
        } = self;
        let mut dot = vec![0.0; width];
        for (k, (beta, v)) in steps.iter().enumerate().rev() {
            if *beta == 0.0 {
                continue;
            }
            let tail = &mut block[(k + 1) * width..];
            dot.fill(0.0);
            for (row, &vi) in tail.chunks_exact(width).zip(v) {
                for (d, &x) in dot.iter_mut().zip(row) {
                    *d += x * vi;
                }
            }
            dot.iter_mut().for_each(|d| *d *= *beta);
            for (row, &vi) in tail.chunks_exact_mut(width).zip(v) {
                for (x, &d) in row.iter_mut().zip(&dot) {
                    *x -= d * vi;
                }
            }
        }
    }
}

/// The subdiagonal `t_k = T[k + 1][k]` of `T = Q^T H Q` and `Q`'s reflections. On a plain
/// column-major buffer holding the strictly lower triangle (a skew matrix's diagonal is zero
/// and its upper triangle the lower one negated): the products run down contiguous columns,
/// and the rank-2 updates touch half the entries the full matrix would.
///
/// Compiled for the CPU's widest vectors ([`pulp::Arch::dispatch`], as the sparse products),
/// with the dot product of each column of `A22 v` summed lane by lane: a single running sum
/// was a chain of dependent additions that no vector width shortens (dispatched without the
/// lanes, the reduction measured no faster: docs/performance.md). The lanes change the order
/// of that sum, so the subdiagonal differs from the scalar loop's in the last bits, and
/// between CPUs of different vector widths (AVX2's four lanes, AVX-512's eight) by as much:
/// deterministic on one machine, the same to round-off across machines.
fn tridiagonalize(h: &Mat<f64>) -> (Vec<f64>, Reflectors) {
    pulp::Arch::new().dispatch(Tridiagonalize { h })
}

struct Tridiagonalize<'a> {
    h: &'a Mat<f64>,
}

impl pulp::WithSimd for Tridiagonalize<'_> {
    type Output = (Vec<f64>, Reflectors);
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) -> Self::Output {
        let h = self.h;
        let big_n = h.nrows();
        // `a[c * big_n + r]` is entry (r, c) for r > c.
        let mut a = vec![0.0; big_n * big_n];
        for c in 0..big_n {
            for r in c + 1..big_n {
                a[c * big_n + r] = h[(r, c)];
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
            // Column k: the reflection maps x to alpha e_1 (only its first entry is read again).
            a[k * big_n + lo] = alpha;
            // w = A22 v with A22 = L - L^T, L its strictly lower triangle: column j of L adds
            // l_ij v_j to w_i (i > j) and takes l_ij v_i from w_j.
            let w = &mut w[..m];
            w.fill(0.0);
            for j in 0..m {
                let col = &a[(lo + j) * big_n + lo + j + 1..(lo + j + 1) * big_n];
                let (head, below) = w.split_at_mut(j + 1);
                let (vj, vs) = (v[j], &v[j + 1..]);
                let (wh, wt) = S::as_mut_simd_f64s(below);
                let (ch, ct) = S::as_simd_f64s(col);
                let (vh, vt) = S::as_simd_f64s(vs);
                let s = simd.splat_f64s(vj);
                let mut acc = simd.splat_f64s(0.0);
                for ((wi, &lij), &vi) in wh.iter_mut().zip(ch).zip(vh) {
                    *wi = simd.add_f64s(*wi, simd.mul_f64s(lij, s));
                    acc = simd.add_f64s(acc, simd.mul_f64s(lij, vi));
                }
                let mut dot = simd.reduce_sum_f64s(acc);
                for ((wi, lij), vi) in wt.iter_mut().zip(ct).zip(vt) {
                    *wi += lij * vj;
                    dot += lij * vi;
                }
                head[j] -= dot;
            }
            // Lower triangle of A22 + beta (v w^T - w v^T).
            for c in 0..m {
                let (vc, wc) = (beta * v[c], beta * w[c]);
                let col = &mut a[(lo + c) * big_n + lo + c + 1..(lo + c + 1) * big_n];
                for ((e, vr), wr) in col.iter_mut().zip(&v[c + 1..]).zip(&w[c + 1..]) {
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
}

#[cfg(test)]
mod tests;

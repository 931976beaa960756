//! Block Lanczos with full reorthogonalization for the largest eigenpairs of a symmetric
//! positive semi-definite operator (the inverted pencil `L^-1 P M P^T L^-T` of
//! [`super::pencil`]), sized to the pairs wanted.
//!
//! Why not faer's Krylov-Schur alone: it builds at least 64 vectors (`MIN_DIM = 32`, twice
//! that before the first restart), and every vector is two triangular solves with the
//! factor. On the paper's boom (5,040 DOFs, 10 modes) that floor was 64 applications and
//! 0.16 s of a 0.26 s modal solve (docs/performance.md). The inverted spectrum `1 / omega^2`
//! falls off quickly (bending `omega_k ~ k^2`), so the wanted pairs converge in a space of a
//! few times their number; applying the operator to a block of vectors at once reads the
//! factor once per block. When the space reaches its cap without every wanted pair
//! converged, the caller falls back to the Krylov-Schur iteration (`None`).
//!
//! The method: `Q = [Q_0, Q_1, ...]` orthonormal, `Q_{j+1}` the part of `A Q_j` orthogonal to
//! every block so far (block classical Gram-Schmidt twice, then within the block column by
//! column); the Rayleigh-Ritz pairs of `H = Q^T (A Q)` (kept exactly, from the stored
//! products) with the true residual `|| (A Q) y - theta Q y ||`, accepted below
//! `tolerance * theta_max` (`theta_max` estimates the operator's norm).

use super::krylov::RealOperator;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::matmul::matmul;
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::{Accum, Mat, MatRef, Par, Side};

/// Vectors per block. Why 8: a block solve with the paper boom's factor costs about as much
/// as three single-vector solves (memory-bound), and 8 keeps the space's granularity fine
/// for 10-20 wanted pairs.
pub const BLOCK: usize = 8;

/// Residual `|| A x - theta x ||` at which a Ritz pair is accepted, relative to the largest
/// Ritz value (the operator's norm). Why 1e-10: the eigenvalue's error is about
/// `r^2 / gap`, below 1e-18 relative for the paper's modes; faer's Krylov-Schur accepts an
/// absolute residual of 1e-12 (`KRYLOV_TOLERANCE`), on the paper's boom about 4e-10 of the
/// largest value, so this is the stricter of the two.
pub const TOLERANCE: f64 = 1e-10;

/// A column whose norm falls below this fraction of its norm before orthogonalization is in
/// the span already (the Krylov space is invariant in that direction); it is replaced by a
/// fresh start vector.
const DEFLATION: f64 = 1e-10;

/// The wanted largest pairs, descending, and the operator applications spent.
pub struct LanczosPairs {
    /// Ritz values `theta`, descending.
    pub values: Vec<f64>,
    /// Ritz vectors (orthonormal), one column per value.
    pub vectors: Mat<f64>,
    /// Vectors the operator was applied to.
    pub applications: usize,
}

/// A deterministic start block: every component non-zero, the columns independent.
fn start_column(n: usize, j: usize) -> Vec<f64> {
    let f = 0.618 * (j as f64 + 1.0);
    (0..n)
        .map(|i| 1.0 + 0.5 * ((i as f64) * f + j as f64).sin())
        .collect()
}

/// Removes from `w`'s columns their components along `q`'s (classical Gram-Schmidt twice:
/// once is not enough in floating point).
fn project_out(q: MatRef<'_, f64>, mut w: faer::MatMut<'_, f64>, par: Par) {
    if q.ncols() == 0 {
        return;
    }
    for _ in 0..2 {
        let c = q.transpose() * w.rb();
        matmul(w.rb_mut(), Accum::Add, q, c.as_ref(), -1.0, par);
    }
}

/// Orthonormalizes the columns of `w` against `q` and among themselves; a column in the span
/// already is replaced by a fresh start column (`fresh` counts them), or zeroed when nothing
/// independent is left (the space is all of `R^n`).
fn orthonormalize(q: MatRef<'_, f64>, w: &mut Mat<f64>, fresh: &mut usize, par: Par) {
    let n = w.nrows();
    project_out(q, w.as_mut(), par);
    for j in 0..w.ncols() {
        for attempt in 0..4 {
            let before = w.col(j).norm_l2();
            if attempt > 0 {
                project_out(q, w.rb_mut().subcols_mut(j, 1), par);
            }
            let (done, mut col) = w.rb_mut().split_at_col_mut(j);
            project_out(done.rb(), col.rb_mut().subcols_mut(0, 1), par);
            let after = col.rb().col(0).norm_l2();
            if after > DEFLATION * before && after > 0.0 {
                let mut c = col.col_mut(0);
                c *= 1.0 / after;
                break;
            }
            *fresh += 1;
            let s = start_column(n, BLOCK + *fresh);
            for (i, v) in s.into_iter().enumerate() {
                w[(i, j)] = if attempt < 3 { v } else { 0.0 };
            }
        }
    }
}

/// The `wanted` largest eigenpairs of `op`, in a space of at most `max_dim` vectors; `None`
/// when they have not converged there (or the operator is smaller than a block). The
/// closure `checkpoint` runs between blocks (cancellation).
pub fn largest_pairs<O: RealOperator>(
    op: &O,
    wanted: usize,
    max_dim: usize,
    tolerance: f64,
    par: Par,
    checkpoint: &mut dyn FnMut() -> bool,
) -> Option<LanczosPairs> {
    let n = op.dim();
    let max_dim = max_dim.min(n);
    if wanted == 0 || max_dim < wanted + BLOCK || n < 2 * BLOCK {
        return None;
    }
    let mut q = Mat::<f64>::zeros(n, 0);
    let mut aq = Mat::<f64>::zeros(n, 0);
    let mut fresh = 0;
    let columns: Vec<Vec<f64>> = (0..BLOCK).map(|j| start_column(n, j)).collect();
    let mut block = Mat::<f64>::from_fn(n, BLOCK, |i, j| columns[j][i]);
    orthonormalize(q.as_ref(), &mut block, &mut fresh, par);
    let mut mem = MemBuffer::new(op.scratch(BLOCK));
    let mut applications = 0;
    while q.ncols() + BLOCK <= max_dim {
        if !checkpoint() {
            return None;
        }
        let mut product = Mat::<f64>::zeros(n, BLOCK);
        op.apply_block(
            product.as_mut(),
            block.as_ref(),
            par,
            MemStack::new(&mut mem),
        );
        applications += BLOCK;
        q = concat(&q, &block);
        aq = concat(&aq, &product);
        if q.ncols() >= wanted + BLOCK {
            if let Some(pairs) = ritz(&q, &aq, wanted, tolerance) {
                return Some(LanczosPairs {
                    applications,
                    ..pairs
                });
            }
        }
        let mut next = product;
        orthonormalize(q.as_ref(), &mut next, &mut fresh, par);
        block = next;
    }
    None
}

/// `[a, b]` side by side.
fn concat(a: &Mat<f64>, b: &Mat<f64>) -> Mat<f64> {
    Mat::<f64>::from_fn(a.nrows(), a.ncols() + b.ncols(), |i, j| {
        if j < a.ncols() {
            a[(i, j)]
        } else {
            b[(i, j - a.ncols())]
        }
    })
}

/// The Rayleigh-Ritz pairs of the space `q` (with `aq = A q`), if the `wanted` largest have
/// converged.
fn ritz(q: &Mat<f64>, aq: &Mat<f64>, wanted: usize, tolerance: f64) -> Option<LanczosPairs> {
    let m = q.ncols();
    let h = q.transpose() * aq;
    let h = Mat::<f64>::from_fn(m, m, |i, j| 0.5 * (h[(i, j)] + h[(j, i)]));
    let evd = h.self_adjoint_eigen(Side::Lower).ok()?;
    let s = evd.S().column_vector();
    let u = evd.U();
    // Ascending: the largest are the last.
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| s[b].total_cmp(&s[a]));
    let theta_max = s[order[0]].abs();
    if theta_max <= 0.0 {
        return None;
    }
    let keep = &order[..wanted];
    let y = Mat::<f64>::from_fn(m, wanted, |i, j| u[(i, keep[j])]);
    let x = q * &y;
    let ax = aq * &y;
    for (j, &k) in keep.iter().enumerate() {
        let r = (ax.col(j) - s[k] * x.col(j)).norm_l2();
        if r > tolerance * theta_max {
            return None;
        }
    }
    Some(LanczosPairs {
        values: keep.iter().map(|&k| s[k]).collect(),
        vectors: x,
        applications: 0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::dyn_stack::StackReq;
    use faer::MatMut;

    /// A diagonal operator with a spectrum falling off like an inverted beam's.
    struct Diagonal(Vec<f64>);

    impl RealOperator for Diagonal {
        fn dim(&self) -> usize {
            self.0.len()
        }
        fn scratch(&self, _ncols: usize) -> StackReq {
            StackReq::EMPTY
        }
        fn apply_block(
            &self,
            mut out: MatMut<'_, f64>,
            rhs: MatRef<'_, f64>,
            _par: Par,
            _stack: &mut MemStack,
        ) {
            for j in 0..rhs.ncols() {
                for i in 0..rhs.nrows() {
                    out[(i, j)] = self.0[i] * rhs[(i, j)];
                }
            }
        }
    }

    #[test]
    fn the_largest_pairs_of_a_known_spectrum_converge_in_a_small_space() {
        let n = 400;
        // theta_k = 1 / (k + 1)^4 in pairs (bending: omega_k ~ k^2; the two directions of a
        // symmetric section give double pairs).
        let mut d: Vec<f64> = (0..n).map(|k| 1.0 / ((k / 2 + 1) as f64).powi(4)).collect();
        d.reverse();
        let op = Diagonal(d.clone());
        let pairs = largest_pairs(&op, 10, 96, 1e-12, Par::Seq, &mut || true).expect("converged");
        let mut want = d.clone();
        want.sort_by(|a, b| b.total_cmp(a));
        for (k, v) in pairs.values.iter().enumerate() {
            assert!((v / want[k] - 1.0).abs() < 1e-10, "{k}: {v} vs {}", want[k]);
        }
        // Orthonormal and eigenvectors.
        let g = pairs.vectors.transpose() * &pairs.vectors;
        for i in 0..10 {
            for j in 0..10 {
                let e = if i == j { 1.0 } else { 0.0 };
                assert!((g[(i, j)] - e).abs() < 1e-10);
            }
        }
        assert!(pairs.applications < 64, "{}", pairs.applications);
    }

    #[test]
    fn a_space_too_small_gives_none_for_the_fallback() {
        let d: Vec<f64> = (0..200).map(|k| 1.0 / (1.0 + 1e-3 * k as f64)).collect();
        let op = Diagonal(d);
        assert!(largest_pairs(&op, 10, 24, 1e-12, Par::Seq, &mut || true).is_none());
    }

    #[test]
    fn a_cancelled_iteration_gives_none() {
        let d: Vec<f64> = (0..200).map(|k| 1.0 / (k as f64 + 1.0)).collect();
        let op = Diagonal(d);
        assert!(largest_pairs(&op, 4, 64, 1e-12, Par::Seq, &mut || false).is_none());
    }
}

//! Block Lanczos with full reorthogonalization for the largest eigenpairs of a symmetric
//! positive semi-definite operator (the inverted pencil `L^-1 P M P^T L^-T` of
//! [`super::pencil`]), sized to the pairs wanted.
//!
//! Why not faer's Krylov-Schur alone: it applies the operator to one vector at a time, and
//! every application is two triangular solves with the factor and a product with `M`,
//! bound by reading the factor from memory. Block Lanczos applies it to eight vectors at
//! once, reading the factor once per block: on the paper's boom (5,040 DOFs, 10 modes) the
//! same 64 applications took 78 ms in eight blocks against 145 ms one by one in faer's
//! Krylov-Schur when this was written, 65-72 ms with the
//! later bookkeeping (`examples/bench_static`, docs/performance.md). The inverted spectrum
//! `1 / omega^2` falls off quickly (bending `omega_k ~ k^2`), so the wanted pairs converge
//! in a space a few times their number without restarts. When the space reaches its cap
//! without every wanted pair converged, the caller falls back (`Err`, with the applications
//! spent): to the dense operator on small models, and above `pencil::DENSE_FALLBACK_DOFS` to
//! this iteration thick-restarted in the same space ([`restarted_largest_pairs`]), which
//! replaced faer's Krylov-Schur there.
//!
//! The method: `Q = [Q_0, Q_1, ...]` orthonormal, `Q_{j+1}` the part of `A Q_j` orthogonal to
//! every block so far (projected off the last two blocks first, then block classical
//! Gram-Schmidt twice against the whole space, repeated while a pass removes more than half of
//! a column, then within the block column by column: [`orthonormalize`]); the Rayleigh-Ritz
//! pairs of `H = Q^T (A Q)` (grown a block at a time from the stored products) with the true
//! residual `|| (A Q) y - theta Q y ||`, accepted below `tolerance * max(theta, FLOOR
//! theta_max)` for each wanted pair; the true residuals are formed only when the Krylov
//! relation's estimate of every one is within twice that ([`ritz`]).
//!
//! No Sturm count checks that no mode below the highest one found was missed (a second
//! factorization, 36 ms on the paper's boom, more than the iteration): like the
//! Krylov-Schur it replaces, the iteration relies on its start block having a component
//! along every wanted mode (every entry non-zero, eight independent columns, so a mode of
//! multiplicity up to eight is found whole).

use super::krylov::{start_entry, RealOperator};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::matmul::matmul;
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::{Accum, Mat, MatRef, Par, Side};

/// Vectors per block. Why 8 (measured, `examples/bench_static`, 10 modes of the paper's
/// boom, before the repeated projections of [`orthonormalize`]): blocks of 6 converged at 54
/// vectors in 60 ms, of 8 at 64 in 57 ms, of 12 at 84 in 68 ms, of 16 at 112 in 95 ms.
pub const BLOCK: usize = 8;

/// Residual `|| A x - theta x ||` at which a Ritz pair is accepted, relative to its own
/// value `theta`. Why 1e-10 (measured on the paper's boom): at 1e-8 the space stops at 56
/// vectors and the ninth and tenth modes' pencil residuals (`Modes::residuals`) are 1.1e-5
/// and 1.4e-5; at 1e-10 (64 vectors) they are 4.7e-8 and 6.6e-8, and no mode's residual
/// changes further at 1e-12 (72 vectors): the first two modes stay at 9e-6, the round-off
/// floor of `K phi` on this model, which faer's Krylov-Schur reaches too (9.3e-6).
pub const TOLERANCE: f64 = 1e-10;

/// The least value, as a fraction of the largest Ritz value, that [`TOLERANCE`] is taken
/// relative to: `|| A x - theta x || <= TOLERANCE * max(theta, FLOOR * theta_max)`. Why: a
/// residual cannot fall much below a few hundred roundings of the operator's norm
/// (`theta_max`), and a pair 1e-4 times smaller than the largest would ask for 1e-14 of it
/// (the paper's tenth mode is about 3e-4 of its first). At 1e-3 the floor is 1e-13 of the
/// operator's norm.
pub const FLOOR: f64 = 1e-3;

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

/// Removes from `w`'s columns their components along `q`'s (classical Gram-Schmidt twice:
/// once is not enough in floating point). The products at the caller's parallelism (faer's
/// `*` operator would take the global one).
fn project_out(q: MatRef<'_, f64>, mut w: faer::MatMut<'_, f64>, par: Par) {
    if q.ncols() == 0 {
        return;
    }
    let mut c = Mat::<f64>::zeros(q.ncols(), w.ncols());
    for _ in 0..2 {
        matmul(c.as_mut(), Accum::Replace, q.transpose(), w.rb(), 1.0, par);
        matmul(w.rb_mut(), Accum::Add, q, c.as_ref(), -1.0, par);
    }
}

/// Column norms.
fn norms(w: &Mat<f64>) -> Vec<f64> {
    (0..w.ncols()).map(|j| w.col(j).norm_l2()).collect()
}

/// The first stage of [`orthonormalize`]: `w`'s columns projected out of the space `q`, the
/// whole block at once (matrix products), again while a pass removes more than half of a
/// column's norm. `recent` columns at the end of `q` (the last two blocks, along which the
/// three-term recurrence puts nearly all of a new block `A Q_j`) are removed first, by a
/// cheap product: the passes against the whole space then see only the new direction and
/// the rounding, and one suffices where two were needed (the first removing all but 1e-9 of
/// the block on the paper's boom, which asks for another).
fn project_out_of_space(q: MatRef<'_, f64>, recent: usize, w: &mut Mat<f64>, par: Par) {
    let recent = recent.min(q.ncols());
    project_out(q.subcols(q.ncols() - recent, recent), w.as_mut(), par);
    let mut before = norms(w);
    for _ in 0..PASSES {
        project_out(q, w.as_mut(), par);
        let after = norms(w);
        let again = after.iter().zip(&before).any(|(a, b)| *a < 0.5 * b);
        before = after;
        if !again {
            break;
        }
    }
}

/// Orthonormalizes the columns of `w` against `q` and among themselves; a column in the span
/// already is replaced by a fresh start column (`fresh` counts them), or zeroed when nothing
/// independent is left (the space is all of `R^n`). The columns must already be projected
/// out of `q` ([`project_out_of_space`]; nothing to do for the start block, `q` empty).
///
/// Each column is projected again while a pass removes more than half of its norm
/// (Kahan-Parlett's "twice is enough" taken literally fails here): the inverted pencil's
/// spectrum falls off so fast that a new block can be 1e-9 of its norm outside the space,
/// and one double pass then leaves rounding of the removed part, `1e-16 / 1e-9` of the
/// normalized column, along the space; on a beam-like test spectrum that grew to a complete
/// loss of orthogonality within four blocks (`linalg/pencil.rs`'s tests).
fn orthonormalize(q: MatRef<'_, f64>, w: &mut Mat<f64>, fresh: &mut usize, par: Par) {
    let n = w.nrows();
    // Within the block, column by column; back against the space only when a column loses
    // more than half of its norm to the block's earlier columns.
    for j in 0..w.ncols() {
        for attempt in 0..4 {
            let original = w.col(j).norm_l2();
            let mut after = original;
            for pass in 0..PASSES {
                let before = after;
                if pass > 0 || attempt > 0 {
                    project_out(q, w.rb_mut().subcols_mut(j, 1), par);
                }
                let (done, mut col) = w.rb_mut().split_at_col_mut(j);
                project_out(done.rb(), col.rb_mut().subcols_mut(0, 1), par);
                after = col.rb().col(0).norm_l2();
                if after > 0.5 * before {
                    break;
                }
            }
            if after > DEFLATION * original && after > 0.0 {
                let mut c = w.col_mut(j);
                c *= 1.0 / after;
                break;
            }
            *fresh += 1;
            for i in 0..n {
                w[(i, j)] = if attempt < 3 {
                    start_entry(i, BLOCK + *fresh)
                } else {
                    0.0
                };
            }
        }
    }
}

/// Projection passes per column at most in [`orthonormalize`].
const PASSES: usize = 4;

/// The `wanted` largest eigenpairs of `op`, in a space of at most `max_dim` vectors; when
/// they have not converged there (or the operator is smaller than two blocks, or
/// `checkpoint`, run between blocks, says stop), `Err` with the applications spent.
pub fn largest_pairs<O: RealOperator>(
    op: &O,
    wanted: usize,
    max_dim: usize,
    tolerance: f64,
    par: Par,
    checkpoint: &mut dyn FnMut() -> bool,
) -> Result<LanczosPairs, usize> {
    restarted_largest_pairs(op, wanted, max_dim, 0, tolerance, par, checkpoint)
}

/// [`largest_pairs`] restarted up to `restarts` times when the space is full: the thick
/// restart (Wu and Simon's, by blocks) keeps the largest `wanted + spares` Ritz vectors `X`
/// with `A X` (from the stored products, no application), `X^T A X` their Ritz values, and
/// goes on from the residual block `(I - Q Q^T) A Q_last`, along which every kept pair's
/// residual lies; the Krylov relation `A Q = Q H + N E_last^T` of the residual estimate in
/// [`ritz`] holds again from the first new block on. Its memory is the same space of
/// `max_dim` vectors; its work at most `restarts + 1` spaces, and `checkpoint` is polled
/// between blocks: bounded and cancellable (the fallback above
/// `pencil::DENSE_FALLBACK_DOFS`, where faer's Krylov-Schur could loop for ever in its
/// re-orthogonalization).
pub fn restarted_largest_pairs<O: RealOperator>(
    op: &O,
    wanted: usize,
    max_dim: usize,
    restarts: usize,
    tolerance: f64,
    par: Par,
    checkpoint: &mut dyn FnMut() -> bool,
) -> Result<LanczosPairs, usize> {
    let n = op.dim();
    let max_dim = max_dim.min(n);
    if wanted == 0 || max_dim < wanted + BLOCK || n < 2 * BLOCK {
        return Err(0);
    }
    // The space and its image, filled block by block: `q[:, ..dim]` and `aq[:, ..dim]`.
    let mut q = Mat::<f64>::zeros(n, max_dim);
    let mut aq = Mat::<f64>::zeros(n, max_dim);
    let mut fresh = 0;
    let mut block = Mat::<f64>::from_fn(n, BLOCK, start_entry);
    orthonormalize(q.as_ref().subcols(0, 0), &mut block, &mut fresh, par);
    let mut mem = MemBuffer::new(op.scratch(BLOCK));
    let mut h = Mat::<f64>::zeros(max_dim, max_dim);
    let mut dim = 0;
    // Vectors the operator was applied to, over every restart.
    let mut applied = 0;
    let mut restarts_left = restarts;
    // The Ritz vectors a restart keeps: the wanted and as many spares (at least a block),
    // leaving room for two blocks.
    let kept = (2 * wanted)
        .max(wanted + BLOCK)
        .min(max_dim.saturating_sub(2 * BLOCK));
    while dim + BLOCK <= max_dim {
        if !checkpoint() {
            return Err(applied);
        }
        q.as_mut().subcols_mut(dim, BLOCK).copy_from(&block);
        op.apply_block(
            aq.as_mut().subcols_mut(dim, BLOCK),
            block.as_ref(),
            par,
            MemStack::new(&mut mem),
        );
        extend_projection(&mut h, q.as_ref(), aq.as_ref(), dim, BLOCK, par);
        dim += BLOCK;
        applied += BLOCK;
        let room = dim + BLOCK <= max_dim;
        let check = dim >= wanted + BLOCK;
        if !room && !check {
            break;
        }
        // The next block's start, `(I - Q Q^T) A Q_last`: also what the Ritz pairs'
        // residuals are made of (below).
        let mut next = aq.as_ref().subcols(dim - BLOCK, BLOCK).to_owned();
        project_out_of_space(q.as_ref().subcols(0, dim), 2 * BLOCK, &mut next, par);
        if check {
            let (qs, aqs) = (q.as_ref().subcols(0, dim), aq.as_ref().subcols(0, dim));
            let h = h.as_ref().submatrix(0, 0, dim, dim);
            if let Some((values, vectors)) = ritz(qs, aqs, h, next.as_ref(), wanted, tolerance, par)
            {
                return Ok(LanczosPairs {
                    values,
                    vectors,
                    applications: applied,
                });
            }
        }
        if !room {
            if restarts_left == 0 || kept < wanted {
                break;
            }
            restarts_left -= 1;
            dim = thick_restart(&mut q, &mut aq, &mut h, dim, kept, par);
        }
        orthonormalize(q.as_ref().subcols(0, dim), &mut next, &mut fresh, par);
        block = next;
    }
    Err(applied)
}

/// Replaces the space `q[:, ..dim]` (with `aq = A q`, `h = q^T A q`) by its `kept` largest
/// Ritz vectors `X = Q Y`, `A X = (A Q) Y` and `X^T A X = Y^T H Y`; returns the new size.
fn thick_restart(
    q: &mut Mat<f64>,
    aq: &mut Mat<f64>,
    h: &mut Mat<f64>,
    dim: usize,
    kept: usize,
    par: Par,
) -> usize {
    let hd = h.as_ref().submatrix(0, 0, dim, dim).to_owned();
    let Ok(evd) = hd.self_adjoint_eigen(Side::Lower) else {
        // No decomposition of a small symmetric matrix: go on in a fresh space of the same
        // start (the caller's cap on restarts bounds it).
        return 0;
    };
    let s = evd.S().column_vector();
    let mut order: Vec<usize> = (0..dim).collect();
    order.sort_by(|&a, &b| s[b].total_cmp(&s[a]));
    let y = Mat::<f64>::from_fn(dim, kept, |i, j| evd.U()[(i, order[j])]);
    let n = q.nrows();
    let mut x = Mat::<f64>::zeros(n, kept);
    matmul(
        x.as_mut(),
        Accum::Replace,
        q.as_ref().subcols(0, dim),
        y.as_ref(),
        1.0,
        par,
    );
    let mut ax = Mat::<f64>::zeros(n, kept);
    matmul(
        ax.as_mut(),
        Accum::Replace,
        aq.as_ref().subcols(0, dim),
        y.as_ref(),
        1.0,
        par,
    );
    let mut hy = Mat::<f64>::zeros(dim, kept);
    matmul(
        hy.as_mut(),
        Accum::Replace,
        hd.as_ref(),
        y.as_ref(),
        1.0,
        par,
    );
    let mut yhy = Mat::<f64>::zeros(kept, kept);
    matmul(
        yhy.as_mut(),
        Accum::Replace,
        y.as_ref().transpose(),
        hy.as_ref(),
        1.0,
        par,
    );
    q.as_mut().subcols_mut(0, kept).copy_from(&x);
    aq.as_mut().subcols_mut(0, kept).copy_from(&ax);
    for i in 0..kept {
        for j in 0..kept {
            h[(i, j)] = 0.5 * (yhy[(i, j)] + yhy[(j, i)]);
        }
    }
    kept
}

/// Grows `h = Q^T (A Q)` by the block of `width` columns at `start`: its rows and columns
/// against every vector so far, `O(n dim width)` instead of the `O(n dim^2)` of forming it
/// anew at each convergence check. From the column block `Q^T (A Q_new)` alone, mirrored,
/// its square diagonal block symmetrized: `A` is symmetric, and the row block
/// `Q_new^T (A Q)` that was averaged with it cost a second product as large, for a difference
/// at the rounding of the products.
fn extend_projection(
    h: &mut Mat<f64>,
    q: MatRef<'_, f64>,
    aq: MatRef<'_, f64>,
    start: usize,
    width: usize,
    par: Par,
) {
    let end = start + width;
    let mut col = Mat::<f64>::zeros(end, width);
    matmul(
        col.as_mut(),
        Accum::Replace,
        q.subcols(0, end).transpose(),
        aq.subcols(start, width),
        1.0,
        par,
    );
    for c in 0..width {
        for i in 0..end {
            let v = if i >= start {
                0.5 * (col[(i, c)] + col[(start + c, i - start)])
            } else {
                col[(i, c)]
            };
            h[(i, start + c)] = v;
            h[(start + c, i)] = v;
        }
    }
}

/// The Rayleigh-Ritz pairs of the space `q` (with `aq = A q`) if the `wanted` largest have
/// converged: each pair's residual `|| A x - theta x ||` at most
/// `tolerance * max(theta, FLOOR * theta_max)`.
///
/// Why relative to each pair's own value, not to the largest: the pencil's residual
/// `K phi - omega^2 M phi` of the mode `phi = P^T L^-T x` is `L r / theta`, amplified by the
/// factor's norm, so a residual small against the largest `theta` only is not small for the
/// higher modes (measured on branch `lanczos`: `1e-10 theta_max` left the tenth mode of a
/// 540-DOF boom at a pencil residual of 1.01e-6, which `tests/validation_tape.rs` bounds by
/// 1e-6).
///
/// The residuals are first estimated from the Krylov relation: with `H y = theta y`,
/// `A Q y - theta Q y = (I - Q Q^T) A Q y = N y_last`, `N = (I - Q Q^T) A Q_last` the next
/// block before its normalization (`next`) and `y_last` the Ritz vector's last block, an
/// `n x block` product instead of forming `Q Y` and `(A Q) Y`. Only when every estimate is
/// within twice the tolerance are the true residuals formed and judged (the estimate differs
/// from them by the rounding of the projections, about `1e-16 theta_max` against a tolerance of
/// at least `1e-13 theta_max`): the estimate decides nothing alone.
fn ritz(
    q: MatRef<'_, f64>,
    aq: MatRef<'_, f64>,
    h: MatRef<'_, f64>,
    next: MatRef<'_, f64>,
    wanted: usize,
    tolerance: f64,
    par: Par,
) -> Option<(Vec<f64>, Mat<f64>)> {
    let m = q.ncols();
    let evd = h.self_adjoint_eigen(Side::Lower).ok()?;
    let s = evd.S().column_vector();
    let u = evd.U();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| s[b].total_cmp(&s[a]));
    let keep = &order[..wanted];
    if keep.iter().any(|&k| s[k] <= 0.0) {
        return None;
    }
    let floor = FLOOR * s[keep[0]];
    let y = Mat::<f64>::from_fn(m, wanted, |i, j| u[(i, keep[j])]);
    let b = next.ncols();
    let mut estimate = Mat::<f64>::zeros(q.nrows(), wanted);
    matmul(
        estimate.as_mut(),
        Accum::Replace,
        next,
        y.as_ref().subrows(m - b, b),
        1.0,
        par,
    );
    for (j, &k) in keep.iter().enumerate() {
        if estimate.col(j).norm_l2() > 2.0 * tolerance * s[k].max(floor) {
            return None;
        }
    }
    let mut x = Mat::<f64>::zeros(q.nrows(), wanted);
    matmul(x.as_mut(), Accum::Replace, q, y.as_ref(), 1.0, par);
    let mut ax = Mat::<f64>::zeros(q.nrows(), wanted);
    matmul(ax.as_mut(), Accum::Replace, aq, y.as_ref(), 1.0, par);
    for (j, &k) in keep.iter().enumerate() {
        let r = (ax.col(j) - s[k] * x.col(j)).norm_l2();
        if r > tolerance * s[k].max(floor) {
            return None;
        }
    }
    Some((keep.iter().map(|&k| s[k]).collect(), x))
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
        let pairs = largest_pairs(&op, 10, 96, TOLERANCE, Par::Seq, &mut || true)
            .unwrap_or_else(|spent| panic!("not converged in {spent}"));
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
        assert_eq!(
            largest_pairs(&op, 10, 24, 1e-12, Par::Seq, &mut || true).err(),
            Some(24)
        );
    }

    /// A slowly falling spectrum (`theta_k = 1 / (k + 1)`): 4 pairs do not converge in one
    /// space of 40 vectors, they do with thick restarts in the same space, and a spectrum
    /// too clustered to converge ends after the restarts asked for, no later.
    #[test]
    fn thick_restarts_converge_in_the_same_space_and_end_when_spent() {
        let d: Vec<f64> = (0..400).map(|k| 1.0 / (k as f64 + 1.0)).collect();
        let op = Diagonal(d);
        assert!(largest_pairs(&op, 4, 40, TOLERANCE, Par::Seq, &mut || true).is_err());
        let pairs = restarted_largest_pairs(&op, 4, 40, 200, TOLERANCE, Par::Seq, &mut || true)
            .unwrap_or_else(|spent| panic!("not converged in {spent}"));
        for (k, v) in pairs.values.iter().enumerate() {
            let want = 1.0 / (k as f64 + 1.0);
            assert!((v / want - 1.0).abs() < 1e-10, "{k}: {v} vs {want}");
        }
        assert!(pairs.applications > 40, "{}", pairs.applications);
        let g = pairs.vectors.transpose() * &pairs.vectors;
        for i in 0..4 {
            for j in 0..4 {
                let e = if i == j { 1.0 } else { 0.0 };
                assert!((g[(i, j)] - e).abs() < 1e-10);
            }
        }
        let cluster: Vec<f64> = (0..400).map(|k| 1.0 / (1.0 + 1e-6 * k as f64)).collect();
        let op = Diagonal(cluster);
        let spent = restarted_largest_pairs(&op, 4, 40, 5, TOLERANCE, Par::Seq, &mut || true)
            .err()
            .expect("too clustered to converge");
        assert!(spent <= 6 * 40, "{spent}");
        let mut polls = 0;
        let stopped = restarted_largest_pairs(&op, 4, 40, 1000, TOLERANCE, Par::Seq, &mut || {
            polls += 1;
            polls < 20
        });
        assert_eq!(stopped.err(), Some(19 * BLOCK), "stopped at the 20th poll");
    }

    #[test]
    fn a_cancelled_iteration_gives_none() {
        let d: Vec<f64> = (0..200).map(|k| 1.0 / (k as f64 + 1.0)).collect();
        let op = Diagonal(d);
        assert_eq!(
            largest_pairs(&op, 4, 64, 1e-12, Par::Seq, &mut || false).err(),
            Some(0)
        );
    }
}

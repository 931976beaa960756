//! The one Krylov-Schur setup of the solver (faer's `matrix_free::eigen`): start vector,
//! convergence tolerance and subspace sizes, shared by the symmetric pencil and the
//! full-order gyroscopic reference.

use faer::dyn_stack::{MemStack, StackReq};
use faer::matrix_free::eigen::PartialEigenParams;
use faer::matrix_free::LinOp;
use faer::{Col, MatMut, MatRef, Par};
use std::sync::atomic::Ordering;

/// Relative residual at which faer's Krylov-Schur accepts a Ritz pair.
pub const KRYLOV_TOLERANCE: f64 = 1e-12;

/// Restarts before the iteration gives up and reports the pairs converged so far.
pub const MAX_RESTARTS: usize = 300;

/// A deterministic start vector with every component non-zero (so no eigenvector is
/// orthogonal to it by symmetry), reproducible from run to run: column 0 of
/// [`start_entry`].
pub fn start_vector(n: usize) -> Col<f64> {
    Col::<f64>::from_fn(n, |i| start_entry(i, 0))
}

/// Entry `(i, j)` of the deterministic start block `1 + 0.5 sin(0.618 (j + 1) i + j)`: every
/// component non-zero, the columns independent (the block Lanczos' start, `super::lanczos`).
pub fn start_entry(i: usize, j: usize) -> f64 {
    let f = 0.618 * (j as f64 + 1.0);
    1.0 + 0.5 * ((i as f64) * f + j as f64).sin()
}

/// Subspace sizes for `nev` wanted pairs of an operator of order `n`: the search space grows
/// from `2 nev` to `3 nev` vectors between restarts (faer raises them to at least 32 and 64).
/// Faer checks convergence only when the space is full, so the top size is the least number
/// of operator applications: at `4 nev` the reduced basis' 14 modes per anchor (`nev` = 21)
/// cost 84 applications, at `3 nev` faer's floor of 64 with the same pairs (the undamped
/// modes of the paper study's 12 analyses: 3.05 s against 2.39 s, `examples/study_stages`).
pub fn params(nev: usize, n: usize) -> PartialEigenParams {
    PartialEigenParams {
        min_dim: (2 * nev).min(n),
        max_dim: (3 * nev).min(n),
        max_restarts: MAX_RESTARTS,
        ..Default::default()
    }
}

/// A real square operator `out = A rhs` applied to blocks of vectors; [`KrylovOp`] adapts it
/// to faer's `LinOp` (real operators: the conjugate is the operator itself).
pub trait RealOperator: Sync {
    /// Order of the operator.
    fn dim(&self) -> usize;
    /// Scratch space of one application to `ncols` vectors.
    fn scratch(&self, _ncols: usize) -> StackReq {
        StackReq::EMPTY
    }
    /// `out = A rhs`.
    fn apply_block(
        &self,
        out: MatMut<'_, f64>,
        rhs: MatRef<'_, f64>,
        par: Par,
        stack: &mut MemStack,
    );
}

/// The `LinOp` of a [`RealOperator`].
pub struct KrylovOp<O> {
    /// The operator.
    pub op: O,
    /// An application gave a vector that is not finite, or zero (see `apply`).
    degenerate: std::sync::atomic::AtomicBool,
}

impl<O: RealOperator> KrylovOp<O> {
    /// Wraps an operator.
    pub fn new(op: O) -> Self {
        KrylovOp {
            op,
            degenerate: std::sync::atomic::AtomicBool::new(false),
        }
    }

    /// Whether an application gave a vector that is not finite, or zero: the iteration's
    /// answer is then meaningless (its caller reports [`super::error::EigenError::Degenerate`]).
    pub fn degenerate(&self) -> bool {
        self.degenerate.load(Ordering::Relaxed)
    }
}

impl<O> std::fmt::Debug for KrylovOp<O> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "KrylovOp({})", std::any::type_name::<O>())
    }
}

impl<O: RealOperator> LinOp<f64> for KrylovOp<O> {
    fn apply_scratch(&self, rhs_ncols: usize, _par: Par) -> StackReq {
        self.op.scratch(rhs_ncols)
    }
    fn nrows(&self) -> usize {
        self.op.dim()
    }
    fn ncols(&self) -> usize {
        self.op.dim()
    }
    fn apply(&self, out: MatMut<'_, f64>, rhs: MatRef<'_, f64>, par: Par, stack: &mut MemStack) {
        // Once cancelled, the operator is the identity: its Krylov space is invariant after
        // one step, so the running Krylov-Schur ends at once (a zero operator made it run
        // all its restarts: measured 10 s and more) and its caller returns `Interrupted` at
        // the next checkpoint.
        if crate::solver::cancel::requested() {
            let mut out = out;
            out.copy_from(rhs);
            return;
        }
        let mut out = out;
        self.op.apply_block(out.as_mut(), rhs, par, stack);
        // faer's re-orthogonalization loops until each coefficient is below a multiple of the
        // new vector's norm: a NaN, or a zero vector (norm 0, coefficient 0), never is, and the
        // iteration never returns nor polls a cancel (found by tests/validation_request_ranges.rs:
        // a valid request whose shifted stiffness is numerically singular at a divergence
        // bracket hung its worker for ever). Such a vector is replaced by a fixed, well-spread
        // one, which the iteration orthogonalizes at once, and the answer is refused.
        for j in 0..out.ncols() {
            let col = out.as_ref().col(j);
            let bad = col.iter().any(|v| !v.is_finite()) || col.iter().all(|v| *v == 0.0);
            if bad {
                self.degenerate.store(true, Ordering::Relaxed);
                let n = out.nrows().max(1) as f64;
                for i in 0..out.nrows() {
                    // A deterministic vector with no structure of the model's.
                    out[(i, j)] =
                        ((i as f64 + 1.0) * 0.618_033_988_749_895).fract() - 0.5 + 1.0 / n;
                }
            }
        }
    }
    fn conj_apply(
        &self,
        out: MatMut<'_, f64>,
        rhs: MatRef<'_, f64>,
        par: Par,
        stack: &mut MemStack,
    ) {
        self.apply(out, rhs, par, stack)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::dyn_stack::MemBuffer;
    use faer::matrix_free::eigen::{
        partial_self_adjoint_eigen, partial_self_adjoint_eigen_scratch,
    };
    use faer::Mat;

    /// An operator whose every output is NaN.
    struct Poisoned(usize);

    impl RealOperator for Poisoned {
        fn dim(&self) -> usize {
            self.0
        }
        fn apply_block(
            &self,
            mut out: MatMut<'_, f64>,
            _rhs: MatRef<'_, f64>,
            _par: Par,
            _stack: &mut MemStack,
        ) {
            out.fill(f64::NAN);
        }
    }

    /// A NaN output would keep faer's re-orthogonalization looping for ever (read from its
    /// source, `operator/self_adjoint_eigen/mod.rs`: no coefficient
    /// is ever below a multiple of a NaN norm); replaced, the iteration returns within its
    /// restarts and the operator says it was degenerate.
    #[test]
    fn a_non_finite_operator_ends_the_iteration_and_is_flagged() {
        let n = 300;
        let op = KrylovOp::new(Poisoned(n));
        let nev = 8;
        let params = params(nev, n);
        let mut vectors = Mat::<f64>::zeros(n, nev);
        let mut values = vec![0.0; nev];
        let mut mem = MemBuffer::new(partial_self_adjoint_eigen_scratch(
            &op,
            nev,
            Par::Seq,
            params,
        ));
        partial_self_adjoint_eigen(
            vectors.as_mut(),
            &mut values,
            &op,
            start_vector(n).as_ref(),
            KRYLOV_TOLERANCE,
            Par::Seq,
            MemStack::new(&mut mem),
            params,
        );
        assert!(op.degenerate());
    }
}

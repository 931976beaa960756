//! Lowest modes of the symmetric pencil `K phi = w^2 M phi` (docs/theory.md section 6).
//!
//! Why inverted: the stiffest modes of a CUF model are 1e14-1e15 times stiffer than the first,
//! so a direct solve of `K phi = w^2 M phi` (dense or iterative) resolves the low modes only to
//! a few digits. We solve the *inverted* pencil instead: with `K - sigma M = P^T L L^T P`,
//! the operator `L^-1 P M P^T L^-T` is symmetric, its largest eigenvalues
//! `theta = 1 / (w^2 - sigma)` are the lowest modes and are well separated.
//!
//! * Production path: the sparse supernodal Cholesky of [`super::cholesky`] (natural banded
//!   order) and the block Lanczos of [`super::lanczos`] on that operator; when the block space
//!   reaches its cap, the operator decomposed whole up to [`DENSE_FALLBACK_DOFS`] and the same
//!   block Lanczos thick-restarted above (bounded, cancellable: faer's Krylov-Schur, the
//!   fallback before, could loop for ever).
//! * Reference path (small models only, `n <= dense_limit`): the same inverted pencil formed
//!   densely and solved by a dense symmetric eigen-decomposition. Never used above the limit.

use super::cholesky::SparseCholesky;
use super::congruence::{congruence, symmetric_part};
pub use super::error::EigenError;
use super::krylov::RealOperator;
use super::lanczos;
use super::sparse::{
    column, combine, component_diagonal_times, dot, symmetric_times, Csc, ROW_MAJOR_MIN_COLUMNS,
};
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::triangular_solve::solve_upper_triangular_in_place;
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::{Mat, MatMut, MatRef, Par, Side};

/// Models up to this many DOFs use the dense reference path by default: below it the dense
/// solve is as fast as the sparse one and exact to round-off.
pub const DEFAULT_DENSE_LIMIT: usize = 400;

/// Which algorithm produced the modes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EigenMethod {
    /// Sparse Cholesky + restarted Lanczos on the inverted pencil.
    SparseShiftInvertLanczos,
    /// Dense inverted pencil (small models, and the verification reference).
    DenseInvertedPencil,
}

impl EigenMethod {
    /// A human-readable name for results and notes.
    pub fn name(self) -> &'static str {
        match self {
            EigenMethod::SparseShiftInvertLanczos => {
                "sparse shift-invert block Lanczos (thick-restarted fallback)"
            }
            EigenMethod::DenseInvertedPencil => "dense inverted pencil",
        }
    }
}

/// What to solve for and how.
#[derive(Clone, Copy, Debug)]
pub struct EigenOptions {
    /// Number of lowest modes wanted.
    pub modes: usize,
    /// Shift `sigma` [rad^2/s^2]: modes are sought above it; `K - sigma M` must be positive
    /// definite.
    pub shift: f64,
    /// Models up to this many DOFs use the dense reference path.
    pub dense_limit: usize,
    /// Force a method (tests, benchmarks); `None` chooses by size.
    pub force: Option<EigenMethod>,
    /// Parallelism of the linear algebra.
    pub par: Par,
}

impl Default for EigenOptions {
    fn default() -> Self {
        EigenOptions {
            modes: 10,
            shift: 0.0,
            dense_limit: DEFAULT_DENSE_LIMIT,
            force: None,
            par: Par::Seq,
        }
    }
}

impl EigenOptions {
    /// The method used for a problem of `n` DOFs: the forced one, else dense up to
    /// `dense_limit` and sparse above.
    pub fn method_for(&self, n: usize) -> EigenMethod {
        self.force.unwrap_or(if n <= self.dense_limit {
            EigenMethod::DenseInvertedPencil
        } else {
            EigenMethod::SparseShiftInvertLanczos
        })
    }

    /// The same options for another number of modes.
    pub fn with_modes(&self, modes: usize) -> EigenOptions {
        EigenOptions { modes, ..*self }
    }
}

/// Lowest modes, ascending; vectors mass-normalized (`phi^T M phi = 1`).
#[derive(Clone, Debug)]
pub struct Modes {
    /// `w^2` [rad^2/s^2].
    pub omega2: Vec<f64>,
    /// One column per mode.
    pub vectors: Mat<f64>,
    /// `|K phi - w^2 M phi| / (|K phi| + |w^2| |M phi|)` per mode.
    pub residuals: Vec<f64>,
    /// The algorithm used.
    pub method: EigenMethod,
    /// Time in the factorization [s].
    pub factor_seconds: f64,
    /// Time in the iterations [s].
    pub iterate_seconds: f64,
    /// Applications of the inverted operator (0 for the dense path).
    pub operator_applications: usize,
}

/// A pencil's mass matrix `M` (symmetric, stored whole), with its scalar matrix `S` when it
/// couples only equal components of the DOFs (`M[3p + a, 3q + b] = delta_ab S[p, q]`, the
/// beam's consistent mass), whose products then read `S` ([`component_diagonal_times`]):
/// the same products bit for bit, a third of the memory read.
#[derive(Clone, Copy, Debug)]
pub struct Mass<'a> {
    whole: &'a Csc,
    scalar: Option<&'a Csc>,
}

impl<'a> Mass<'a> {
    /// `whole` with its scalar matrix `scalar`, which the caller knows it to be made of.
    pub fn component_diagonal(whole: &'a Csc, scalar: &'a Csc) -> Self {
        debug_assert_eq!(3 * scalar.nrows(), whole.nrows());
        Mass {
            whole,
            scalar: Some(scalar),
        }
    }

    /// `M B`: from the scalar matrix where that is [`symmetric_times`]' product bit for bit
    /// (its row-major gather, from [`ROW_MAJOR_MIN_COLUMNS`] columns on).
    pub(crate) fn times(&self, b: MatRef<'_, f64>) -> Mat<f64> {
        match self.scalar {
            Some(scalar) if b.ncols() >= ROW_MAJOR_MIN_COLUMNS => {
                component_diagonal_times(scalar, b)
            }
            _ => symmetric_times(self.whole, b, Par::Seq),
        }
    }
}

impl<'a> From<&'a Csc> for Mass<'a> {
    fn from(whole: &'a Csc) -> Self {
        Mass {
            whole,
            scalar: None,
        }
    }
}

/// The lowest `opts.modes` modes of `K phi = w^2 M phi` above the shift.
pub fn lowest_modes<'a>(
    k: &Csc,
    m: impl Into<Mass<'a>>,
    opts: &EigenOptions,
) -> Result<Modes, EigenError> {
    let m = m.into();
    let n = k.nrows();
    let wanted = opts.modes.min(n);
    // Every mode of a small model: the dense path whatever was chosen. The sparse path's
    // inverted operator `1 / (w^2 - sigma)` rounds the top of a stiff spectrum to zero and
    // loses a pair (found by tests/validation_request_ranges.rs: 53 of 54 modes with
    // Poisson's ratio -0.999; a reduced basis asks its anchor for `modes + 4`, which can be
    // the whole space).
    let method = if wanted == n && n <= DENSE_OPERATOR_DOFS {
        EigenMethod::DenseInvertedPencil
    } else {
        opts.method_for(n)
    };
    let (mut modes, mass_vectors) = match method {
        EigenMethod::DenseInvertedPencil => dense_inverted_pencil(k, m, wanted, opts.shift)?,
        EigenMethod::SparseShiftInvertLanczos => sparse_shift_invert(k, m, wanted, opts)?,
    };
    modes.residuals = residuals_with(k, &mass_vectors, &modes.omega2, modes.vectors.as_ref());
    Ok(modes)
}

/// `K - sigma M` on the pattern of K.
fn shifted(k: &Csc, m: &Csc, shift: f64) -> Result<Csc, EigenError> {
    Ok(combine(k, &[(-shift, m)])?)
}

/// The modes, and `M` times their vectors (for the residuals).
type ModesAndMass = (Modes, Mat<f64>);

fn dense_inverted_pencil(
    k: &Csc,
    m: Mass<'_>,
    wanted: usize,
    shift: f64,
) -> Result<ModesAndMass, EigenError> {
    let t0 = std::time::Instant::now();
    let n = k.nrows();
    let a = shifted(k, m.whole, shift)?.to_dense();
    let llt = a
        .llt(Side::Lower)
        .map_err(|_| EigenError::NotPositiveDefinite { shift })?;
    let l = llt.L().to_owned();
    let c = congruence(l.as_ref(), m.whole.to_dense().as_ref(), Par::Seq);
    let factor_seconds = t0.elapsed().as_secs_f64();
    let t1 = std::time::Instant::now();
    let evd = c
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| EigenError::Dense)?;
    let s = evd.S().column_vector();
    // Largest theta first.
    let order: Vec<usize> = (0..n).rev().take(wanted).collect();
    let omega2 = order.iter().map(|&idx| shift + 1.0 / s[idx]).collect();
    let mut vectors = Mat::<f64>::from_fn(n, wanted, |r, col| evd.U()[(r, order[col])]);
    solve_upper_triangular_in_place(l.transpose(), vectors.as_mut(), Par::Seq);
    let mass_vectors = mass_normalize(m, vectors.as_mut());
    let modes = Modes {
        omega2,
        vectors,
        residuals: vec![],
        method: EigenMethod::DenseInvertedPencil,
        factor_seconds,
        iterate_seconds: t1.elapsed().as_secs_f64(),
        operator_applications: 0,
    };
    Ok((modes, mass_vectors))
}

/// The symmetric operator `L^-1 P M P^T L^-T`.
struct InvertedPencil<'a> {
    chol: &'a SparseCholesky,
    m: Mass<'a>,
}

impl RealOperator for InvertedPencil<'_> {
    fn dim(&self) -> usize {
        self.chol.dim()
    }
    fn scratch(&self, ncols: usize) -> StackReq {
        self.chol.scratch(ncols)
    }
    fn apply_block(
        &self,
        out: MatMut<'_, f64>,
        rhs: MatRef<'_, f64>,
        par: Par,
        stack: &mut MemStack,
    ) {
        // In `out` throughout: the permutations' copies, two more copies and three
        // allocations per block were 0.7 ms of its 3.4 (the paper's boom, eight vectors).
        let mut out = out;
        out.copy_from(rhs);
        self.chol.lt_solve(out.rb_mut(), par, stack);
        let mx = if self.chol.is_permuted() {
            let x = self.chol.unpermute(&out.to_owned());
            self.chol.permute(&self.m.times(x.as_ref()))
        } else {
            self.m.times(out.rb())
        };
        out.copy_from(&mx);
        self.chol.l_solve(out.rb_mut(), par, stack);
    }
}

fn sparse_shift_invert(
    k: &Csc,
    m: Mass<'_>,
    wanted: usize,
    opts: &EigenOptions,
) -> Result<ModesAndMass, EigenError> {
    let t0 = std::time::Instant::now();
    // Unshifted, `K` itself is factored (a copy of its 2.1 million entries on the paper's
    // boom was 12 % of a modal solve, `perf`).
    let a = if opts.shift == 0.0 {
        std::borrow::Cow::Borrowed(k)
    } else {
        std::borrow::Cow::Owned(shifted(k, m.whole, opts.shift)?)
    };
    let chol = SparseCholesky::new(&a, opts.par).map_err(|e| match e {
        EigenError::NotPositiveDefinite { .. } => {
            EigenError::NotPositiveDefinite { shift: opts.shift }
        }
        other => other,
    })?;
    iterate_shift_invert(&chol, m, wanted, opts, t0.elapsed().as_secs_f64())
}

/// [`lowest_modes`] with the factor of `K - opts.shift M` given (one the caller holds
/// already: the system's `K_e` at rest, shared with the reduced basis' static vectors).
/// The sparse path whatever the size; `chol` must factor exactly that matrix.
pub fn lowest_modes_factored<'a>(
    k: &Csc,
    m: impl Into<Mass<'a>>,
    chol: &SparseCholesky,
    opts: &EigenOptions,
) -> Result<Modes, EigenError> {
    let m = m.into();
    let wanted = opts.modes.min(k.nrows());
    let (mut modes, mass_vectors) = iterate_shift_invert(chol, m, wanted, opts, 0.0)?;
    modes.residuals = residuals_with(k, &mass_vectors, &modes.omega2, modes.vectors.as_ref());
    Ok(modes)
}

/// The iteration on the inverted pencil with the factor `chol` of `K - sigma M`: block
/// Lanczos first; if it did not converge, the dense operator up to [`DENSE_FALLBACK_DOFS`],
/// the thick-restarted block Lanczos above.
fn iterate_shift_invert(
    chol: &SparseCholesky,
    m: Mass<'_>,
    wanted: usize,
    opts: &EigenOptions,
    factor_seconds: f64,
) -> Result<ModesAndMass, EigenError> {
    let t1 = std::time::Instant::now();
    let pencil = InvertedPencil { chol, m };
    let (omega2, (vectors, mass_vectors), applications) =
        match lanczos_first(&pencil, wanted, opts)? {
            Ok(found) => found,
            Err(spent) if chol.dim() <= DENSE_FALLBACK_DOFS => {
                let (omega2, shapes, applications) = dense_operator_pairs(pencil, wanted, opts)?;
                (omega2, shapes, spent + applications)
            }
            Err(spent) => {
                let (omega2, shapes, applications) = restarted_lanczos(&pencil, wanted, opts)?;
                (omega2, shapes, spent + applications)
            }
        };
    let modes = Modes {
        omega2,
        vectors,
        residuals: vec![],
        method: EigenMethod::SparseShiftInvertLanczos,
        factor_seconds,
        iterate_seconds: t1.elapsed().as_secs_f64(),
        operator_applications: applications,
    };
    Ok((modes, mass_vectors))
}

/// `omega^2` of the lowest modes, their `M`-normalized shapes and `M` times them, and the
/// operator applications spent.
type FoundModes = (Vec<f64>, (Mat<f64>, Mat<f64>), usize);

/// The `wanted` lowest pairs by the thick-restarted block Lanczos (the fallback of
/// [`lanczos_first`] above [`DENSE_FALLBACK_DOFS`]): the same space of [`lanczos_cap`]
/// vectors restarted at most [`FALLBACK_RESTARTS`] times, polling the cancel between blocks;
/// `NotConverged` when the wanted pairs have not converged by then. It replaces faer's
/// Krylov-Schur, whose re-orthogonalization can loop for ever on a degenerate operator and
/// polls no cancel (docs/reliability.md section 25).
fn restarted_lanczos(
    pencil: &InvertedPencil<'_>,
    wanted: usize,
    opts: &EigenOptions,
) -> Result<FoundModes, EigenError> {
    let pairs = lanczos::restarted_largest_pairs(
        pencil,
        wanted,
        lanczos_cap(wanted),
        FALLBACK_RESTARTS,
        lanczos::TOLERANCE,
        opts.par,
        &mut || crate::solver::cancel::checkpoint().is_ok(),
    );
    crate::solver::cancel::checkpoint()?;
    let pairs = pairs.map_err(|applications| EigenError::RestartsExhausted {
        wanted,
        restarts: FALLBACK_RESTARTS,
        applications,
    })?;
    Ok(found_modes(pencil, pairs, opts))
}

/// Thick restarts of the fallback iteration at most ([`restarted_lanczos`]): its work is at
/// most `FALLBACK_RESTARTS + 1` spaces of [`lanczos_cap`] vectors.
const FALLBACK_RESTARTS: usize = 60;

/// `omega^2` of the lowest modes, and their `M`-normalized shapes with `M` times them.
type ShapedModes = (Vec<f64>, (Mat<f64>, Mat<f64>));

/// The `wanted` lowest modes from eigenpairs `theta` (columns of `vectors`) of the inverted
/// pencil: the largest positive `theta` are the lowest modes, `omega^2 = shift + 1 / theta`,
/// their shapes back-transformed; fewer positive ones than wanted is `NotConverged`.
fn lowest_of_inverted(
    chol: &SparseCholesky,
    m: Mass<'_>,
    theta: &[f64],
    vectors: MatRef<'_, f64>,
    wanted: usize,
    opts: &EigenOptions,
) -> Result<ShapedModes, EigenError> {
    let mut order: Vec<usize> = (0..theta.len()).filter(|&i| theta[i] > 0.0).collect();
    order.sort_by(|&a, &b| theta[b].total_cmp(&theta[a]));
    order.truncate(wanted);
    if order.len() < wanted {
        return Err(EigenError::NotConverged {
            converged: order.len(),
            wanted,
        });
    }
    let omega2 = order.iter().map(|&i| opts.shift + 1.0 / theta[i]).collect();
    let y = Mat::<f64>::from_fn(vectors.nrows(), wanted, |r, col| vectors[(r, order[col])]);
    Ok((omega2, back_transform(chol, m, y, opts.par)))
}

/// At or below this many DOFs the sparse path's operator is formed as a dense matrix
/// (`n` applications) and decomposed whole instead of by Krylov-Schur: faer's
/// `partial_self_adjoint_eigen` panics when its Krylov space does not fit in the operator's
/// dimension (measured: TE 1 on two B2 elements, 10 modes, `"eigen_solver": "sparse"`, an
/// explicit panic inside faer), and block Lanczos declines below two blocks.
/// Such a model costs microseconds either way.
const DENSE_OPERATOR_DOFS: usize = 256;

/// Where block Lanczos did not converge, up to this many DOFs the operator is decomposed whole
/// (as [`DENSE_OPERATOR_DOFS`]); above it the block Lanczos is thick-restarted
/// ([`restarted_lanczos`]). Lanczos fails on a clustered operator (measured: a valid 1509-DOF
/// request with 45 divergence speeds between 0.080 and 1.01 rad/s, the inverted pencil's top
/// 56 Ritz values within a factor 1.41 of each other at 1.01 rad/s), and there faer's Krylov-Schur, the
/// fallback before, looped for ever in its re-orthogonalization (each pass leaves a
/// coefficient above `8 eps` of a vanishing vector), which no cancel reaches (found by
/// tests/validation_request_ranges.rs; that request is now refused by validation, its strain).
/// The dense decomposition of 1509 DOFs took 1.4 s here.
const DENSE_FALLBACK_DOFS: usize = 2048;

/// The answer for a small operator: `L^-1 P M P^T L^-T` applied to the
/// identity, symmetrized and decomposed by faer's dense self-adjoint eigen-solver.
fn dense_operator_pairs(
    pencil: InvertedPencil<'_>,
    wanted: usize,
    opts: &EigenOptions,
) -> Result<FoundModes, EigenError> {
    let (chol, m) = (pencil.chol, pencil.m);
    let n = chol.dim();
    let identity = Mat::<f64>::identity(n, n);
    let mut a = Mat::<f64>::zeros(n, n);
    let mut mem = MemBuffer::new(pencil.scratch(n));
    pencil.apply_block(
        a.as_mut(),
        identity.as_ref(),
        opts.par,
        MemStack::new(&mut mem),
    );
    let a = symmetric_part(a.as_ref());
    let evd = a
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| EigenError::Dense)?;
    let theta: Vec<f64> = (0..n).map(|i| evd.S().column_vector()[i]).collect();
    let (omega2, shapes) = lowest_of_inverted(chol, m, &theta, evd.U(), wanted, opts)?;
    Ok((omega2, shapes, n))
}

/// The mode shapes `P^T L^-T y` of the inverted pencil's eigenvectors `y`, `M`-normalized,
/// and `M` times them.
fn back_transform(
    chol: &SparseCholesky,
    m: Mass<'_>,
    mut y: Mat<f64>,
    par: Par,
) -> (Mat<f64>, Mat<f64>) {
    let mut mem = MemBuffer::new(chol.scratch(y.ncols()));
    chol.lt_solve(y.as_mut(), par, MemStack::new(&mut mem));
    let mut vectors = chol.unpermute(&y);
    let mass_vectors = mass_normalize(m, vectors.as_mut());
    (vectors, mass_vectors)
}

/// The block Lanczos's space for `wanted` pairs before the fallback: six times
/// the pairs and two blocks. Measured (`examples/bench_static`, `examples/study_stages`): the
/// paper boom's 10 modes converge at 64 vectors, the reduced basis' 14 modes per anchor at
/// 80, both `4 wanted + 24`; the cap leaves half as much again (a fallback costs the cap on
/// top of the fallback's).
fn lanczos_cap(wanted: usize) -> usize {
    6 * wanted + 2 * lanczos::BLOCK
}

/// The `wanted` lowest pairs by block Lanczos, or `Err` with the applications spent when they
/// did not converge in [`lanczos_cap`] vectors.
fn lanczos_first(
    pencil: &InvertedPencil<'_>,
    wanted: usize,
    opts: &EigenOptions,
) -> Result<Result<FoundModes, usize>, EigenError> {
    let pairs = lanczos::largest_pairs(
        pencil,
        wanted,
        lanczos_cap(wanted),
        lanczos::TOLERANCE,
        opts.par,
        &mut || crate::solver::cancel::checkpoint().is_ok(),
    );
    crate::solver::cancel::checkpoint()?;
    let pairs = match pairs {
        Ok(pairs) => pairs,
        Err(spent) => return Ok(Err(spent)),
    };
    Ok(Ok(found_modes(pencil, pairs, opts)))
}

/// Lanczos' Ritz pairs of the inverted pencil as modes: `omega^2 = shift + 1 / theta`, the
/// shapes back-transformed and `M`-normalized.
fn found_modes(
    pencil: &InvertedPencil<'_>,
    pairs: lanczos::LanczosPairs,
    opts: &EigenOptions,
) -> FoundModes {
    let omega2 = pairs
        .values
        .iter()
        .map(|&theta| opts.shift + 1.0 / theta)
        .collect();
    let vectors = back_transform(pencil.chol, pencil.m, pairs.vectors, opts.par);
    (omega2, vectors, pairs.applications)
}

/// Scales each column to `phi^T M phi = 1`, with its largest entry positive so that results
/// are reproducible; returns `M phi` of the scaled columns (the product before scaling,
/// scaled alike), which the residuals reuse.
fn mass_normalize(m: Mass<'_>, mut v: MatMut<'_, f64>) -> Mat<f64> {
    let mut mv = m.times(v.rb());
    for j in 0..v.ncols() {
        let x = column(v.rb(), j);
        let norm = dot(&x, &column(mv.as_ref(), j)).sqrt();
        let big = x
            .iter()
            .copied()
            .fold(0.0f64, |acc, v| if v.abs() > acc.abs() { v } else { acc });
        let s = if big < 0.0 { -1.0 } else { 1.0 } / norm;
        for i in 0..v.nrows() {
            v[(i, j)] *= s;
            mv[(i, j)] *= s;
        }
    }
    mv
}

/// Relative eigen-residuals `|K phi - w^2 M phi| / (|K phi| + |w^2| |M phi|)`, with `M phi`
/// given (`mx`, from the mass normalization).
fn residuals_with(k: &Csc, mx: &Mat<f64>, omega2: &[f64], vectors: MatRef<'_, f64>) -> Vec<f64> {
    let kx = symmetric_times(k, vectors, Par::Seq);
    omega2
        .iter()
        .enumerate()
        .map(|(j, w2)| {
            let (kj, mj) = (kx.col(j), mx.col(j));
            let r = kj
                .iter()
                .zip(mj.iter())
                .map(|(a, b)| (a - w2 * b).powi(2))
                .sum::<f64>()
                .sqrt();
            r / (kj.norm_l2() + w2.abs() * mj.norm_l2())
        })
        .collect()
}

#[cfg(test)]
mod tests;

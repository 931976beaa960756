//! Lowest modes of the symmetric pencil `K phi = w^2 M phi` (docs/theory.md section 6).
//!
//! Why inverted: the stiffest modes of a CUF model are 1e14-1e15 times stiffer than the first,
//! so a direct solve of `K phi = w^2 M phi` (dense or iterative) resolves the low modes only to
//! a few digits. We solve the *inverted* pencil instead: with `K - sigma M = P^T L L^T P`,
//! the operator `L^-1 P M P^T L^-T` is symmetric, its largest eigenvalues
//! `theta = 1 / (w^2 - sigma)` are the lowest modes and are well separated.
//!
//! * Production path: sparse supernodal Cholesky (faer, AMD ordering) and the restarted
//!   Lanczos / Krylov-Schur of `faer::matrix_free::eigen` on that operator.
//! * Reference path (small models only, `n <= dense_limit`): the same inverted pencil formed
//!   densely and solved by a dense symmetric eigen-decomposition. Never used above the limit.

use super::assembly::{sparse_matvec, to_dense};
use faer::dyn_stack::StackReq;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::matrix_free::eigen::{partial_self_adjoint_eigen, partial_self_adjoint_eigen_scratch};
use faer::matrix_free::LinOp;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, supernodal::SupernodalLltRef, CholeskySymbolicParams,
    SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::SparseColMat;
use faer::Conj;
use faer::{Col, Mat, MatMut, MatRef, Par, Side};

/// Which algorithm produced the modes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EigenMethod {
    /// Sparse Cholesky + restarted Lanczos on the inverted pencil.
    SparseShiftInvertLanczos,
    /// Dense inverted pencil (small models, and the verification reference).
    DenseInvertedPencil,
}

impl EigenMethod {
    pub fn name(self) -> &'static str {
        match self {
            EigenMethod::SparseShiftInvertLanczos => "sparse shift-invert Lanczos (Krylov-Schur)",
            EigenMethod::DenseInvertedPencil => "dense inverted pencil",
        }
    }
}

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
    pub par: Par,
}

impl Default for EigenOptions {
    fn default() -> Self {
        EigenOptions {
            modes: 10,
            shift: 0.0,
            dense_limit: 400,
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
}

#[derive(Debug, Clone, thiserror::Error)]
pub enum EigenError {
    #[error("the shifted stiffness K - sigma M is not positive definite (sigma = {shift:e})")]
    NotPositiveDefinite { shift: f64 },
    #[error("the eigen-solver converged only {converged} of {wanted} modes")]
    NotConverged { converged: usize, wanted: usize },
    #[error("sparse factorization failed: {0}")]
    Factorization(String),
    #[error("dense eigen-decomposition failed")]
    Dense,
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
    pub method: EigenMethod,
    /// Time in the factorization and in the iterations [s].
    pub factor_seconds: f64,
    pub iterate_seconds: f64,
    /// Applications of the inverted operator (0 for the dense path).
    pub operator_applications: usize,
}

pub fn lowest_modes(
    k: &SparseColMat<usize, f64>,
    m: &SparseColMat<usize, f64>,
    opts: &EigenOptions,
) -> Result<Modes, EigenError> {
    let n = k.nrows();
    let method = opts.method_for(n);
    let wanted = opts.modes.min(n);
    let mut modes = match method {
        EigenMethod::DenseInvertedPencil => dense_inverted_pencil(k, m, wanted, opts.shift)?,
        EigenMethod::SparseShiftInvertLanczos => sparse_shift_invert(k, m, wanted, opts)?,
    };
    modes.residuals = residuals(k, m, &modes.omega2, modes.vectors.as_ref());
    Ok(modes)
}

/// `A = K - sigma M` on the pattern of K; the pattern of M must be contained in it (true for
/// everything assembled here: M is K's band with its structural zeros dropped).
pub fn shifted(
    k: &SparseColMat<usize, f64>,
    m: &SparseColMat<usize, f64>,
    shift: f64,
) -> Result<SparseColMat<usize, f64>, EigenError> {
    combine(k, &[(-shift, m)])
}

/// `A = K + sum_i c_i B_i` on the pattern of K (each `B_i`'s pattern must lie inside it).
pub fn combine(
    k: &SparseColMat<usize, f64>,
    terms: &[(f64, &SparseColMat<usize, f64>)],
) -> Result<SparseColMat<usize, f64>, EigenError> {
    let mut out = k.clone();
    let (col_ptr, row_idx) = {
        let ks = k.symbolic();
        (ks.col_ptr().to_vec(), ks.row_idx().to_vec())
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
                let Ok(pos) = rows.binary_search(&bs.row_idx()[p]) else {
                    return Err(EigenError::Factorization(
                        "a matrix pattern is not contained in the stiffness pattern".into(),
                    ));
                };
                values[col_ptr[c] + pos] += scale * bv[p];
            }
        }
    }
    Ok(out)
}

fn dense_inverted_pencil(
    k: &SparseColMat<usize, f64>,
    m: &SparseColMat<usize, f64>,
    wanted: usize,
    shift: f64,
) -> Result<Modes, EigenError> {
    let t0 = std::time::Instant::now();
    let n = k.nrows();
    let a = to_dense(&shifted(k, m, shift)?);
    let md = to_dense(m);
    let llt = a
        .llt(Side::Lower)
        .map_err(|_| EigenError::NotPositiveDefinite { shift })?;
    let l = llt.L().to_owned();
    // C = L^-1 M L^-T
    let mut c = md.clone();
    solve_lower_triangular_in_place(l.as_ref(), c.as_mut(), Par::Seq);
    let mut ct = c.transpose().to_owned();
    solve_lower_triangular_in_place(l.as_ref(), ct.as_mut(), Par::Seq);
    let factor_seconds = t0.elapsed().as_secs_f64();
    let t1 = std::time::Instant::now();
    let evd = ct
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| EigenError::Dense)?;
    let s = evd.S().column_vector();
    let u = evd.U();
    // Largest theta first.
    let mut omega2 = Vec::with_capacity(wanted);
    let mut vectors = Mat::<f64>::zeros(n, wanted);
    for (col, idx) in (0..n).rev().take(wanted).enumerate() {
        let theta = s[idx];
        omega2.push(shift + 1.0 / theta);
        let mut y = u.col(idx).to_owned().into_column_vector_mat();
        solve_upper_triangular_in_place(l.transpose(), y.as_mut(), Par::Seq);
        for r in 0..n {
            vectors[(r, col)] = y[(r, 0)];
        }
    }
    mass_normalize(m, vectors.as_mut());
    Ok(Modes {
        omega2,
        vectors,
        residuals: vec![],
        method: EigenMethod::DenseInvertedPencil,
        factor_seconds,
        iterate_seconds: t1.elapsed().as_secs_f64(),
        operator_applications: 0,
    })
}

trait IntoColumnMat {
    fn into_column_vector_mat(self) -> Mat<f64>;
}

impl IntoColumnMat for Col<f64> {
    fn into_column_vector_mat(self) -> Mat<f64> {
        let n = self.nrows();
        Mat::from_fn(n, 1, |i, _| self[i])
    }
}

/// A factored `K - sigma M` that can apply `L^-1`, `L^-T` and the permutation.
pub struct SparseCholesky {
    symbolic: SymbolicCholesky<usize>,
    values: Vec<f64>,
    fwd: Vec<usize>,
    n: usize,
}

impl std::fmt::Debug for SparseCholesky {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "SparseCholesky(n = {})", self.n)
    }
}

impl SparseCholesky {
    pub fn new(a: &SparseColMat<usize, f64>, par: Par) -> Result<Self, EigenError> {
        let n = a.nrows();
        let symbolic = factorize_symbolic_cholesky(
            a.symbolic(),
            Side::Lower,
            // The node-by-node numbering is already banded; AMD only adds fill on this 1-D
            // chain (measured: 82 ms vs 34 ms for the paper's boom at TE 6 / 20 B4).
            SymmetricOrdering::Identity,
            CholeskySymbolicParams {
                supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
                ..Default::default()
            },
        )
        .map_err(|e| EigenError::Factorization(format!("{e:?}")))?;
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
        let fwd = match symbolic.perm() {
            Some(p) => p.arrays().0.to_vec(),
            None => (0..n).collect(),
        };
        Ok(SparseCholesky {
            symbolic,
            values,
            fwd,
            n,
        })
    }

    fn supernodal(&self) -> SupernodalLltRef<'_, usize, f64> {
        match self.symbolic.raw() {
            SymbolicCholeskyRaw::Supernodal(s) => SupernodalLltRef::new(s, &self.values),
            SymbolicCholeskyRaw::Simplicial(_) => {
                unreachable!("factorization is forced supernodal")
            }
        }
    }

    fn scratch(&self, ncols: usize) -> StackReq {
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

    /// `L^-1 P B` for the columns of `B`: `|L^-1 P b|^2 = b^T A^-1 b`, the squared `A^-1`-norm.
    pub fn l_solve_columns(&self, b: &Mat<f64>, par: Par) -> Mat<f64> {
        let mut x = Mat::<f64>::from_fn(self.n, b.ncols(), |i, j| b[(self.fwd[i], j)]);
        let mut mem = MemBuffer::new(self.scratch(b.ncols()));
        self.l_solve(x.as_mut(), par, MemStack::new(&mut mem));
        x
    }

    /// Full solve `A x = b` in the original ordering.
    pub fn solve(&self, b: &[f64]) -> Vec<f64> {
        let mut x = Mat::<f64>::from_fn(self.n, 1, |i, _| b[self.fwd[i]]);
        let mut mem = MemBuffer::new(self.scratch(1));
        let stack = MemStack::new(&mut mem);
        self.l_solve(x.as_mut(), Par::Seq, stack);
        self.lt_solve(x.as_mut(), Par::Seq, stack);
        let mut out = vec![0.0; self.n];
        for i in 0..self.n {
            out[self.fwd[i]] = x[(i, 0)];
        }
        out
    }
}

/// The symmetric operator `L^-1 P M P^T L^-T`.
struct InvertedPencil<'a> {
    chol: &'a SparseCholesky,
    m: &'a SparseColMat<usize, f64>,
    applications: std::sync::atomic::AtomicUsize,
}

impl std::fmt::Debug for InvertedPencil<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "InvertedPencil(n = {})", self.chol.n)
    }
}

impl LinOp<f64> for InvertedPencil<'_> {
    fn apply_scratch(&self, rhs_ncols: usize, _par: Par) -> StackReq {
        self.chol.scratch(rhs_ncols)
    }
    fn nrows(&self) -> usize {
        self.chol.n
    }
    fn ncols(&self) -> usize {
        self.chol.n
    }
    fn apply(&self, out: MatMut<'_, f64>, rhs: MatRef<'_, f64>, par: Par, stack: &mut MemStack) {
        self.applications
            .fetch_add(rhs.ncols(), std::sync::atomic::Ordering::Relaxed);
        let n = self.chol.n;
        let fwd = &self.chol.fwd;
        let mut out = out;
        let mut z = vec![0.0; n];
        let mut w = vec![0.0; n];
        for j in 0..rhs.ncols() {
            let mut col = rhs.col(j).to_owned().into_column_vector_mat();
            self.chol.lt_solve(col.as_mut(), par, stack);
            for i in 0..n {
                z[fwd[i]] = col[(i, 0)];
            }
            sparse_matvec(self.m, &z, &mut w);
            for i in 0..n {
                col[(i, 0)] = w[fwd[i]];
            }
            self.chol.l_solve(col.as_mut(), par, stack);
            for i in 0..n {
                out[(i, j)] = col[(i, 0)];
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

fn sparse_shift_invert(
    k: &SparseColMat<usize, f64>,
    m: &SparseColMat<usize, f64>,
    wanted: usize,
    opts: &EigenOptions,
) -> Result<Modes, EigenError> {
    let n = k.nrows();
    let t0 = std::time::Instant::now();
    let a = shifted(k, m, opts.shift)?;
    let chol = SparseCholesky::new(&a, opts.par).map_err(|e| match e {
        EigenError::NotPositiveDefinite { .. } => {
            EigenError::NotPositiveDefinite { shift: opts.shift }
        }
        other => other,
    })?;
    let factor_seconds = t0.elapsed().as_secs_f64();
    let t1 = std::time::Instant::now();
    let op = InvertedPencil {
        chol: &chol,
        m,
        applications: Default::default(),
    };
    // A few spare Ritz vectors help the wanted ones converge and catch near-multiple pairs.
    let extra = (wanted / 2).max(4);
    let nev = (wanted + extra).min(n);
    let params = faer::matrix_free::eigen::PartialEigenParams {
        min_dim: (2 * nev).min(n),
        max_dim: (4 * nev).min(n),
        max_restarts: 200,
        ..Default::default()
    };
    let v0 = Col::<f64>::from_fn(n, |i| 1.0 + 0.5 * ((i as f64) * 0.618).sin());
    let mut eigvecs = Mat::<f64>::zeros(n, nev);
    let mut eigvals = vec![0.0; nev];
    let mut mem = MemBuffer::new(partial_self_adjoint_eigen_scratch(
        &op, nev, opts.par, params,
    ));
    let info = partial_self_adjoint_eigen(
        eigvecs.as_mut(),
        &mut eigvals,
        &op,
        v0.as_ref(),
        1e-12,
        opts.par,
        MemStack::new(&mut mem),
        params,
    );
    if info.n_converged_eigen < wanted {
        return Err(EigenError::NotConverged {
            converged: info.n_converged_eigen,
            wanted,
        });
    }
    // Largest theta = lowest mode; keep the `wanted` largest positive ones.
    let mut order: Vec<usize> = (0..info.n_converged_eigen)
        .filter(|&i| eigvals[i] > 0.0)
        .collect();
    order.sort_by(|&a, &b| eigvals[b].total_cmp(&eigvals[a]));
    order.truncate(wanted);
    if order.len() < wanted {
        return Err(EigenError::NotConverged {
            converged: order.len(),
            wanted,
        });
    }
    let mut vectors = Mat::<f64>::zeros(n, wanted);
    let mut omega2 = Vec::with_capacity(wanted);
    let mut mem = MemBuffer::new(chol.scratch(1));
    let stack = MemStack::new(&mut mem);
    for (col, &idx) in order.iter().enumerate() {
        omega2.push(opts.shift + 1.0 / eigvals[idx]);
        let mut y = eigvecs.col(idx).to_owned().into_column_vector_mat();
        chol.lt_solve(y.as_mut(), opts.par, stack);
        for i in 0..n {
            vectors[(chol.fwd[i], col)] = y[(i, 0)];
        }
    }
    mass_normalize(m, vectors.as_mut());
    Ok(Modes {
        omega2,
        vectors,
        residuals: vec![],
        method: EigenMethod::SparseShiftInvertLanczos,
        factor_seconds,
        iterate_seconds: t1.elapsed().as_secs_f64(),
        operator_applications: op.applications.into_inner(),
    })
}

fn mass_normalize(m: &SparseColMat<usize, f64>, mut v: MatMut<'_, f64>) {
    let n = v.nrows();
    let mut mx = vec![0.0; n];
    for j in 0..v.ncols() {
        let x: Vec<f64> = (0..n).map(|i| v[(i, j)]).collect();
        sparse_matvec(m, &x, &mut mx);
        let norm: f64 = x.iter().zip(&mx).map(|(a, b)| a * b).sum::<f64>().sqrt();
        // Sign convention: the largest entry positive, so results are reproducible.
        let big = x
            .iter()
            .copied()
            .fold(0.0f64, |acc, v| if v.abs() > acc.abs() { v } else { acc });
        let s = if big < 0.0 { -1.0 } else { 1.0 } / norm;
        for i in 0..n {
            v[(i, j)] *= s;
        }
    }
}

/// Relative eigen-residuals `|K phi - w^2 M phi| / (|K phi| + |w^2| |M phi|)`.
pub fn residuals(
    k: &SparseColMat<usize, f64>,
    m: &SparseColMat<usize, f64>,
    omega2: &[f64],
    vectors: MatRef<'_, f64>,
) -> Vec<f64> {
    let n = k.nrows();
    let mut kx = vec![0.0; n];
    let mut mx = vec![0.0; n];
    omega2
        .iter()
        .enumerate()
        .map(|(j, w2)| {
            let x: Vec<f64> = (0..n).map(|i| vectors[(i, j)]).collect();
            sparse_matvec(k, &x, &mut kx);
            sparse_matvec(m, &x, &mut mx);
            let r: f64 = kx
                .iter()
                .zip(&mx)
                .map(|(a, b)| (a - w2 * b).powi(2))
                .sum::<f64>()
                .sqrt();
            let nk: f64 = kx.iter().map(|a| a * a).sum::<f64>().sqrt();
            let nm: f64 = mx.iter().map(|a| a * a).sum::<f64>().sqrt();
            r / (nk + w2.abs() * nm)
        })
        .collect()
}

//! Full-order references for the reduced basis (docs/theory.md section 6): the lowest pairs
//! of the full-order linearization by shift-invert Arnoldi, and dense full-order solves for
//! small models (one of them valid for an indefinite `K`).

use super::dense::{solve_dense_qep, QepMode};
use crate::solver::linalg::cholesky::SparseCholesky;
use crate::solver::linalg::general;
use crate::solver::linalg::krylov::{
    params, start_vector, KrylovOp, RealOperator, KRYLOV_TOLERANCE,
};
use crate::solver::linalg::pencil::EigenError;
use crate::solver::linalg::sparse::{sparse_times, Csc};
use crate::solver::spinning::system::SpinningSystem;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::{c64, Mat, MatMut, MatRef, Par};

/// Eigenvalues `mu = 1 / lambda` of the dense inverted linearization smaller than this
/// fraction of the largest are the stiff end of the spectrum, lost to round-off.
const RESOLVED_FRACTION: f64 = 1e-6;
/// `|Im(lambda)|` below this fraction of `|lambda|` makes a real pair.
const REAL_PAIR_TOLERANCE: f64 = 1e-9;

/// The lowest `wanted` pairs of the full-order QEP by shift-invert Arnoldi on the
/// linearization `A^-1 [u; v] = [-K^-1 (G u + M v); u]` (needs `K(Omega)` positive definite).
/// Returns `(lambda, phi)` with `phi` on the system DOFs. For verification of the reduced basis.
pub fn full_order_qep(
    sys: &SpinningSystem<'_>,
    spin_rad_s: f64,
    coriolis: bool,
    wanted: usize,
    par: Par,
) -> Result<Vec<(c64, Vec<c64>)>, EigenError> {
    let k = sys.stiffness_at(spin_rad_s)?;
    let scale_g = if coriolis { spin_rad_s } else { 0.0 };
    let chol = SparseCholesky::new(&k, par)?;
    let n = k.nrows();
    let op = KrylovOp::new(Linearized {
        chol: &chol,
        g: &sys.g1,
        m: &sys.mass,
        scale_g,
        n,
    });
    // Both members of each conjugate pair, plus spares.
    let nev = (wanted * 2 + 8).min(2 * n);
    let params = params(nev, 2 * n);
    let mut eigvecs = Mat::<c64>::zeros(2 * n, nev);
    let mut eigvals = vec![c64::new(0.0, 0.0); nev];
    let mut mem = MemBuffer::new(faer::matrix_free::eigen::partial_eigen_scratch(
        &op, nev, par, params,
    ));
    let info = faer::matrix_free::eigen::partial_eigen(
        eigvecs.as_mut(),
        &mut eigvals,
        &op,
        start_vector(2 * n).as_ref(),
        KRYLOV_TOLERANCE,
        par,
        MemStack::new(&mut mem),
        params,
    );
    crate::solver::cancel::checkpoint()?;
    if op.degenerate() {
        return Err(EigenError::Degenerate);
    }
    let mut out: Vec<(c64, Vec<c64>)> = (0..info.n_converged_eigen)
        .filter_map(|i| {
            let mu = eigvals[i];
            if mu.norm() == 0.0 {
                return None;
            }
            let lambda = c64::new(1.0, 0.0) / mu;
            (lambda.im >= 0.0).then(|| (lambda, (0..n).map(|r| eigvecs[(r, i)]).collect()))
        })
        .collect();
    out.sort_by(|a, b| a.0.im.total_cmp(&b.0.im));
    out.truncate(wanted);
    if out.len() < wanted {
        return Err(EigenError::NotConverged {
            converged: out.len(),
            wanted,
        });
    }
    Ok(out)
}

/// The inverted linearization `A^-1 [u; v] = [-K^-1 (G u + M v); u]`.
struct Linearized<'a> {
    chol: &'a SparseCholesky,
    g: &'a Csc,
    m: &'a Csc,
    scale_g: f64,
    n: usize,
}

impl RealOperator for Linearized<'_> {
    fn dim(&self) -> usize {
        2 * self.n
    }
    fn apply_block(
        &self,
        out: MatMut<'_, f64>,
        rhs: MatRef<'_, f64>,
        _par: Par,
        _stack: &mut MemStack,
    ) {
        let n = self.n;
        let (u, v) = (rhs.subrows(0, n), rhs.subrows(n, n));
        let gu = sparse_times(self.g, u, Par::Seq);
        let mv = sparse_times(self.m, v, Par::Seq);
        let b = Mat::<f64>::from_fn(n, rhs.ncols(), |i, j| {
            self.scale_g * gu[(i, j)] + mv[(i, j)]
        });
        let a = self.chol.solve_columns(&b, Par::Seq);
        let mut out = out;
        for j in 0..rhs.ncols() {
            for i in 0..n {
                out[(i, j)] = -a[(i, j)];
                out[(n + i, j)] = u[(i, j)];
            }
        }
    }
}

/// Dense full-order reference (small models only): all pairs of the system's QEP.
pub fn dense_full_order(
    sys: &SpinningSystem<'_>,
    spin_rad_s: f64,
    coriolis: bool,
) -> Result<(Vec<QepMode>, f64), EigenError> {
    let k = sys.stiffness_at(spin_rad_s)?.to_dense();
    let g = if coriolis {
        let g1 = sys.g1.to_dense();
        Mat::from_fn(g1.nrows(), g1.ncols(), |i, j| spin_rad_s * g1[(i, j)])
    } else {
        Mat::<f64>::zeros(k.nrows(), k.ncols())
    };
    let m = sys.mass.to_dense();
    solve_dense_qep(k.as_ref(), g.as_ref(), Some(m.as_ref()))
}

/// Dense full-order reference that also works for an indefinite `K` (small models only): the
/// eigenvalues `mu = 1 / lambda` of the inverted linearization
/// `A^-1 = [[-K^-1 G, -K^-1 M], [I, 0]]`, with `K^-1` applied by a pivoted LU. The low modes
/// are its largest eigenvalues, resolved to round-off relative to themselves. Returns one
/// `lambda` per pair (`Im > 0`, or `Re > 0` for a real pair), ordered by frequency.
pub fn dense_inverted_linearization(
    sys: &SpinningSystem<'_>,
    spin_rad_s: f64,
    coriolis: bool,
) -> Result<Vec<c64>, EigenError> {
    let k = sys.stiffness_at(spin_rad_s)?.to_dense();
    let n = k.nrows();
    let gs = if coriolis { spin_rad_s } else { 0.0 };
    let g1 = sys.g1.to_dense();
    let m = sys.mass.to_dense();
    let lu = k.partial_piv_lu();
    let mut rhs = Mat::<f64>::from_fn(n, 2 * n, |i, j| {
        if j < n {
            -gs * g1[(i, j)]
        } else {
            -m[(i, j - n)]
        }
    });
    faer::linalg::solvers::SolveCore::solve_in_place_with_conj(&lu, faer::Conj::No, rhs.as_mut());
    let a = Mat::<f64>::from_fn(2 * n, 2 * n, |i, j| {
        if i < n {
            rhs[(i, j)]
        } else if j == i - n {
            1.0
        } else {
            0.0
        }
    });
    let mu = general::eigenvalues(a.as_ref()).map_err(|_| EigenError::Dense)?;
    let mu_max = mu.iter().fold(0.0f64, |acc, v| acc.max(v.norm()));
    // Only the low end of the spectrum is resolved; the stiffest pairs are round-off.
    let tiny = RESOLVED_FRACTION * mu_max;
    let mut out: Vec<c64> = mu
        .iter()
        .filter(|v| v.norm() > tiny)
        .map(|v| c64::new(1.0, 0.0) / *v)
        .filter(|l| {
            let t = REAL_PAIR_TOLERANCE * l.norm();
            l.im > t || (l.im.abs() <= t && l.re > 0.0)
        })
        .map(|l| {
            if l.im.abs() <= REAL_PAIR_TOLERANCE * l.norm() {
                c64::new(l.re, 0.0)
            } else {
                l
            }
        })
        .collect();
    out.sort_by(|a, b| a.im.total_cmp(&b.im).then(b.re.total_cmp(&a.re)));
    Ok(out)
}

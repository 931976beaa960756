//! The gyroscopic eigenproblem `(lambda^2 M + lambda G + K) phi = 0` (docs/theory.md section 6).
//!
//! Three pieces:
//! * [`solve_dense_qep`]: a small dense problem, solved so that it cannot invent instability.
//!   With `M = L L^T` and `K' = L^-1 K L^-T = Q Lambda Q^T`, the state
//!   `z = [Lambda^1/2 Q^T L^T phi; lambda Q^T L^T phi]` turns the problem into `H z = lambda z`
//!   with `H = [[0, S], [-S, -G'']]`, `S = Lambda^1/2`, `G'' = Q^T L^-1 G L^-T Q`. While `K` is
//!   positive definite `H` is real skew-symmetric, so `i H` is Hermitian: its eigenvalues are
//!   computed as exactly real numbers and every `lambda` is exactly imaginary. Plain QZ on the
//!   companion form gives spurious `Re(lambda)` of a few percent of `|lambda|` on these
//!   matrices (theory.md section 6). Beyond divergence (`K` indefinite) `H` loses its symmetry
//!   and is solved by a general dense eigen-solver; its entries are then of size `w`, not
//!   `w^2`, so round-off in `Re(lambda)` is of order `eps * w_max` and is judged against
//!   [`STABILITY_TOLERANCE`].
//! * [`ReducedBasis`]: undamped modes at a few anchor spin rates plus static Coriolis
//!   corrections, orthonormalized; each sweep point is then a small dense QEP
//!   (rotordynamics' "QR-damp" approach), with full-order residuals from a precomputed Gram
//!   matrix.
//! * [`full_order_qep`]: the full-order linearization solved by shift-invert Arnoldi (faer's
//!   Krylov-Schur on `A^-1`), the reference the reduced basis is checked against.

use super::assembly::{sparse_matvec, to_dense};
use super::eigen::{EigenError, EigenOptions, SparseCholesky};
use super::rotation::SpinningSystem;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::matmul::matmul;
use faer::matrix_free::LinOp;
use faer::{c64, Accum, Col, Mat, MatMut, MatRef, Par, Side};

/// `|Re(lambda)|` below this fraction of the largest `|lambda|` of the problem is round-off.
pub const STABILITY_TOLERANCE: f64 = 1e-9;

/// One eigenvalue pair of the QEP.
#[derive(Clone, Debug)]
pub struct QepMode {
    /// `lambda = re + i im` with `im >= 0`; a divergent (real) pair is reported as `+a`.
    pub lambda: c64,
    /// Eigenvector in the coordinates of the problem solved (complex).
    pub vector: Vec<c64>,
}

impl QepMode {
    /// Frequency in the rotating frame [rad/s].
    pub fn omega(&self) -> f64 {
        self.lambda.im
    }
}

/// Verdict on one pair, given the tolerance `tol` [rad/s] on `Re(lambda)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Verdict {
    Stable,
    Divergent,
    Flutter,
}

pub fn verdict(lambda: c64, tol: f64) -> Verdict {
    if lambda.re <= tol {
        Verdict::Stable
    } else if lambda.im <= tol {
        Verdict::Divergent
    } else {
        Verdict::Flutter
    }
}

/// Dense QEP with `M` SPD (or the identity when `None`), `G` skew, `K` symmetric. Returns all
/// `n` pairs, ordered by frequency `Im(lambda)` (divergent pairs, frequency 0, first), and the
/// absolute tolerance on `Re(lambda)` [rad/s] that separates round-off from instability.
///
/// While `K` is positive definite the problem is solved inverted, in `mu = 1 / lambda`
/// (`(mu^2 K + mu G + M) phi = 0`, congruence by the Cholesky factor of `K`): the low modes
/// are then the large, well-resolved eigenvalues even when `K` spans 15 orders of magnitude
/// (a full-order model). An indefinite `K` is handled in `lambda` with `M`'s factor.
pub fn solve_dense_qep(
    k: MatRef<'_, f64>,
    g: MatRef<'_, f64>,
    m: Option<MatRef<'_, f64>>,
) -> Result<(Vec<QepMode>, f64), EigenError> {
    let n = k.nrows();
    let identity = Mat::<f64>::identity(n, n);
    let m = m.unwrap_or(identity.as_ref());
    let ks = Mat::from_fn(n, n, |i, j| 0.5 * (k[(i, j)] + k[(j, i)]));
    if let Ok(llt) = ks.llt(Side::Lower) {
        let l = llt.L().to_owned();
        let (inverted, _) = structured_pairs(l.as_ref(), m, g)?;
        let mut modes: Vec<QepMode> = inverted
            .into_iter()
            .filter(|mode| mode.lambda.im > 0.0)
            .map(|mode| QepMode {
                // mu = i w'  ->  lambda = -i / w', whose conjugate pair is +i / w'.
                lambda: c64::new(0.0, 1.0 / mode.lambda.im),
                vector: mode.vector.iter().map(|v| v.conj()).collect(),
            })
            .collect();
        sort_by_frequency(&mut modes);
        let w_max = modes.last().map_or(1.0, |m| m.lambda.im);
        return Ok((modes, STABILITY_TOLERANCE * w_max.max(1.0)));
    }
    let mm = Mat::from_fn(n, n, |i, j| 0.5 * (m[(i, j)] + m[(j, i)]));
    let l = mm
        .llt(Side::Lower)
        .map_err(|_| EigenError::NotPositiveDefinite { shift: 0.0 })?
        .L()
        .to_owned();
    let (mut modes, tol) = structured_pairs(l.as_ref(), ks.as_ref(), g)?;
    sort_by_frequency(&mut modes);
    Ok((modes, tol))
}

fn sort_by_frequency(modes: &mut [QepMode]) {
    modes.sort_by(|a, b| {
        a.lambda
            .im
            .total_cmp(&b.lambda.im)
            .then(b.lambda.re.total_cmp(&a.lambda.re))
    });
}

/// The QEP `(x^2 A + x G + B) phi = 0` with `A = L L^T` (SPD), `G` skew, `B` symmetric:
/// congruence by `L`, eigen-decomposition `L^-1 B L^-T = Q Lambda Q^T`, then the state-space
/// matrix `H` (see the module doc). Returns the pairs in `x` and the tolerance on `Re(x)`.
fn structured_pairs(
    l: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    g: MatRef<'_, f64>,
) -> Result<(Vec<QepMode>, f64), EigenError> {
    let n = b.nrows();
    let congruent = |a: MatRef<'_, f64>| -> Mat<f64> {
        let mut c = a.to_owned();
        faer::linalg::triangular_solve::solve_lower_triangular_in_place(l, c.as_mut(), Par::Seq);
        let mut ct = c.transpose().to_owned();
        faer::linalg::triangular_solve::solve_lower_triangular_in_place(l, ct.as_mut(), Par::Seq);
        ct.transpose().to_owned()
    };
    let bp = congruent(b);
    let gp = congruent(g);
    let bs = Mat::from_fn(n, n, |i, j| 0.5 * (bp[(i, j)] + bp[(j, i)]));
    let evd = bs
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| EigenError::Dense)?;
    let q = evd.U().to_owned();
    let lam: Vec<f64> = (0..n).map(|i| evd.S().column_vector()[i]).collect();
    let lam_max = lam.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    // G'' = Q^T G' Q, made exactly skew.
    let mut tmp = Mat::<f64>::zeros(n, n);
    matmul(
        tmp.as_mut(),
        Accum::Replace,
        gp.as_ref(),
        q.as_ref(),
        1.0,
        Par::Seq,
    );
    let mut g2 = Mat::<f64>::zeros(n, n);
    matmul(
        g2.as_mut(),
        Accum::Replace,
        q.transpose(),
        tmp.as_ref(),
        1.0,
        Par::Seq,
    );
    let g2 = Mat::from_fn(n, n, |i, j| 0.5 * (g2[(i, j)] - g2[(j, i)]));
    let floor = 1e-14 * lam_max.max(f64::MIN_POSITIVE);
    let s: Vec<f64> = lam.iter().map(|v| v.abs().max(floor).sqrt()).collect();
    let g_norm = (0..n)
        .map(|i| (0..n).map(|j| g2[(i, j)].abs()).sum::<f64>())
        .fold(0.0f64, f64::max);
    let scale = s.iter().fold(0.0f64, |a, v| a.max(*v)).max(g_norm);
    let tol = STABILITY_TOLERANCE * scale.max(1.0);
    let positive_definite = lam.iter().all(|v| *v > 0.0);
    let pairs: Vec<(c64, Vec<c64>)> = if positive_definite {
        hermitian_pairs(&s, &g2)?
    } else {
        general_pairs(&lam, &s, &g2)?
    };
    // Back to phi: psi = z2 / x (rotated), phi = L^-T Q psi.
    let modes = pairs
        .into_iter()
        .map(|(x, z)| {
            let psi: Vec<c64> = (0..n)
                .map(|i| if x.norm() > 0.0 { z[n + i] / x } else { z[i] })
                .collect();
            let mut phi: Vec<c64> = (0..n)
                .map(|r| (0..n).fold(c64::new(0.0, 0.0), |acc, c| acc + psi[c] * q[(r, c)]))
                .collect();
            back_substitute_lt(l, &mut phi);
            QepMode {
                lambda: x,
                vector: phi,
            }
        })
        .collect();
    Ok((modes, tol))
}

/// `x <- L^-T x` for a dense lower-triangular `L` (complex right-hand side).
fn back_substitute_lt(l: MatRef<'_, f64>, x: &mut [c64]) {
    let n = x.len();
    for i in (0..n).rev() {
        let mut v = x[i];
        for k in i + 1..n {
            v -= x[k] * l[(k, i)];
        }
        x[i] = v / l[(i, i)];
    }
}

/// `H = [[0, diag(upper)], [diag(lower), -G'']]`, the state-space matrix of the module doc.
fn state_matrix(upper: &[f64], lower: &[f64], g2: &Mat<f64>) -> Mat<f64> {
    let n = upper.len();
    Mat::<f64>::from_fn(2 * n, 2 * n, |r, c| match (r < n, c < n) {
        (true, true) => 0.0,
        (true, false) if c - n == r => upper[r],
        (false, true) if r - n == c => lower[c],
        (false, false) => -g2[(r - n, c - n)],
        _ => 0.0,
    })
}

/// `K` positive definite: `i H` is Hermitian; its negative eigenvalues `-w` give `lambda = i w`.
fn hermitian_pairs(s: &[f64], g2: &Mat<f64>) -> Result<Vec<(c64, Vec<c64>)>, EigenError> {
    let n = s.len();
    // H = [[0, S], [-S, -G'']]; i H.
    let h = state_matrix(s, &s.iter().map(|v| -v).collect::<Vec<_>>(), g2);
    let ih = Mat::<c64>::from_fn(2 * n, 2 * n, |r, c| c64::new(0.0, h[(r, c)]));
    let evd = ih
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| EigenError::Dense)?;
    let u = evd.U();
    let mut out = Vec::with_capacity(n);
    for idx in 0..2 * n {
        let mu = evd.S().column_vector()[idx].re;
        // H z = lambda z with lambda = -i mu; keep the positive frequencies.
        if mu < 0.0 && out.len() < n {
            let z: Vec<c64> = (0..2 * n).map(|r| u[(r, idx)]).collect();
            out.push((c64::new(0.0, -mu), z));
        }
    }
    Ok(out)
}

/// `K` indefinite: general eigen-solve of `H = [[0, S], [-Lambda S^-1, -G'']]`.
fn general_pairs(
    lam: &[f64],
    s: &[f64],
    g2: &Mat<f64>,
) -> Result<Vec<(c64, Vec<c64>)>, EigenError> {
    let n = s.len();
    let lower: Vec<f64> = (0..n).map(|i| -lam[i] / s[i]).collect();
    let h = state_matrix(s, &lower, g2);
    let evd = h.eigen().map_err(|_| EigenError::Dense)?;
    let u = evd.U();
    let vals: Vec<c64> = (0..2 * n).map(|i| evd.S().column_vector()[i]).collect();
    let scale = vals.iter().fold(0.0f64, |a, v| a.max(v.norm())).max(1.0);
    let tiny = STABILITY_TOLERANCE * scale;
    // Each pair is two eigenvalues: keep Im > 0, and for real pairs the one with Re > 0.
    let mut chosen: Vec<usize> = (0..2 * n).filter(|&i| vals[i].im > tiny).collect();
    let mut real: Vec<usize> = (0..2 * n).filter(|&i| vals[i].im.abs() <= tiny).collect();
    real.sort_by(|&a, &b| vals[b].re.total_cmp(&vals[a].re));
    chosen.extend(real.into_iter().take(n.saturating_sub(chosen.len())));
    Ok(chosen
        .into_iter()
        .map(|i| {
            let z: Vec<c64> = (0..2 * n).map(|r| u[(r, i)]).collect();
            let lambda = if vals[i].im.abs() <= tiny {
                c64::new(vals[i].re, 0.0)
            } else {
                vals[i]
            };
            (lambda, z)
        })
        .collect())
}

/// A reduced basis `V` for a spin sweep of one system.
pub struct ReducedBasis {
    /// Basis vectors (system DOFs x r), `V^T M V` close to the identity.
    pub v: Mat<f64>,
    pub ke: Mat<f64>,
    pub k2: Mat<f64>,
    pub g1: Mat<f64>,
    pub m: Mat<f64>,
    /// `R` of the thin QR of `L^-1 P W`, `W = [M V, G_1 V, K_e V, K_2 V]`, `K_e = P^T L L^T P`:
    /// `|W x|_{K_e^-1} = |R x|` gives full-order residual norms in the energy norm without
    /// touching full-order vectors (and without the squared conditioning of a Gram matrix).
    r_factor: Mat<f64>,
    pub anchors_rad_s: Vec<f64>,
}

impl ReducedBasis {
    /// Undamped modes at each anchor spin rate (`modes_per_anchor` of them) and static
    /// Krylov vectors from the first anchor's modes (see below).
    pub fn build(
        sys: &SpinningSystem<'_>,
        anchors_rad_s: &[f64],
        modes_per_anchor: usize,
        coriolis: bool,
        opts: &EigenOptions,
    ) -> Result<ReducedBasis, EigenError> {
        let n = sys.dim();
        let mut cols: Vec<Vec<f64>> = Vec::new();
        let mut first_modes: Vec<Vec<f64>> = Vec::new();
        for (a, &spin) in anchors_rad_s.iter().enumerate() {
            let modes = sys.undamped_modes(
                spin,
                &EigenOptions {
                    modes: modes_per_anchor.min(n),
                    ..*opts
                },
            )?;
            for j in 0..modes.vectors.ncols() {
                let v: Vec<f64> = (0..n).map(|i| modes.vectors[(i, j)]).collect();
                if a == 0 {
                    first_modes.push(v.clone());
                }
                cols.push(v);
            }
        }
        // Krylov enrichment from the first anchor's modes with one factorization of `K_e`:
        // `K_e^-1 K_2 phi` and `K_e^-1 K_2 K_e^-1 K_2 phi` carry the first and second
        // derivatives of the modes in Omega^2 (what the prestress and softening do to them),
        // `K_e^-1 G_1 phi` the quasi-static Coriolis response of the stiff DOFs.
        let chol = SparseCholesky::new(&sys.stiffness, opts.par)?;
        let mut w = vec![0.0; n];
        let solve_of = |a: &faer::sparse::SparseColMat<usize, f64>, v: &[f64], w: &mut Vec<f64>| {
            sparse_matvec(a, v, w);
            chol.solve(w)
        };
        // The second derivative matters for the lowest modes (the ones the centrifugal field
        // changes most, relative to their frequency): measured 1e-4 on the paper's study
        // without it, 3e-6 with it for the lower half.
        let second_order = first_modes.len().div_ceil(2);
        for (k, v) in first_modes.iter().enumerate() {
            let first = solve_of(&sys.k2, v, &mut w);
            if k < second_order {
                cols.push(solve_of(&sys.k2, &first, &mut w));
            }
            cols.push(first);
            if coriolis {
                cols.push(solve_of(&sys.g1, v, &mut w));
            }
        }
        Self::from_vectors(sys, &chol, cols, anchors_rad_s, opts.par)
    }

    fn from_vectors(
        sys: &SpinningSystem<'_>,
        ke_factor: &SparseCholesky,
        cols: Vec<Vec<f64>>,
        anchors_rad_s: &[f64],
        par: Par,
    ) -> Result<ReducedBasis, EigenError> {
        let v = m_orthonormalize(&sys.mass, cols);
        let r = v.ncols();
        // One sparse x dense product per matrix (all basis vectors at once).
        let apply = |a: &faer::sparse::SparseColMat<usize, f64>| -> Mat<f64> { a * &v };
        let (mv, gv, kv, k2v) = (
            apply(&sys.mass),
            apply(&sys.g1),
            apply(&sys.stiffness),
            apply(&sys.k2),
        );
        let project = |av: &Mat<f64>| -> Mat<f64> {
            let mut out = Mat::<f64>::zeros(r, r);
            matmul(
                out.as_mut(),
                Accum::Replace,
                v.transpose(),
                av.as_ref(),
                1.0,
                Par::Seq,
            );
            out
        };
        let sym = |a: Mat<f64>| Mat::from_fn(r, r, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]));
        let skew = |a: Mat<f64>| Mat::from_fn(r, r, |i, j| 0.5 * (a[(i, j)] - a[(j, i)]));
        let w = Mat::<f64>::from_fn(v.nrows(), 4 * r, |i, c| {
            let (blk, j) = (c / r, c % r);
            match blk {
                0 => mv[(i, j)],
                1 => gv[(i, j)],
                2 => kv[(i, j)],
                _ => k2v[(i, j)],
            }
        });
        // Residuals are measured in the K_e^-1 norm (the energy norm of the error): with
        // K_e = P^T L L^T P, |r|_{K_e^-1} = |L^-1 P r| = |R x| for the QR of L^-1 P W.
        let r_factor = ke_factor.l_solve_columns(&w, par).qr().thin_R().to_owned();
        Ok(ReducedBasis {
            ke: sym(project(&kv)),
            k2: sym(project(&k2v)),
            g1: skew(project(&gv)),
            m: sym(project(&mv)),
            r_factor,
            anchors_rad_s: anchors_rad_s.to_vec(),
            v,
        })
    }

    pub fn len(&self) -> usize {
        self.v.ncols()
    }

    pub fn is_empty(&self) -> bool {
        self.v.ncols() == 0
    }

    /// All pairs of the reduced problem at one spin rate, with the stability tolerance.
    pub fn solve(
        &self,
        spin_rad_s: f64,
        coriolis: bool,
    ) -> Result<(Vec<QepMode>, f64), EigenError> {
        let r = self.len();
        let w2 = spin_rad_s * spin_rad_s;
        let k = Mat::from_fn(r, r, |i, j| self.ke[(i, j)] + w2 * self.k2[(i, j)]);
        let g = if coriolis {
            Mat::from_fn(r, r, |i, j| spin_rad_s * self.g1[(i, j)])
        } else {
            Mat::<f64>::zeros(r, r)
        };
        solve_dense_qep(k.as_ref(), g.as_ref(), Some(self.m.as_ref()))
    }

    /// Relative full-order residual `|(lambda^2 M + lambda G + K) V y| /
    /// (|lambda|^2 |M V y| + |lambda| |G V y| + |K V y|)`, all norms the `K_e^-1` norm (the
    /// energy norm: the Euclidean norm is dominated by the stiff axial DOFs and says little
    /// about the frequency), from the `R` factor.
    pub fn residual(&self, spin_rad_s: f64, coriolis: bool, mode: &QepMode) -> f64 {
        let r = self.len();
        let l = mode.lambda;
        let y = &mode.vector;
        let om = if coriolis { spin_rad_s } else { 0.0 };
        let coef = [
            l * l,
            l * om,
            c64::new(1.0, 0.0),
            c64::new(spin_rad_s * spin_rad_s, 0.0),
        ];
        let zero = c64::new(0.0, 0.0);
        // |W x| for x = sum over the chosen blocks of coef[b] y in block b.
        let norm = |blocks: &[usize]| -> f64 {
            let mut x = vec![zero; 4 * r];
            for &b in blocks {
                for i in 0..r {
                    x[b * r + i] = coef[b] * y[i];
                }
            }
            let rows = self.r_factor.nrows();
            let mut s = 0.0;
            for i in 0..rows {
                let mut acc = zero;
                for j in i..4 * r {
                    acc += x[j] * self.r_factor[(i, j)];
                }
                s += acc.norm() * acc.norm();
            }
            s.sqrt()
        };
        let denom = norm(&[0]) + norm(&[1]) + norm(&[2, 3]);
        if denom == 0.0 {
            return 0.0;
        }
        norm(&[0, 1, 2, 3]) / denom
    }

    /// `V y` for a reduced complex vector: real and imaginary parts on the system DOFs.
    pub fn lift(&self, y: &[c64]) -> (Vec<f64>, Vec<f64>) {
        let n = self.v.nrows();
        let mut re = vec![0.0; n];
        let mut im = vec![0.0; n];
        for (j, yj) in y.iter().enumerate() {
            for i in 0..n {
                let v = self.v[(i, j)];
                re[i] += v * yj.re;
                im[i] += v * yj.im;
            }
        }
        (re, im)
    }

    /// Mass-weighted MAC of two reduced vectors, `|a^H M b|^2 / (a^H M a)(b^H M b)`.
    pub fn mac(&self, a: &[c64], b: &[c64]) -> f64 {
        let inner = |x: &[c64], y: &[c64]| -> c64 {
            let mut acc = c64::new(0.0, 0.0);
            for i in 0..x.len() {
                let mut row = c64::new(0.0, 0.0);
                for j in 0..y.len() {
                    row += y[j] * self.m[(i, j)];
                }
                acc += x[i].conj() * row;
            }
            acc
        };
        let ab = inner(a, b).norm();
        let aa = inner(a, a).re;
        let bb = inner(b, b).re;
        if aa <= 0.0 || bb <= 0.0 {
            0.0
        } else {
            ab * ab / (aa * bb)
        }
    }
}

/// `M`-orthonormal basis of the span of `cols`: modified Gram-Schmidt in the `M` inner
/// product, twice ("twice is enough"); a vector that keeps less than 1e-8 of its norm after
/// the projections is dependent and dropped.
fn m_orthonormalize(m: &faer::sparse::SparseColMat<usize, f64>, cols: Vec<Vec<f64>>) -> Mat<f64> {
    let n = cols.first().map_or(0, |c| c.len());
    let mut q: Vec<Vec<f64>> = Vec::new();
    let mut mq: Vec<Vec<f64>> = Vec::new();
    let mut mv = vec![0.0; n];
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    for mut v in cols {
        sparse_matvec(m, &v, &mut mv);
        let norm0 = dot(&v, &mv).max(0.0).sqrt();
        if norm0 == 0.0 || !norm0.is_finite() {
            continue;
        }
        for _pass in 0..2 {
            for (qk, mqk) in q.iter().zip(&mq) {
                let c = dot(mqk, &v);
                v.iter_mut().zip(qk).for_each(|(a, b)| *a -= c * b);
            }
        }
        sparse_matvec(m, &v, &mut mv);
        let norm = dot(&v, &mv).max(0.0).sqrt();
        if norm < 1e-8 * norm0 {
            continue;
        }
        v.iter_mut().for_each(|a| *a /= norm);
        mv.iter_mut().for_each(|a| *a /= norm);
        q.push(v);
        mq.push(mv.clone());
    }
    Mat::<f64>::from_fn(n, q.len(), |i, j| q[j][i])
}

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
    let op = Linearized {
        chol: &chol,
        g: &sys.g1,
        m: &sys.mass,
        scale_g,
        n,
    };
    let nev = (wanted * 2 + 8).min(2 * n);
    let params = faer::matrix_free::eigen::PartialEigenParams {
        min_dim: (2 * nev).min(2 * n),
        max_dim: (4 * nev).min(2 * n),
        max_restarts: 300,
        ..Default::default()
    };
    let v0 = Col::<f64>::from_fn(2 * n, |i| 1.0 + 0.5 * ((i as f64) * 0.618).sin());
    let mut eigvecs = Mat::<c64>::zeros(2 * n, nev);
    let mut eigvals = vec![c64::new(0.0, 0.0); nev];
    let mut mem = MemBuffer::new(faer::matrix_free::eigen::partial_eigen_scratch(
        &op, nev, par, params,
    ));
    let info = faer::matrix_free::eigen::partial_eigen(
        eigvecs.as_mut(),
        &mut eigvals,
        &op,
        v0.as_ref(),
        1e-12,
        par,
        MemStack::new(&mut mem),
        params,
    );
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

struct Linearized<'a> {
    chol: &'a SparseCholesky,
    g: &'a faer::sparse::SparseColMat<usize, f64>,
    m: &'a faer::sparse::SparseColMat<usize, f64>,
    scale_g: f64,
    n: usize,
}

impl std::fmt::Debug for Linearized<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Linearized(n = {})", self.n)
    }
}

impl LinOp<f64> for Linearized<'_> {
    fn apply_scratch(&self, _rhs_ncols: usize, _par: Par) -> StackReq {
        StackReq::EMPTY
    }
    fn nrows(&self) -> usize {
        2 * self.n
    }
    fn ncols(&self) -> usize {
        2 * self.n
    }
    fn apply(&self, out: MatMut<'_, f64>, rhs: MatRef<'_, f64>, _par: Par, _stack: &mut MemStack) {
        let n = self.n;
        let mut out = out;
        let mut gu = vec![0.0; n];
        let mut mv = vec![0.0; n];
        for j in 0..rhs.ncols() {
            let u: Vec<f64> = (0..n).map(|i| rhs[(i, j)]).collect();
            let v: Vec<f64> = (0..n).map(|i| rhs[(n + i, j)]).collect();
            sparse_matvec(self.g, &u, &mut gu);
            sparse_matvec(self.m, &v, &mut mv);
            let b: Vec<f64> = (0..n).map(|i| self.scale_g * gu[i] + mv[i]).collect();
            let a = self.chol.solve(&b);
            for i in 0..n {
                out[(i, j)] = -a[i];
                out[(n + i, j)] = u[i];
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

/// Dense full-order reference (small models only): all pairs of the system's QEP.
pub fn dense_full_order(
    sys: &SpinningSystem<'_>,
    spin_rad_s: f64,
    coriolis: bool,
) -> Result<(Vec<QepMode>, f64), EigenError> {
    let k = to_dense(&sys.stiffness_at(spin_rad_s)?);
    let g = if coriolis {
        let g1 = to_dense(&sys.g1);
        Mat::from_fn(g1.nrows(), g1.ncols(), |i, j| spin_rad_s * g1[(i, j)])
    } else {
        Mat::<f64>::zeros(k.nrows(), k.ncols())
    };
    let m = to_dense(&sys.mass);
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
    let k = to_dense(&sys.stiffness_at(spin_rad_s)?);
    let n = k.nrows();
    let gs = if coriolis { spin_rad_s } else { 0.0 };
    let g1 = to_dense(&sys.g1);
    let m = to_dense(&sys.mass);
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
    let mu = a.eigenvalues().map_err(|_| EigenError::Dense)?;
    let mu_max = mu.iter().fold(0.0f64, |acc, v| acc.max(v.norm()));
    // Only the low end of the spectrum is resolved; the stiffest pairs are round-off.
    let tiny = 1e-6 * mu_max;
    let mut out: Vec<c64> = mu
        .iter()
        .filter(|v| v.norm() > tiny)
        .map(|v| c64::new(1.0, 0.0) / *v)
        .filter(|l| {
            let t = 1e-9 * l.norm();
            l.im > t || (l.im.abs() <= t && l.re > 0.0)
        })
        .map(|l| {
            if l.im.abs() <= 1e-9 * l.norm() {
                c64::new(l.re, 0.0)
            } else {
                l
            }
        })
        .collect();
    out.sort_by(|a, b| a.im.total_cmp(&b.im).then(b.re.total_cmp(&a.re)));
    Ok(out)
}

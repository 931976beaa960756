//! The reduced basis of a spin sweep (docs/theory.md section 6): undamped modes at a few
//! anchor spin rates plus static Krylov vectors, `M`-orthonormalized; each sweep point is then
//! a small dense QEP (rotordynamics' "QR-damp" approach), with full-order residuals in the
//! energy norm from a precomputed `R` factor.

use super::dense::{solve_dense_qep_lowest, QepMode};
use crate::solver::cancel::checkpoint;
use crate::solver::linalg::cholesky::SparseCholesky;
use crate::solver::linalg::congruence::{skew_part, symmetric_part};
use crate::solver::linalg::pencil::{EigenError, EigenOptions, Mass};
use crate::solver::linalg::sparse::{
    column, dense_transpose_times, sparse_times, symmetric_times, Csc,
};
use crate::solver::spinning::system::SpinningSystem;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::matmul::matmul;
use faer::linalg::qr::no_pivoting::factor::{
    qr_in_place, qr_in_place_scratch, recommended_block_size,
};
use faer::{c64, Accum, Mat, MatMut, MatRef, Par};

/// A sparse times dense product: [`sparse_times`], or [`symmetric_times`] for a symmetric
/// matrix (twice as fast).
type Product = fn(&Csc, MatRef<'_, f64>, Par) -> Mat<f64>;

/// Columns projected together in [`m_orthonormalize`].
const ORTHONORMALIZE_BLOCK: usize = 8;

/// A vector that keeps less than this fraction of its `M`-norm after the projections of the
/// Gram-Schmidt passes is taken as dependent on the basis and dropped.
const DEPENDENCE_TOLERANCE: f64 = 1e-8;
/// A vector left with less than this fraction of its `M`-norm after the projections has its
/// `M v` formed anew and is projected again (see `m_orthonormalize`).
const CANCELLATION_FRACTION: f64 = 1e-4;
/// Columns per block of the basis' sparse products (a cancel check after each block; 32
/// columns of a 30,888-DOF product take about 1.3 s).
const PRODUCT_BLOCK_COLUMNS: usize = 32;

/// A reduced basis `V` for a spin sweep of one system.
pub struct ReducedBasis {
    /// Basis vectors (system DOFs x r), `V^T M V` close to the identity.
    pub v: Mat<f64>,
    /// `V^T K_e V` [N/m].
    pub ke: Mat<f64>,
    /// `V^T K_2 V` [kg].
    pub k2: Mat<f64>,
    /// `V^T G_1 V` (skew) [kg].
    pub g1: Mat<f64>,
    /// `V^T M V` [kg].
    pub m: Mat<f64>,
    /// `R` of the thin QR of `L^-1 P W`, `W = [M V, G_1 V, K_e V, K_2 V]`, `K_e = P^T L L^T P`:
    /// `|W x|_{K_e^-1} = |R x|` gives full-order residual norms in the energy norm without
    /// touching full-order vectors (and without the squared conditioning of a Gram matrix).
    r_factor: Mat<f64>,
    /// The spin rates whose undamped modes span the basis [rad/s].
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
        Self::build_with_loads(sys, anchors_rad_s, modes_per_anchor, coriolis, opts, &[])
    }

    /// [`ReducedBasis::build`] plus the static responses `K_e^-1 f` to `loads` (a satellite's
    /// boom: the root couplings, so that the component model carries the boom's quasi-static
    /// response to the hub's motion, docs/satellite.md section 6).
    pub fn build_with_loads(
        sys: &SpinningSystem<'_>,
        anchors_rad_s: &[f64],
        modes_per_anchor: usize,
        coriolis: bool,
        opts: &EigenOptions,
        loads: &[Vec<f64>],
    ) -> Result<ReducedBasis, EigenError> {
        let n = sys.dim();
        let mut cols: Vec<Vec<f64>> = Vec::new();
        // The first anchor's modes, the Krylov vectors' start block.
        let mut phi = Mat::<f64>::zeros(n, 0);
        for (a, &spin) in anchors_rad_s.iter().enumerate() {
            checkpoint()?;
            let modes = sys.undamped_modes(spin, &opts.with_modes(modes_per_anchor.min(n)))?;
            cols.extend((0..modes.vectors.ncols()).map(|j| column(modes.vectors.as_ref(), j)));
            if a == 0 {
                phi = modes.vectors;
            }
        }
        // Krylov enrichment from the first anchor's modes with one factorization of `K_e`:
        // `K_e^-1 K_2 phi` and `K_e^-1 K_2 K_e^-1 K_2 phi` carry the first and second
        // derivatives of the modes in Omega^2 (what the prestress and softening do to them),
        // `K_e^-1 G_1 phi` the quasi-static Coriolis response of the stiff DOFs.
        let chol = sys.stiffness_factor(opts.par)?;
        // The second derivative matters for the lowest modes (the ones the centrifugal field
        // changes most, relative to their frequency): measured 1e-4 on the paper's study
        // without it, 3e-6 with it for the lower half.
        let second_order = phi.ncols().div_ceil(2);
        // Each family in one block solve: the factor is read once per block instead of once
        // per vector (a single-vector solve is memory-bound).
        // `times`: the symmetric product for `K_2`, the general one for the skew `G_1`.
        let solve_block = |a: &Csc, b: MatRef<'_, f64>, times: Product| {
            checkpoint()?;
            Ok::<_, EigenError>(chol.solve_columns(&times(a, b, opts.par), opts.par))
        };
        let first = solve_block(&sys.k2, phi.as_ref(), symmetric_times)?;
        let second = solve_block(
            &sys.k2,
            first.as_ref().subcols(0, second_order),
            symmetric_times,
        )?;
        let coriolis_response = if coriolis {
            Some(solve_block(&sys.g1, phi.as_ref(), sparse_times)?)
        } else {
            None
        };
        for k in 0..phi.ncols() {
            if k < second_order {
                cols.push(column(second.as_ref(), k));
            }
            cols.push(column(first.as_ref(), k));
            if let Some(c) = &coriolis_response {
                cols.push(column(c.as_ref(), k));
            }
        }
        if !loads.is_empty() {
            checkpoint()?;
            let f = Mat::<f64>::from_fn(n, loads.len(), |i, j| loads[j][i]);
            let x = chol.solve_columns(&f, opts.par);
            cols.extend((0..x.ncols()).map(|j| column(x.as_ref(), j)));
        }
        Self::from_vectors(sys, chol, cols, anchors_rad_s, opts.par)
    }

    /// The columns `cols` (system DOFs) as a basis: `M`-orthonormalized (dependent columns
    /// dropped) and the system's matrices projected on it, as for a built basis. A coarser
    /// model's copy of a component basis (`solver::satellite::build_satellite_with_coarser`).
    pub fn from_columns(
        sys: &SpinningSystem<'_>,
        cols: Vec<Vec<f64>>,
        anchors_rad_s: &[f64],
        par: Par,
    ) -> Result<ReducedBasis, EigenError> {
        let chol = sys.stiffness_factor(par)?;
        Self::from_vectors(sys, chol, cols, anchors_rad_s, par)
    }

    fn from_vectors(
        sys: &SpinningSystem<'_>,
        ke_factor: &SparseCholesky,
        cols: Vec<Vec<f64>>,
        anchors_rad_s: &[f64],
        par: Par,
    ) -> Result<ReducedBasis, EigenError> {
        checkpoint()?;
        let v = m_orthonormalize(sys.pencil_mass(), cols)?;
        let r = v.ncols();
        // Sparse x dense products by blocks of columns, a cancel check after each block: the
        // four products took 7.5 s without a check at 23,760 DOFs and 84 vectors, one of them
        // 9.3 s at 30,888 DOFs and 224 vectors (`examples/cost_calibration`, longest step).
        // Each column of the product depends on its own column only: the blocks change no
        // bit of the result.
        let apply = |times: &dyn Fn(MatRef<'_, f64>) -> Mat<f64>| -> Result<Mat<f64>, EigenError> {
            let mut av = Mat::<f64>::zeros(v.nrows(), r);
            let mut c0 = 0;
            while c0 < r {
                let w = PRODUCT_BLOCK_COLUMNS.min(r - c0);
                let block = times(v.as_ref().subcols(c0, w));
                av.as_mut().subcols_mut(c0, w).copy_from(block.as_ref());
                checkpoint()?;
                c0 += w;
            }
            Ok(av)
        };
        let (mv, gv, kv, k2v) = (
            apply(&|b| sys.pencil_mass().times(b))?,
            apply(&|b| sparse_times(&sys.g1, b, par))?,
            apply(&|b| symmetric_times(&sys.stiffness, b, par))?,
            apply(&|b| symmetric_times(&sys.k2, b, par))?,
        );
        let project = |av: &Mat<f64>| dense_transpose_times(v.as_ref(), av.as_ref(), Par::Seq);
        let w = Mat::<f64>::from_fn(v.nrows(), 4 * r, |i, c| {
            let (blk, j) = (c / r, c % r);
            match blk {
                0 => mv[(i, j)],
                1 => gv[(i, j)],
                2 => kv[(i, j)],
                _ => k2v[(i, j)],
            }
        });
        checkpoint()?;
        // Residuals are measured in the K_e^-1 norm (the energy norm of the error): with
        // K_e = P^T L L^T P, |r|_{K_e^-1} = |L^-1 P r| = |R x| for the QR of L^-1 P W.
        let r_factor = thin_r(ke_factor.l_solve_columns(&w, par), par);
        Ok(ReducedBasis {
            ke: symmetric_part(project(&kv).as_ref()),
            k2: symmetric_part(project(&k2v).as_ref()),
            g1: skew_part(project(&gv).as_ref()),
            m: symmetric_part(project(&mv).as_ref()),
            r_factor,
            anchors_rad_s: anchors_rad_s.to_vec(),
            v,
        })
    }

    /// A "basis" given by its reduced matrices alone (`V` the identity, no residuals: they
    /// read 0), for checks of the sweep's stages on small systems with known eigenvalues
    /// (`analysis::inspect::small_gyroscopic_sweep`).
    pub fn from_matrices(ke: Mat<f64>, k2: Mat<f64>, g1: Mat<f64>, m: Mat<f64>) -> ReducedBasis {
        let r = ke.nrows();
        ReducedBasis {
            v: Mat::<f64>::identity(r, r),
            ke: symmetric_part(ke.as_ref()),
            k2: symmetric_part(k2.as_ref()),
            g1: skew_part(g1.as_ref()),
            m: symmetric_part(m.as_ref()),
            r_factor: Mat::<f64>::zeros(0, 4 * r),
            anchors_rad_s: Vec::new(),
        }
    }

    /// Number of basis vectors.
    pub fn len(&self) -> usize {
        self.v.ncols()
    }

    /// True for an empty basis.
    pub fn is_empty(&self) -> bool {
        self.v.ncols() == 0
    }

    /// All pairs of the reduced problem at one spin rate, with the stability tolerance.
    pub fn solve(
        &self,
        spin_rad_s: f64,
        coriolis: bool,
    ) -> Result<(Vec<QepMode>, f64), EigenError> {
        self.solve_lowest(spin_rad_s, coriolis, usize::MAX)
    }

    /// The `count` lowest pairs of the reduced problem at one spin rate (every pair beyond a
    /// divergence speed), with the stability tolerance of [`ReducedBasis::solve`].
    pub fn solve_lowest(
        &self,
        spin_rad_s: f64,
        coriolis: bool,
        count: usize,
    ) -> Result<(Vec<QepMode>, f64), EigenError> {
        let r = self.len();
        let w2 = spin_rad_s * spin_rad_s;
        let k = Mat::from_fn(r, r, |i, j| self.ke[(i, j)] + w2 * self.k2[(i, j)]);
        let g = if coriolis {
            Mat::from_fn(r, r, |i, j| spin_rad_s * self.g1[(i, j)])
        } else {
            Mat::<f64>::zeros(r, r)
        };
        solve_dense_qep_lowest(k.as_ref(), g.as_ref(), Some(self.m.as_ref()), count)
    }

    /// Relative full-order residual `|(lambda^2 M + lambda G + K) V y| /
    /// (|lambda|^2 |M V y| + |lambda| |G V y| + |K V y|)`, all norms the `K_e^-1` norm (the
    /// energy norm: the Euclidean norm is dominated by the stiff axial DOFs and says little
    /// about the frequency), from the `R` factor.
    pub fn residual(&self, spin_rad_s: f64, coriolis: bool, mode: &QepMode) -> f64 {
        self.residuals(spin_rad_s, coriolis, std::slice::from_ref(mode))[0]
    }

    /// [`Self::residual`] of several pairs at one spin rate. `R`'s four column blocks (`M V`,
    /// `G V`, `K_e V`, `K_2 V`) times all the pairs' vectors at once: one dense product per
    /// block, then each norm is a sum of the four images with the pair's coefficients. Mode by
    /// mode, one triangular pass per norm, this was 6 % of the paper study's CPU (`perf`).
    pub fn residuals(&self, spin_rad_s: f64, coriolis: bool, modes: &[QepMode]) -> Vec<f64> {
        let (r, n, rows) = (self.len(), modes.len(), self.r_factor.nrows());
        if n == 0 {
            return Vec::new();
        }
        if rows == 0 {
            return vec![0.0; n];
        }
        // Real and imaginary parts side by side: columns 0..n and n..2n.
        let y = Mat::<f64>::from_fn(r, 2 * n, |i, c| {
            let v = modes[c % n].vector[i];
            if c < n {
                v.re
            } else {
                v.im
            }
        });
        let images: Vec<Mat<f64>> = (0..4)
            .map(|b| {
                let mut u = Mat::<f64>::zeros(rows, 2 * n);
                faer::linalg::matmul::matmul(
                    u.as_mut(),
                    faer::Accum::Replace,
                    self.r_factor.as_ref().subcols(b * r, r),
                    y.as_ref(),
                    1.0,
                    Par::Seq,
                );
                u
            })
            .collect();
        let om = if coriolis { spin_rad_s } else { 0.0 };
        let w2 = spin_rad_s * spin_rad_s;
        modes
            .iter()
            .enumerate()
            .map(|(k, mode)| {
                let l = mode.lambda;
                let coef = [l * l, l * om, c64::new(1.0, 0.0), c64::new(w2, 0.0)];
                let at = |b: usize, i: usize| c64::new(images[b][(i, k)], images[b][(i, n + k)]);
                let norm = |blocks: &[usize]| -> f64 {
                    (0..rows)
                        .map(|i| {
                            let acc: c64 = blocks.iter().map(|&b| coef[b] * at(b, i)).sum();
                            acc.norm_sqr()
                        })
                        .sum::<f64>()
                        .sqrt()
                };
                let denom = norm(&[0]) + norm(&[1]) + norm(&[2, 3]);
                if denom == 0.0 {
                    0.0
                } else {
                    norm(&[0, 1, 2, 3]) / denom
                }
            })
            .collect()
    }

    /// `V y` for a reduced complex vector: real and imaginary parts on the system DOFs.
    pub fn lift(&self, y: &[c64]) -> (Vec<f64>, Vec<f64>) {
        let r = self.len();
        let parts = Mat::<f64>::from_fn(r, 2, |j, c| if c == 0 { y[j].re } else { y[j].im });
        let mut out = Mat::<f64>::zeros(self.v.nrows(), 2);
        faer::linalg::matmul::matmul(
            out.as_mut(),
            faer::Accum::Replace,
            self.v.as_ref(),
            parts.as_ref(),
            1.0,
            Par::Seq,
        );
        (column(out.as_ref(), 0), column(out.as_ref(), 1))
    }

    /// A reduced real vector `V y` on the system DOFs (basis column `j` for a unit `y`).
    pub fn basis_vector(&self, j: usize) -> Vec<f64> {
        column(self.v.as_ref(), j)
    }

    /// Mass-weighted MAC of two reduced vectors, `|a^H M b|^2 / (a^H M a)(b^H M b)`.
    pub fn mac(&self, a: &[c64], b: &[c64]) -> f64 {
        mac_of(a, &self.mass_times(a), b, &self.mass_times(b))
    }

    /// `M y` in the reduced coordinates (for [`mac_of`], once per vector). Row `i` of `M` read
    /// as its column `i` (`M` is symmetric bit for bit, `symmetric_part`): contiguous, where
    /// the row of a column-major matrix strided every term (the same sums in the same order).
    pub fn mass_times(&self, y: &[c64]) -> Vec<c64> {
        (0..self.m.ncols())
            .map(|i| {
                let mut row = c64::new(0.0, 0.0);
                for (yj, &mji) in y.iter().zip(self.m.col(i).iter()) {
                    row += *yj * mji;
                }
                row
            })
            .collect()
    }
}

/// Mass-weighted MAC from the vectors and their mass products `ma = M a`, `mb = M b`
/// ([`ReducedBasis::mass_times`]): `O(r)` per pair instead of `O(r^2)` (tracking 40 modes
/// over 101 points spent 8 s in the pairs' products at 154 basis vectors).
pub fn mac_of(a: &[c64], ma: &[c64], b: &[c64], mb: &[c64]) -> f64 {
    let dot = |x: &[c64], mx: &[c64]| -> c64 {
        let mut acc = c64::new(0.0, 0.0);
        for (xi, mxi) in x.iter().zip(mx) {
            acc += xi.conj() * *mxi;
        }
        acc
    };
    let ab = dot(a, mb).norm();
    let aa = dot(a, ma).re;
    let bb = dot(b, mb).re;
    if aa <= 0.0 || bb <= 0.0 {
        0.0
    } else {
        ab * ab / (aa * bb)
    }
}

/// `R` of the thin QR of `a` (`a.ncols()` square, exactly upper triangular: `residuals`
/// multiplies whole blocks of it), factored in place at the given parallelism. faer's
/// convenience `a.qr()` copies `a` and runs at the global parallelism: 36 ms against 22 ms
/// for the paper boom's 5,040 x 196 (a temporary timing example).
fn thin_r(mut a: Mat<f64>, par: Par) -> Mat<f64> {
    let (n, m) = (a.nrows(), a.ncols());
    let size = n.min(m);
    let block = recommended_block_size::<f64>(n, m).max(1);
    let mut householder = Mat::<f64>::zeros(block, size);
    let mut mem = MemBuffer::new(qr_in_place_scratch::<f64>(
        n,
        m,
        block,
        par,
        Default::default(),
    ));
    qr_in_place(
        a.as_mut(),
        householder.as_mut(),
        par,
        MemStack::new(&mut mem),
        Default::default(),
    );
    Mat::<f64>::from_fn(size, m, |i, j| if i <= j { a[(i, j)] } else { 0.0 })
}

/// `M`-orthonormal basis of the span of `cols`, in their order (classical Gram-Schmidt twice
/// per vector, "twice is enough"; a vector keeping less than [`DEPENDENCE_TOLERANCE`] of its
/// `M`-norm is dropped).
///
/// `M X` is formed once for all vectors (one blocked sparse product) and carried through the
/// projections (`M (v - Q c) = M v - (M Q) c`), and the projections are dense products:
/// vector by vector with a sparse product each and scalar dot loops, this took 0.72 s of the
/// paper study's 14 s (sum of its 12 analyses, `examples/study_stages`). Blocks of
/// [`ORTHONORMALIZE_BLOCK`] columns are projected against the vectors accepted before them
/// together (block classical Gram-Schmidt twice), then column by column within the block:
/// one matrix-vector product per column against the whole basis read it from memory four
/// times per column (0.28 s of the study's 11 s). The carried `M v`
/// differs from a fresh product by round-off amplified at most by the dropped fraction (1e8):
/// it serves only the orthogonalization; the reduced matrices are formed from fresh products
/// of the final basis ([`ReducedBasis::from_vectors`]).
fn m_orthonormalize(m: Mass<'_>, cols: Vec<Vec<f64>>) -> Result<Mat<f64>, EigenError> {
    let n = cols.first().map_or(0, |c| c.len());
    let x = Mat::<f64>::from_fn(n, cols.len(), |i, j| cols[j][i]);
    drop(cols);
    checkpoint()?;
    let mx = m.times(x.as_ref());
    let mut q = Mat::<f64>::zeros(n, x.ncols());
    let mut mq = Mat::<f64>::zeros(n, x.ncols());
    let mut k = 0;
    let mut j0 = 0;
    while j0 < x.ncols() {
        // A cancel check per block: the whole took 12.8 s at 30,888 DOFs and 224 vectors
        // (before it was blocked).
        checkpoint()?;
        let width = ORTHONORMALIZE_BLOCK.min(x.ncols() - j0);
        // The block against the vectors accepted before it, twice, by matrix products.
        let mut v = x.as_ref().subcols(j0, width).to_owned();
        let mut mv = mx.as_ref().subcols(j0, width).to_owned();
        let norm0: Vec<f64> = (0..width)
            .map(|c| (v.col(c).transpose() * mv.col(c)).max(0.0).sqrt())
            .collect();
        let k0 = k;
        project_out_twice(
            q.as_ref().subcols(0, k0),
            mq.as_ref().subcols(0, k0),
            v.as_mut(),
            mv.as_mut(),
        );
        // Then each column against the block's vectors accepted before it, twice.
        for col in 0..width {
            if norm0[col] == 0.0 || !norm0[col].is_finite() {
                continue;
            }
            let (mut vc, mut mvc) = (v.col(col).to_owned(), mv.col(col).to_owned());
            project_out_twice(
                q.as_ref().subcols(k0, k - k0),
                mq.as_ref().subcols(k0, k - k0),
                vc.as_mat_mut(),
                mvc.as_mat_mut(),
            );
            let mut norm = (vc.transpose() * &mvc).max(0.0).sqrt();
            if norm < CANCELLATION_FRACTION * norm0[col] {
                // Most of the vector was in the basis already: the carried `M v` has lost
                // about `log10(norm0 / norm)` digits, and a basis built on it was not
                // `M`-orthonormal (measured: 60 modes of the paper's boom at rest, 224
                // vectors, `V^T M V` off the identity by 5e-6 on its diagonal and not
                // positive definite, so the sweep's dense solve failed). `M v` is formed
                // anew and the vector projected again.
                let fresh = m.times(vc.as_mat());
                mvc = fresh.col(0).to_owned();
                project_out_twice(
                    q.as_ref().subcols(0, k),
                    mq.as_ref().subcols(0, k),
                    vc.as_mat_mut(),
                    mvc.as_mat_mut(),
                );
                let fresh = m.times(vc.as_mat());
                mvc = fresh.col(0).to_owned();
                norm = (vc.transpose() * &mvc).max(0.0).sqrt();
            }
            if norm < DEPENDENCE_TOLERANCE * norm0[col] {
                continue;
            }
            q.as_mut().col_mut(k).copy_from(&vc * (1.0 / norm));
            mq.as_mut().col_mut(k).copy_from(&mvc * (1.0 / norm));
            k += 1;
        }
        j0 += width;
    }
    Ok(q.as_ref().subcols(0, k).to_owned())
}

/// `v -= Q (MQ)^T v` twice (classical Gram-Schmidt against the `M`-orthonormal `Q`), with
/// `M v` carried along: `M v -= (M Q) c`.
fn project_out_twice(
    q: MatRef<'_, f64>,
    mq: MatRef<'_, f64>,
    mut v: MatMut<'_, f64>,
    mut mv: MatMut<'_, f64>,
) {
    let mut c = Mat::<f64>::zeros(q.ncols(), v.ncols());
    for _pass in 0..2 {
        matmul(
            c.as_mut(),
            Accum::Replace,
            mq.transpose(),
            v.as_ref(),
            1.0,
            Par::Seq,
        );
        matmul(v.as_mut(), Accum::Add, q, c.as_ref(), -1.0, Par::Seq);
        matmul(mv.as_mut(), Accum::Add, mq, c.as_ref(), -1.0, Par::Seq);
    }
}

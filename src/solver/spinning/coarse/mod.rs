//! Coarser models of a spinning system, obtained by Galerkin restriction instead of a new
//! assembly (docs/theory.md section 6.7): the error estimate compares the system's undamped
//! frequencies with theirs.
//!
//! Both coarser spaces are exact subspaces of the system's, so `A_c = P^T A P` for each of
//! `K_e`, `M`, `K_2` *is* the coarser model (same section integrals, same prestress field,
//! same tip body), and by the Courant-Fischer theorem each undamped frequency of the coarser
//! model is an upper bound of the system's with the same index:
//!
//! * **Order N - 1.** The expansion is the hierarchical orthonormal Taylor basis (`F~ = L^-1 m`
//!   with `L` lower-triangular, functions ordered by degree, `expansion.rs`): its first
//!   `M' = N (N + 1) / 2` functions span exactly the monomials of degree `<= N - 1`. Keeping the
//!   DOFs with `tau < M'` is TE N-1 (on TE N's section quadrature). The tip body's rigid end
//!   section only moves the constant and linear functions (`tau < 3`), so its six master DOFs
//!   are kept as they are.
//! * **Half the elements.** Neighbouring elements merged pairwise (the last one alone when the
//!   count is odd): a Lagrange polynomial on the union of two elements is one on each, so the
//!   merged mesh's space lies in the system's; `P` interpolates the merged elements' shape
//!   functions at the system's nodes. The element ends kept are every other one of the
//!   system's, whatever the grading.

use super::rigid_body::rigid_section_map;
use super::system::SpinningSystem;
use crate::solver::linalg::cholesky::{CholeskyPattern, SparseCholesky};
use crate::solver::linalg::congruence::{congruence, symmetric_part};
use crate::solver::linalg::pencil::EigenError;
use crate::solver::linalg::sparse::{
    combine, dense_transpose_times, sparse_times, symmetric_times, transpose_times, Csc,
};
use faer::sparse::{SymbolicSparseColMat, Triplet};
use faer::{Mat, MatRef, Par, Side};
use std::sync::Arc;

/// Interpolation weights below this are the round-off of a shape function at another node
/// (exactly 0 in exact arithmetic; measured at most 4e-16 on B4): dropped from `P`.
const SHAPE_ROUND_OFF: f64 = 1e-12;

/// Which coarser space.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Coarsening {
    /// The Taylor order one lower (the DOFs of the first `N (N + 1) / 2` functions).
    Order {
        /// The coarser order, `N - 1`.
        order: usize,
    },
    /// Neighbouring elements merged pairwise.
    Mesh {
        /// Elements of the coarser mesh, `ceil(n_e / 2)`.
        elements: usize,
    },
}

/// Shifts tried, in units of `-Omega^2`, when the coarser `K(Omega)` is not positive definite
/// (beyond a divergence speed): 1, 4, 16, ..., as the system's undamped solve does.
const MAX_SHIFT_STEPS: i32 = 30;

/// A coarser model of a spinning system: `P^T K_e P`, `P^T M P`, `P^T K_2 P`.
pub struct CoarseSystem {
    /// What was coarsened.
    pub coarsening: Coarsening,
    /// The parts that depend on `K_e` and `M` only (shared between the systems of a
    /// `RestShare` entry).
    rest: Arc<CoarseRest>,
    k2: Csc,
}

/// The coarser model's parts made from the model, `K_e` and `M` alone.
pub(crate) struct CoarseRest {
    coarsening: Coarsening,
    rows: Prolongation,
    /// `P` (system DOFs x coarser DOFs); `P^T x` is `transpose_times(P, x)`.
    p: Csc,
    stiffness: Csc,
    mass: Csc,
    /// The symbolic factorization of `K_e`'s pattern, for `K(Omega) - sigma M` at every check
    /// spin rate and shift.
    pattern: CholeskyPattern,
}

impl CoarseRest {
    /// Bytes of its three sparse matrices.
    pub(crate) fn bytes(&self) -> usize {
        [&self.p, &self.stiffness, &self.mass]
            .into_iter()
            .map(super::rest::matrix_bytes)
            .sum()
    }
}

impl CoarseSystem {
    /// TE N-1 of the system (none at order 1).
    pub fn lower_order(sys: &SpinningSystem<'_>) -> Result<Option<Self>, EigenError> {
        let order = sys.model.spec.order;
        if order < 2 {
            return Ok(None);
        }
        let coarsening = Coarsening::Order { order: order - 1 };
        Self::restrict(sys, coarsening, || {
            order_prolongation(sys, order * (order + 1) / 2)
        })
        .map(Some)
    }

    /// The system on half its elements (none on one element).
    pub fn coarser_mesh(sys: &SpinningSystem<'_>) -> Result<Option<Self>, EigenError> {
        let elements = sys.model.mesh.elements();
        if elements < 2 {
            return Ok(None);
        }
        let coarsening = Coarsening::Mesh {
            elements: elements.div_ceil(2),
        };
        Self::restrict(sys, coarsening, || mesh_prolongation(sys)).map(Some)
    }

    /// Number of DOFs of the coarser model.
    #[cfg(test)]
    pub fn dim(&self) -> usize {
        self.rest.stiffness.nrows()
    }

    /// Lowest undamped modes at one spin rate, as [`SpinningSystem::undamped_modes`].
    #[cfg(test)]
    pub fn undamped_modes(
        &self,
        spin_rad_s: f64,
        opts: &crate::solver::linalg::pencil::EigenOptions,
    ) -> Result<crate::solver::linalg::pencil::Modes, EigenError> {
        super::system::undamped_modes_of(
            &self.rest.stiffness,
            &self.k2,
            &self.rest.mass,
            spin_rad_s,
            opts,
        )
    }

    /// Upper bounds of the coarser model's lowest undamped `w^2` at one spin rate, one per
    /// column of `mass_modes = M Phi` (the system's modes times its mass): the Ritz values of
    /// the coarser pencil on `X = K_c(Omega)^-1 P^T M Phi`. For an exact mode
    /// `P^T M phi w^2 = P^T K phi`, so each column is the energy projection of a system mode
    /// onto the coarser space, its best approximation there: the Ritz values are close to the
    /// coarser model's eigenvalues and never below them (Courant-Fischer), at the cost of one
    /// factorization and one solve per mode instead of an eigen-solve. Beyond a divergence
    /// speed `K_c(Omega)` is shifted as in the system's undamped solve.
    pub fn projected_omega2(
        &self,
        spin_rad_s: f64,
        mass_modes: MatRef<'_, f64>,
        par: Par,
    ) -> Result<Vec<f64>, EigenError> {
        crate::solver::cancel::checkpoint()?;
        let omega2 = spin_rad_s * spin_rad_s;
        let rest = &*self.rest;
        let k = combine(&rest.stiffness, &[(omega2, &self.k2)])?;
        let rhs = transpose_times(&rest.p, mass_modes, par);
        let mut shift = 0.0;
        let mut factor = SparseCholesky::on_pattern(&rest.pattern, &k, par);
        let mut step = 0;
        while factor.is_err() && omega2 > 0.0 && step <= MAX_SHIFT_STEPS {
            shift = -(4f64.powi(step)) * omega2;
            factor = SparseCholesky::on_pattern(
                &rest.pattern,
                &combine(&k, &[(-shift, &rest.mass)])?,
                par,
            );
            step += 1;
        }
        let x = factor?.solve_columns(&rhs, par);
        crate::solver::cancel::checkpoint()?;
        // `(K - sigma M) X = rhs`, so `X^T K X = X^T rhs + sigma X^T M X`: no product with
        // the coarser `K`.
        let mx = symmetric_times(&rest.mass, x.as_ref(), par);
        let xm = symmetric_part(dense_transpose_times(x.as_ref(), mx.as_ref(), par).as_ref());
        let xr = dense_transpose_times(x.as_ref(), rhs.as_ref(), par);
        let xk = symmetric_part(
            Mat::from_fn(xm.nrows(), xm.ncols(), |i, j| {
                xr[(i, j)] + shift * xm[(i, j)]
            })
            .as_ref(),
        );
        dense_pencil_values(&xk, &xm)
    }

    /// The energy projections onto the coarser space of the columns of `v` (system DOFs x
    /// r), as system DOFs: `P K_c^-1 P^T K_e v` with the stiffness at rest, each column's
    /// best approximation in the coarser space in the energy norm. A basis of the system (a
    /// satellite boom's component basis: its clamped modes, Krylov vectors and static root
    /// responses) carried to the coarser model this way represents the same motions there, so
    /// the coarser satellite is the run's with each boom's space coarsened
    /// (`solver::satellite::build_satellite_with_coarser`).
    pub fn energy_projection(
        &self,
        sys: &SpinningSystem<'_>,
        v: MatRef<'_, f64>,
        par: Par,
    ) -> Result<Mat<f64>, EigenError> {
        crate::solver::cancel::checkpoint()?;
        let rest = &*self.rest;
        let kv = symmetric_times(&sys.stiffness, v, par);
        let rhs = transpose_times(&rest.p, kv.as_ref(), par);
        let factor = SparseCholesky::on_pattern(&rest.pattern, &rest.stiffness, par)?;
        let x = factor.solve_columns(&rhs, par);
        Ok(sparse_times(&rest.p, x.as_ref(), par))
    }

    /// The restrictions of `K_e` and `M` (from the system's rest entry when it has one) and
    /// of `K_2`.
    fn restrict(
        sys: &SpinningSystem<'_>,
        coarsening: Coarsening,
        prolongation: impl FnOnce() -> Prolongation,
    ) -> Result<Self, EigenError> {
        let make = || -> Result<CoarseRest, EigenError> {
            let rows = prolongation();
            let p = rows.matrix()?;
            // The patterns nest as the system's do (`K_2`'s and `M`'s inside `K_e`'s): a
            // product's pattern depends only on its factors' patterns.
            let stiffness = galerkin(&rows, &p, &sys.stiffness)?;
            let mass = galerkin(&rows, &p, &sys.mass)?;
            Ok(CoarseRest {
                coarsening,
                pattern: CholeskyPattern::new(&stiffness)?,
                stiffness,
                mass,
                rows,
                p,
            })
        };
        let rest = match sys.rest_entry() {
            Some(entry) => entry.coarse(|c| c.coarsening == coarsening, make)?,
            None => Arc::new(make()?),
        };
        let k2 = galerkin(&rest.rows, &rest.p, &sys.k2)?;
        Ok(CoarseSystem {
            coarsening,
            rest,
            k2,
        })
    }
}

/// `P^T A P` (a selection when `P` is one), after a cancel check.
fn galerkin(rows: &Prolongation, p: &Csc, a: &Csc) -> Result<Csc, EigenError> {
    crate::solver::cancel::checkpoint()?;
    Ok(match &rows.selection {
        Some(map) => select(a, map, rows.cols),
        None => galerkin_product(a, &rows.rows, p),
    })
}

/// The rows and columns of `a` kept by a selection (`map[i]`: the new index of `i`, in
/// increasing order), directly: no product, the rows stay sorted.
fn select(a: &Csc, map: &[Option<usize>], n: usize) -> Csc {
    let (sym, vals) = a.parts();
    let mut col_ptr = Vec::with_capacity(n + 1);
    let mut row_idx = Vec::new();
    let mut values = Vec::new();
    col_ptr.push(0);
    for (c, new_c) in map.iter().enumerate() {
        if new_c.is_none() {
            continue;
        }
        for p in sym.col_ptr()[c]..sym.col_ptr()[c + 1] {
            if let Some(r) = map[sym.row_idx()[p]] {
                row_idx.push(r);
                values.push(vals[p]);
            }
        }
        col_ptr.push(row_idx.len());
    }
    let symbolic = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
    Csc::new(symbolic, values)
}

/// `P^T A P`, column by column of the result, through two dense accumulators: coarser column
/// `c` is first `A P[:, c]` (the columns `j` of `A` that `c` interpolates, weighted by
/// `P[j][c]`), then mapped through `P`'s rows (`rows[i]`: the coarser DOFs and weights of
/// system DOF `i`). The pattern is structural (an entry is kept once touched, even if it sums
/// to zero), so the three matrices' patterns nest as the system's do. In place of two general
/// sparse products and a sort of each column (faer leaves a product's rows unsorted), which
/// were 5 % of the paper study's CPU (`perf`); a single pass (`P^T` applied to each entry of
/// `A` as it is read) does four times the multiply-adds of the two stages and was no faster.
///
/// Each accumulator is a dense vector with a flag per entry, set without a test, and read
/// back by a scan of the range the column touched (a banded product's columns fill most of
/// theirs): the first version marked entries on first touch in a list and sorted it per
/// column: 43 ms for the paper boom's `K_e` (with its tip body), 15.8 ms for its `M` and
/// 15.6 ms for its `K_2`, against 30.7, 10.5 and 10.4 ms for this one (a temporary timing
/// test, median of 7; docs/performance.md).
fn galerkin_product(a: &Csc, rows: &[Vec<(usize, f64)>], p: &Csc) -> Csc {
    let (n_fine, n) = (p.nrows(), p.ncols());
    // `P` by rows, flattened: row `i` is `entries[row_ptr[i]..row_ptr[i + 1]]`.
    let mut row_ptr = Vec::with_capacity(rows.len() + 1);
    let mut entries: Vec<(usize, f64)> = Vec::new();
    row_ptr.push(0);
    for row in rows {
        entries.extend_from_slice(row);
        row_ptr.push(entries.len());
    }
    // The row range of each column of `A`.
    let range: Vec<(usize, usize)> = (0..a.ncols())
        .map(|j| {
            let r = a.symbolic().row_idx_of_col_raw(j);
            let lo = r.iter().copied().min().unwrap_or(usize::MAX);
            (lo, r.iter().copied().max().unwrap_or(0))
        })
        .collect();
    let (mut fine, mut fine_touched) = (vec![0.0; n_fine], vec![false; n_fine]);
    let (mut coarse, mut coarse_touched) = (vec![0.0; n], vec![false; n]);
    let mut col_ptr = Vec::with_capacity(n + 1);
    let mut row_idx = Vec::new();
    let mut values = Vec::new();
    col_ptr.push(0);
    for c in 0..n {
        let (mut lo, mut hi) = (usize::MAX, 0);
        for (j, &w) in p.symbolic().row_idx_of_col(c).zip(p.val_of_col(c)) {
            for (&i, &v) in a
                .symbolic()
                .row_idx_of_col_raw(j)
                .iter()
                .zip(a.val_of_col(j))
            {
                fine[i] += w * v;
                fine_touched[i] = true;
            }
            lo = lo.min(range[j].0);
            hi = hi.max(range[j].1);
        }
        let (mut clo, mut chi) = (usize::MAX, 0);
        for i in lo..=hi.min(n_fine.saturating_sub(1)) {
            if !fine_touched[i] {
                continue;
            }
            let v = fine[i];
            fine[i] = 0.0;
            fine_touched[i] = false;
            for &(ci, wi) in &entries[row_ptr[i]..row_ptr[i + 1]] {
                coarse[ci] += wi * v;
                coarse_touched[ci] = true;
                clo = clo.min(ci);
                chi = chi.max(ci);
            }
        }
        for ci in clo..=chi.min(n.saturating_sub(1)) {
            if coarse_touched[ci] {
                row_idx.push(ci);
                values.push(coarse[ci]);
                coarse[ci] = 0.0;
                coarse_touched[ci] = false;
            }
        }
        col_ptr.push(row_idx.len());
    }
    let symbolic = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
    Csc::new(symbolic, values)
}

/// Eigenvalues of the dense pencil `A y = w^2 B y` (`B` positive definite), ascending.
pub(crate) fn dense_pencil_values(a: &Mat<f64>, b: &Mat<f64>) -> Result<Vec<f64>, EigenError> {
    let llt = b.llt(Side::Lower).map_err(|_| EigenError::Dense)?;
    let c = congruence(llt.L(), a.as_ref(), Par::Seq);
    let mut values = symmetric_part(c.as_ref())
        .self_adjoint_eigenvalues(Side::Lower)
        .map_err(|_| EigenError::Dense)?;
    values.sort_by(f64::total_cmp);
    Ok(values)
}

/// The lowest `wanted` pairs of the dense pencil `A y = w^2 B y` (`B` positive definite):
/// `w^2` ascending and the `B`-orthonormal vectors as columns.
pub(crate) fn dense_pencil(
    a: &Mat<f64>,
    b: &Mat<f64>,
    wanted: usize,
) -> Result<(Vec<f64>, Mat<f64>), EigenError> {
    let llt = b.llt(Side::Lower).map_err(|_| EigenError::Dense)?;
    let l = llt.L().to_owned();
    let c = symmetric_part(congruence(l.as_ref(), a.as_ref(), Par::Seq).as_ref());
    let evd = c
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| EigenError::Dense)?;
    let s = evd.S().column_vector();
    let mut order: Vec<usize> = (0..c.nrows()).collect();
    order.sort_by(|&i, &j| s[i].total_cmp(&s[j]));
    order.truncate(wanted);
    let mut y = Mat::<f64>::from_fn(c.nrows(), order.len(), |r, col| evd.U()[(r, order[col])]);
    faer::linalg::triangular_solve::solve_upper_triangular_in_place(
        l.transpose(),
        y.as_mut(),
        Par::Seq,
    );
    Ok((order.iter().map(|&i| s[i]).collect(), y))
}

/// `P` by rows: the coarser DOFs (and weights) each system DOF interpolates.
struct Prolongation {
    rows: Vec<Vec<(usize, f64)>>,
    cols: usize,
    /// For a selection (every row one unit entry or none): the new index of each DOF.
    selection: Option<Vec<Option<usize>>>,
}

impl Prolongation {
    /// `P` as a sparse matrix.
    fn matrix(&self) -> Result<Csc, EigenError> {
        let mut t = Vec::new();
        for (r, row) in self.rows.iter().enumerate() {
            for &(c, w) in row {
                t.push(Triplet::new(r, c, w));
            }
        }
        Csc::try_new_from_triplets(self.rows.len(), self.cols, &t)
            .map_err(|e| EigenError::Factorization(format!("{e:?}")))
    }
}

/// Free nodes of the system that keep their own coefficients (all but the tip node when the
/// tip body's masters replace it), and whether there are masters.
fn own_nodes(sys: &SpinningSystem<'_>) -> (usize, bool) {
    let free_nodes = sys.model.mesh.nodes() - 1;
    match sys.tip {
        Some(_) => (free_nodes - 1, true),
        None => (free_nodes, false),
    }
}

/// Selection of the DOFs of the first `m_coarse` expansion functions.
fn order_prolongation(sys: &SpinningSystem<'_>, m_coarse: usize) -> Prolongation {
    let m = sys.model.basis.len;
    let (nodes, masters) = own_nodes(sys);
    let mut rows = Vec::with_capacity(sys.dim());
    for node in 0..nodes {
        for tau in 0..m {
            for comp in 0..3 {
                rows.push(if tau < m_coarse {
                    vec![((node * m_coarse + tau) * 3 + comp, 1.0)]
                } else {
                    Vec::new()
                });
            }
        }
    }
    let first = nodes * m_coarse * 3;
    if masters {
        rows.extend((0..6).map(|k| vec![(first + k, 1.0)]));
    }
    let selection = rows.iter().map(|r| r.first().map(|e| e.0)).collect();
    Prolongation {
        rows,
        cols: first + if masters { 6 } else { 0 },
        selection: Some(selection),
    }
}

/// Interpolation from the mesh with neighbouring elements merged pairwise.
fn mesh_prolongation(sys: &SpinningSystem<'_>) -> Prolongation {
    let model = sys.model;
    let mesh = &model.mesh;
    let kind = mesh.kind;
    let k = kind.nodes() - 1;
    let m = model.basis.len;
    let fine_elements = mesh.elements();
    let coarse_elements = fine_elements.div_ceil(2);
    let coarse_nodes = coarse_elements * k + 1;
    let (nodes, masters) = own_nodes(sys);
    // The coarse system's own nodes are its free nodes but the tip when there are masters.
    let coarse_own = coarse_nodes - 1 - usize::from(masters);
    let first = coarse_own * m * 3;
    let tip_map = masters.then(|| rigid_section_map(&model.basis));
    let reference = kind.reference_nodes();
    let mut rows = Vec::with_capacity(sys.dim());
    for node in 1..=nodes {
        // The fine element holding the node (its last node for a node on an element end).
        let e = ((node - 1) / k).min(fine_elements - 1);
        let local = node - e * k;
        let (ya, yb) = (mesh.ends[e], mesh.ends[e + 1]);
        let y = ya + 0.5 * (reference[local] + 1.0) * (yb - ya);
        let c = e / 2;
        let (ca, cb) = (mesh.ends[2 * c], mesh.ends[(2 * c + 2).min(fine_elements)]);
        let xi = 2.0 * (y - ca) / (cb - ca) - 1.0;
        let (shape, _) = kind.shape(xi);
        for tau in 0..m {
            for comp in 0..3 {
                let mut row = Vec::new();
                for (j, &w) in shape.iter().enumerate() {
                    let coarse = c * k + j;
                    if w.abs() < SHAPE_ROUND_OFF || coarse == 0 {
                        continue;
                    }
                    match &tip_map {
                        Some(t) if coarse == coarse_nodes - 1 => {
                            for master in 0..6 {
                                let tw = t[(tau * 3 + comp, master)];
                                if tw != 0.0 {
                                    row.push((first + master, w * tw));
                                }
                            }
                        }
                        _ => row.push((((coarse - 1) * m + tau) * 3 + comp, w)),
                    }
                }
                rows.push(row);
            }
        }
    }
    if masters {
        rows.extend((0..6).map(|k| vec![(first + k, 1.0)]));
    }
    Prolongation {
        rows,
        cols: first + if masters { 6 } else { 0 },
        selection: None,
    }
}

#[cfg(test)]
mod tests;

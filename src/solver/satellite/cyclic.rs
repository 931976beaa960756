//! Cyclic symmetry of equal booms: the coupled problem split into its Fourier families
//! (docs/satellite.md section 12).
//!
//! `N` equal booms (one component) mounted at equal angles `2 pi b / N` about the spin axis,
//! every root at the same place relative to the centre of mass turned by that angle, make the
//! coupled matrices block-circulant: boom `b` sees the hub's motion turned by its angle, and
//! booms couple to each other only through the hub. The real orthogonal transform of the boom
//! coordinates `eta_b = sum_j F[b, j] z_j` (`F` the real Fourier basis: `1 / sqrt(N)`, then
//! `sqrt(2 / N) cos(2 pi k b / N)` and `sqrt(2 / N) sin(2 pi k b / N)` for `1 <= k < N / 2`,
//! and `(-1)^b / sqrt(N)` for `k = N / 2`) leaves each boom's own blocks unchanged and sends
//! the hub couplings to two families only: the axial motions (spin angle, translation along
//! the axis) to `k = 0`, the in-plane ones (tilts, transverse translation) to `k = 1` with
//! `k = N - 1` (the cosine and sine of `k = 1`, which keeps the problem real and gyroscopic).
//! Every other cosine or sine column, and every column under a prescribed spin, is the clamped
//! boom's problem in its component basis, solved once per spin rate and reused.
//!
//! The families are formed from the assembled system itself (`U^T A U`, a congruence by an
//! orthogonal `U` with `N` entries per column) and checked: the entries coupling different
//! families must be below [`CYCLIC_TOLERANCE`] of each matrix's largest, and the hub-free
//! blocks must be the component's, or the dense path is kept. A family's roots are the dense
//! problem's, and its vectors expand back exactly (`y = U_f z`), so everything downstream
//! (rigid roots, shares, classes, branches, shapes) reads full-system vectors as before.
//! The solve at one spin rate: [`super::cyclic_solve`].

use super::assembly::{BoomMount, Component, Routh, SatelliteError, SatelliteSystem, SpinModel};
use crate::solver::linalg::congruence::{complex_form, skew_part, symmetric_part};
use faer::{c64, Mat, MatRef};
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use std::f64::consts::PI;

/// A pattern is cyclic when every boom's frame and root (relative to the centre of mass) are
/// the first boom's turned about the spin axis by `2 pi b / N` (either sense) to this
/// fraction (frames: absolute, unit columns; roots: of the satellite's size, at least 1 m, as
/// `Layout`'s radial check), and the transformed matrices couple different families by at
/// most this fraction of each matrix's largest entry. Round-off of a pattern's trigonometry
/// is about 1e-16; a real asymmetry of 1e-9 moves a root by its square away from a degeneracy.
pub const CYCLIC_TOLERANCE: f64 = 1e-9;

/// A column of the transform: `(coordinate, weight)` pairs.
pub(super) type SparseColumn = Vec<(usize, f64)>;

/// `T^T A T` for a `T` given by sparse columns.
pub(super) fn sparse_congruence(a: MatRef<'_, f64>, cols: &[SparseColumn]) -> Mat<f64> {
    let n = a.nrows();
    let mut at = Mat::<f64>::zeros(n, cols.len());
    for (j, col) in cols.iter().enumerate() {
        for &(idx, v) in col {
            let src = a.col(idx);
            let mut dst = at.col_mut(j);
            for i in 0..n {
                dst[i] += v * src[i];
            }
        }
    }
    Mat::from_fn(cols.len(), cols.len(), |i, j| {
        cols[i].iter().map(|&(idx, v)| v * at[(idx, j)]).sum()
    })
}

/// The four matrices of one family's (or the clamped boom's) problem.
pub(super) struct Problem {
    pub(super) ke: Mat<f64>,
    pub(super) k2: Mat<f64>,
    pub(super) g1: Mat<f64>,
    pub(super) m: Mat<f64>,
}

impl Problem {
    /// `K(Omega)`, `Omega G_1 (+ D)`, `M` with the local coordinates `cyclic` eliminated.
    pub(super) fn reduced(
        &self,
        spin_rad_s: f64,
        damping: Option<&Mat<f64>>,
        cyclic: &[usize],
    ) -> Result<Routh, SatelliteError> {
        let n = self.m.nrows();
        let w2 = spin_rad_s * spin_rad_s;
        let k = Mat::from_fn(n, n, |i, j| self.ke[(i, j)] + w2 * self.k2[(i, j)]);
        let g = Mat::from_fn(n, n, |i, j| {
            spin_rad_s * self.g1[(i, j)] + damping.map_or(0.0, |d| d[(i, j)])
        });
        Routh::new(&k, &g, &self.m, cyclic)
    }
}

/// A family that carries hub coordinates: its hub coordinates first (system indices), then
/// one component's coordinates per weight column.
pub(super) struct Family {
    pub(super) family: usize,
    pub(super) hub: Vec<usize>,
    pub(super) weights: Vec<Vec<f64>>,
    pub(super) problem: Problem,
}

/// The cyclic families of a symmetric pattern of equal booms.
pub struct CyclicSymmetry {
    /// Number of booms.
    pub booms: usize,
    /// Coordinates of the component.
    pub(super) r: usize,
    /// Start of each boom's coordinates in the system.
    pub(super) starts: Vec<usize>,
    /// The families with hub coordinates (free hub: `k = 0` and `k = 1`).
    pub(super) coupled: Vec<Family>,
    /// The hub-free columns (family, weights), each a copy of the clamped problem.
    pub(super) copies: Vec<(usize, Vec<f64>)>,
    /// The component's own problem.
    pub(super) clamped: Problem,
}

/// The real Fourier basis of `N` booms: (family `min(k, N - k)`, column).
fn fourier_columns(n: usize) -> Vec<(usize, Vec<f64>)> {
    let nf = n as f64;
    let mut out = vec![(0, vec![1.0 / nf.sqrt(); n])];
    let mut k = 1;
    while 2 * k < n {
        let s = (2.0 / nf).sqrt();
        let angle = |b: usize| 2.0 * PI * (k * b) as f64 / nf;
        out.push((k, (0..n).map(|b| s * angle(b).cos()).collect()));
        out.push((k, (0..n).map(|b| s * angle(b).sin()).collect()));
        k += 1;
    }
    if n.is_multiple_of(2) {
        let s = 1.0 / nf.sqrt();
        out.push((
            n / 2,
            (0..n)
                .map(|b| if b.is_multiple_of(2) { s } else { -s })
                .collect(),
        ));
    }
    out
}

/// Whether the mounts are the first one's turned by `2 pi b / N` (`b` their order) about
/// the spin axis `axis` through the centre of mass `centre_m`, in one sense for all (either),
/// to [`CYCLIC_TOLERANCE`]. The cost estimate asks it of a request's layout as the build does.
pub fn is_rotational_pattern(
    axis: &Vector3<f64>,
    centre_m: &Vector3<f64>,
    mounts: &[BoomMount],
) -> bool {
    let n = mounts.len();
    if n < 2 || axis.norm() == 0.0 {
        return false;
    }
    let axis = Unit::new_normalize(*axis);
    let size = mounts
        .iter()
        .map(|m| (m.root_m - centre_m).norm())
        .fold(1.0f64, f64::max);
    let (f0, p0) = (mounts[0].frame, mounts[0].root_m - centre_m);
    let matches = |sense: f64| {
        mounts.iter().enumerate().all(|(b, mount)| {
            let r: Matrix3<f64> =
                Rotation3::from_axis_angle(&axis, sense * 2.0 * PI * b as f64 / n as f64)
                    .into_inner();
            let p: Vector3<f64> = mount.root_m - centre_m;
            (mount.frame - r * f0).amax() <= CYCLIC_TOLERANCE
                && (p - r * p0).norm() <= CYCLIC_TOLERANCE * size
        })
    };
    matches(1.0) || matches(-1.0)
}

fn max_abs(a: MatRef<'_, f64>) -> f64 {
    let mut out = 0.0f64;
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            out = out.max(a[(i, j)].abs());
        }
    }
    out
}

/// A family's spec: its index, its hub coordinates, its Fourier weights over the booms.
type FamilySpec = (usize, Vec<usize>, Vec<Vec<f64>>);

/// The columns of `U` (the coupled families' hub coordinates and boom columns, then each
/// copy's boom columns; `r` coordinates per boom from `starts`), and each family's range of
/// them.
fn family_columns(
    coupled_specs: &[FamilySpec],
    copies: &[(usize, Vec<f64>)],
    starts: &[usize],
    r: usize,
    dim: usize,
) -> (Vec<SparseColumn>, Vec<std::ops::Range<usize>>) {
    // Every column of U, family by family, copies last.
    let column = |hub: Option<usize>, w: &[f64], i: usize| -> SparseColumn {
        match hub {
            Some(h) => vec![(h, 1.0)],
            None => w
                .iter()
                .zip(starts)
                .filter(|(x, _)| **x != 0.0)
                .map(|(x, s)| (s + i, *x))
                .collect(),
        }
    };
    let mut cols: Vec<SparseColumn> = Vec::with_capacity(dim);
    let mut ranges = Vec::new();
    for (_, hub, weights) in coupled_specs {
        let start = cols.len();
        cols.extend(hub.iter().map(|&h| column(Some(h), &[], 0)));
        for w in weights {
            cols.extend((0..r).map(|i| column(None, w, i)));
        }
        ranges.push(start..cols.len());
    }
    for (_, w) in copies {
        let start = cols.len();
        cols.extend((0..r).map(|i| column(None, w, i)));
        ranges.push(start..cols.len());
    }
    (cols, ranges)
}

/// Each family's blocks of `U^T A U` for `K_e`, `K_2`, `G_1`, `M` in that order; `None` when
/// an entry between two families is above [`CYCLIC_TOLERANCE`] of the largest (not a
/// symmetric pattern after all).
fn family_blocks(
    sys: &SatelliteSystem,
    cols: &[SparseColumn],
    ranges: &[std::ops::Range<usize>],
) -> Option<Vec<Vec<Mat<f64>>>> {
    let mut blocks: Vec<Vec<Mat<f64>>> = vec![Vec::new(); ranges.len()];
    for a in [&sys.ke, &sys.k2, &sys.g1, &sys.m] {
        let w = sparse_congruence(a.as_ref(), cols);
        let limit = CYCLIC_TOLERANCE * max_abs(w.as_ref());
        // The entries between families must vanish.
        for (f, rf) in ranges.iter().enumerate() {
            for (g, rg) in ranges.iter().enumerate() {
                if f != g {
                    let off = w.as_ref().submatrix(rf.start, rg.start, rf.len(), rg.len());
                    if max_abs(off) > limit {
                        return None;
                    }
                }
            }
        }
        for (f, rf) in ranges.iter().enumerate() {
            let block = w
                .as_ref()
                .submatrix(rf.start, rf.start, rf.len(), rf.len())
                .to_owned();
            blocks[f].push(block);
        }
    }
    Some(blocks)
}

impl CyclicSymmetry {
    /// The families of `sys` when its booms (`booms[b] = (component, mount)`, as assembled)
    /// are equal and in a rotationally symmetric pattern; `None` otherwise (the dense path).
    pub fn detect(
        sys: &SatelliteSystem,
        components: &[Component],
        booms: &[(usize, BoomMount)],
    ) -> Option<CyclicSymmetry> {
        let n = booms.len();
        if n < 2 || sys.blocks.len() != n {
            return None;
        }
        let c0 = booms[0].0;
        let comp = components.get(c0)?;
        let r = comp.len();
        if booms.iter().any(|(c, _)| *c != c0)
            || sys
                .blocks
                .iter()
                .any(|(c, range)| *c != c0 || range.len() != r)
            || r == 0
            || !is_rotational_pattern(
                &sys.layout.axis,
                &sys.layout.centre_m,
                &booms.iter().map(|(_, m)| *m).collect::<Vec<_>>(),
            )
        {
            return None;
        }
        let starts: Vec<usize> = sys.blocks.iter().map(|(_, range)| range.start).collect();
        let mut coupled_specs: Vec<FamilySpec> = Vec::new();
        let mut copies = Vec::new();
        let free = sys.spin == SpinModel::Free && sys.hub_dofs == 3;
        if free {
            coupled_specs.push((0, vec![2], Vec::new()));
            coupled_specs.push((1, vec![0, 1], Vec::new()));
        }
        for (family, col) in fourier_columns(n) {
            match coupled_specs.iter_mut().find(|s| s.0 == family) {
                Some(spec) => spec.2.push(col),
                None => copies.push((family, col)),
            }
        }
        let (cols, ranges) = family_columns(&coupled_specs, &copies, &starts, r, sys.dim());
        if cols.len() != sys.dim() {
            return None;
        }
        let blocks = family_blocks(sys, &cols, &ranges)?;
        // The hub-free blocks are the component's own problem.
        let own = [&comp.ke, &comp.k2, &comp.g1, &comp.m];
        for b in blocks.iter().skip(coupled_specs.len()) {
            for (x, y) in b.iter().zip(own) {
                let diff = Mat::from_fn(r, r, |i, j| x[(i, j)] - y[(i, j)]);
                if max_abs(diff.as_ref()) > CYCLIC_TOLERANCE * max_abs(y.as_ref()).max(1e-300) {
                    return None;
                }
            }
        }
        let coupled = coupled_specs
            .into_iter()
            .zip(blocks)
            .map(|((family, hub, weights), mut b)| {
                let m = symmetric_part(b.pop()?.as_ref());
                let g1 = skew_part(b.pop()?.as_ref());
                let k2 = symmetric_part(b.pop()?.as_ref());
                let ke = symmetric_part(b.pop()?.as_ref());
                Some(Family {
                    family,
                    hub,
                    weights,
                    problem: Problem { ke, k2, g1, m },
                })
            })
            .collect::<Option<Vec<Family>>>()?;
        Some(CyclicSymmetry {
            booms: n,
            r,
            starts,
            coupled,
            copies,
            clamped: Problem {
                ke: comp.ke.clone(),
                k2: comp.k2.clone(),
                g1: comp.g1.clone(),
                m: comp.m.clone(),
            },
        })
    }

    /// Number of distinct problems solved per spin rate (the hub's families and the clamped
    /// boom's) and their sizes.
    pub fn problem_sizes(&self) -> Vec<usize> {
        let mut out: Vec<usize> = self.coupled.iter().map(|f| f.problem.m.nrows()).collect();
        if !self.copies.is_empty() {
            out.push(self.r);
        }
        out
    }

    /// A family vector on all coordinates: `y = U_f z`.
    pub(super) fn expand(
        &self,
        dim: usize,
        hub: &[usize],
        weights: &[&[f64]],
        z: &[c64],
    ) -> Vec<c64> {
        let mut y = vec![c64::new(0.0, 0.0); dim];
        for (i, &h) in hub.iter().enumerate() {
            y[h] = z[i];
        }
        for (j, w) in weights.iter().enumerate() {
            let zj = &z[hub.len() + j * self.r..hub.len() + (j + 1) * self.r];
            for (x, s) in w.iter().zip(&self.starts) {
                if *x != 0.0 {
                    for (i, v) in zj.iter().enumerate() {
                        y[s + i] += *v * *x;
                    }
                }
            }
        }
        y
    }

    /// A full-system vector's part in family `f`: `z = U_f^T y`.
    pub(super) fn project(&self, f: &Family, y: &[c64]) -> Vec<c64> {
        let mut z: Vec<c64> = f.hub.iter().map(|&h| y[h]).collect();
        for w in &f.weights {
            z.extend(self.project_on(w, y));
        }
        z
    }

    /// A full-system vector's boom coordinates along one weight column: `sum_b w_b eta_b`.
    pub(super) fn project_on(&self, w: &[f64], y: &[c64]) -> Vec<c64> {
        (0..self.r)
            .map(|i| {
                w.iter()
                    .zip(&self.starts)
                    .fold(c64::new(0.0, 0.0), |s, (x, st)| s + y[st + i] * *x)
            })
            .collect()
    }

    /// The local coordinates of family `f` that Routh's procedure eliminates at this spin.
    pub(super) fn cyclic_of(f: &Family, sys: &SatelliteSystem, spin_rad_s: f64) -> Vec<usize> {
        let global = sys.cyclic(spin_rad_s);
        (0..f.hub.len())
            .filter(|&i| global.contains(&f.hub[i]))
            .collect()
    }
}

/// The rigid share of `y` (see `SatelliteMode::rigid_share`) for a mass matrix whose first
/// two coordinates are the tilts: the system's, or a cyclic family's with the tilts first.
pub(super) fn rigid_share_of(m: MatRef<'_, f64>, y: &[c64]) -> f64 {
    let total = complex_form(y, m).re;
    if total <= 0.0 || y.len() < 2 {
        return 0.0;
    }
    // b = P^T M y on the two tilts, A = P^T M P.
    let mut b = [c64::new(0.0, 0.0); 2];
    for (i, bi) in b.iter_mut().enumerate() {
        for (j, yj) in y.iter().enumerate() {
            *bi += *yj * m[(i, j)];
        }
    }
    let (a11, a12, a22) = (m[(0, 0)], m[(0, 1)], m[(1, 1)]);
    let det = a11 * a22 - a12 * a12;
    if det <= 0.0 {
        return 0.0;
    }
    // x = A^-1 b; share = b^H x / total.
    let x0 = (b[0] * a22 - b[1] * a12) / det;
    let x1 = (b[1] * a11 - b[0] * a12) / det;
    ((b[0].conj() * x0 + b[1].conj() * x1).re / total).clamp(0.0, 1.0)
}

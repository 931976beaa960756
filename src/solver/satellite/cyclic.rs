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

use super::assembly::{pairs, rigid_share_of, BoomMount, Component, Routh, SatelliteError};
use super::assembly::{SatelliteMode, SatelliteModes, SatelliteSystem, SpinModel};
use super::rigid_roots::{damped_nutation, RigidRoots, Stability};
use crate::solver::linalg::congruence::{complex_form, skew_part, symmetric_part};
use crate::solver::qep::dense::{verdict, QepMode, STABILITY_TOLERANCE};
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
struct Problem {
    ke: Mat<f64>,
    k2: Mat<f64>,
    g1: Mat<f64>,
    m: Mat<f64>,
}

impl Problem {
    /// `K(Omega)`, `Omega G_1 (+ D)`, `M` with the local coordinates `cyclic` eliminated.
    fn reduced(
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
struct Family {
    family: usize,
    hub: Vec<usize>,
    weights: Vec<Vec<f64>>,
    problem: Problem,
}

/// The cyclic families of a symmetric pattern of equal booms.
pub struct CyclicSymmetry {
    /// Number of booms.
    pub booms: usize,
    /// Coordinates of the component.
    r: usize,
    /// Start of each boom's coordinates in the system.
    starts: Vec<usize>,
    /// The families with hub coordinates (free hub: `k = 0` and `k = 1`).
    coupled: Vec<Family>,
    /// The hub-free columns (family, weights), each a copy of the clamped problem.
    copies: Vec<(usize, Vec<f64>)>,
    /// The component's own problem.
    clamped: Problem,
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
    if n % 2 == 0 {
        let s = 1.0 / nf.sqrt();
        out.push((
            n / 2,
            (0..n).map(|b| if b % 2 == 0 { s } else { -s }).collect(),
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
        let mut coupled_specs: Vec<(usize, Vec<usize>, Vec<Vec<f64>>)> = Vec::new();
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
        // Every column of U, family by family, copies last.
        let column = |hub: Option<usize>, w: &[f64], i: usize| -> SparseColumn {
            match hub {
                Some(h) => vec![(h, 1.0)],
                None => w
                    .iter()
                    .zip(&starts)
                    .filter(|(x, _)| **x != 0.0)
                    .map(|(x, s)| (s + i, *x))
                    .collect(),
            }
        };
        let mut cols: Vec<SparseColumn> = Vec::with_capacity(sys.dim());
        let mut ranges = Vec::new();
        for (_, hub, weights) in &coupled_specs {
            let start = cols.len();
            cols.extend(hub.iter().map(|&h| column(Some(h), &[], 0)));
            for w in weights {
                cols.extend((0..r).map(|i| column(None, w, i)));
            }
            ranges.push(start..cols.len());
        }
        for (_, w) in &copies {
            let start = cols.len();
            cols.extend((0..r).map(|i| column(None, w, i)));
            ranges.push(start..cols.len());
        }
        if cols.len() != sys.dim() {
            return None;
        }
        let mut blocks: Vec<Vec<Mat<f64>>> = vec![Vec::new(); ranges.len()];
        for a in [&sys.ke, &sys.k2, &sys.g1, &sys.m] {
            let w = sparse_congruence(a.as_ref(), &cols);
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
    fn expand(&self, dim: usize, hub: &[usize], weights: &[&[f64]], z: &[c64]) -> Vec<c64> {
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
    fn project(&self, f: &Family, y: &[c64]) -> Vec<c64> {
        let mut z: Vec<c64> = f.hub.iter().map(|&h| y[h]).collect();
        for w in &f.weights {
            z.extend(self.project_on(w, y));
        }
        z
    }

    /// A full-system vector's boom coordinates along one weight column: `sum_b w_b eta_b`.
    fn project_on(&self, w: &[f64], y: &[c64]) -> Vec<c64> {
        (0..self.r)
            .map(|i| {
                w.iter()
                    .zip(&self.starts)
                    .fold(c64::new(0.0, 0.0), |s, (x, st)| s + y[st + i] * *x)
            })
            .collect()
    }

    /// The local coordinates of family `f` that Routh's procedure eliminates at this spin.
    fn cyclic_of(f: &Family, sys: &SatelliteSystem, spin_rad_s: f64) -> Vec<usize> {
        let global = sys.cyclic(spin_rad_s);
        (0..f.hub.len())
            .filter(|&i| global.contains(&f.hub[i]))
            .collect()
    }

    /// [`SatelliteSystem::modes_lowest`] by families: the same roots, vectors on all
    /// coordinates, the same shares (each form taken in its family: `U` is orthogonal).
    pub fn modes_lowest(
        &self,
        sys: &SatelliteSystem,
        spin_rad_s: f64,
        wanted: usize,
    ) -> Result<SatelliteModes, SatelliteError> {
        enum Source {
            Coupled(usize),
            Copy(usize),
        }
        // The problems: the hub's families, then the clamped boom's (once for all copies).
        let mut problems: Vec<(&Problem, Vec<usize>, usize)> = self
            .coupled
            .iter()
            .map(|f| {
                (
                    &f.problem,
                    Self::cyclic_of(f, sys, spin_rad_s),
                    f.weights.len(),
                )
            })
            .collect();
        if !self.copies.is_empty() {
            problems.push((&self.clamped, Vec::new(), 1));
        }
        // Each family first for its likely share of the `wanted` lowest pairs (a family of
        // `c` boom columns holds about `c / N` of them), all `wanted` where that is too few.
        let share = wanted.div_ceil(self.booms) + 2;
        let mut counts: Vec<usize> = problems
            .iter()
            .map(|(_, _, columns)| (share * columns + 2).min(wanted))
            .collect();
        let mut solved: Vec<Option<(Routh, Vec<QepMode>, f64)>> =
            (0..problems.len()).map(|_| None).collect();
        let copies_of = |p: usize| {
            if p < self.coupled.len() {
                1
            } else {
                self.copies.len()
            }
        };
        let candidates = loop {
            for (p, (problem, cyclic, _)) in problems.iter().enumerate() {
                if solved[p].is_none() {
                    let routh = problem.reduced(spin_rad_s, None, cyclic)?;
                    let (found, tol) = pairs(&routh, spin_rad_s, counts[p])?;
                    solved[p] = Some((routh, found, tol));
                }
            }
            let mut candidates: Vec<(f64, Source, usize)> = Vec::new();
            for (p, entry) in solved.iter().enumerate() {
                let Some((_, found, _)) = entry else {
                    continue;
                };
                for (i, pair) in found.iter().enumerate() {
                    for c in 0..copies_of(p) {
                        let source = if p < self.coupled.len() {
                            Source::Coupled(p)
                        } else {
                            Source::Copy(c)
                        };
                        candidates.push((pair.lambda.norm(), source, i));
                    }
                }
            }
            candidates.sort_by(|a, b| a.0.total_cmp(&b.0));
            candidates.truncate(wanted);
            // A problem solved for fewer than `wanted` pairs that gives as many below the cut,
            // or all it returned, may hold more there: solved again for all `wanted`, as the
            // dense problem is (its pairs are its lowest, so one with a pair above the cut
            // has none missing below it; the indefinite path returns every resolved pair
            // but checks only the `count` lowest for spurious ones).
            let cut = candidates.last().map_or(f64::INFINITY, |c| c.0);
            let mut again = false;
            for (p, entry) in solved.iter_mut().enumerate() {
                let short = entry.as_ref().is_some_and(|(routh, found, _)| {
                    let taken = found.iter().filter(|q| q.lambda.norm() <= cut).count();
                    counts[p] < wanted
                        && (taken >= counts[p]
                            || (taken == found.len() && found.len() < routh.m.nrows()))
                });
                if short {
                    counts[p] = wanted;
                    *entry = None;
                    again = true;
                }
            }
            if !again {
                break candidates;
            }
        };
        let tol_all = solved
            .iter()
            .flatten()
            .fold(0.0f64, |acc, (_, _, tol)| acc.max(*tol));
        let solved: Vec<(Routh, Vec<QepMode>, f64)> = solved.into_iter().flatten().collect();
        let clamped: &[QepMode] = match solved.get(self.coupled.len()) {
            Some((_, found, _)) => found,
            None => &[],
        };
        let dim = sys.dim();
        let mut clamped_forms: Vec<Option<Forms>> = vec![None; clamped.len()];
        let mut modes: Vec<SatelliteMode> = candidates
            .into_iter()
            .map(|(_, source, i)| match source {
                Source::Coupled(f) => {
                    let (routh, found, _) = &solved[f];
                    let fam = &self.coupled[f];
                    let p = &found[i];
                    let z = routh.restore(p.lambda, &p.vector);
                    let weights: Vec<&[f64]> = fam.weights.iter().map(Vec::as_slice).collect();
                    let vector = self.expand(dim, &fam.hub, &weights, &z);
                    let forms = Forms::of(&fam.problem, &z);
                    let restored = QepMode {
                        lambda: p.lambda,
                        vector: z,
                    };
                    family_mode(
                        fam.family,
                        &fam.hub,
                        &fam.problem,
                        &restored,
                        forms,
                        vector,
                        tol_all,
                    )
                }
                Source::Copy(c) => {
                    let (family, w) = &self.copies[c];
                    let p = &clamped[i];
                    let vector = self.expand(dim, &[], &[w.as_slice()], &p.vector);
                    // Every copy of a clamped pair has the same forms: taken once.
                    let forms = *clamped_forms[i]
                        .get_or_insert_with(|| Forms::of(&self.clamped, &p.vector));
                    family_mode(*family, &[], &self.clamped, p, forms, vector, tol_all)
                }
            })
            .collect();
        modes.sort_by(|a, b| {
            a.lambda
                .im
                .total_cmp(&b.lambda.im)
                .then(b.lambda.re.total_cmp(&a.lambda.re))
        });
        let top = modes.iter().fold(1.0f64, |acc, m| acc.max(m.lambda.norm()));
        Ok(SatelliteModes {
            spin_rad_s,
            modes,
            tolerance: tol_all.min(STABILITY_TOLERANCE * top),
        })
    }

    /// [`super::rigid_roots::stability`] on the nutation's family (`k = 1`: the damping of
    /// equal booms, `I_N` times one boom's, keeps the families apart). `None` when it does
    /// not apply (a damping matrix that is not one boom's repeated on every boom and zero on
    /// the hub): the caller takes the dense path.
    pub fn stability(
        &self,
        sys: &SatelliteSystem,
        modes: &SatelliteModes,
        rigid: &RigidRoots,
        damping: Option<&Mat<f64>>,
    ) -> Result<Option<Stability>, SatelliteError> {
        let undamped_unstable = modes.modes.iter().any(|m| m.lambda.re > modes.tolerance);
        let (Some(d), Some(nut)) = (damping, rigid.nutation) else {
            return Ok(Some(Stability {
                undamped_unstable,
                damped_nutation: None,
                energy_sink_real_part: None,
            }));
        };
        let undamped = &modes.modes[nut];
        let Some(dc) = self.boom_damping(sys, d) else {
            return Ok(None);
        };
        let spin = modes.spin_rad_s;
        // The root's problem: its hub family, or (a root taken for the nutation where the
        // rigid roots are not among the lowest pairs) the clamped boom's, on the copy that
        // holds it; the inverse iteration stays in it as it does in the dense problem.
        let (problem, nh, z, cyclic) = match self
            .coupled
            .iter()
            .find(|f| Some(f.family) == undamped.family)
        {
            Some(fam) => (
                &fam.problem,
                fam.hub.len(),
                self.project(fam, &undamped.vector),
                Self::cyclic_of(fam, sys, spin),
            ),
            None => {
                let norm = |z: &[c64]| z.iter().map(|v| v.norm_sqr()).sum::<f64>();
                let Some(z) = self
                    .copies
                    .iter()
                    .filter(|(family, _)| Some(*family) == undamped.family)
                    .map(|(_, w)| self.project_on(w, &undamped.vector))
                    .max_by(|a, b| norm(a).total_cmp(&norm(b)))
                else {
                    return Ok(None);
                };
                (&self.clamped, 0, z, Vec::new())
            }
        };
        let size = problem.m.nrows();
        let d_fam = Mat::from_fn(size, size, |i, j| {
            if i < nh || j < nh || (i - nh) / self.r != (j - nh) / self.r {
                0.0
            } else {
                dc[((i - nh) % self.r, (j - nh) % self.r)]
            }
        });
        let y: Vec<c64> = (0..size)
            .filter(|i| !cyclic.contains(i))
            .map(|i| z[i])
            .collect();
        let with = problem.reduced(spin, Some(&d_fam), &cyclic)?;
        let plain = problem.reduced(spin, None, &cyclic)?;
        let (damped, estimate) =
            damped_nutation(&with, &plain, undamped.lambda, &y, modes.tolerance);
        Ok(Some(Stability {
            undamped_unstable,
            damped_nutation: damped,
            energy_sink_real_part: estimate,
        }))
    }

    /// One boom's damping block when `d` is that block on every boom, zero on the hub and
    /// between booms (as `damping_matrix` makes it); `None` otherwise.
    fn boom_damping(&self, sys: &SatelliteSystem, d: &Mat<f64>) -> Option<Mat<f64>> {
        let n = sys.dim();
        if d.nrows() != n || d.ncols() != n {
            return None;
        }
        let r = self.r;
        let s0 = self.starts[0];
        let block = d.as_ref().submatrix(s0, s0, r, r).to_owned();
        // Column by column (contiguous): each boom's column holds the block in its own rows
        // and zeros elsewhere; the hub's columns are zero.
        let mut owner = vec![usize::MAX; n];
        for (b, &s) in self.starts.iter().enumerate() {
            owner[s..s + r].iter_mut().for_each(|o| *o = b);
        }
        for j in 0..n {
            let col = d.col(j);
            let b = owner[j];
            for i in 0..n {
                let expected = if b != usize::MAX && owner[i] == b {
                    block[(i - self.starts[b], j - self.starts[b])]
                } else {
                    0.0
                };
                if col[i] != expected {
                    return None;
                }
            }
        }
        Some(block)
    }
}

/// `z^H M z` and `z^H K_e z` of a family vector (`y^H A y` of its expansion: `U` is
/// orthogonal).
#[derive(Clone, Copy)]
struct Forms {
    kinetic: f64,
    elastic: f64,
}

impl Forms {
    fn of(p: &Problem, z: &[c64]) -> Forms {
        Forms {
            kinetic: complex_form(z, p.m.as_ref()).re,
            elastic: complex_form(z, p.ke.as_ref()).re,
        }
    }
}

/// A family's root as a mode of the whole satellite: the shares are forms in the family
/// (`z^H U_f^T A U_f z = y^H A y`); the tilts are the family's local coordinates 0 and 1 when
/// its hub coordinates are `[0, 1]` (the system's `theta_1, theta_2`).
fn family_mode(
    family: usize,
    hub: &[usize],
    p: &Problem,
    pair: &QepMode,
    forms: Forms,
    vector: Vec<c64>,
    tol: f64,
) -> SatelliteMode {
    let (lambda, z) = (pair.lambda, &pair.vector);
    let total = forms.kinetic;
    let part = |idx: &[usize]| -> f64 {
        if idx.is_empty() || total <= 0.0 {
            return 0.0;
        }
        let (a, b) = (idx[0], idx.len());
        let zs = &z[a..a + b];
        complex_form(zs, p.m.as_ref().submatrix(a, a, b, b)).re / total
    };
    let tilts: Vec<usize> = (0..hub.len()).filter(|&i| hub[i] < 2).collect();
    let spin: Vec<usize> = (0..hub.len()).filter(|&i| hub[i] == 2).collect();
    let kinetic = lambda.norm_sqr() * total;
    let elastic_share = if kinetic > 0.0 {
        forms.elastic / kinetic
    } else {
        f64::INFINITY
    };
    let rigid_share = if hub == [0, 1] {
        rigid_share_of(p.m.as_ref(), z)
    } else {
        0.0
    };
    SatelliteMode {
        verdict: verdict(lambda, tol),
        lambda,
        vector,
        tilt_share: part(&tilts),
        spin_angle_share: part(&spin),
        elastic_share,
        rigid_share,
        family: Some(family),
    }
}

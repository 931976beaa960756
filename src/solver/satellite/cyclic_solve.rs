//! The cyclic families solved at one spin rate (docs/satellite.md section 12): the lowest
//! pairs of every family merged as the dense problem's, and the energy-sink root on the
//! family that holds the nutation. The families themselves: [`super::cyclic`].

use super::assembly::{pairs, Routh, SatelliteError};
use super::assembly::{SatelliteMode, SatelliteModes, SatelliteSystem};
use super::cyclic::{rigid_share_of, CyclicSymmetry, Problem};
use super::rigid_roots::{damped_nutation, RigidRoots, Stability};
use crate::solver::linalg::congruence::complex_form;
use crate::solver::qep::dense::{verdict, QepMode};
use faer::{c64, Mat};

/// Where a candidate pair comes from: a coupled family, or a copy of the clamped boom.
enum Source {
    Coupled(usize),
    Copy(usize),
}

/// A problem to solve: the problem, its cyclic coordinates at the spin rate, its boom columns.
type FamilyProblem<'a> = (&'a Problem, Vec<usize>, usize);

/// A problem solved: Routh's reduction, its pairs and their tolerance.
type Solved = (Routh, Vec<QepMode>, f64);

/// A pair taken: its `|lambda|`, where it comes from and its index there.
type Candidate = (f64, Source, usize);

impl CyclicSymmetry {
    /// [`SatelliteSystem::modes_lowest`] by families: the same roots, vectors on all
    /// coordinates, the same shares (each form taken in its family: `U` is orthogonal).
    pub fn modes_lowest(
        &self,
        sys: &SatelliteSystem,
        spin_rad_s: f64,
        wanted: usize,
    ) -> Result<SatelliteModes, SatelliteError> {
        let problems = self.problems(sys, spin_rad_s);
        let (solved, candidates) = self.lowest_candidates(&problems, spin_rad_s, wanted)?;
        let tol_all = solved
            .iter()
            .flatten()
            .fold(0.0f64, |acc, (_, _, tol)| acc.max(*tol));
        let solved: Vec<Solved> = solved.into_iter().flatten().collect();
        let clamped: &[QepMode] = match solved.get(self.coupled.len()) {
            Some((_, found, _)) => found,
            None => &[],
        };
        let dim = sys.dim();
        let mut clamped_forms: Vec<Option<Forms>> = vec![None; clamped.len()];
        let modes: Vec<SatelliteMode> = candidates
            .into_iter()
            .map(|(_, source, i)| match source {
                Source::Coupled(f) => self.coupled_mode(f, &solved[f], i, dim, tol_all),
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
        Ok(SatelliteModes::in_order(spin_rad_s, modes, tol_all))
    }

    /// The problems: the hub's families (each with its cyclic coordinates at `spin_rad_s`
    /// and its boom columns), then the clamped boom's (once for all copies).
    fn problems<'a>(&'a self, sys: &SatelliteSystem, spin_rad_s: f64) -> Vec<FamilyProblem<'a>> {
        let mut problems: Vec<FamilyProblem<'a>> = self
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
        problems
    }

    /// Each problem solved for enough pairs, and the `wanted` lowest pairs of all of them (by
    /// `|lambda|`, a clamped pair once per copy) with where each comes from.
    fn lowest_candidates(
        &self,
        problems: &[FamilyProblem<'_>],
        spin_rad_s: f64,
        wanted: usize,
    ) -> Result<(Vec<Option<Solved>>, Vec<Candidate>), SatelliteError> {
        // Each family first for its likely share of the `wanted` lowest pairs (a family of
        // `c` boom columns holds about `c / N` of them), all `wanted` where that is too few.
        let share = wanted.div_ceil(self.booms) + 2;
        let mut counts: Vec<usize> = problems
            .iter()
            .map(|(_, _, columns)| (share * columns + 2).min(wanted))
            .collect();
        let mut solved: Vec<Option<Solved>> = (0..problems.len()).map(|_| None).collect();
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
            let mut candidates: Vec<Candidate> = Vec::new();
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
        Ok((solved, candidates))
    }

    /// The mode of pair `i` of coupled family `f` (solved as `solved`), on all coordinates.
    fn coupled_mode(
        &self,
        f: usize,
        (routh, found, _): &Solved,
        i: usize,
        dim: usize,
        tol_all: f64,
    ) -> SatelliteMode {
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

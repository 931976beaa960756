//! Flutter between sweep points (docs/theory.md section 7.5): the onset and end of every
//! flutter range bisected on the stability verdict of the reduced QEP at intermediate spins,
//! and flutter bands narrower than the sweep step looked for where two branches nearly meet.
//!
//! Why only where `K(Omega)` is indefinite: with `M` and `K` positive definite and `G` skew,
//! the system is stable whatever `G` (Thomson-Tait-Chetayev: every eigenvalue is imaginary,
//! which the Hermitian path of `qep::dense` computes exactly), so flutter needs a negative
//! direction of `K`, i.e. a spin rate above the lowest divergence speed (the exact inertia
//! count of `divergence`), and Coriolis coupling (without `G` an indefinite `K` gives real
//! pairs only).

use super::crossings::UnstableRange;
use super::sweep::SweepPoint;
use super::tracking::Tracking;
use crate::solver::qep::dense::{QepMode, Verdict};
use crate::solver::qep::reduced::ReducedBasis;
use faer::c64;

/// An edge of a flutter range is bisected down to a bracket of this fraction of its spin rate
/// (about ten halvings of the paper's 0.25 rad/s step at 20 rad/s): the verdict itself is
/// sharp (`Re(lambda)` grows like the square root of the distance from the coalescence), so
/// the edge is where `Re(lambda)` reaches the stability tolerance, within 1e-5 of the rate.
pub const FLUTTER_EDGE_TOLERANCE: f64 = 1e-5;

/// Two neighbouring branches whose frequencies come within this fraction of the higher one at
/// a sweep point (or change order between two points) in the indefinite region are probed
/// between those points for a flutter band narrower than the step. A band exists only around
/// a coalescence, where the gap is zero, so a band inside a step leaves a small gap at one of
/// its ends when the branches move by less than this over a step. The value is a judgement,
/// not a measurement (no narrow band was constructed to test it: docs/theory.md section 7.5);
/// the probes it allows are bounded by [`solve_budget`].
pub const NARROW_BAND_GAP: f64 = 0.05;

/// Reduced solves per probed interval: a golden-section search of the smallest gap between the
/// two branches (stopping at the first flutter verdict). Six steps shrink the interval to
/// 0.618^5 = 9 % of the step, enough to land inside a band wider than a tenth of the step.
pub const NARROW_BAND_PROBES: usize = 6;

/// Reduced solves at least that the flutter refinement may spend per run (besides
/// [`SOLVES_PER_POINT_DIVISOR`]): two ranges refined at both ends (four edges of about ten
/// halvings each) with a few probes. The cost model counts this budget in full.
pub const FLUTTER_MIN_SOLVES: usize = 48;
/// And one more solve per this many sweep points (longer sweeps have more bands to find).
pub const SOLVES_PER_POINT_DIVISOR: usize = 8;

/// The reduced solves the flutter refinement may spend on a sweep of `points` points.
pub const fn solve_budget(points: usize) -> usize {
    FLUTTER_MIN_SOLVES + points / SOLVES_PER_POINT_DIVISOR
}

/// The reduced solves of the refinement, within the budget.
pub struct Refiner<'a> {
    rb: &'a ReducedBasis,
    coriolis: bool,
    /// Candidates per solve (reported and spare modes).
    candidates: usize,
    /// Solves left.
    pub left: usize,
    /// Solves done.
    pub used: usize,
    /// True when an edge or a probe was given up for want of solves.
    pub exhausted: bool,
}

impl<'a> Refiner<'a> {
    /// A refiner with the budget of a sweep of `points` points.
    pub fn new(rb: &'a ReducedBasis, coriolis: bool, candidates: usize, points: usize) -> Self {
        Refiner {
            rb,
            coriolis,
            candidates,
            left: solve_budget(points),
            used: 0,
            exhausted: false,
        }
    }

    /// The pairs at `spin_rad_s` (the first `candidates`) and the stability tolerance; `None`
    /// when the budget is spent, the run is cancelled or the solve fails.
    fn solve_at(&mut self, spin_rad_s: f64) -> Option<(Vec<QepMode>, f64)> {
        if self.left == 0 {
            self.exhausted = true;
            return None;
        }
        if crate::solver::cancel::requested() {
            return None;
        }
        self.left -= 1;
        self.used += 1;
        let (mut modes, tol) = self.rb.solve(spin_rad_s, self.coriolis).ok()?;
        modes.truncate(self.candidates);
        Some((modes, tol))
    }

    /// The mode of `modes` closest by MAC to `reference`, and whether it flutters (both
    /// partners of a quadruple do: `|Re| > tol` with a frequency).
    fn best_match(
        &self,
        modes: &[QepMode],
        tol: f64,
        reference: &[c64],
    ) -> Option<(QepMode, bool)> {
        let m_ref = self.rb.mass_times(reference);
        let best = modes
            .iter()
            .map(|m| {
                let mac = crate::solver::qep::reduced::mac_of(
                    reference,
                    &m_ref,
                    &m.vector,
                    &self.rb.mass_times(&m.vector),
                );
                (mac, m)
            })
            .max_by(|a, b| a.0.total_cmp(&b.0))?
            .1
            .clone();
        let flutter = best.lambda.re.abs() > tol && best.lambda.im > tol;
        Some((best, flutter))
    }

    /// One solve at `spin_rad_s`, the mode followed from `reference`.
    fn follow(&mut self, spin_rad_s: f64, reference: &[c64]) -> Option<(QepMode, bool)> {
        let (modes, tol) = self.solve_at(spin_rad_s)?;
        self.best_match(&modes, tol, reference)
    }

    /// The edge between `stable_rad_s` (the pair is stable there) and `flutter_rad_s` (it
    /// flutters), bisected to [`FLUTTER_EDGE_TOLERANCE`] following the mode from `reference`
    /// (its vector on the flutter side). `None` when the budget ran out first.
    pub fn edge(
        &mut self,
        stable_rad_s: f64,
        flutter_rad_s: f64,
        reference: &[c64],
    ) -> Option<f64> {
        let (mut s, mut f) = (stable_rad_s, flutter_rad_s);
        let mut reference = reference.to_vec();
        while (f - s).abs() > FLUTTER_EDGE_TOLERANCE * s.abs().max(f.abs()) {
            let mid = 0.5 * (s + f);
            let (mode, flutters) = self.follow(mid, &reference)?;
            if flutters {
                f = mid;
            } else {
                s = mid;
            }
            reference = mode.vector;
        }
        Some(0.5 * (s + f))
    }

    /// Looks for a flutter band of the pair `(a, b)` of reported modes between sweep points
    /// `pa` and `pb` (both stable for the pair): golden-section search of the smallest gap
    /// between the two modes followed by MAC, [`NARROW_BAND_PROBES`] solves at most. Returns a
    /// spin rate where the pair flutters and the vector of one partner there.
    pub fn probe(
        &mut self,
        pa: &SweepPoint,
        pb: &SweepPoint,
        a: usize,
        b: usize,
    ) -> Option<(f64, Vec<c64>)> {
        let (refs_a, refs_b) = (&pa.modes[a].vector, &pa.modes[b].vector);
        // One solve per probe, both modes followed on it.
        let gap_at = |this: &mut Self, s: f64| -> Option<(f64, Option<Vec<c64>>)> {
            let (modes, tol) = this.solve_at(s)?;
            let (ma, fa) = this.best_match(&modes, tol, refs_a)?;
            if fa {
                return Some((0.0, Some(ma.vector)));
            }
            let (mb, fb) = this.best_match(&modes, tol, refs_b)?;
            if fb {
                return Some((0.0, Some(mb.vector)));
            }
            Some(((mb.omega() - ma.omega()).abs(), None))
        };
        let golden = 0.5 * (5f64.sqrt() - 1.0);
        let (mut lo, mut hi) = (pa.spin_rad_s, pb.spin_rad_s);
        let mut x1 = hi - golden * (hi - lo);
        let mut x2 = lo + golden * (hi - lo);
        let (mut g1, found) = gap_at(self, x1)?;
        if let Some(v) = found {
            return Some((x1, v));
        }
        let (mut g2, found) = gap_at(self, x2)?;
        if let Some(v) = found {
            return Some((x2, v));
        }
        for _ in 2..NARROW_BAND_PROBES {
            if g1 < g2 {
                hi = x2;
                (x2, g2) = (x1, g1);
                x1 = hi - golden * (hi - lo);
                let (g, found) = gap_at(self, x1)?;
                if let Some(v) = found {
                    return Some((x1, v));
                }
                g1 = g;
            } else {
                lo = x1;
                (x1, g1) = (x2, g2);
                x2 = lo + golden * (hi - lo);
                let (g, found) = gap_at(self, x2)?;
                if let Some(v) = found {
                    return Some((x2, v));
                }
                g2 = g;
            }
        }
        None
    }
}

/// Relative gap between two frequencies [rad/s].
pub fn relative_gap(wa: f64, wb: f64) -> f64 {
    (wb - wa).abs() / wa.abs().max(wb.abs()).max(f64::MIN_POSITIVE)
}

/// What the refinement did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FlutterRefinement {
    /// Reduced solves spent.
    pub solves: usize,
    /// Intervals probed for a narrow band.
    pub probed: usize,
    /// Bands found between sweep points.
    pub narrow_bands: usize,
    /// Some edge or probe was left for want of solves (the budget of [`solve_budget`]).
    pub exhausted: bool,
}

/// The vector of branch `b`'s mode at point `p` (reported or spare).
fn vector_of(point: &SweepPoint, tracking: &Tracking, p: usize, b: usize) -> Option<Vec<c64>> {
    if let Some(k) = tracking.branch[p].iter().position(|&x| x == b) {
        return Some(point.modes[k].vector.clone());
    }
    let s = tracking.spare_branch[p]
        .iter()
        .position(|&x| x == Some(b))?;
    Some(point.spare[s].vector.clone())
}

/// Bisects the onset and end of every flutter range of `ranges` between its sweep points, and
/// (with Coriolis, above `indefinite_above_rad_s`, the lowest divergence speed) probes the
/// intervals where two neighbouring branches nearly meet for bands narrower than the step,
/// adding the ranges found. All within [`solve_budget`] reduced solves.
pub fn refine_flutter(
    rb: &ReducedBasis,
    coriolis: bool,
    points: &[SweepPoint],
    tracking: &Tracking,
    ranges: &mut Vec<UnstableRange>,
    indefinite_above_rad_s: Option<f64>,
) -> FlutterRefinement {
    let candidates = points.first().map_or(0, |p| p.modes.len() + p.spare.len());
    let mut r = Refiner::new(rb, coriolis, candidates, points.len());
    let mut report = FlutterRefinement::default();
    for range in ranges.iter_mut() {
        if range.verdict != Verdict::Flutter {
            continue;
        }
        if range.first > 0 {
            if let Some(v) = vector_of(&points[range.first], tracking, range.first, range.branch) {
                range.onset_rad_s = r.edge(
                    points[range.first - 1].spin_rad_s,
                    points[range.first].spin_rad_s,
                    &v,
                );
            }
        }
        if range.last + 1 < points.len() {
            if let Some(v) = vector_of(&points[range.last], tracking, range.last, range.branch) {
                range.end_rad_s = r.edge(
                    points[range.last + 1].spin_rad_s,
                    points[range.last].spin_rad_s,
                    &v,
                );
            }
        }
    }
    if let (true, Some(from)) = (coriolis, indefinite_above_rad_s) {
        let mut found = Vec::new();
        'intervals: for p in 0..points.len().saturating_sub(1) {
            let (pa, pb) = (&points[p], &points[p + 1]);
            if pb.spin_rad_s <= from {
                continue;
            }
            for k in 0..pa.modes.len().saturating_sub(1) {
                if r.left == 0 || crate::solver::cancel::requested() {
                    r.exhausted |= r.left == 0;
                    break 'intervals;
                }
                let (a, b) = (tracking.branch[p][k], tracking.branch[p][k + 1]);
                let at_b = |x: usize| tracking.branch[p + 1].iter().position(|&y| y == x);
                let (Some(ia), Some(ib)) = (at_b(a), at_b(b)) else {
                    continue;
                };
                let stable = [
                    pa.verdicts[k],
                    pa.verdicts[k + 1],
                    pb.verdicts[ia],
                    pb.verdicts[ib],
                ]
                .iter()
                .all(|v| *v == Verdict::Stable);
                let (wa0, wb0) = (pa.modes[k].omega(), pa.modes[k + 1].omega());
                let (wa1, wb1) = (pb.modes[ia].omega(), pb.modes[ib].omega());
                let near = relative_gap(wa0, wb0) < NARROW_BAND_GAP
                    || relative_gap(wa1, wb1) < NARROW_BAND_GAP
                    || (wb1 - wa1).signum() != (wb0 - wa0).signum();
                if !stable || !near {
                    continue;
                }
                report.probed += 1;
                let Some((s, v)) = r.probe(pa, pb, k, k + 1) else {
                    continue;
                };
                let onset = r.edge(pa.spin_rad_s, s, &v);
                let end = r.edge(pb.spin_rad_s, s, &v);
                found.push(UnstableRange {
                    branch: a.min(b),
                    partner: Some(a.max(b)),
                    verdict: Verdict::Flutter,
                    first: p,
                    last: p + 1,
                    onset_rad_s: Some(onset.unwrap_or(s)),
                    end_rad_s: end,
                    between_points: true,
                });
            }
        }
        report.narrow_bands = found.len();
        ranges.extend(found);
        ranges.sort_by_key(|x| x.first);
    }
    report.solves = r.used;
    report.exhausted = r.exhausted;
    report
}

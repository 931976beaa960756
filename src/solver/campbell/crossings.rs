//! Resonance crossings and instability ranges (docs/theory.md section 7): sign changes of
//! `f_b(Omega) - EO Omega / 2 pi` along a branch, refined by the Illinois method with extra
//! reduced solves; spin ranges where a branch is divergent or flutters on the sweep. A
//! bracket is taken only on a join of its branch (MAC at least [`MAC_FLOOR`]), and a crossing
//! whose refinement loses the mode (MAC below the floor between iterates) is rejected.

use super::sweep::SweepPoint;
use super::tracking::{Tracking, MAC_FLOOR};
use crate::solver::qep::dense::{QepMode, Verdict};
use crate::solver::qep::reduced::ReducedBasis;
use faer::c64;
use std::f64::consts::PI;

/// Illinois iterations at most per crossing.
const ILLINOIS_STEPS: usize = 60;
/// The bracket is accepted at this relative width.
const BRACKET_TOLERANCE: f64 = 1e-11;
/// Smallest spin rate the relative bracket width refers to [rad/s].
const SPIN_FLOOR_RAD_S: f64 = 1e-12;
/// Or when the excess frequency is this small relative to the frequency.
const RESIDUAL_TOLERANCE: f64 = 1e-12;

/// A crossing of a branch with an engine-order line.
#[derive(Clone, Debug)]
pub struct Crossing {
    pub engine_order: u32,
    pub branch: usize,
    pub spin_rad_s: f64,
    pub frequency_hz: f64,
}

/// The crossings found, and how many sign changes were not reported as crossings.
#[derive(Clone, Debug, Default)]
pub struct Crossings {
    /// Ascending spin rate.
    pub found: Vec<Crossing>,
    /// Sign changes of the frequency-order curve across a break of its branch (the branch
    /// ends or starts there: what a join forced through would have called a crossing), and
    /// brackets whose refinement lost the mode (MAC below the floor between iterates).
    pub rejected: usize,
}

/// Crossings of every branch with the lines `f = EO Omega / 2 pi`, bracketed on the sweep and
/// refined by the Illinois method (each step a reduced solve, the mode followed by MAC).
pub fn engine_order_crossings(
    rb: &ReducedBasis,
    points: &[SweepPoint],
    tracking: &Tracking,
    coriolis: bool,
    engine_orders: &[u32],
) -> Crossings {
    let mut out = Crossings::default();
    let branch = &tracking.branch;
    let g_of = |eo: u32, p: &SweepPoint, k: usize| p.modes[k].omega() - eo as f64 * p.spin_rad_s;
    let opposite = |ga: f64, gb: f64| ga != 0.0 && ga.signum() != gb.signum();
    // A cancelled run stops at the next bracket or refinement step (each a reduced solve:
    // 0.15 s at 154 basis vectors; checking per branch only left 8.8 s between polls with
    // 40 modes, `examples/cost_calibration`); the driver's next checkpoint reports it.
    'branches: for b in 0..tracking.count() {
        for p in 1..points.len() {
            if crate::solver::cancel::requested() {
                break 'branches;
            }
            let (Some(i), Some(j)) = (
                branch[p - 1].iter().position(|x| *x == b),
                branch[p].iter().position(|x| *x == b),
            ) else {
                continue;
            };
            let (pa, pb) = (&points[p - 1], &points[p]);
            // A divergent pair has no frequency: its drop to zero is not a crossing.
            if pa.verdicts[i] == Verdict::Divergent || pb.verdicts[j] == Verdict::Divergent {
                continue;
            }
            // Both reported and on one branch: joined directly, at or above the floor (a
            // branch through a spare mode in between has no frequency to bracket).
            if !tracking.join_mac[p][j].is_some_and(|m| m >= MAC_FLOOR) {
                continue;
            }
            for &eo in engine_orders {
                let (ga, gb) = (g_of(eo, pa, i), g_of(eo, pb, j));
                if !opposite(ga, gb) {
                    continue;
                }
                let g = |spin: f64, omega: f64| omega - eo as f64 * spin;
                let Some(refined) = bisect_crossing(
                    rb,
                    coriolis,
                    &pa.modes[i],
                    pa.spin_rad_s,
                    pb.spin_rad_s,
                    ga,
                    &g,
                ) else {
                    out.rejected += 1;
                    continue;
                };
                out.found.push(Crossing {
                    engine_order: eo,
                    branch: b,
                    spin_rad_s: refined.0,
                    frequency_hz: refined.1 / (2.0 * PI),
                });
            }
        }
    }
    // The frequency-order curves across breaks: mode k changes branch between two points and
    // one of the two branches ends or starts there.
    for p in 1..points.len() {
        let (pa, pb) = (&points[p - 1], &points[p]);
        for k in 0..pa.modes.len().min(pb.modes.len()) {
            let (ba, bb) = (branch[p - 1][k], branch[p][k]);
            let broken =
                ba != bb && (tracking.last_point[ba] == p - 1 || tracking.first_point[bb] == p);
            if !broken
                || pa.verdicts[k] == Verdict::Divergent
                || pb.verdicts[k] == Verdict::Divergent
            {
                continue;
            }
            out.rejected += engine_orders
                .iter()
                .filter(|&&eo| opposite(g_of(eo, pa, k), g_of(eo, pb, k)))
                .count();
        }
    }
    out.found
        .sort_by(|a, b| a.spin_rad_s.total_cmp(&b.spin_rad_s));
    out
}

/// Illinois (modified regula falsi) on the bracket, following the mode by MAC: converges
/// superlinearly, a handful of reduced solves per crossing. `None` when the followed mode's
/// MAC with the previous iterate falls below [`MAC_FLOOR`] (the mode changed identity inside
/// the bracket: no crossing of this branch can be claimed).
fn bisect_crossing(
    rb: &ReducedBasis,
    coriolis: bool,
    reference: &QepMode,
    mut lo: f64,
    mut hi: f64,
    g_lo: f64,
    g: &dyn Fn(f64, f64) -> f64,
) -> Option<(f64, f64)> {
    let mut omega = reference.omega();
    let mut reference: Vec<c64> = reference.vector.clone();
    let (mut f_lo, mut f_hi) = (g_lo, -g_lo);
    let mut have_hi = false;
    let mut side = 0i8;
    let mut mid = 0.5 * (lo + hi);
    for _ in 0..ILLINOIS_STEPS {
        if crate::solver::cancel::requested() {
            break;
        }
        mid = if have_hi && f_lo != f_hi {
            (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
        } else {
            0.5 * (lo + hi)
        };
        if !(mid > lo && mid < hi) {
            mid = 0.5 * (lo + hi);
        }
        let Ok((modes, _)) = rb.solve(mid, coriolis) else {
            break;
        };
        let Some((mac, best)) = modes
            .iter()
            .take(reference.len().min(modes.len()))
            .map(|m| (rb.mac(&reference, &m.vector), m))
            .max_by(|a, b| a.0.total_cmp(&b.0))
        else {
            break;
        };
        if mac < MAC_FLOOR {
            return None;
        }
        omega = best.omega();
        reference = best.vector.clone();
        let f_mid = g(mid, omega);
        if f_mid == 0.0
            || (hi - lo) < BRACKET_TOLERANCE * hi.max(SPIN_FLOOR_RAD_S)
            || f_mid.abs() < RESIDUAL_TOLERANCE * omega
        {
            break;
        }
        if f_mid.signum() == f_lo.signum() {
            lo = mid;
            f_lo = f_mid;
            if side == -1 {
                f_hi *= 0.5;
            }
            side = -1;
        } else {
            hi = mid;
            f_hi = f_mid;
            have_hi = true;
            if side == 1 {
                f_lo *= 0.5;
            }
            side = 1;
        }
    }
    Some((mid, omega))
}

/// A spin range where a branch is unstable on the sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct UnstableRange {
    /// The branch (for a flutter pair: the lower id of the two).
    pub branch: usize,
    /// Flutter: the partner's branch, when it is reported.
    pub partner: Option<usize>,
    pub verdict: Verdict,
    /// First and last sweep point of the range (for a band found between two points, the
    /// stable points around it).
    pub first: usize,
    pub last: usize,
    /// The onset and the end between sweep points [rad/s]: flutter's bisected on the
    /// verdict, divergence's the pencil's speeds ([`divergence_edges`]); `None` at the ends of
    /// the sweep or where not refined.
    pub onset_rad_s: Option<f64>,
    pub end_rad_s: Option<f64>,
    /// Found by probing between two stable sweep points (narrower than the step).
    pub between_points: bool,
}

/// Spin ranges where a branch is unstable, per branch and verdict; a flutter pair (both
/// partners [`Verdict::Flutter`]) gives one range, keyed by the lower branch id of the two.
pub fn instability_ranges(points: &[SweepPoint], tracking: &Tracking) -> Vec<UnstableRange> {
    let mut out: Vec<UnstableRange> = Vec::new();
    let branch_of = |p: usize, idx: usize| -> Option<usize> {
        let n = points[p].modes.len();
        if idx < n {
            Some(tracking.branch[p][idx])
        } else {
            tracking.spare_branch[p].get(idx - n).copied().flatten()
        }
    };
    // Open ranges: (branch, verdict) -> (first point, partner).
    let mut open: std::collections::BTreeMap<(usize, Verdict), (usize, Option<usize>)> =
        Default::default();
    for (p, point) in points.iter().enumerate() {
        let mut present: std::collections::BTreeMap<(usize, Verdict), Option<usize>> =
            Default::default();
        for (k, v) in point.verdicts.iter().enumerate() {
            if *v == Verdict::Stable {
                continue;
            }
            let b = tracking.branch[p][k];
            let partner = point.partners[k].and_then(|j| branch_of(p, j));
            let (key, other) = match partner {
                Some(q) if q < b => (q, Some(b)),
                q => (b, q),
            };
            let slot = present.entry((key, *v)).or_insert(None);
            *slot = slot.or(other);
        }
        open.retain(|&(b, v), (start, partner)| {
            let still = present.contains_key(&(b, v));
            if !still {
                out.push(UnstableRange {
                    branch: b,
                    partner: *partner,
                    verdict: v,
                    first: *start,
                    last: p - 1,
                    onset_rad_s: None,
                    end_rad_s: None,
                    between_points: false,
                });
            }
            still
        });
        for (key, partner) in present {
            let slot = open.entry(key).or_insert((p, None));
            slot.1 = slot.1.or(partner);
        }
    }
    for ((b, v), (start, partner)) in open {
        out.push(UnstableRange {
            branch: b,
            partner,
            verdict: v,
            first: start,
            last: points.len() - 1,
            onset_rad_s: None,
            end_rad_s: None,
            between_points: false,
        });
    }
    out.sort_by_key(|r| r.first);
    out
}

/// The onset and end of every divergent range of `ranges` from the divergence speeds of the
/// pencil (docs/theory.md section 7.5), where one lies between the range's end point and the
/// stable sweep point beside it. Why these are the range's edges: a pair passes from `+-i w`
/// (stable) to `+-a` (divergent) only through `lambda = 0`, where `det K(Omega) = 0`, which
/// is where the inertia count of `K(Omega)` changes: a divergence speed. With Coriolis a
/// count that steps up can also end a divergent range (an even number of negative directions
/// can be held oscillatory by the gyroscopic coupling: the spinning asymmetric shaft of
/// docs/theory.md section 4.8, unstable between its two bending frequencies). An edge stays
/// `None` at the ends of the sweep, when the branch flutters at the point beside the range (a
/// divergence that turns into flutter has no zero of `det K` there), and when no speed or
/// several lie in the step (the sweep points are then the bounds).
pub fn divergence_edges(
    ranges: &mut [UnstableRange],
    points: &[SweepPoint],
    tracking: &Tracking,
    speeds_rad_s: &[f64],
) {
    let only_speed_in = |lo: f64, hi: f64| -> Option<f64> {
        let mut inside = speeds_rad_s.iter().filter(|&&s| s >= lo && s <= hi);
        let first = *inside.next()?;
        inside.next().is_none().then_some(first)
    };
    let flutters = |p: usize, b: usize| {
        tracking.branch[p]
            .iter()
            .position(|&x| x == b)
            .is_some_and(|k| points[p].verdicts[k] == Verdict::Flutter)
    };
    for range in ranges.iter_mut() {
        if range.verdict != Verdict::Divergent || range.between_points {
            continue;
        }
        let stable_at = |p: usize| !flutters(p, range.branch);
        if range.first > 0 && stable_at(range.first - 1) {
            range.onset_rad_s = only_speed_in(
                points[range.first - 1].spin_rad_s,
                points[range.first].spin_rad_s,
            );
        }
        if range.last + 1 < points.len() && stable_at(range.last + 1) {
            range.end_rad_s = only_speed_in(
                points[range.last].spin_rad_s,
                points[range.last + 1].spin_rad_s,
            );
        }
    }
}

//! Resonance crossings and instability ranges (docs/theory.md section 7): sign changes of
//! `f_b(Omega) - EO Omega / 2 pi` along a branch, refined by the Illinois method with extra
//! reduced solves; spin ranges where a branch is divergent or flutters on the sweep.

use super::sweep::SweepPoint;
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

/// Crossings of every branch with the lines `f = EO Omega / 2 pi`, bracketed on the sweep and
/// refined by the Illinois method (each step a reduced solve, the mode followed by MAC).
pub fn engine_order_crossings(
    rb: &ReducedBasis,
    points: &[SweepPoint],
    branch: &[Vec<usize>],
    coriolis: bool,
    engine_orders: &[u32],
) -> Vec<Crossing> {
    let mut out = Vec::new();
    let branches = branch.iter().flatten().copied().max().map_or(0, |b| b + 1);
    // A cancelled run stops at the next bracket or refinement step (each a reduced solve:
    // 0.15 s at 154 basis vectors; checking per branch only left 8.8 s between polls with
    // 40 modes, `examples/cost_calibration`); the driver's next checkpoint reports it.
    'branches: for b in 0..branches {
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
            for &eo in engine_orders {
                let g = |spin: f64, omega: f64| omega - eo as f64 * spin;
                let (ga, gb) = (
                    g(pa.spin_rad_s, pa.modes[i].omega()),
                    g(pb.spin_rad_s, pb.modes[j].omega()),
                );
                if ga == 0.0 || ga.signum() == gb.signum() {
                    continue;
                }
                let refined = bisect_crossing(
                    rb,
                    coriolis,
                    &pa.modes[i],
                    pa.spin_rad_s,
                    pb.spin_rad_s,
                    ga,
                    &g,
                );
                out.push(Crossing {
                    engine_order: eo,
                    branch: b,
                    spin_rad_s: refined.0,
                    frequency_hz: refined.1 / (2.0 * PI),
                });
            }
        }
    }
    out.sort_by(|a, b| a.spin_rad_s.total_cmp(&b.spin_rad_s));
    out
}

/// Illinois (modified regula falsi) on the bracket, following the mode by MAC: converges
/// superlinearly, a handful of reduced solves per crossing.
fn bisect_crossing(
    rb: &ReducedBasis,
    coriolis: bool,
    reference: &QepMode,
    mut lo: f64,
    mut hi: f64,
    g_lo: f64,
    g: &dyn Fn(f64, f64) -> f64,
) -> (f64, f64) {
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
        let Some(best) = modes
            .iter()
            .take(reference.len().min(modes.len()))
            .max_by(|a, b| {
                rb.mac(&reference, &a.vector)
                    .total_cmp(&rb.mac(&reference, &b.vector))
            })
        else {
            break;
        };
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
    (mid, omega)
}

/// Spin ranges where a branch is unstable: `(branch, verdict, first point, last point)`.
pub fn instability_ranges(
    points: &[SweepPoint],
    branch: &[Vec<usize>],
) -> Vec<(usize, Verdict, usize, usize)> {
    let mut out: Vec<(usize, Verdict, usize, usize)> = Vec::new();
    // Open ranges: (branch, verdict) -> first point.
    let mut open: std::collections::BTreeMap<(usize, Verdict), usize> = Default::default();
    for (p, point) in points.iter().enumerate() {
        let present: std::collections::BTreeSet<(usize, Verdict)> = point
            .verdicts
            .iter()
            .enumerate()
            .filter(|(_, v)| **v != Verdict::Stable)
            .map(|(k, v)| (branch[p][k], *v))
            .collect();
        open.retain(|&(b, v), start| {
            let still = present.contains(&(b, v));
            if !still {
                out.push((b, v, *start, p - 1));
            }
            still
        });
        for key in present {
            open.entry(key).or_insert(p);
        }
    }
    for ((b, v), start) in open {
        out.push((b, v, start, points.len() - 1));
    }
    out.sort_by_key(|r| r.2);
    out
}

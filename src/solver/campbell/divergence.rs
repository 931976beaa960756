//! Divergence speeds (docs/theory.md section 7.3): `K(Omega)` is singular where an eigenvalue
//! `kappa` of `K(Omega) phi = kappa M phi` crosses zero. The number of negative eigenvalues of
//! `K(Omega)` (its inertia, counted exactly from a sparse Bunch-Kaufman `L B L^T`,
//! [`crate::solver::linalg::inertia`]) is the number of divergent modes at `Omega`; it never
//! decreases with `Omega` (`K_e` SPD, `K_2` fixed), so bisection on the count brackets every
//! speed below the top of the range, and a full-order Newton iteration on `kappa(Omega^2)`
//! (its derivative is `phi^T K_2 phi`, Hellmann-Feynman) refines each bracket and yields the
//! buckling mode.

use crate::solver::cancel::checkpoint;
use crate::solver::linalg::inertia::InertiaCounter;
use crate::solver::linalg::pencil::{EigenError, EigenOptions};
use crate::solver::linalg::sparse::{bilinear, column};
use crate::solver::spinning::system::SpinningSystem;

/// Newton stops at this relative step in `Omega^2`.
const NEWTON_STEP_TOLERANCE: f64 = 1e-8;
/// A stalled Newton iterate is accepted if its last relative step is below this.
const NEWTON_ACCEPT_TOLERANCE: f64 = 1e-6;
/// Newton iterations at most.
const NEWTON_ITERATIONS: usize = 8;
/// The inertia is counted this far (relatively) below and above a root.
const INERTIA_OFFSET: f64 = 1e-6;
/// Modes computed beyond the root's index when looking for the crossing eigenvalue.
const INERTIA_SPARES: usize = 3;
/// Bisection on the count hands a bracket holding one speed to Newton once it is this narrow
/// (relative to its upper end). Why: one count is one factorization, one Newton step is an
/// eigen-solve of several factorizations' cost; from a 1e-3 bracket Newton converges in two
/// or three steps, while bisecting on to 1e-8 would take 17 more counts.
const NEWTON_BRACKET: f64 = 1e-3;
/// Bisection on the count stops at this relative bracket width (a bracket this narrow that
/// still holds several speeds is reported as one multiple root).
const BISECTION_TOLERANCE: f64 = 1e-10;

/// A divergence speed and its buckling mode (system DOFs, `M`-normalized).
#[derive(Clone, Debug)]
pub struct Divergence {
    pub spin_rad_s: f64,
    pub mode: Vec<f64>,
    /// Negative eigenvalues of `K` just below and just above the speed (exact inertia counts
    /// at `Omega_c (1 -+ 1e-6)`).
    pub negative_below: usize,
    pub negative_above: usize,
}

/// Every divergence speed up to the top of the range, and the count there.
#[derive(Clone, Debug, Default)]
pub struct DivergenceSearch {
    /// The speeds in `(0, Omega_max]`, ascending (a multiple root once).
    pub speeds: Vec<Divergence>,
    /// Negative eigenvalues of `K(Omega_max)`: the number of divergent modes at the top of
    /// the range (the sum of the speeds' multiplicities when `K_e` is positive definite).
    pub divergent_modes_at_max: usize,
    /// Inertia counts (sparse Bunch-Kaufman factorizations) spent.
    pub counts: usize,
}

/// Negative eigenvalues of `K(Omega)` on one system, one factorization each.
struct Counter<'s, 'a> {
    sys: &'s SpinningSystem<'a>,
    counter: InertiaCounter,
    opts: &'s EigenOptions,
    counts: usize,
}

impl Counter<'_, '_> {
    fn negative_at(&mut self, spin_rad_s: f64) -> Result<usize, EigenError> {
        checkpoint()?;
        self.counts += 1;
        let k = self.sys.stiffness_at(spin_rad_s)?;
        Ok(self.counter.count(&k, self.opts.par)?.negative)
    }
}

/// A bracket `(lo, hi]` with the counts at its ends.
#[derive(Clone, Copy, Debug)]
struct Bracket {
    lo: f64,
    count_lo: usize,
    hi: f64,
    count_hi: usize,
}

/// Divergence speeds up to `max_spin_rad_s`: the exact count at the top (one Bunch-Kaufman
/// factorization; nothing more when it is zero), bisection on the count down to one speed per
/// bracket, Newton inside each bracket (to about 1e-8 relative in `Omega`, the round-off
/// floor of the undamped eigenvalue), accepted only inside its bracket; otherwise bisection
/// on to 1e-10. Every speed below `Omega_max` is found, whatever the spacing of the speeds.
pub fn divergence_speeds(
    sys: &SpinningSystem<'_>,
    max_spin_rad_s: f64,
    opts: &EigenOptions,
) -> Result<DivergenceSearch, EigenError> {
    let mut c = Counter {
        sys,
        counter: InertiaCounter::on_pattern(sys.cholesky_pattern()?),
        opts,
        counts: 0,
    };
    let at_max = c.negative_at(max_spin_rad_s)?;
    if at_max == 0 {
        return Ok(DivergenceSearch {
            speeds: Vec::new(),
            divergent_modes_at_max: 0,
            counts: c.counts,
        });
    }
    // 0 when K_e is positive definite (the clamped boom); counted rather than assumed so that a
    // stiffness indefinite at rest is not reported as divergences.
    let at_zero = c.negative_at(0.0)?;
    let mut work = vec![Bracket {
        lo: 0.0,
        count_lo: at_zero,
        hi: max_spin_rad_s,
        count_hi: at_max,
    }];
    let mut speeds = Vec::new();
    while let Some(b) = work.pop() {
        if b.count_hi <= b.count_lo {
            continue;
        }
        let width = b.hi - b.lo;
        let single = b.count_hi - b.count_lo == 1;
        if (single && width <= NEWTON_BRACKET * b.hi) || width <= BISECTION_TOLERANCE * b.hi {
            speeds.push(refine(&mut c, b)?);
            continue;
        }
        let mid = 0.5 * (b.lo + b.hi);
        // Monotone in exact arithmetic; round-off next to a root cannot move it outside the
        // ends' counts.
        let count_mid = c.negative_at(mid)?.clamp(b.count_lo, b.count_hi);
        // Lower half last, so that it is taken first: speeds come out ascending.
        work.push(Bracket {
            lo: mid,
            count_lo: count_mid,
            ..b
        });
        work.push(Bracket {
            hi: mid,
            count_hi: count_mid,
            ..b
        });
    }
    speeds.sort_by(|a, b| a.spin_rad_s.total_cmp(&b.spin_rad_s));
    Ok(DivergenceSearch {
        speeds,
        divergent_modes_at_max: at_max,
        counts: c.counts,
    })
}

/// The speed inside a bracket: Newton from its midpoint, accepted inside the bracket (with the
/// Newton acceptance tolerance as slack); otherwise bisection on the count to 1e-10 and the
/// crossing mode at the upper end.
fn refine(c: &mut Counter<'_, '_>, mut b: Bracket) -> Result<Divergence, EigenError> {
    let index = b.count_lo;
    let start = 0.5 * (b.lo + b.hi);
    let slack = NEWTON_ACCEPT_TOLERANCE * b.hi;
    let newton = newton_divergence(c.sys, start, index, c.opts)?
        .filter(|(spin, _)| *spin >= b.lo - slack && *spin <= b.hi + slack);
    let (spin, mode) = match newton {
        Some(root) => root,
        None => {
            while b.hi - b.lo > BISECTION_TOLERANCE * b.hi {
                let mid = 0.5 * (b.lo + b.hi);
                if c.negative_at(mid)? > b.count_lo {
                    b.hi = mid;
                } else {
                    b.lo = mid;
                }
            }
            (b.hi, crossing_mode(c.sys, b.hi, index, c.opts)?.1)
        }
    };
    let below = c.negative_at(spin * (1.0 - INERTIA_OFFSET))?;
    let above = c.negative_at(spin * (1.0 + INERTIA_OFFSET))?;
    Ok(Divergence {
        spin_rad_s: spin,
        mode,
        negative_below: below,
        negative_above: above,
    })
}

/// The undamped eigenvalue closest to zero among the lowest `index + 3` at `spin_rad_s`, with
/// its `M`-normalized mode.
fn crossing_mode(
    sys: &SpinningSystem<'_>,
    spin_rad_s: f64,
    index: usize,
    opts: &EigenOptions,
) -> Result<(f64, Vec<f64>), EigenError> {
    let probe = index + INERTIA_SPARES;
    let modes = sys.undamped_modes(spin_rad_s, &opts.with_modes(probe.min(sys.dim())))?;
    let k = (0..modes.omega2.len())
        .min_by(|&a, &b| modes.omega2[a].abs().total_cmp(&modes.omega2[b].abs()))
        .unwrap_or(0);
    let kappa = modes.omega2.get(k).copied().unwrap_or(f64::NAN);
    Ok((kappa, column(modes.vectors.as_ref(), k)))
}

/// Full-order Newton on the crossing eigenvalue in `s = Omega^2`; `None` when it leaves
/// `s > 0`, meets a non-negative slope or does not settle.
fn newton_divergence(
    sys: &SpinningSystem<'_>,
    estimate: f64,
    index: usize,
    opts: &EigenOptions,
) -> Result<Option<(f64, Vec<f64>)>, EigenError> {
    let mut s = estimate * estimate;
    let mut last_step = f64::INFINITY;
    let mut phi = Vec::new();
    // kappa has a round-off floor of about 1e-8 of the torsion stiffness scale (measured: noise
    // of 5e-7 rad^2/s^2 on the paper's boom), so Newton stops at a relative step of 1e-8 in
    // Omega^2, or accepts a stalled iterate whose step is below 1e-6.
    for _ in 0..NEWTON_ITERATIONS {
        checkpoint()?;
        let (kappa, mode) = crossing_mode(sys, s.max(0.0).sqrt(), index, opts)?;
        phi = mode;
        let slope = bilinear(&sys.k2, &phi, &phi);
        if slope.is_nan() || slope >= 0.0 || !kappa.is_finite() {
            return Ok(None);
        }
        let step = -kappa / slope;
        s += step;
        last_step = step.abs();
        if s <= 0.0 {
            return Ok(None);
        }
        if last_step < NEWTON_STEP_TOLERANCE * s {
            break;
        }
    }
    if last_step > NEWTON_ACCEPT_TOLERANCE * s {
        return Ok(None);
    }
    Ok(Some((s.sqrt(), phi)))
}

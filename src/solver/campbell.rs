//! Campbell sweeps on a reduced basis, branch tracking and critical speeds
//! (docs/theory.md sections 6-7).
//!
//! * Sweep: every spin point is a small dense QEP on the [`ReducedBasis`]; results come out
//!   sorted by frequency ("order k" curves, what the paper plots).
//! * Tracking: modes of neighbouring points are matched by the mass-weighted MAC, solved as an
//!   assignment (Hungarian algorithm), so branches follow the physics through veering and
//!   crossings instead of the frequency order.
//! * Divergence: `K(Omega)` is singular where the lowest eigenvalue `kappa` of
//!   `K(Omega) phi = kappa M phi` crosses zero. A Rayleigh-Ritz estimate from the reduced
//!   pencil `K_2 y = nu K_e y` starts a full-order Newton iteration on `kappa(Omega^2)` (its
//!   derivative is `phi^T K_2 phi`, Hellmann-Feynman); the count of negative eigenvalues just
//!   below and above the root confirms it (the inertia argument of section 7).
//! * Resonances: sign changes of `f_b(Omega) - EO Omega / 2 pi` along a branch, refined by
//!   bisection with extra reduced solves.

use super::eigen::{EigenError, EigenOptions, SparseCholesky};
use super::gyroscopic::{verdict, QepMode, ReducedBasis, Verdict};
use super::rotation::SpinningSystem;
use faer::{c64, Mat, Side};
use std::f64::consts::PI;

/// The modes kept at one spin point.
#[derive(Clone, Debug)]
pub struct SweepPoint {
    pub spin_rad_s: f64,
    pub modes: Vec<QepMode>,
    pub verdicts: Vec<Verdict>,
    pub residuals: Vec<f64>,
    /// Tolerance on `Re(lambda)` used for the verdicts [rad/s].
    pub tolerance: f64,
}

/// Solves one spin point on the reduced basis and keeps the `wanted` lowest pairs.
pub fn sweep_point(
    rb: &ReducedBasis,
    spin_rad_s: f64,
    coriolis: bool,
    wanted: usize,
) -> Result<SweepPoint, EigenError> {
    let (mut modes, tol) = rb.solve(spin_rad_s, coriolis)?;
    modes.truncate(wanted);
    let verdicts = modes.iter().map(|m| verdict(m.lambda, tol)).collect();
    let residuals = modes
        .iter()
        .map(|m| rb.residual(spin_rad_s, coriolis, m))
        .collect();
    Ok(SweepPoint {
        spin_rad_s,
        modes,
        verdicts,
        residuals,
        tolerance: tol,
    })
}

/// Branch of every mode of every point: `branch[p][k]` for mode `k` of point `p`, and the
/// smallest MAC seen along each branch.
pub fn track_branches(rb: &ReducedBasis, points: &[SweepPoint]) -> (Vec<Vec<usize>>, Vec<f64>) {
    let Some(first) = points.first() else {
        return (Vec::new(), Vec::new());
    };
    let n = first.modes.len();
    let mut assign: Vec<Vec<usize>> = vec![(0..n).collect()];
    let mut min_mac = vec![1.0f64; n];
    for p in 1..points.len() {
        let (prev, cur) = (&points[p - 1], &points[p]);
        let size = prev.modes.len().max(cur.modes.len());
        // cost[i][j]: branch of previous mode i continued by current mode j.
        let mut cost = vec![vec![1.0; size]; size];
        let mut macs = vec![vec![0.0; size]; size];
        for (i, a) in prev.modes.iter().enumerate() {
            for (j, b) in cur.modes.iter().enumerate() {
                let mac = rb.mac(&a.vector, &b.vector);
                macs[i][j] = mac;
                cost[i][j] = 1.0 - mac;
            }
        }
        let matching = hungarian(&cost);
        let mut branch_of = vec![usize::MAX; cur.modes.len()];
        for (i, &j) in matching.iter().enumerate() {
            if i < prev.modes.len() && j < cur.modes.len() {
                let b = assign[p - 1][i];
                branch_of[j] = b;
                if b < min_mac.len() {
                    min_mac[b] = min_mac[b].min(macs[i][j]);
                }
            }
        }
        // Modes that continue no previous one (the kept count changed) open new branches.
        for b in branch_of.iter_mut() {
            if *b == usize::MAX {
                *b = min_mac.len();
                min_mac.push(1.0);
            }
        }
        assign.push(branch_of);
    }
    (assign, min_mac)
}

/// Minimum-cost perfect matching of a square cost matrix (Hungarian algorithm, O(n^3)):
/// `result[row] = column`.
pub fn hungarian(cost: &[Vec<f64>]) -> Vec<usize> {
    let n = cost.len();
    let inf = f64::INFINITY;
    // 1-based potentials (e-maxx formulation).
    let mut u = vec![0.0; n + 1];
    let mut v = vec![0.0; n + 1];
    let mut p = vec![0usize; n + 1];
    let mut way = vec![0usize; n + 1];
    for i in 1..=n {
        p[0] = i;
        let mut j0 = 0;
        let mut minv = vec![inf; n + 1];
        let mut used = vec![false; n + 1];
        loop {
            used[j0] = true;
            let i0 = p[j0];
            let mut delta = inf;
            let mut j1 = 0;
            for j in 1..=n {
                if !used[j] {
                    let cur = cost[i0 - 1][j - 1] - u[i0] - v[j];
                    if cur < minv[j] {
                        minv[j] = cur;
                        way[j] = j0;
                    }
                    if minv[j] < delta {
                        delta = minv[j];
                        j1 = j;
                    }
                }
            }
            for j in 0..=n {
                if used[j] {
                    u[p[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
            if p[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            p[j0] = p[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut result = vec![0; n];
    for j in 1..=n {
        if p[j] > 0 {
            result[p[j] - 1] = j - 1;
        }
    }
    result
}

/// A divergence speed and its buckling mode (system DOFs, `M`-normalized).
#[derive(Clone, Debug)]
pub struct Divergence {
    pub spin_rad_s: f64,
    pub mode: Vec<f64>,
    /// Negative eigenvalues of `K` just below and just above the speed (inertia check).
    pub negative_below: usize,
    pub negative_above: usize,
}

/// Rayleigh-Ritz estimates of the divergence speeds from the reduced pencil
/// `K_2 y = nu K_e y` (`Omega_c = sqrt(-1 / nu)` for `nu < 0`), ascending.
pub fn ritz_divergence_estimates(rb: &ReducedBasis) -> Vec<f64> {
    let r = rb.len();
    let Ok(llt) = rb.ke.llt(Side::Lower) else {
        return Vec::new();
    };
    let l = llt.L().to_owned();
    let mut c = rb.k2.clone();
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(
        l.as_ref(),
        c.as_mut(),
        faer::Par::Seq,
    );
    let mut ct = c.transpose().to_owned();
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(
        l.as_ref(),
        ct.as_mut(),
        faer::Par::Seq,
    );
    let sym = Mat::from_fn(r, r, |i, j| 0.5 * (ct[(i, j)] + ct[(j, i)]));
    let Ok(evd) = sym.self_adjoint_eigen(Side::Lower) else {
        return Vec::new();
    };
    let mut out: Vec<f64> = (0..r)
        .map(|i| evd.S().column_vector()[i])
        .filter(|nu| *nu < 0.0)
        .map(|nu| (-1.0 / nu).sqrt())
        .collect();
    out.sort_by(f64::total_cmp);
    out
}

/// Number of negative eigenvalues of `K(Omega)` (relative to `M`), counted among the lowest
/// `probe` undamped modes (enough when few modes diverge, which the result reports).
pub fn negative_count(
    sys: &SpinningSystem<'_>,
    spin_rad_s: f64,
    probe: usize,
    opts: &EigenOptions,
) -> Result<usize, EigenError> {
    let modes = sys.undamped_modes(
        spin_rad_s,
        &EigenOptions {
            modes: probe.min(sys.dim()),
            ..*opts
        },
    )?;
    Ok(modes.omega2.iter().filter(|w2| **w2 < 0.0).count())
}

/// Divergence speeds up to `max_spin_rad_s`, to the round-off floor of the undamped eigenvalue
/// (about 1e-8 relative in `Omega`): full-order Newton on
/// the undamped eigenvalue through zero, started from the Ritz estimates and verified by
/// inertia counts. One Cholesky of `K(Omega_max)` tells whether any speed lies below the top
/// of the range; if it does and no Ritz estimate found it, bisection on that test does.
pub fn divergence_speeds(
    sys: &SpinningSystem<'_>,
    rb: &ReducedBasis,
    max_spin_rad_s: f64,
    opts: &EigenOptions,
) -> Result<Vec<Divergence>, EigenError> {
    let definite_at = |spin: f64| -> Result<bool, EigenError> {
        Ok(SparseCholesky::new(&sys.stiffness_at(spin)?, opts.par).is_ok())
    };
    let definite_at_max = definite_at(max_spin_rad_s)?;
    let estimates: Vec<f64> = ritz_divergence_estimates(rb)
        .into_iter()
        .filter(|e| *e <= 1.05 * max_spin_rad_s)
        .take(8)
        .collect();
    let mut found: Vec<Divergence> = Vec::new();
    for (j, est) in estimates.iter().enumerate() {
        let Some(root) = newton_divergence(sys, *est, j, opts)? else {
            continue;
        };
        if root.spin_rad_s > max_spin_rad_s
            || found
                .iter()
                .any(|d| (d.spin_rad_s - root.spin_rad_s).abs() < 1e-6 * root.spin_rad_s)
        {
            continue;
        }
        found.push(root);
    }
    if found.is_empty() && !definite_at_max {
        let (mut lo, mut hi) = (0.0, max_spin_rad_s);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if definite_at(mid)? {
                lo = mid;
            } else {
                hi = mid;
            }
            if hi - lo < 1e-10 * hi {
                break;
            }
        }
        if let Some(root) = newton_divergence(sys, hi, 0, opts)? {
            found.push(root);
        }
    }
    found.sort_by(|a, b| a.spin_rad_s.total_cmp(&b.spin_rad_s));
    Ok(found)
}

fn newton_divergence(
    sys: &SpinningSystem<'_>,
    estimate: f64,
    index: usize,
    opts: &EigenOptions,
) -> Result<Option<Divergence>, EigenError> {
    let probe = index + 3;
    let mut s = estimate * estimate;
    let mut last_step = f64::INFINITY;
    let mut phi = Vec::new();
    // kappa has a round-off floor of about 1e-8 of the torsion stiffness scale (measured: noise
    // of 5e-7 rad^2/s^2 on the paper's boom), so Newton stops at a relative step of 1e-8 in
    // Omega^2, or accepts a stalled iterate whose step is below 1e-6.
    for _ in 0..8 {
        let spin = s.max(0.0).sqrt();
        let modes = sys.undamped_modes(
            spin,
            &EigenOptions {
                modes: probe.min(sys.dim()),
                ..*opts
            },
        )?;
        // The eigenvalue closest to zero is the one crossing.
        let k = (0..modes.omega2.len())
            .min_by(|&a, &b| modes.omega2[a].abs().total_cmp(&modes.omega2[b].abs()))
            .unwrap_or(0);
        let kappa = modes.omega2[k];
        phi = (0..modes.vectors.nrows())
            .map(|i| modes.vectors[(i, k)])
            .collect();
        let mut k2phi = vec![0.0; phi.len()];
        super::assembly::sparse_matvec(&sys.k2, &phi, &mut k2phi);
        let slope: f64 = phi.iter().zip(&k2phi).map(|(a, b)| a * b).sum();
        if slope >= 0.0 {
            return Ok(None);
        }
        let step = -kappa / slope;
        s += step;
        last_step = step.abs();
        if s <= 0.0 {
            return Ok(None);
        }
        if last_step < 1e-8 * s {
            break;
        }
    }
    if last_step > 1e-6 * s {
        return Ok(None);
    }
    let spin = s.sqrt();
    let below = negative_count(sys, spin * (1.0 - 1e-6), probe, opts)?;
    let above = negative_count(sys, spin * (1.0 + 1e-6), probe, opts)?;
    Ok(Some(Divergence {
        spin_rad_s: spin,
        mode: phi,
        negative_below: below,
        negative_above: above,
    }))
}

/// A crossing of a branch with an engine-order line.
#[derive(Clone, Debug)]
pub struct Crossing {
    pub engine_order: u32,
    pub branch: usize,
    pub spin_rad_s: f64,
    pub frequency_hz: f64,
}

/// Crossings of every branch with the lines `f = EO Omega / 2 pi`, bracketed on the sweep and
/// refined by bisection (each step a reduced solve, the mode followed by MAC).
pub fn engine_order_crossings(
    rb: &ReducedBasis,
    points: &[SweepPoint],
    branch: &[Vec<usize>],
    coriolis: bool,
    engine_orders: &[u32],
) -> Vec<Crossing> {
    let mut out = Vec::new();
    let branches = branch.iter().flatten().copied().max().map_or(0, |b| b + 1);
    for b in 0..branches {
        for p in 1..points.len() {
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
    for _ in 0..60 {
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
        if f_mid == 0.0 || (hi - lo) < 1e-11 * hi.max(1e-12) || f_mid.abs() < 1e-12 * omega {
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

#[cfg(test)]
mod tests {
    use super::hungarian;

    #[test]
    fn hungarian_finds_the_optimal_assignment_not_the_greedy_one() {
        // Greedy row-by-row would take (0,0) = 0.1 and then (1,1) = 0.9: total 1.0.
        // The optimum is (0,1) + (1,0) = 0.2 + 0.2.
        let cost = vec![vec![0.1, 0.2], vec![0.2, 0.9]];
        assert_eq!(hungarian(&cost), vec![1, 0]);
        let cost = vec![
            vec![4.0, 1.0, 3.0],
            vec![2.0, 0.0, 5.0],
            vec![3.0, 2.0, 2.0],
        ];
        let a = hungarian(&cost);
        let total: f64 = a.iter().enumerate().map(|(i, &j)| cost[i][j]).sum();
        assert_eq!(total, 5.0);
    }
}

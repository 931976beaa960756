//! Divergence speeds (docs/theory.md section 7): `K(Omega)` is singular where the lowest
//! eigenvalue `kappa` of `K(Omega) phi = kappa M phi` crosses zero. A Rayleigh-Ritz estimate
//! from the reduced pencil `K_2 y = nu K_e y` starts a full-order Newton iteration on
//! `kappa(Omega^2)` (its derivative is `phi^T K_2 phi`, Hellmann-Feynman); the count of
//! negative eigenvalues just below and above the root confirms it (the inertia argument).

use crate::solver::cancel::checkpoint;
use crate::solver::linalg::cholesky::SparseCholesky;
use crate::solver::linalg::congruence::{congruence, symmetric_part};
use crate::solver::linalg::pencil::{EigenError, EigenOptions};
use crate::solver::linalg::sparse::{bilinear, column};
use crate::solver::qep::reduced::ReducedBasis;
use crate::solver::spinning::system::SpinningSystem;
use faer::Side;

/// Ritz estimates up to this factor above the top of the sweep are followed by Newton (an
/// estimate from a basis anchored at the lowest spin can lie a few percent high).
const ESTIMATE_MARGIN: f64 = 1.05;
/// At most this many Ritz estimates are refined.
const MAX_ESTIMATES: usize = 8;
/// Newton stops at this relative step in `Omega^2`.
const NEWTON_STEP_TOLERANCE: f64 = 1e-8;
/// A stalled Newton iterate is accepted if its last relative step is below this.
const NEWTON_ACCEPT_TOLERANCE: f64 = 1e-6;
/// Newton iterations at most.
const NEWTON_ITERATIONS: usize = 8;
/// The inertia is counted this far (relatively) below and above a root.
const INERTIA_OFFSET: f64 = 1e-6;
/// Modes computed beyond the root's index when probing the inertia.
const INERTIA_SPARES: usize = 3;
/// Bisection on the Cholesky test stops at this relative bracket width.
const BISECTION_TOLERANCE: f64 = 1e-10;
/// Bisection steps at most.
const BISECTION_STEPS: usize = 60;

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
    let sym = symmetric_part(congruence(l.as_ref(), rb.k2.as_ref(), faer::Par::Seq).as_ref());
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
    let modes = sys.undamped_modes(spin_rad_s, &opts.with_modes(probe.min(sys.dim())))?;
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
        .filter(|e| *e <= ESTIMATE_MARGIN * max_spin_rad_s)
        .take(MAX_ESTIMATES)
        .collect();
    let mut found: Vec<Divergence> = Vec::new();
    for (j, est) in estimates.iter().enumerate() {
        let Some(root) = newton_divergence(sys, *est, j, opts)? else {
            continue;
        };
        if root.spin_rad_s > max_spin_rad_s
            || found
                .iter()
                .any(|d| (d.spin_rad_s - root.spin_rad_s).abs() < INERTIA_OFFSET * root.spin_rad_s)
        {
            continue;
        }
        found.push(root);
    }
    if found.is_empty() && !definite_at_max {
        let (mut lo, mut hi) = (0.0, max_spin_rad_s);
        for _ in 0..BISECTION_STEPS {
            checkpoint()?;
            let mid = 0.5 * (lo + hi);
            if definite_at(mid)? {
                lo = mid;
            } else {
                hi = mid;
            }
            if hi - lo < BISECTION_TOLERANCE * hi {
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
    let probe = index + INERTIA_SPARES;
    let mut s = estimate * estimate;
    let mut last_step = f64::INFINITY;
    let mut phi = Vec::new();
    // kappa has a round-off floor of about 1e-8 of the torsion stiffness scale (measured: noise
    // of 5e-7 rad^2/s^2 on the paper's boom), so Newton stops at a relative step of 1e-8 in
    // Omega^2, or accepts a stalled iterate whose step is below 1e-6.
    for _ in 0..NEWTON_ITERATIONS {
        checkpoint()?;
        let spin = s.max(0.0).sqrt();
        let modes = sys.undamped_modes(spin, &opts.with_modes(probe.min(sys.dim())))?;
        // The eigenvalue closest to zero is the one crossing.
        let k = (0..modes.omega2.len())
            .min_by(|&a, &b| modes.omega2[a].abs().total_cmp(&modes.omega2[b].abs()))
            .unwrap_or(0);
        let kappa = modes.omega2[k];
        phi = column(modes.vectors.as_ref(), k);
        let slope = bilinear(&sys.k2, &phi, &phi);
        if slope >= 0.0 {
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
    let spin = s.sqrt();
    let below = negative_count(sys, spin * (1.0 - INERTIA_OFFSET), probe, opts)?;
    let above = negative_count(sys, spin * (1.0 + INERTIA_OFFSET), probe, opts)?;
    Ok(Some(Divergence {
        spin_rad_s: spin,
        mode: phi,
        negative_below: below,
        negative_above: above,
    }))
}

//! The pairs of the coupled problem after Routh's elimination: the structure-preserving
//! dense solve for a definite `K`, the shifted inverted linearization for an indefinite (or
//! singular) one, its far roots kept only when they solve the quadratic problem.

use super::routh::Routh;
use crate::solver::linalg::general;
use crate::solver::linalg::pencil::EigenError;
use crate::solver::qep::dense::{solve_dense_qep_lowest, QepMode};
use faer::linalg::solvers::Solve;
use faer::{c64, Mat, Side};

/// The pairs of the reduced problem (at least the `count` lowest) and the tolerance.
///
/// A definite K goes to the structure-preserving inverted solve, which forms only the
/// `count` lowest pairs' vectors. An indefinite one (a minor-axis spin: the tilts have
/// negative stiffness) does not go to its general `lambda` path: with the stiff boom modes
/// in the problem its state matrix spans 1e7 rad/s and the rigid roots (a few rad/s) lost
/// their gyroscopic coupling (measured: the minor-axis nutation of
/// `rigid_booms_reproduce_eulers_equations` came out as the real root sqrt(-K/M) = 2.55
/// rad/s instead of 2.017i). The inverted linearization resolves the low end to round-off
/// relative to itself.
pub(crate) fn pairs(
    routh: &Routh,
    spin_rad_s: f64,
    count: usize,
) -> Result<(Vec<QepMode>, f64), EigenError> {
    if routh.k.llt(Side::Lower).is_ok() {
        solve_dense_qep_lowest(
            routh.k.as_ref(),
            routh.g.as_ref(),
            Some(routh.m.as_ref()),
            count,
        )
    } else {
        solve_inverted(&routh.k, &routh.g, &routh.m, spin_rad_s, count)
    }
}

/// Roots below this fraction of the largest `|mu| = 1 / |lambda - sigma|` of the shifted
/// inverted linearization are the unresolved stiff end and are dropped (as in
/// `qep/reference.rs`).
const RESOLVED_FRACTION: f64 = 1e-6;

/// Doublings of the shift at most, from `Omega`, until `K + sigma^2 M` is positive definite.
const SHIFT_DOUBLINGS: usize = 64;

/// All resolved pairs of `(lambda^2 M + lambda G + K) phi = 0` for an indefinite (or
/// singular) `K`, from the inverted linearization about a real shift `sigma`: with `lambda =
/// sigma + nu`, `nu^2 M + nu (2 sigma M + G) + Q(sigma) = 0`, `Q(sigma) = sigma^2 M + sigma G +
/// K`, and `mu = 1 / nu` the eigenvalues of `[[-Q^-1 C, -Q^-1 M], [I, 0]]` (`C = 2 sigma M + G`;
/// the lower half of an eigenvector is `phi`; `Q^-1` by pivoted LU). The shift is the spin rate,
/// doubled until `K + sigma^2 M` (the symmetric part of `Q(sigma)`) is positive definite, so
/// that `Q(sigma)` is never singular: the rigid roots lie within `Omega` of the origin
/// (`|lambda| <= Omega` for the nutation), the boom modes above. Why a shift: about `sigma = 0`
/// a slow nutation (a near-isotropic hub: `|lambda| ~ 1e-5 Omega`) made every boom mode look
/// unresolved next to it (their `|mu|` below `1e-6` of its), and they were dropped: two booms on
/// an isotropic hub of 1000 kg m^2 gave one coupled mode instead of eight; a singular `K` (a
/// tie of two principal inertias) could not be inverted at all. The tolerance on `Re(lambda)`
/// is `STABILITY_TOLERANCE` times the largest resolved `|lambda|`.
fn solve_inverted(
    k: &Mat<f64>,
    g: &Mat<f64>,
    m: &Mat<f64>,
    spin_rad_s: f64,
    count: usize,
) -> Result<(Vec<QepMode>, f64), EigenError> {
    use crate::solver::qep::dense::STABILITY_TOLERANCE;
    let sigma = definite_shift(k, m, spin_rad_s)?;
    let out = shifted_roots(k, g, m, sigma)?;
    let mut out = solving_roots(out, (k, g, m), sigma, count);
    out.sort_by(|a, b| {
        a.lambda
            .im
            .total_cmp(&b.lambda.im)
            .then(b.lambda.re.total_cmp(&a.lambda.re))
    });
    let scale = out.iter().fold(1.0f64, |acc, p| acc.max(p.lambda.norm()));
    Ok((out, STABILITY_TOLERANCE * scale))
}

/// The shift of [`solve_inverted`]: the spin rate, doubled (at most [`SHIFT_DOUBLINGS`]
/// times) until `K + sigma^2 M` is positive definite.
fn definite_shift(k: &Mat<f64>, m: &Mat<f64>, spin_rad_s: f64) -> Result<f64, EigenError> {
    let n = k.nrows();
    let mut sigma = spin_rad_s.abs().max(f64::MIN_POSITIVE.sqrt());
    let mut found = false;
    for _ in 0..SHIFT_DOUBLINGS {
        let s2 = sigma * sigma;
        if Mat::<f64>::from_fn(n, n, |i, j| k[(i, j)] + s2 * m[(i, j)])
            .llt(Side::Lower)
            .is_ok()
        {
            found = true;
            break;
        }
        sigma *= 2.0;
    }
    if !found {
        return Err(EigenError::NotPositiveDefinite {
            shift: -sigma * sigma,
        });
    }
    Ok(sigma)
}

/// The resolved roots of the inverted linearization about `sigma` (above
/// [`RESOLVED_FRACTION`] of the largest `|mu|`, finite), one of each pair: `Im(lambda) > 0`,
/// or a real root with `Re(lambda) > 0`.
fn shifted_roots(
    k: &Mat<f64>,
    g: &Mat<f64>,
    m: &Mat<f64>,
    sigma: f64,
) -> Result<Vec<QepMode>, EigenError> {
    use crate::solver::qep::dense::STABILITY_TOLERANCE;
    let n = k.nrows();
    let q0 = Mat::<f64>::from_fn(n, n, |i, j| {
        sigma * sigma * m[(i, j)] + sigma * g[(i, j)] + k[(i, j)]
    });
    let lu = q0.partial_piv_lu();
    let rhs = Mat::<f64>::from_fn(n, 2 * n, |i, j| {
        if j < n {
            -(2.0 * sigma * m[(i, j)] + g[(i, j)])
        } else {
            -m[(i, j - n)]
        }
    });
    let x = lu.solve(rhs.as_ref());
    let a = Mat::<f64>::from_fn(2 * n, 2 * n, |i, j| {
        if i < n {
            x[(i, j)]
        } else {
            f64::from(u8::from(j == i - n))
        }
    });
    let (mu, u) = general::eigen(a.as_ref()).map_err(|_| EigenError::Dense)?;
    let mu_max = mu.iter().fold(0.0f64, |acc, v| acc.max(v.norm()));
    let mut out = Vec::new();
    for (i, v) in mu.iter().enumerate() {
        if v.norm() <= RESOLVED_FRACTION * mu_max || !v.re.is_finite() || !v.im.is_finite() {
            continue;
        }
        let l = c64::new(sigma, 0.0) + c64::new(1.0, 0.0) / *v;
        let real = l.im.abs() <= STABILITY_TOLERANCE * l.norm();
        if !((l.im > 0.0 && !real) || (real && l.re > 0.0)) {
            continue;
        }
        let vector: Vec<c64> = (0..n).map(|r| u[(n + r, i)]).collect();
        out.push(QepMode {
            lambda: if real { c64::new(l.re, 0.0) } else { l },
            vector,
        });
    }
    Ok(out)
}

/// The roots of `out` that are resolved: far from the shift a root is checked against the
/// quadratic problem `(k, g, m)` (see [`SUSPECT_DISTANCE`]); sorted by `|lambda|`.
fn solving_roots(
    mut out: Vec<QepMode>,
    (k, g, m): (&Mat<f64>, &Mat<f64>, &Mat<f64>),
    sigma: f64,
    count: usize,
) -> Vec<QepMode> {
    let n = k.nrows();
    // Far from the shift the roots are resolved only relative to the nearest one: a root
    // `|lambda - sigma|` more than `SUSPECT_DISTANCE` times the nearest root's distance is kept
    // only if it solves the quadratic problem to `ROOT_BACKWARD_ERROR` (measured: two
    // spurious roots at 3.2e6 and 3.3e6 rad/s with `Re = 0.006` and `39.8`, among the stiff
    // booms of `rigid_booms_reproduce_eulers_equations`, backward errors far above it). Only
    // the `count` lowest are checked: the rest are not reported.
    out.sort_by(|a, b| a.lambda.norm().total_cmp(&b.lambda.norm()));
    let d_min = out
        .iter()
        .map(|p| (p.lambda - sigma).norm())
        .fold(f64::INFINITY, f64::min);
    let (nm, ng, nk) = (m.norm_l2(), g.norm_l2(), k.norm_l2());
    let mut kept = Vec::with_capacity(out.len());
    for (rank, p) in out.into_iter().enumerate() {
        if rank < count && (p.lambda - sigma).norm() > SUSPECT_DISTANCE * d_min {
            let l = p.lambda;
            let y = &p.vector;
            let norm_y = y.iter().map(|v| v.norm_sqr()).sum::<f64>().sqrt();
            let mut r2 = 0.0;
            for i in 0..n {
                let mut acc = c64::new(0.0, 0.0);
                for (j, yj) in y.iter().enumerate() {
                    acc += *yj * (l * l * m[(i, j)] + l * g[(i, j)] + k[(i, j)]);
                }
                r2 += acc.norm_sqr();
            }
            let scale = (l.norm_sqr() * nm + l.norm() * ng + nk) * norm_y;
            // Written so that a NaN residual is not kept either.
            let solves = r2.sqrt() <= ROOT_BACKWARD_ERROR * scale;
            if !solves {
                continue;
            }
        }
        kept.push(p);
    }
    kept
}

/// See `solve_inverted`: the distance from the shift, in units of the nearest root's, beyond
/// which a root is checked, and the backward error it must have, `|Q(lambda) y| / ((|lambda|^2
/// |M| + |lambda| |G| + |K|) |y|)` (Frobenius norms; a resolved root has about 1e-14).
const SUSPECT_DISTANCE: f64 = 1e3;
const ROOT_BACKWARD_ERROR: f64 = 1e-10;

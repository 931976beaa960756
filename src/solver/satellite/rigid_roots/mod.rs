//! Which roots are the rigid satellite's, what the others are, and the spin-stability verdicts
//! (docs/satellite.md sections 4-5).
//!
//! After the exact reductions of [`super::assembly`] (centre of mass held, spin angle and rate
//! eliminated by Routh) two rigid-body roots remain for a spinning free hub: the inertially
//! fixed tilt of the angular momentum, at exactly `lambda = +-i Omega` in the spinning frame
//! (a steady spin about a tilted axis seen from the reference frame), and the nutation. Both
//! move the booms with the hub, straining them only quasi-statically (largest rigid share);
//! the tilt is the one at `Omega`. At zero spin
//! the tilts are eliminated as well (free rotations): no rigid root remains.

use super::assembly::{
    Component, Routh, SatelliteError, SatelliteModes, SatelliteSystem, SpinModel,
};
use crate::solver::linalg::congruence::{complex_form, symmetric_part};
use crate::solver::linalg::general;
use crate::solver::linalg::pencil::EigenError;
use faer::linalg::matmul::matmul;
use faer::linalg::solvers::Solve;
use faer::{c64, Accum, Mat, Par, Side};

/// The rigid-body roots among the pairs of one spin rate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct RigidRoots {
    /// Index of the inertially fixed tilt (`+-i Omega`).
    pub tilt: Option<usize>,
    /// Index of the nutation root.
    pub nutation: Option<usize>,
    /// The nutation's rigid share is below [`HYBRID_RIGID_SHARE`]: it is shared with a boom
    /// mode (a veering), and the named root is the one with more of the rigid motion.
    pub hybrid: bool,
}

impl RigidRoots {
    /// Whether pair `i` is a rigid-body root.
    pub fn contains(&self, i: usize) -> bool {
        self.tilt == Some(i) || self.nutation == Some(i)
    }
}

/// Below this rigid share the nutation is not one root but shared with a boom mode (a veering
/// of the nutation with a family-1 mode): the result says so (`RigidRoots::hybrid`).
pub const HYBRID_RIGID_SHARE: f64 = 0.5;

/// The two pairs with the largest rigid share (`SatelliteMode::rigid_share`: the
/// `M`-projection of the mode on the rigid satellite's tilts) are the rigid satellite's
/// roots; of them the one nearer `i Omega` is the tilt (the inertially fixed tilt of the
/// angular momentum is exactly there, docs/satellite.md section 5), the other the nutation.
///
/// Why not the smallest elastic share `y^H K_e y / (|lambda|^2 y^H M y)` (the rule before):
/// it divides the quasi-static strain by `|lambda|^2`, so a slow nutation (a minor-axis or
/// near-isotropic hub: 0.10 Hz against the booms' 1.4 Hz on `boomcuf preset cubesat --booms 4
/// --hub-inertia-kg-m2 1,0.8,1`) scores worse than a boom mode and the boom mode was taken for
/// it. Why not the hub's own share of the energy: a hub of small inertia about a boom's axis
/// takes a large part in the booms' torsion (measured: a 107,764 rad/s torsion-hub mode came
/// ahead of the nutation in `rigid_booms_reproduce_eulers_equations`); that mode carries no
/// angular momentum and has no rigid share.
///
/// Limits: when the nutation meets a boom mode that tilts the hub (a veering), the two share
/// the rigid motion and the one with more of it is called the nutation (`hybrid` is set when
/// its share is below [`HYBRID_RIGID_SHARE`]); when the nutation ratio is 1 to round-off (a flat
/// disc hub) the two rigid roots coincide at `i Omega` and which is which is arbitrary.
pub fn identify(modes: &SatelliteModes, sys: &SatelliteSystem) -> RigidRoots {
    if sys.spin == SpinModel::Prescribed || modes.spin_rad_s == 0.0 || modes.modes.len() < 2 {
        return RigidRoots::default();
    }
    let mut order: Vec<usize> = (0..modes.modes.len()).collect();
    order.sort_by(|&a, &b| {
        modes.modes[b]
            .rigid_share
            .total_cmp(&modes.modes[a].rigid_share)
    });
    let (a, b) = (order[0], order[1]);
    let spin = c64::new(0.0, modes.spin_rad_s);
    let da = (modes.modes[a].lambda - spin).norm();
    let db = (modes.modes[b].lambda - spin).norm();
    let (tilt, nutation) = if da <= db { (a, b) } else { (b, a) };
    RigidRoots {
        tilt: Some(tilt),
        nutation: Some(nutation),
        hybrid: modes.modes[nutation].rigid_share < HYBRID_RIGID_SHARE,
    }
}

/// The `wanted` lowest pairs at one spin rate together with the rigid roots, searched for
/// where they are not among them: the pairs are solved for `wanted + 2`, then twice as many
/// at a time, until both named roots carry the rigid motion (rigid share at least
/// [`HYBRID_RIGID_SHARE`]), or the pairs reach twice the larger of the spin rate (the tilt is
/// at `i Omega`) and the rigid satellite's nutation (a nutation shared with a boom mode in a
/// veering stays `hybrid` there), or every pair is solved.
///
/// Why: with many booms and few modes asked the lowest pairs are all boom modes (sixteen
/// booms, eight modes: the hub-free families' first bending copies come before the tilt and
/// the nutation), and [`identify`] among them named a boom mode the nutation, whose damping then
/// decided the verdict. The search costs nothing where the roots are among the lowest pairs
/// (the usual case: one solve, as before).
pub fn lowest_with_rigid_roots(
    sys: &SatelliteSystem,
    spin_rad_s: f64,
    wanted: usize,
) -> Result<(SatelliteModes, RigidRoots), SatelliteError> {
    let free = sys.spin == SpinModel::Free && spin_rad_s != 0.0;
    if !free {
        let modes = sys.modes_lowest(spin_rad_s, wanted)?;
        let rigid = identify(&modes, sys);
        return Ok((modes, rigid));
    }
    let nutation_rad_s = sys
        .layout
        .rigid_nutation_ratio()
        .map_or(0.0, |p| p * spin_rad_s.abs());
    let reach_rad_s = 2.0 * spin_rad_s.abs().max(nutation_rad_s);
    let mut count = (wanted + 2).min(sys.dim());
    loop {
        let modes = sys.modes_lowest(spin_rad_s, count)?;
        let rigid = identify(&modes, sys);
        let carries =
            |i: Option<usize>| i.is_some_and(|i| modes.modes[i].rigid_share >= HYBRID_RIGID_SHARE);
        let top_rad_s = modes
            .modes
            .iter()
            .map(|m| m.lambda.norm())
            .fold(0.0f64, f64::max);
        let both_named = rigid.tilt.is_some() && rigid.nutation.is_some();
        if (carries(rigid.tilt) && carries(rigid.nutation))
            || (both_named && top_rad_s > reach_rad_s)
            || count >= sys.dim()
        {
            return Ok((modes, rigid));
        }
        count = (2 * count).min(sys.dim());
    }
}

/// Sense of a mode's tilt `(theta_1, theta_2)` about the spin axis in the spinning frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Whirl {
    /// In the sense of the spin.
    Forward,
    /// Against the spin.
    Backward,
    /// No tilt, or a real root.
    Undefined,
}

/// Forward and backward amplitudes equal to within this fraction of their sum are a planar
/// tilt: at rest every pair is a standing wave, whose two amplitudes agree to round-off
/// (`tests/validation_satellite.rs` checks that the CubeSat's tilting modes are `undefined` at
/// rest and whirl at 1 rad/s).
pub const WHIRL_TIE_TOLERANCE: f64 = 1e-9;

/// The whirl of a pair's tilt: `theta = Re(y e^{i w t})` turns forward with amplitude
/// `|y_1 + i y_2| / 2` and backward with `|y_1 - i y_2| / 2` (`e_1, e_2, n` right-handed).
pub fn whirl(y: &[c64], lambda: c64) -> Whirl {
    if y.len() < 2 || lambda.im <= 0.0 {
        return Whirl::Undefined;
    }
    let i = c64::new(0.0, 1.0);
    let fwd = (y[0] + i * y[1]).norm();
    let bwd = (y[0] - i * y[1]).norm();
    // A planar tilt (at rest every tilt is one: the pairs are standing waves) has equal
    // amplitudes; a tie within round-off has no sense of rotation.
    if fwd.max(bwd) == 0.0 || (fwd - bwd).abs() <= WHIRL_TIE_TOLERANCE * (fwd + bwd) {
        Whirl::Undefined
    } else if fwd >= bwd {
        Whirl::Forward
    } else {
        Whirl::Backward
    }
}

/// Frequency in the inertial frame of a tilt whirling at `w` in the spinning frame [rad/s]:
/// `w + Omega` forward, `|w - Omega|` backward.
pub fn inertial_frequency(w_rad_s: f64, spin_rad_s: f64, whirl: Whirl) -> Option<f64> {
    match whirl {
        Whirl::Forward => Some(w_rad_s + spin_rad_s),
        Whirl::Backward => Some((w_rad_s - spin_rad_s).abs()),
        Whirl::Undefined => None,
    }
}

/// For `N` equal booms in a symmetric pattern: the cyclic family `k` (0 = collective; the
/// harmonics `k` and `N - k` are one family) carrying the largest share of the booms'
/// relative motion, `|c_k|^2 + |c_{N-k}|^2` with `c_k = sum_b exp(-2 pi i k b / N) eta_b`
/// weighted by the component's mass. Every harmonic is summed, not `k` doubled: a
/// Coriolis-split pair of family 1 is a travelling wave, all of it in `c_1` or all in
/// `c_{N-1}` (measured: four booms at 8 rad/s, one mode of the split pair at 927.74 rad/s
/// had next to nothing in `c_1` and came out as family 2 from the round-off in `c_2`, when
/// only `k <= N/2` were summed). `None` unless every boom uses the
/// same component.
pub fn symmetry_family(
    sys: &SatelliteSystem,
    components: &[Component],
    y: &[c64],
) -> Option<usize> {
    let nb = sys.blocks.len();
    let c0 = sys.blocks.first()?.0;
    if nb < 2 || sys.blocks.iter().any(|(c, _)| *c != c0) {
        return None;
    }
    let m = &components[c0].m;
    let r = m.nrows();
    let mut family_energy = vec![0.0f64; nb / 2 + 1];
    for k in 0..nb {
        let mut ck = vec![c64::new(0.0, 0.0); r];
        for (b, (_, range)) in sys.blocks.iter().enumerate() {
            let ph = -2.0 * std::f64::consts::PI * (k * b) as f64 / nb as f64;
            let w = c64::new(ph.cos(), ph.sin());
            for i in 0..r {
                ck[i] += w * y[range.start + i];
            }
        }
        family_energy[k.min(nb - k)] += complex_form(&ck, m.as_ref()).re;
    }
    let mut best = (0usize, -1.0f64);
    for (k, &e) in family_energy.iter().enumerate() {
        if e > best.1 {
            best = (k, e);
        }
    }
    Some(best.0)
}

/// Structural damping of the booms' motion relative to their roots (the hub is rigid).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Damping {
    /// The same ratio on every clamped boom mode: `D = M Psi diag(2 zeta w_i) Psi^T M`.
    ModalRatio(f64),
    /// `D = alpha M + beta K_e` on each boom's relative coordinates [1/s, s].
    Rayleigh {
        /// Mass coefficient [1/s].
        alpha: f64,
        /// Stiffness coefficient [s].
        beta: f64,
    },
}

/// The damping matrix on the satellite's coordinates (zero on the hub's).
pub fn damping_matrix(
    sys: &SatelliteSystem,
    components: &[Component],
    damping: Damping,
) -> Mat<f64> {
    let n = sys.dim();
    let mut d = Mat::<f64>::zeros(n, n);
    let per_component: Vec<Mat<f64>> = components
        .iter()
        .map(|c| component_damping(c, damping))
        .collect();
    for (c, range) in &sys.blocks {
        let dc = &per_component[*c];
        for i in 0..range.len() {
            for j in 0..range.len() {
                d[(range.start + i, range.start + j)] = dc[(i, j)];
            }
        }
    }
    d
}

/// The first-order real part of an undamped oscillating root `lambda = i w` of the free or
/// prescribed satellite under the damping `d` (on all coordinates, zero on the hub's):
/// `d lambda = -lambda y^H D y / (y^H (2 lambda M + G) y)` on the restored vector `y` (which
/// solves the unreduced equations; `G = Omega G_1`), the left vector of an imaginary root of
/// a gyroscopic problem being `conj(y)`. Its error is second order in the damping (measured
/// against the damped roots themselves, `tests/validation_satellite.rs`
/// `the_first_order_damping_ratios_are_the_damped_roots`: at most 3.2e-3 of the damping ratio
/// at 1 % modal and at Rayleigh damping). `None` for a real root, or a vector of another
/// length.
///
/// Why first order and not each damped root: one dense damped solve per mode and spin rate
/// (the nutation's inverse iteration, `damped_nutation`) on all coordinates costs a complex
/// factorization of the state matrix each, 16 booms' 851 coordinates about 1e10 flops per
/// mode; the estimate is three forms per mode, the booms' blocks of `D` only.
pub fn first_order_real_part(
    sys: &SatelliteSystem,
    d: &Mat<f64>,
    spin_rad_s: f64,
    lambda: c64,
    y: &[c64],
) -> Option<f64> {
    let n = sys.dim();
    if y.len() != n || lambda.im <= 0.0 || d.nrows() != n {
        return None;
    }
    // `D` is block diagonal on the booms (each boom's relative motion damped alone).
    let mut ydy = 0.0;
    for (_, range) in &sys.blocks {
        let block = d
            .as_ref()
            .submatrix(range.start, range.start, range.len(), range.len());
        ydy += complex_form(&y[range.clone()], block).re;
    }
    let ymy = complex_form(y, sys.m.as_ref()).re;
    // `y^H G_1 y` of a real skew `G_1` is imaginary.
    let ygy = complex_form(y, sys.g1.as_ref()) * spin_rad_s;
    let denom = lambda * (2.0 * ymy) + ygy;
    (denom.norm() > 0.0).then(|| (-(lambda * ydy) / denom).re)
}

fn component_damping(c: &Component, damping: Damping) -> Mat<f64> {
    let r = c.len();
    match damping {
        Damping::Rayleigh { alpha, beta } => {
            Mat::from_fn(r, r, |i, j| alpha * c.m[(i, j)] + beta * c.ke[(i, j)])
        }
        Damping::ModalRatio(zeta) => {
            let Ok(llt) = c.m.llt(Side::Lower) else {
                return Mat::zeros(r, r);
            };
            let l = llt.L().to_owned();
            let a =
                crate::solver::linalg::congruence::congruence(l.as_ref(), c.ke.as_ref(), Par::Seq);
            let Ok(evd) = symmetric_part(a.as_ref()).self_adjoint_eigen(Side::Lower) else {
                return Mat::zeros(r, r);
            };
            // M Psi = L Q with Psi = L^-T Q: D = L Q diag(2 zeta w) Q^T L^T.
            let mut lq = Mat::<f64>::zeros(r, r);
            matmul(
                lq.as_mut(),
                Accum::Replace,
                l.as_ref(),
                evd.U(),
                1.0,
                Par::Seq,
            );
            let w: Vec<f64> = (0..r)
                .map(|i| 2.0 * zeta * evd.S().column_vector()[i].max(0.0).sqrt())
                .collect();
            Mat::from_fn(r, r, |i, j| {
                (0..r).map(|k| lq[(i, k)] * w[k] * lq[(j, k)]).sum()
            })
        }
    }
}

/// All `2n` roots of `lambda^2 M + lambda C + K` (any `C`), from the companion form
/// `[[0, I], [-M^-1 K, -M^-1 C]]` (dense general eigen-solve).
pub fn general_roots(k: &Mat<f64>, c: &Mat<f64>, m: &Mat<f64>) -> Result<Vec<c64>, EigenError> {
    let n = k.nrows();
    let llt = m
        .llt(Side::Lower)
        .map_err(|_| EigenError::NotPositiveDefinite { shift: 0.0 })?;
    let mk = llt.solve(k.as_ref());
    let mc = llt.solve(c.as_ref());
    let a = Mat::<f64>::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => 0.0,
        (true, false) => f64::from(u8::from(j - n == i)),
        (false, true) => -mk[(i - n, j)],
        (false, false) => -mc[(i - n, j - n)],
    });
    // Balanced first (a diagonal similarity, eigenvalues unchanged): the CubeSat's damped
    // state matrix is badly scaled, and unbalanced it was the first matrix on which faer's
    // multishift QR looped without end (`linalg::general` says why that code is not used).
    let a = balanced(a);
    general::eigenvalues(a.as_ref()).map_err(|_| EigenError::Dense)
}

/// Inverse iterations at most for a damped root (each one complex solve with the factor of
/// `T(sigma)`); from the undamped nutation the CubeSat's damped root converges in 3 to 5.
const INVERSE_ITERATIONS: usize = 60;
/// The damped root is accepted when `|T(lambda) x| <= 1e-11 (|lambda|^2 |M| + |lambda| |C| +
/// |K|) |x|` (Frobenius norms), about a thousand times round-off on these dense problems.
const INVERSE_TOLERANCE: f64 = 1e-11;

/// The root of `lambda^2 M + lambda C + K` nearest `sigma` and its relative residual, by
/// inverse iteration on the companion form `A = [[0, I], [-M^-1 K, -M^-1 C]]` from `x0`:
/// `(A - sigma I)^-1 [a; b] = [x; a + sigma x]` with `x = -T(sigma)^-1 (M b + (C + sigma M) a)`,
/// `T(sigma) = sigma^2 M + sigma C + K` factored once (complex LU). Replaces the general
/// eigen-solve of the whole companion matrix ([`general_roots`], kept as this one's check):
/// faer's multishift QR looped there in `schur_swap` at eight booms (742 coordinates) even
/// balanced, before `linalg::general`; and this costs one factorization of the size of the
/// coupled model and a few solves instead of a QR iteration on twice that size, and always
/// stops. `None` when the iteration does not
/// reach [`INVERSE_TOLERANCE`] (a root as near `sigma` as another: no single nearest root).
/// Returns the root, its relative residual and its vector (unit norm).
pub fn root_nearest(
    k: &Mat<f64>,
    c: &Mat<f64>,
    m: &Mat<f64>,
    sigma: c64,
    x0: &[c64],
) -> Option<(c64, f64, Vec<c64>)> {
    let n = k.nrows();
    if x0.len() != n || n == 0 {
        return None;
    }
    let t = Mat::<c64>::from_fn(n, n, |i, j| {
        sigma * sigma * m[(i, j)] + sigma * c[(i, j)] + k[(i, j)]
    });
    let lu = t.partial_piv_lu();
    let times = |a: &Mat<f64>, v: &[c64]| -> Vec<c64> {
        (0..n)
            .map(|i| (0..n).map(|j| v[j] * a[(i, j)]).sum())
            .collect()
    };
    let frob = |a: &Mat<f64>| a.norm_l2();
    let (nm, nc, nk) = (frob(m), frob(c), frob(k));
    let norm = |v: &[c64]| v.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
    let mut x: Vec<c64> = x0.to_vec();
    let mut y: Vec<c64> = x.iter().map(|v| *v * sigma).collect();
    let mut previous = sigma;
    for _ in 0..INVERSE_ITERATIONS {
        let (mb, ma, ca) = (times(m, &y), times(m, &x), times(c, &x));
        let rhs = Mat::<c64>::from_fn(n, 1, |i, _| mb[i] + ca[i] + ma[i] * sigma);
        let sol = lu.solve(&rhs);
        let x1: Vec<c64> = (0..n).map(|i| -sol[(i, 0)]).collect();
        let y1: Vec<c64> = (0..n).map(|i| x[i] + sigma * x1[i]).collect();
        // The Rayleigh-like quotient of the step: z' = mu z at convergence, mu = 1 / (lambda -
        // sigma).
        let dot =
            |a: &[c64], b: &[c64]| -> c64 { a.iter().zip(b).map(|(p, q)| p.conj() * q).sum() };
        let mu = (dot(&x, &x1) + dot(&y, &y1)) / (dot(&x, &x) + dot(&y, &y));
        if mu.norm() == 0.0 || !mu.re.is_finite() || !mu.im.is_finite() {
            return None;
        }
        let lambda = sigma + c64::new(1.0, 0.0) / mu;
        let s = 1.0 / (norm(&x1).powi(2) + norm(&y1).powi(2)).sqrt();
        x = x1.iter().map(|v| *v * s).collect();
        y = y1.iter().map(|v| *v * s).collect();
        let (mx, cx, kx) = (times(m, &x), times(c, &x), times(k, &x));
        let r: Vec<c64> = (0..n)
            .map(|i| lambda * lambda * mx[i] + lambda * cx[i] + kx[i])
            .collect();
        let scale = (lambda.norm_sqr() * nm + lambda.norm() * nc + nk) * norm(&x);
        let residual = norm(&r) / scale;
        // The residual is scaled by the stiffest part of `K`; `lambda` is also required to
        // have settled, so that a small real part (1e-5 of `|lambda|` on the CubeSat) is
        // resolved to the digits the iteration can give.
        let settled = (lambda - previous).norm() <= 1e-14 * lambda.norm();
        previous = lambda;
        if residual <= INVERSE_TOLERANCE && settled {
            let nx = norm(&x);
            return Some((lambda, residual, x.iter().map(|v| *v / nx).collect()));
        }
    }
    None
}

/// `D^-1 A D` with `D` diagonal powers of two making each row and column of comparable norm
/// (Parlett and Reinsch's balancing, as LAPACK's `gebal` without permutations).
fn balanced(mut a: Mat<f64>) -> Mat<f64> {
    let n = a.nrows();
    let mut converged = false;
    while !converged {
        converged = true;
        for i in 0..n {
            let (mut c, mut r) = (0.0, 0.0);
            for j in 0..n {
                if j != i {
                    c += a[(j, i)].abs();
                    r += a[(i, j)].abs();
                }
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let (mut f, s) = (1.0, c + r);
            let (mut cc, mut rr) = (c, r);
            while cc < rr / 2.0 {
                cc *= 2.0;
                rr /= 2.0;
                f *= 2.0;
            }
            while cc >= rr * 2.0 {
                cc /= 2.0;
                rr *= 2.0;
                f /= 2.0;
            }
            if cc + rr < 0.95 * s {
                converged = false;
                for j in 0..n {
                    a[(i, j)] /= f;
                    a[(j, i)] *= f;
                }
            }
        }
    }
    a
}

/// The spin-stability verdicts at one spin rate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stability {
    /// The undamped gyroscopic problem has a root with `Re(lambda) >` its tolerance
    /// (divergence or flutter of any root, the nutation of an intermediate-axis spin included).
    pub undamped_unstable: bool,
    /// The nutation root of the damped problem [rad/s], if there is damping and a nutation.
    pub damped_nutation: Option<c64>,
    /// The energy-sink estimate: the first-order change of the nutation root by the damping,
    /// `d lambda = -lambda y^H D y / (y^H (2 lambda M + G) y)` [rad/s].
    pub energy_sink_real_part: Option<f64>,
}

/// The undamped verdict and, with damping, the nutation root of the damped problem (the one
/// nearest the undamped nutation) and its energy-sink estimate.
///
/// The estimate is the first-order perturbation of a simple root of `Q(lambda) = lambda^2 M +
/// lambda G + K` by `lambda D`: `d lambda = -lambda z^T D y / (z^T (2 lambda M + G) y)` with
/// `z` the left vector, `Q(lambda)^T z = 0`. For an imaginary root of a gyroscopic system
/// `z = conj(y)` (the forms are `y^H A y`); for a real root (the nutation of an
/// intermediate-axis spin) `z` is the right vector of the transposed problem
/// `lambda^2 M - lambda G + K` at the same root: taking `y^H` there, as before, gave the
/// estimate the wrong sign.
pub fn stability(
    sys: &SatelliteSystem,
    modes: &SatelliteModes,
    rigid: &RigidRoots,
    damping: Option<&Mat<f64>>,
) -> Result<Stability, SatelliteError> {
    let undamped_unstable = modes.modes.iter().any(|m| m.lambda.re > modes.tolerance);
    let (Some(d), Some(nut)) = (damping, rigid.nutation) else {
        return Ok(Stability {
            undamped_unstable,
            damped_nutation: None,
            energy_sink_real_part: None,
        });
    };
    if let Some(c) = &sys.cyclic {
        if let Some(s) = c.stability(sys, modes, rigid, damping)? {
            return Ok(s);
        }
    }
    let undamped = &modes.modes[nut];
    let routh = sys.reduced_at(modes.spin_rad_s, Some(d))?;
    // On the reduced coordinates (the spin angle is not damped).
    let kept: Vec<usize> = (0..sys.dim())
        .filter(|i| !sys.cyclic(modes.spin_rad_s).contains(i))
        .collect();
    let y: Vec<c64> = kept.iter().map(|&i| undamped.vector[i]).collect();
    let plain = sys.reduced_at(modes.spin_rad_s, None)?;
    let (damped, estimate) = damped_nutation(&routh, &plain, undamped.lambda, &y, modes.tolerance);
    Ok(Stability {
        undamped_unstable,
        damped_nutation: damped,
        energy_sink_real_part: estimate,
    })
}

/// The damped root nearest the undamped nutation `target` (vector `y` on the reduced
/// coordinates) of the problem `with` (damping in its `g`), and the first-order estimate of
/// its real part from the undamped problem `plain` (see [`stability`]); `tolerance` on
/// `Im(lambda)` tells a real root. The dense path and each cyclic family use it alike.
pub(super) fn damped_nutation(
    with: &Routh,
    plain: &Routh,
    target: c64,
    y: &[c64],
    tolerance: f64,
) -> (Option<c64>, Option<f64>) {
    // The damped root nearest the undamped nutation, from its vector.
    let damped = root_nearest(&with.k, &with.g, &with.m, target, y).map(|(l, _, _)| l);
    let dm = Mat::from_fn(y.len(), y.len(), |i, j| with.g[(i, j)] - plain.g[(i, j)]);
    let real_root = target.im.abs() <= tolerance;
    let z: Option<Vec<c64>> = if real_root {
        let minus_g = Mat::from_fn(y.len(), y.len(), |i, j| -plain.g[(i, j)]);
        root_nearest(&plain.k, &minus_g, &plain.m, target, y).map(|(_, _, z)| z)
    } else {
        Some(y.iter().map(|v| v.conj()).collect())
    };
    let estimate = z.and_then(|z| {
        let form = |a: &Mat<f64>| -> c64 {
            let mut s = c64::new(0.0, 0.0);
            for (i, zi) in z.iter().enumerate() {
                for (j, yj) in y.iter().enumerate() {
                    s += *zi * *yj * a[(i, j)];
                }
            }
            s
        };
        let l = target;
        let denom = l * 2.0 * form(&plain.m) + form(&plain.g);
        (denom.norm() > 0.0).then(|| (-(l * form(&dm)) / denom).re)
    });
    (damped, estimate)
}

#[cfg(test)]
mod tests;

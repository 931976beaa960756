//! An independent reduced model of the paper's boom with a heavy tip box (docs/validation.md,
//! "Near-cancellation study"): a Vlasov thin-walled beam, torsion about the shear centre
//! coupled with bending along the spin axis (`n = e_x`) through the shear-centre offset;
//! `GJ`, `E Gamma` warping, the Wagner term `T(y) I_p,s / A` with the tension of the boom and
//! the tip pull, the boom's own torsional terms per length `rho Omega^2 (<z^2> - <x^2>)`
//! (softening and the self-balanced section stress, docs/theory.md 4.4), the tip body's
//! mass, rotary inertia and centrifugal terms (docs/theory.md 5.4-5.5), no base radius, no
//! Coriolis. Hermite cubic elements; clamped root, warping restrained at the rigid tip.
//! Used by `examples/near_cancellation.rs` and `tests/validation_near_cancellation.rs`.

#![allow(dead_code)]

use nalgebra::{DMatrix, SymmetricEigen};
use std::f64::consts::PI;

// The paper's boom (docs/theory.md section 1).
/// `(K_e, K_2, the tip body's part of K_2, M, the kept DOFs)`.
type Matrices = (
    DMatrix<f64>,
    DMatrix<f64>,
    DMatrix<f64>,
    DMatrix<f64>,
    Vec<usize>,
);
/// The first torsion frequency [Hz] per spin, and its `(tip body, boom)` sensitivities.
pub type Frequencies = (Vec<Option<f64>>, Vec<Option<(f64, f64)>>);

pub const L: f64 = 1.2;
pub const R: f64 = 13.3e-3;
pub const HALF_ANGLE: f64 = 0.925;
pub const H: f64 = 0.1e-3;
pub const E: f64 = 200e9;
pub const NU: f64 = 0.3;
pub const RHO: f64 = 7850.0;

/// Thin-wall constants of the arc about its centroid and shear centre.
pub struct Arc {
    pub area: f64,
    /// `int x^2 dA` (x along the spin axis) and `int z^2 dA` about the centroid.
    pub ixx: f64,
    pub izz: f64,
    /// Shear centre's distance from the centroid along z (away from the centre of curvature).
    pub z_s: f64,
    /// Polar moment about the shear centre.
    pub ip_s: f64,
    /// Warping constant about the shear centre, St Venant constant.
    pub gamma: f64,
    pub j: f64,
}

pub fn arc() -> Arc {
    let a = HALF_ANGLE;
    let (s, c) = (a.sin(), a.cos());
    let area = 2.0 * a * R * H;
    let z_c = R * s / a;
    let e = 2.0 * R * (s - a * c) / (a - s * c);
    // Midline integrals by a fine midpoint rule (thin wall: dA = h r dphi).
    let n = 20000;
    let (mut ixx, mut izz, mut gamma) = (0.0, 0.0, 0.0);
    for i in 0..n {
        let phi = -a + (i as f64 + 0.5) * 2.0 * a / n as f64;
        let da = H * R * 2.0 * a / n as f64;
        let (x, z) = (R * phi.sin(), R * phi.cos() - z_c);
        ixx += x * x * da;
        izz += z * z * da;
        // Sectorial coordinate about the shear centre, zero at the symmetry line.
        let omega = R * (e * phi.sin() - R * phi);
        gamma += omega * omega * da;
    }
    let z_s = e - z_c;
    Arc {
        area,
        ixx,
        izz,
        z_s,
        ip_s: ixx + izz + area * z_s * z_s,
        gamma,
        j: 2.0 * a * R * H * H * H / 3.0,
    }
}

/// The reduced model's matrices on the kept DOFs: `(K_e, K_2, the tip body's part of K_2, M,
/// the kept DOFs)`.
fn assemble(box_m: [f64; 3], mass_ratio: f64, elements: usize) -> Matrices {
    let s = arc();
    let g = E / (2.0 * (1.0 + NU));
    let mpl = RHO * s.area;
    let m_t = mass_ratio * mpl * L;
    let [ly, lx, lz] = box_m;
    let d = 0.5 * ly;
    let nodes = elements + 1;
    let n = 4 * nodes;
    // Node DOFs: U (x displacement of the shear centre), U', theta, theta'.
    let mut ke = DMatrix::<f64>::zeros(n, n);
    let mut k2 = DMatrix::<f64>::zeros(n, n);
    let mut kb = DMatrix::<f64>::zeros(n, n);
    let mut mm = DMatrix::<f64>::zeros(n, n);
    let gauss = [
        (-0.906_179_845_938_664, 0.236_926_885_056_189),
        (-0.538_469_310_105_683, 0.478_628_670_499_366),
        (0.0, 0.568_888_888_888_889),
        (0.538_469_310_105_683, 0.478_628_670_499_366),
        (0.906_179_845_938_664, 0.236_926_885_056_189),
    ];
    let tip_pull = m_t * (L + d);
    let tension = |y: f64| mpl * 0.5 * (L * L - y * y) + tip_pull;
    // Boom's own torsional terms per Omega^2 and length: softening of the in-plane motion
    // -rho int x^2, the self-balanced section stress +rho int z^2 (docs/theory.md 4.4).
    let k_theta = RHO * (s.izz - s.ixx);
    let le = L / elements as f64;
    for e in 0..elements {
        let y0 = e as f64 * le;
        for (xi, w) in gauss {
            let t = 0.5 * (xi + 1.0);
            let y = y0 + t * le;
            let wl = 0.5 * w * le;
            let nv = [
                1.0 - 3.0 * t * t + 2.0 * t * t * t,
                le * (t - 2.0 * t * t + t * t * t),
                3.0 * t * t - 2.0 * t * t * t,
                le * (-t * t + t * t * t),
            ];
            let n1 = [
                (-6.0 * t + 6.0 * t * t) / le,
                1.0 - 4.0 * t + 3.0 * t * t,
                (6.0 * t - 6.0 * t * t) / le,
                -2.0 * t + 3.0 * t * t,
            ];
            let n2 = [
                (-6.0 + 12.0 * t) / (le * le),
                (-4.0 + 6.0 * t) / le,
                (6.0 - 12.0 * t) / (le * le),
                (-2.0 + 6.0 * t) / le,
            ];
            let u = |i: usize| 4 * e + [0, 1, 4, 5][i];
            let th = |i: usize| 4 * e + [2, 3, 6, 7][i];
            let tn = tension(y);
            for i in 0..4 {
                for j in 0..4 {
                    ke[(u(i), u(j))] += wl * E * s.ixx * n2[i] * n2[j];
                    ke[(th(i), th(j))] +=
                        wl * (g * s.j * n1[i] * n1[j] + E * s.gamma * n2[i] * n2[j]);
                    k2[(u(i), u(j))] += wl * tn * n1[i] * n1[j];
                    // Wagner coupling: u_x' = U' + theta' (z - z_s), z_c = 0.
                    k2[(u(i), th(j))] -= wl * tn * s.z_s * n1[i] * n1[j];
                    k2[(th(j), u(i))] -= wl * tn * s.z_s * n1[i] * n1[j];
                    k2[(th(i), th(j))] +=
                        wl * (tn * s.ip_s / s.area * n1[i] * n1[j] + k_theta * nv[i] * nv[j]);
                    mm[(u(i), u(j))] += wl * mpl * nv[i] * nv[j];
                    mm[(u(i), th(j))] -= wl * mpl * s.z_s * nv[i] * nv[j];
                    mm[(th(j), u(i))] -= wl * mpl * s.z_s * nv[i] * nv[j];
                    mm[(th(i), th(j))] += wl * RHO * s.ip_s * nv[i] * nv[j];
                }
            }
        }
    }
    // The tip body: its centre at d beyond the tip on the boom axis (z = 0, so -z_s from the
    // shear centre); rotations U' about z (v_z = -U') and theta about y.
    let tip = 4 * (nodes - 1);
    let gvec = [(tip, 1.0), (tip + 1, d), (tip + 2, -s.z_s)];
    for (a, ga) in gvec {
        for (b, gb) in gvec {
            mm[(a, b)] += m_t * ga * gb;
        }
    }
    mm[(tip + 1, tip + 1)] += m_t * (ly * ly + lx * lx) / 12.0;
    mm[(tip + 2, tip + 2)] += m_t * (lx * lx + lz * lz) / 12.0;
    // docs/theory.md 5.4-5.5 with n = e_x: about z m d (L + d) + S_yy - S_xx, about y
    // m (h^2 - w^2) / 12.
    kb[(tip + 1, tip + 1)] += m_t * d * L + m_t * (ly * ly / 12.0 + d * d) - m_t * lx * lx / 12.0;
    kb[(tip + 2, tip + 2)] += m_t * (lz * lz - lx * lx) / 12.0;
    let k2 = k2 + &kb;
    // Clamped root (U, U', theta, theta'), the rigid end section restrains warping (theta').
    let keep: Vec<usize> = (4..n).filter(|&i| i != tip + 3).collect();
    let sub =
        |a: &DMatrix<f64>| DMatrix::from_fn(keep.len(), keep.len(), |i, j| a[(keep[i], keep[j])]);
    (sub(&ke), sub(&k2), sub(&kb), sub(&mm), keep)
}

/// The lowest spin rate below `max_rad_s` where the reduced model's `K(Omega)` becomes
/// singular (bisection to 1e-9 rad/s), if any.
pub fn divergence_speed(
    box_m: [f64; 3],
    mass_ratio: f64,
    elements: usize,
    max_rad_s: f64,
) -> Option<f64> {
    let (ke, k2, _, _, _) = assemble(box_m, mass_ratio, elements);
    let definite = |om: f64| (&ke + &k2 * (om * om)).cholesky().is_some();
    if definite(max_rad_s) {
        return None;
    }
    let (mut lo, mut hi) = (0.0, max_rad_s);
    while hi - lo > 1e-9 {
        let mid = 0.5 * (lo + hi);
        if definite(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

/// The first torsion frequency [Hz] at each spin (None when it diverged) of a box with edges
/// `[y, x, z]` [m] of `mass_ratio` times the boom's mass, flush on the boom axis, with its
/// `d ln f / d ln s` for the tip body's centrifugal terms and for the boom's (tension, Wagner,
/// softening and section stress).
pub fn vlasov(
    box_m: [f64; 3],
    mass_ratio: f64,
    spins_rad_s: &[f64],
    elements: usize,
) -> Frequencies {
    let (ke, k2, kb, mm, keep) = assemble(box_m, mass_ratio, elements);
    let chol = mm.clone().cholesky().expect("mass is positive definite");
    let linv = chol.l().try_inverse().expect("invertible");
    let mut freqs = Vec::new();
    let mut sens = Vec::new();
    for &om in spins_rad_s {
        let k = &ke + &k2 * (om * om);
        let c = &linv * &k * linv.transpose();
        let eig = SymmetricEigen::new(c);
        let mut order: Vec<usize> = (0..eig.eigenvalues.len()).collect();
        order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
        // The lowest mode whose kinetic energy is mostly twist (theta DOFs' diagonal block).
        let mut found = None;
        for &k_ in order.iter().take(6) {
            let phi = linv.transpose() * eig.eigenvectors.column(k_);
            let total = (phi.transpose() * &mm * &phi)[0];
            let twist: f64 = (0..keep.len())
                .filter(|&i| keep[i] % 4 >= 2)
                .map(|i| {
                    (0..keep.len())
                        .filter(|&j| keep[j] % 4 >= 2)
                        .map(|j| phi[i] * mm[(i, j)] * phi[j])
                        .sum::<f64>()
                })
                .sum();
            if twist > 0.5 * total {
                found = Some((eig.eigenvalues[k_], phi));
                break;
            }
        }
        match found {
            Some((w2, phi)) if w2 > 0.0 => {
                freqs.push(Some(w2.sqrt() / (2.0 * PI)));
                let kb_form = (phi.transpose() * &kb * &phi)[0];
                let k_form = (phi.transpose() * &k * &phi)[0];
                let k2_form = (phi.transpose() * &k2 * &phi)[0];
                let half = 0.5 * om * om / k_form;
                sens.push(Some((half * kb_form, half * (k2_form - kb_form))));
            }
            _ => {
                freqs.push(None);
                sens.push(None);
            }
        }
    }
    (freqs, sens)
}

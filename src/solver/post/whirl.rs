//! The whirl of a clamped boom's mode: how its motion splits, seen from the inertial frame,
//! into a part along the spin axis and the forward and backward circular parts in the plane
//! normal to it (docs/theory.md section 7.9).
//!
//! A mode `q = phi e^{i w t}` of the boom spinning at `Omega` about `n` moves the material
//! point by `u(t) = Re(phi e^{i w t})`. With `e1 = e_y` (the boom's axis; `e_x` for an axial
//! boom, [`plane_axes`]) and `e2 = n x e1`, the motion in the plane normal to `n`, written `z = u.e1 + j u.e2`, is
//! `a e^{j w t} + b e^{-j w t}` in the rotating frame: a forward circle (the spin's sense) of
//! amplitude `a` and a backward one of amplitude `b`. Seen from the inertial frame the plane
//! turns by `Omega t`: the forward part moves at `w + Omega`, the backward at `|w - Omega|`,
//! and the motion along `n` keeps `w`. So a clamped boom's mode has no single inertial
//! frequency unless one part dominates: a lag mode (planar, `|a| = |b|`) is seen at both
//! `f + Omega/2pi` and `|f - Omega/2pi|`.
//!
//! Shares of the boom's time-averaged `<rho |u|^2>`, with `phi = phi_r + i phi_i`:
//!
//! ```text
//! E     = <rho (|phi_r|^2 + |phi_i|^2)>,     E_n = <rho ((n.phi_r)^2 + (n.phi_i)^2)>,
//! E_p   = E - E_n,                           D   = <rho ((phi_r.e2)(phi_i.e1) - (phi_r.e1)(phi_i.e2))>,
//! forward = (E_p + 2 D) / 2E,   backward = (E_p - 2 D) / 2E,   along_axis = E_n / E.
//! ```
//!
//! Each is a quadratic form of the section fields, so in a reduced basis `V` each is
//! `y^H Q y` (`D` with an antisymmetric `Q`), precomputed once per basis from the stations
//! the classifier samples. The boom's material only: a tip body moves with the end section.

use super::classify::{RigidFields, Stations};
use super::reduced_classifier::real_imaginary_columns;
use faer::linalg::matmul::matmul;
use faer::{c64, Accum, Mat, Par};
use nalgebra::Vector3;

/// How a mode's motion splits in the inertial frame (shares add up to 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WhirlShares {
    /// In the plane normal to the spin axis, circling with the spin: seen at `f + Omega/2pi`.
    pub forward: f64,
    /// In that plane, circling against the spin: seen at `|f - Omega/2pi|`.
    pub backward: f64,
    /// Along the spin axis: seen at `f`.
    pub along_axis: f64,
}

/// The three forms of [`WhirlShares`] in the coordinates of a reduced basis.
pub struct ReducedWhirl {
    r: usize,
    /// `<rho (n.u)(n.v)>`, symmetric.
    along_axis: Mat<f64>,
    /// `<rho (P u).(P v)>`, symmetric (`P = I - n n^T`).
    in_plane: Mat<f64>,
    /// `<rho ((u.e2)(v.e1) - (u.e1)(v.e2))>`, antisymmetric.
    cross: Mat<f64>,
}

impl ReducedWhirl {
    /// The forms of the basis vectors sampled at `basis_stations` (all with the same
    /// weights), for the spin axis `axis` (normalized here): normal to the boom's `e_y` or
    /// along it ([`plane_axes`]).
    pub fn new(rigid: &RigidFields, basis_stations: &[Stations], axis: Vector3<f64>) -> Self {
        let r = basis_stations.len();
        let m = rigid.m;
        let n = axis.normalize();
        let (e1, e2) = plane_axes(&n);
        let mut along_axis = Mat::<f64>::zeros(r, r);
        let mut in_plane = Mat::<f64>::zeros(r, r);
        let mut cross = Mat::<f64>::zeros(r, r);
        let n_st = basis_stations.first().map_or(0, |s| s.weights.len());
        // A station's three projections of the `r` vectors, `u[(tau, k r + j)]` (k: along
        // n, along e1, along e2), and their product with the section mass.
        let mut u = Mat::<f64>::zeros(m, 3 * r);
        let mut mu = Mat::<f64>::zeros(m, 3 * r);
        for s in 0..n_st {
            let w = basis_stations[0].weights[s];
            for (j, b) in basis_stations.iter().enumerate() {
                let c = &b.coefficients[s];
                for tau in 0..m {
                    let v = Vector3::new(c[tau * 3], c[tau * 3 + 1], c[tau * 3 + 2]);
                    u[(tau, j)] = n.dot(&v);
                    u[(tau, r + j)] = e1.dot(&v);
                    u[(tau, 2 * r + j)] = e2.dot(&v);
                }
            }
            matmul(
                mu.as_mut(),
                Accum::Replace,
                rigid.section_mass.as_ref(),
                u.as_ref(),
                1.0,
                Par::Seq,
            );
            let part = |k: usize| u.as_ref().subcols(k * r, r);
            let mpart = |k: usize| mu.as_ref().subcols(k * r, r);
            let add = |target: &mut Mat<f64>, a: usize, b: usize, scale: f64| {
                matmul(
                    target.as_mut(),
                    Accum::Add,
                    part(a).transpose(),
                    mpart(b),
                    scale * w,
                    Par::Seq,
                );
            };
            add(&mut along_axis, 0, 0, 1.0);
            add(&mut in_plane, 1, 1, 1.0);
            add(&mut in_plane, 2, 2, 1.0);
            add(&mut cross, 2, 1, 1.0);
            add(&mut cross, 1, 2, -1.0);
        }
        ReducedWhirl {
            r,
            along_axis,
            in_plane,
            cross,
        }
    }

    /// The shares of the mode `V y` of frequency `Im(lambda) >= 0`; `None` when `y` is not of
    /// the basis' size or the boom does not move (a mode of the tip body alone).
    #[cfg(test)]
    pub fn shares(&self, y: &[c64]) -> Option<WhirlShares> {
        self.shares_of_all(&[y]).pop().flatten()
    }

    /// [`ReducedWhirl::shares`] of every vector at once: each form applied to all of them in
    /// one dense product (a matrix-vector loop per mode and form would cost as much as the
    /// classification's did before it was batched, `reduced_classifier.rs`).
    pub fn shares_of_all(&self, ys: &[&[c64]]) -> Vec<Option<WhirlShares>> {
        let (r, m) = (self.r, ys.len());
        if m == 0 || ys.iter().any(|y| y.len() != r) {
            return vec![None; m];
        }
        let y = real_imaginary_columns(r, ys);
        let mut qy = Mat::<f64>::zeros(r, 2 * m);
        let mut apply = |q: &Mat<f64>| -> Vec<(f64, f64)> {
            matmul(
                qy.as_mut(),
                Accum::Replace,
                q.as_ref(),
                y.as_ref(),
                1.0,
                Par::Seq,
            );
            // Per mode: y_r^T Q y_r + y_i^T Q y_i, and y_r^T Q y_i.
            (0..m)
                .map(|k| {
                    let (mut energy, mut cross) = (0.0, 0.0);
                    for i in 0..r {
                        energy += y[(i, k)] * qy[(i, k)] + y[(i, m + k)] * qy[(i, m + k)];
                        cross += y[(i, k)] * qy[(i, m + k)];
                    }
                    (energy, cross)
                })
                .collect()
        };
        let along = apply(&self.along_axis);
        let plane = apply(&self.in_plane);
        let cross = apply(&self.cross);
        (0..m)
            .map(|k| split(along[k].0.max(0.0), plane[k].0.max(0.0), cross[k].1))
            .collect()
    }
}

/// The axes `(e1, e2)` of the plane normal to the unit spin axis `n`, `e2 = n x e1` (the
/// spin's sense from `e1` to `e2`): `e1 = e_y`, the boom, for a radial boom; for an axial one
/// (`n = +-e_y`, the boom's axis has no part in the plane) `e1 = e_x`, the section's `x`.
/// Any `e1` in the plane gives the same shares (a turn of the plane leaves `|a|`, `|b|`).
pub(crate) fn plane_axes(n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let in_plane = |v: Vector3<f64>| v - n * n.dot(&v);
    let boom = in_plane(Vector3::y());
    let e1 = if boom.norm() >= 0.5 {
        boom.normalize()
    } else {
        in_plane(Vector3::x()).normalize()
    };
    (e1, n.cross(&e1))
}

/// [`WhirlShares`] from the energies along the axis and in the plane and the cross term `D`.
fn split(e_n: f64, e_p: f64, d: f64) -> Option<WhirlShares> {
    let e = e_n + e_p;
    if e.is_nan() || e <= 0.0 || !d.is_finite() {
        return None;
    }
    // |2 D| <= E_p by Cauchy-Schwarz; round-off may push it just past.
    let d2 = (2.0 * d).clamp(-e_p, e_p);
    Some(WhirlShares {
        forward: (e_p + d2) / (2.0 * e),
        backward: (e_p - d2) / (2.0 * e),
        along_axis: e_n / e,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Mat;

    /// One material point (a section of one coefficient and unit mass) in the rotating
    /// frame, the basis its motion along `e_y` and along `n x e_y`.
    fn point_forms(axis: Vector3<f64>) -> ReducedWhirl {
        let rigid = RigidFields {
            m: 1,
            fields: Vec::new(),
            section_mass: Mat::from_fn(1, 1, |_, _| 1.0),
        };
        let (e1, e2) = plane_axes(&axis.normalize());
        let station = |v: Vector3<f64>| Stations {
            weights: vec![1.0],
            coefficients: vec![vec![v.x, v.y, v.z]],
        };
        ReducedWhirl::new(&rigid, &[station(e1), station(e2)], axis)
    }

    #[test]
    fn an_isotropic_oscillator_in_the_rotating_frame_whirls_forward_at_the_lower_root() {
        // u'' + 2 Omega n x u' + (w0^2 - Omega^2) u = 0 in the plane normal to n (the
        // solver's convention: Coriolis `2 Omega n x u'`, softening `-Omega^2 P u`, modes
        // `phi e^{lambda t}` with Im(lambda) >= 0). Its roots are `w0 - Omega` (forward: seen
        // at w0 from the inertial frame) and `w0 + Omega` (backward: seen at w0 too).
        // Two radial booms' axes and an axial boom's (along the boom, either sense).
        for axis in [
            Vector3::x(),
            Vector3::new(0.6, 0.0, 0.8),
            Vector3::y(),
            -Vector3::y(),
        ] {
            let forms = point_forms(axis);
            let (w0, spin) = (5.0, 2.0);
            for (w, forward) in [(w0 - spin, true), (w0 + spin, false)] {
                // (-w^2 + i w 2 Omega J + (w0^2 - Omega^2)) phi = 0 with J = [[0,-1],[1,0]]
                // in (e1, e2): phi = (1, -i) solves it at w0 - Omega, (1, i) at w0 + Omega.
                let phi = if forward {
                    [c64::new(1.0, 0.0), c64::new(0.0, -1.0)]
                } else {
                    [c64::new(1.0, 0.0), c64::new(0.0, 1.0)]
                };
                let j = [[0.0, -1.0], [1.0, 0.0]];
                for row in 0..2 {
                    let mut r = c64::new(w0 * w0 - spin * spin - w * w, 0.0) * phi[row];
                    for (col, p) in phi.iter().enumerate() {
                        r += c64::new(0.0, w * 2.0 * spin * j[row][col]) * *p;
                    }
                    assert!(r.norm() < 1e-12, "phi is not the mode at {w}: {r}");
                }
                let s = forms.shares(&phi).expect("shares");
                let (want_f, want_b) = if forward { (1.0, 0.0) } else { (0.0, 1.0) };
                assert!((s.forward - want_f).abs() < 1e-12, "{s:?}");
                assert!((s.backward - want_b).abs() < 1e-12, "{s:?}");
                assert!(s.along_axis.abs() < 1e-12, "{s:?}");
            }
        }
    }

    #[test]
    fn planar_motion_is_half_forward_half_backward_and_motion_along_the_axis_is_neither() {
        let forms = point_forms(Vector3::x());
        // Lag: along e2 only, real.
        let s = forms
            .shares(&[c64::new(0.0, 0.0), c64::new(0.3, 0.0)])
            .expect("shares");
        assert!((s.forward - 0.5).abs() < 1e-12 && (s.backward - 0.5).abs() < 1e-12);
        // An elliptic forward motion: 1 along e1, 0.5 along e2 a quarter period behind.
        let s = forms
            .shares(&[c64::new(1.0, 0.0), c64::new(0.0, -0.5)])
            .expect("shares");
        // |a|^2 = ((1 + 0.5)/2)^2, |b|^2 = ((1 - 0.5)/2)^2: forward 0.9, backward 0.1.
        assert!((s.forward - 0.9).abs() < 1e-12, "{s:?}");
        assert!((s.backward - 0.1).abs() < 1e-12, "{s:?}");
        assert!(split(0.0, 0.0, 0.0).is_none());
        let s = split(3.0, 1.0, 0.25).expect("split");
        assert!((s.along_axis - 0.75).abs() < 1e-15 && (s.forward - 0.1875).abs() < 1e-15);
    }
}

//! The energy shares of a coupled mode: its rigid content, elastic over kinetic energy, and
//! the hub's parts of the kinetic energy (the hub body's, and the tilt's and spin angle's
//! blocks).

use super::SatelliteSystem;
use crate::solver::linalg::congruence::complex_form;
use crate::solver::satellite::cyclic::rigid_share_of;
use crate::solver::satellite::hub::MassProperties;
use faer::{c64, Mat};

impl SatelliteSystem {
    /// The rigid content of a mode (see [`SatelliteMode::rigid_share`](super::SatelliteMode::rigid_share)): the share of its
    /// `M`-norm that lies along the rigid satellite's tilts. Why this and not the hub's own
    /// energy: a boom mode of a free satellite carries no angular momentum at rest (it is
    /// `M`-orthogonal to the rigid rotations), so its projection is zero there and small at
    /// low spin, whatever the hub's share of its energy (a light hub turns a lot in the booms'
    /// torsion); a rigid root is nearly all projection (its booms deform quasi-statically).
    /// Unlike the elastic share it does not depend on how slow the root is (the
    /// minor-axis nutation at 0.1 Hz, docs/satellite.md section 5). Zero for a prescribed spin.
    pub fn rigid_share(&self, y: &[c64]) -> f64 {
        if self.hub_dofs == 0 || y.len() != self.dim() {
            return 0.0;
        }
        rigid_share_of(self.m.as_ref(), y)
    }

    /// `y^H K_e y / (|lambda|^2 y^H M y)` (see [`SatelliteMode::elastic_share`](super::SatelliteMode::elastic_share)).
    pub fn elastic_share(&self, lambda: c64, y: &[c64]) -> f64 {
        let quad = |a: &Mat<f64>| complex_form(y, a.as_ref()).re;
        let kinetic = lambda.norm_sqr() * quad(&self.m);
        if kinetic > 0.0 {
            quad(&self.ke) / kinetic
        } else {
            f64::INFINITY
        }
    }

    /// Kinetic-energy shares of the hub body itself (`hub` about the satellite frame's
    /// origin): `(whole, tilt, spin)`, each `x^H M_hub x / y^H M y` with the hub's motion
    /// `x = [a; v]` (`a` the translation the held centre of mass gives it, `v = Q theta`), the
    /// tilt with `theta_3 = 0`, the spin with `theta_1 = theta_2 = 0`. The whole is a part's
    /// kinetic energy over the total, in `[0, 1]`; [`SatelliteSystem::hub_shares`] is not (its
    /// block `M_hh` is the whole satellite carried rigidly, which the booms' relative motion
    /// can cancel: 2.7 on the CubeSat's collective in-plane mode). Zero for a prescribed spin.
    pub fn hub_body_shares(&self, hub: &MassProperties, y: &[c64]) -> (f64, f64, f64) {
        if self.hub_dofs == 0 || y.len() != self.dim() {
            return (0.0, 0.0, 0.0);
        }
        let m6 = hub.shifted(&-self.layout.centre_m).body().mass_matrix();
        let total = complex_form(y, self.m.as_ref()).re;
        if total <= 0.0 {
            return (0.0, 0.0, 0.0);
        }
        let q = self.layout.principal;
        let energy = |theta: [c64; 3], with_translation: bool| -> f64 {
            let mut x = [c64::new(0.0, 0.0); 6];
            if with_translation {
                for (i, xi) in x.iter_mut().take(3).enumerate() {
                    for (j, yj) in y.iter().enumerate() {
                        *xi += *yj * self.translation[(i, j)];
                    }
                }
            }
            for i in 0..3 {
                for (j, t) in theta.iter().enumerate() {
                    x[3 + i] += *t * q[(i, j)];
                }
            }
            let mut s = c64::new(0.0, 0.0);
            for i in 0..6 {
                for j in 0..6 {
                    s += x[i].conj() * x[j] * m6[(i, j)];
                }
            }
            s.re / total
        };
        let zero = c64::new(0.0, 0.0);
        (
            energy([y[0], y[1], y[2]], true),
            energy([y[0], y[1], zero], false),
            energy([zero, zero, y[2]], false),
        )
    }

    /// Kinetic-energy shares `(y_h^H M_hh y_h) / (y^H M y)` of the tilt and the spin angle.
    pub fn hub_shares(&self, y: &[c64]) -> (f64, f64) {
        if self.hub_dofs == 0 {
            return (0.0, 0.0);
        }
        let quad = |rows: std::ops::Range<usize>| -> f64 {
            let a = self
                .m
                .as_ref()
                .submatrix(rows.start, rows.start, rows.len(), rows.len());
            complex_form(&y[rows], a).re
        };
        let total = quad(0..self.dim());
        if total <= 0.0 {
            return (0.0, 0.0);
        }
        (quad(0..2) / total, quad(2..3) / total)
    }
}

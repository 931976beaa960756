//! What each boom's root carries in a coupled mode of the satellite (docs/satellite.md section
//! 5, "Root reactions"): the force and moment the hub applies to the boom, per boom, the free satellite's
//! counterpart of the clamped boom's `post::root_reaction`.
//!
//! The hub's six equations (translation of, and rotation about, the centre of mass) are the
//! rigid satellite's matrices on `x = [a; v]` plus every boom's root coupling on its own
//! coordinates. Split by part, with `Q(lambda) = lambda^2 M + lambda Omega G_1 + Omega^2 K_2`:
//!
//! ```text
//! Q_hub(lambda) x + sum_b F_b = 0,
//! F_b = Q_b(lambda) x + phi_b^T (lambda^2 C_M^T - lambda Omega C_G^T + Omega^2 C_K^T) eta_b,
//! ```
//!
//! `Q_hub`, `Q_b` the rigid matrices of the hub's and boom `b`'s own mass properties about the
//! centre of mass (the rigid satellite's are their sum: every block of `RigidMatrices` is
//! linear in the mass properties), `phi_b` the boom's root map and `eta_b` its component
//! coordinates. `F_b` is the generalized force boom `b` needs from the hub on `[a; v]`; seen at
//! the boom's root in its frame (`x^T F_b = X_b^T W_b`, `X_b = phi_b x`) it is
//! `W_b = phi_b^-T F_b`: with the hub held (`x = 0`) exactly the clamped reaction. The hub's
//! own inertia balances the sum, which the tests check on every mode.
//!
//! A boom's part of the rigid blocks is its mass properties' share of Euler's matrices; the
//! static root load of the spinning boom turning with a tilt of the hub (a moment `v x F_0`
//! at the root, which cancels between booms of a balanced pattern and against the hub's
//! reaction in the total) is not part of the mode's reaction.
//!
//! Amplitude: the mode is scaled so that `y^H M y` equals the booms' mass (booms and tip
//! bodies, the hub's kinetic energy counted in the form): one boom on a very heavy hub then
//! has the clamped boom's scaling. Complex modes give complex reactions; the moduli are
//! reported, as for the clamped boom.

use super::assembly::{BoomMount, Component, SatelliteSystem, SpinModel};
use super::hub::{root_map, MassProperties, RigidMatrices};
use crate::solver::linalg::congruence::complex_form;
use crate::solver::post::root_reaction::RootReaction;
use faer::c64;
use nalgebra::{Matrix6, Vector6};

/// What a coupled mode asks of the hub and the booms' roots, at the amplitude of the module
/// doc (moduli of the complex amplitudes).
#[derive(Clone, Debug, PartialEq)]
pub struct CoupledModeLoads {
    /// Per boom (`sys.blocks` order): the force and moment the hub applies at its root.
    pub reactions: Vec<RootReaction>,
    /// The hub's translation along the satellite axes [m per m] (zero under a prescribed
    /// spin).
    pub hub_translation_m_per_m: [f64; 3],
    /// The hub's rotation about the satellite axes [rad per m] (zero under a prescribed spin).
    pub hub_rotation_rad_per_m: [f64; 3],
    /// `|Q_hub x + sum_b F_b| / max_b |F_b|`: the residual of the hub's own equations (near
    /// round-off for a root of the system; a check, not a result).
    pub balance_residual: f64,
}

/// The loads of the coupled mode `(lambda, y)` at the spin rate `spin_rad_s`.
///
/// `mounts[b]` is boom `b`'s mount and `hub` the hub's mass properties about the satellite
/// frame's origin (as `Layout::new` takes them). `None` for a vector of another size, a mode
/// without a positive modal mass, or mounts that do not match the booms.
pub fn boom_root_reactions(
    sys: &SatelliteSystem,
    components: &[Component],
    mounts: &[BoomMount],
    hub: &MassProperties,
    spin_rad_s: f64,
    lambda: c64,
    y: &[c64],
) -> Option<CoupledModeLoads> {
    if y.len() != sys.dim() || mounts.len() != sys.blocks.len() {
        return None;
    }
    let ymy = complex_form(y, sys.m.as_ref()).re;
    let booms_kg: f64 = sys
        .blocks
        .iter()
        .map(|(c, _)| components.get(*c).map_or(0.0, |k| k.props.mass_kg))
        .sum();
    if ymy.is_nan() || ymy <= 0.0 || booms_kg <= 0.0 {
        return None;
    }
    let scale = (booms_kg / ymy).sqrt();
    let x = hub_motion(sys, y);
    let layout = &sys.layout;
    let omega2 = spin_rad_s * spin_rad_s;
    let complex = |m: &Matrix6<f64>| m.map(|v| c64::new(v, 0.0));
    let rigid = |props: &MassProperties| {
        let r = RigidMatrices::about_centre_of_mass(props, &layout.axis);
        complex(&r.mass) * (lambda * lambda)
            + complex(&r.g1) * (lambda * spin_rad_s)
            + complex(&r.k2) * c64::new(omega2, 0.0)
    };
    let mut total = rigid(&hub.shifted(&-layout.centre_m)) * x;
    let mut largest: f64 = 0.0;
    let mut reactions = Vec::with_capacity(mounts.len());
    for ((c, range), mount) in sys.blocks.iter().zip(mounts) {
        let comp = components.get(*c)?;
        if comp.len() != range.len() {
            return None;
        }
        let eta = &y[range.clone()];
        // `C^T eta` of each coupling, on the root's six motions (boom frame).
        let form = |cpl: &faer::Mat<f64>| {
            Vector6::from_fn(|k, _| {
                eta.iter()
                    .enumerate()
                    .map(|(i, e)| *e * cpl[(i, k)])
                    .sum::<c64>()
            })
        };
        let w_eta = form(&comp.cm) * (lambda * lambda) - form(&comp.cg) * (lambda * spin_rad_s)
            + form(&comp.ck) * c64::new(omega2, 0.0);
        let phi = root_map(&mount.frame, &(mount.root_m - layout.centre_m));
        let own = comp
            .props
            .rotated(&mount.frame)
            .shifted(&(mount.root_m - layout.centre_m));
        let f_b = rigid(&own) * x + complex(&phi.transpose()) * w_eta;
        total += f_b;
        largest = largest.max(f_b.norm());
        let phi_inv_t = phi.try_inverse()?.transpose();
        let w = complex(&phi_inv_t) * f_b * c64::new(scale, 0.0);
        reactions.push(RootReaction {
            force_n_per_m: [w[0].norm(), w[1].norm(), w[2].norm()],
            moment_n_m_per_m: [w[3].norm(), w[4].norm(), w[5].norm()],
        });
    }
    let residual = if largest > 0.0 {
        total.norm() / largest
    } else {
        0.0
    };
    Some(CoupledModeLoads {
        reactions,
        hub_translation_m_per_m: [0, 1, 2].map(|i| x[i].norm() * scale),
        hub_rotation_rad_per_m: [3, 4, 5].map(|i| x[i].norm() * scale),
        balance_residual: residual,
    })
}

/// The hub's motion `[a; v]` in the mode (satellite frame, about the centre of mass): the
/// rotation `v = Q theta` from the principal-axis coordinates and the translation that holds
/// the centre of mass; zero under a prescribed spin.
fn hub_motion(sys: &SatelliteSystem, y: &[c64]) -> Vector6<c64> {
    let mut x = Vector6::zeros();
    if sys.spin == SpinModel::Prescribed || sys.hub_dofs == 0 {
        return x;
    }
    let q = sys.layout.principal;
    for i in 0..3 {
        x[i] = y
            .iter()
            .enumerate()
            .map(|(j, yj)| *yj * sys.translation[(i, j)])
            .sum();
        x[3 + i] = (0..3).map(|j| y[j] * q[(i, j)]).sum();
    }
    x
}

//! The spinning boom: the rigid tip body ([`rigid_body`]) and its condensation onto the tip
//! section ([`condense`]), the centrifugal prestress ([`prestress`]), and the spinning system
//! `K_e + Omega^2 K_2`, `Omega G_1`, `M` ([`system`]). A hub body will join here.
//!
//! Invariant: depends on [`crate::solver::discretization`] and [`crate::solver::linalg`];
//! knows nothing of eigenproblems beyond the undamped solve at one spin rate.

pub(crate) mod coarse;
pub(crate) mod condense;
pub(crate) mod prestress;
pub(crate) mod rest;
pub(crate) mod rigid_body;
pub(crate) mod statics;
pub(crate) mod system;

pub use prestress::{analytic_geometric, analytic_stress_geometric};
pub use rest::{RestShare, SharedModel};
pub use rigid_body::TipBody;
pub use statics::{centrifugal_statics, CentrifugalStatics};
pub use system::{Hub, Prestress, SpinSetup, SpinStiffnessPart, SpinningSystem};

//! After the solve: what each mode is ([`classify`], and [`reduced_classifier`] for modes in a
//! reduced basis), how much its frequency hinges on the spin-dependent stiffness
//! ([`sensitivity`]), how it whirls seen from the inertial frame ([`whirl`]), how much of the
//! mass a motion of the root drives in it ([`participation`]), what the root carries in it
//! ([`root_reaction`]) and how it looks
//! ([`mode_shape`]).
//!
//! Invariant: depends on [`crate::solver::discretization`] and the rigid body of
//! [`crate::solver::spinning`]; knows nothing of eigen-solvers.

pub(crate) mod classify;
pub(crate) mod mode_shape;
pub(crate) mod participation;
pub(crate) mod reduced_classifier;
pub(crate) mod root_reaction;
pub(crate) mod sensitivity;
pub(crate) mod whirl;

pub use classify::{ordinals, ModeClass, MotionClass, Shares};
pub use participation::Participation;
pub use sensitivity::{ReducedSpinParts, SpinSensitivity};
pub use whirl::WhirlShares;

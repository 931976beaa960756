//! After the solve: what each mode is ([`classify`], and [`reduced_classifier`] for modes in a
//! reduced basis) and how it looks ([`mode_shape`]).
//!
//! Invariant: depends on [`crate::solver::discretization`] and the rigid body of
//! [`crate::solver::spinning`]; knows nothing of eigen-solvers.

pub(crate) mod classify;
pub(crate) mod mode_shape;
pub(crate) mod reduced_classifier;

pub use classify::{ordinals, ModeClass, MotionClass, Shares};

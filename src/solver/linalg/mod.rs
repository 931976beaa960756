//! Linear algebra that knows no physics (the `la` beside the `fem`): sparse products and
//! combinations on a pattern, the supernodal Cholesky factor, the inertia count (sparse
//! Bunch-Kaufman), dense congruences and
//! symmetric/skew parts, the block Lanczos and the Krylov-Schur setup, and the lowest modes of a
//! symmetric pencil.
//!
//! Invariant: depends on faer only; nothing here knows sections, elements or spin.

pub(crate) mod cholesky;
pub(crate) mod congruence;
pub(crate) mod error;
pub(crate) mod general;
pub(crate) mod inertia;
pub(crate) mod krylov;
pub(crate) mod lanczos;
pub(crate) mod pencil;
pub(crate) mod sparse;

pub use error::EigenError;
pub use pencil::{EigenMethod, EigenOptions, Modes};

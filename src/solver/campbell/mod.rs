//! Campbell sweeps and critical speeds (docs/theory.md sections 6-7): the sweep on a reduced
//! basis ([`sweep`]), branch tracking by MAC ([`tracking`]), divergence speeds
//! ([`divergence`]), engine-order crossings and instability ranges ([`crossings`]), flutter
//! edges and narrow bands between sweep points ([`flutter`]).
//!
//! Invariant: depends on [`crate::solver::qep`], [`crate::solver::spinning`] and
//! [`crate::solver::linalg`]; knows nothing of what a mode looks like ([`crate::solver::post`]).

pub(crate) mod coupled;
pub(crate) mod crossings;
pub(crate) mod divergence;
pub(crate) mod flutter;
pub(crate) mod sweep;
pub(crate) mod tracking;

pub use crossings::Crossing;
pub use divergence::Divergence;
pub use sweep::SweepPoint;

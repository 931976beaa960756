//! The gyroscopic eigenproblem `(lambda^2 M + lambda G + K) phi = 0` (docs/theory.md
//! section 6): the structure-preserving dense solve ([`dense`]), the reduced basis of a sweep
//! ([`reduced`]) and the full-order references it is checked against ([`reference`]).
//!
//! Invariant: depends on [`crate::solver::spinning`] (the system's matrices) and
//! [`crate::solver::linalg`]; knows nothing of sweeps, tracking or classification.

pub(crate) mod dense;
pub(crate) mod reduced;
pub(crate) mod reference;
mod skew;

pub use dense::{solve_dense_qep, verdict, QepMode, Verdict, STABILITY_TOLERANCE};
pub use reduced::ReducedBasis;
pub use reference::{dense_full_order, dense_inverted_linearization, full_order_qep};

//! Why an eigen-solve failed: the one error of `linalg`'s solvers (the Cholesky factor, the
//! inertia count, the pencil) and of the solves built on them, in a file of its own so that
//! the factorizations do not import the pencil that uses them (`linalg` has no cycle).

use super::sparse::PatternMismatch;

/// Why an eigen-solve failed.
#[derive(Debug, Clone, thiserror::Error)]
pub enum EigenError {
    /// The shifted stiffness has a non-positive pivot.
    #[error("the shifted stiffness K - sigma M is not positive definite (sigma = {shift:e})")]
    NotPositiveDefinite {
        /// The shift [rad^2/s^2].
        shift: f64,
    },
    /// Fewer pairs converged than were asked for.
    #[error("the eigen-solver converged only {converged} of {wanted} modes")]
    NotConverged {
        /// Pairs converged.
        converged: usize,
        /// Pairs asked for.
        wanted: usize,
    },
    /// The fallback iteration (the thick-restarted block Lanczos above
    /// `DENSE_FALLBACK_DOFS`) ran all its restarts without the wanted pairs converging.
    #[error("the eigen-solver did not converge the {wanted} lowest modes in {restarts} restarts ({applications} operator applications): the spectrum is too clustered at this spin rate")]
    RestartsExhausted {
        /// Pairs asked for.
        wanted: usize,
        /// Restarts spent.
        restarts: usize,
        /// Operator applications spent.
        applications: usize,
    },
    /// The sparse factorization could not be set up.
    #[error("sparse factorization failed: {0}")]
    Factorization(String),
    /// A dense eigen-decomposition did not converge.
    #[error("dense eigen-decomposition failed")]
    Dense,
    /// The caller asked to stop (`solver::cancel`).
    #[error("stopped on request")]
    Interrupted,
    /// The iterative eigen-solver's operator gave a vector that is not finite, or zero: the
    /// model is numerically singular there (`krylov::KrylovOp::apply`).
    #[error("the eigen-solver's operator is numerically singular (a vector that is not finite, or zero); the model is too ill-conditioned at this spin rate")]
    Degenerate,
}

impl From<PatternMismatch> for EigenError {
    fn from(e: PatternMismatch) -> Self {
        EigenError::Factorization(e.to_string())
    }
}

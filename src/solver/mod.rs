//! The CUF refined-beam solver: a pure library (no I/O, no HTTP or serde types).
//!
//! Follow the pipeline in module order (each module's invariant is in its own doc and in
//! `ARCHITECTURE.md`):
//!
//! 1. `discretization`: section and quadrature -> orthonormal Taylor expansion -> 1-D
//!    elements -> section integrals (nuclei) -> assembled `K_e`, `M` of the clamped boom.
//! 2. `linalg`: sparse products, Cholesky, congruences, the Krylov setup and the lowest modes
//!    of a symmetric pencil (used by everything below; knows no physics).
//! 3. `spinning`: the rigid tip body, the centrifugal prestress and the spinning system
//!    `K_e + Omega^2 K_2`, `Omega G_1`.
//! 4. `qep`: the gyroscopic eigenproblem (structure-preserving dense solve, reduced basis,
//!    full-order references).
//! 5. `campbell`: sweeps, branch tracking, divergence speeds, engine-order crossings.
//! 6. `post`: what each mode is (classification) and how it looks (mode-shape meshes).
//!
//! The items re-exported here are the library's surface; everything else is `pub(crate)`.

#![warn(missing_docs)]

pub(crate) mod campbell;
pub mod cancel;
pub(crate) mod discretization;
pub(crate) mod linalg;
pub(crate) mod post;
pub(crate) mod qep;
pub mod satellite;
pub(crate) mod spinning;

pub use cancel::Cancel;
pub use discretization::{
    clamped_dof_count, BasisError, BeamModel, ElementKind, Grading, Isotropic, ModelError,
    ModelSpec, Section, SectionProperties, SectionShape,
};
pub use linalg::{EigenError, EigenMethod, EigenOptions, Modes};
pub use post::{ordinals, ModeClass, MotionClass, ReducedSpinParts, Shares, SpinSensitivity};
pub use qep::{
    dense_full_order, dense_inverted_linearization, full_order_qep, solve_dense_qep, verdict,
    QepMode, ReducedBasis, Verdict, STABILITY_TOLERANCE,
};
pub use spinning::{
    analytic_geometric, analytic_stress_geometric, centrifugal_statics, CentrifugalStatics, Hub,
    Prestress, RestShare, SharedModel, SpinSetup, SpinStiffnessPart, SpinningSystem, TipBody,
};

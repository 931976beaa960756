//! The discrete non-rotating beam, in data-flow order: [`section`] (a shape and its
//! quadrature, using [`quadrature`]) -> [`expansion`] (the orthonormal Taylor basis, factored
//! in [`extended`] precision) -> [`element`] (1-D Lagrange elements and the mesh) ->
//! [`nuclei`] (section integrals with the [`material`] law inside) -> [`assembly`] (element
//! matrices, banded pattern, clamped root) -> [`model`] (the assembled `K_e` and `M`).
//!
//! Invariant: depends on [`crate::solver::linalg`] and faer/nalgebra only; knows nothing of
//! spin, tip bodies or eigenproblems beyond the static modal solve of [`model`].

pub(crate) mod assembly;
pub(crate) mod element;
pub(crate) mod expansion;
pub(crate) mod extended;
pub(crate) mod material;
pub(crate) mod model;
pub(crate) mod nuclei;
pub(crate) mod quadrature;
pub(crate) mod section;

pub use assembly::clamped_dof_count;
pub use element::{ElementKind, Grading};
pub use expansion::BasisError;
pub use material::Isotropic;
pub use model::{BeamModel, ModelError, ModelSpec};
pub use section::{Section, SectionProperties, SectionShape};

//! The CUF refined-beam solver: a pure library (no I/O, no HTTP types).
//!
//! Follow the pipeline in module order: [`section`] (shape and quadrature) ->
//! [`expansion`] (Taylor basis) -> [`element`] (1-D Lagrange elements) -> [`nuclei`]
//! (section integrals) -> [`assembly`] (global sparse K and M, clamp) -> [`eigen`]
//! (lowest modes of a symmetric pencil) -> [`tip`] and [`prestress`] (the rigid tip body,
//! centrifugal prestress) -> [`rotation`] (the spinning system `K_e + Omega^2 K_2`,
//! `Omega G_1`) -> [`gyroscopic`] (the quadratic eigenproblem, reduced basis) -> [`campbell`]
//! (sweeps, branch tracking, critical speeds) -> [`classify`] and [`mode_shape`] (what each
//! mode is and how it looks). [`model`] wires the non-rotating part together.

pub mod assembly;
pub mod campbell;
pub mod classify;
pub mod eigen;
pub mod element;
pub mod expansion;
pub mod extended;
pub mod gyroscopic;
pub mod material;
pub mod mode_shape;
pub mod model;
pub mod nuclei;
pub mod prestress;
pub mod quadrature;
pub mod rotation;
pub mod section;
pub mod tip;

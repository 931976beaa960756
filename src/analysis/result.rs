//! The analysis result: what `boomcuf analyze` prints and `GET /v1/analyses/{id}/result` returns.

use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AnalysisResult {
    /// `boomcuf <version>`; part of the identity of a result.
    pub solver_version: String,
    pub model: ModelFacts,
    /// One entry per spin rate (a single entry at 0 rad/s for a non-rotating analysis).
    pub spin_points: Vec<SpinPoint>,
    /// Things the user should know about how the numbers were obtained.
    pub notes: Vec<String>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelFacts {
    /// Free degrees of freedom after clamping the root.
    pub dofs: usize,
    pub boom_mass_kg: f64,
    pub length_m: f64,
    pub section: SectionFacts,
    pub expansion: ExpansionFacts,
    pub elements: ElementFacts,
    /// Algorithm used for the eigenvalues.
    pub eigen_solver: String,
    pub timings_s: Timings,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SectionFacts {
    pub area_m2: f64,
    /// `int z^2 dA` about the centroid [m^4].
    pub second_moment_x_m4: f64,
    /// `int x^2 dA` about the centroid [m^4].
    pub second_moment_z_m4: f64,
    pub product_moment_xz_m4: f64,
    /// Where the centroid lies in the shape's own coordinates (arc: distance from its centre) [m].
    pub centroid_offset_m: [f64; 2],
    /// Section quadrature points.
    pub quadrature_points: usize,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExpansionFacts {
    pub family: String,
    pub order: usize,
    /// Number of expansion functions M = (N+1)(N+2)/2.
    pub functions: usize,
    pub poisson_locking_fix_applied: bool,
    /// Condition number of the monomial Gram matrix (the basis is orthonormalized in
    /// double-double arithmetic; orders whose basis is unreliable are refused).
    pub gram_condition: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ElementFacts {
    pub count: usize,
    pub kind: String,
    pub grading: String,
    pub nodes: usize,
    /// Shortest and longest element [m].
    pub shortest_m: f64,
    pub longest_m: f64,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Timings {
    pub section_integrals: f64,
    pub assembly: f64,
    pub factorization: f64,
    pub eigen_iterations: f64,
    pub classification: f64,
    pub total: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpinPoint {
    pub spin_rad_s: f64,
    pub modes: Vec<ModeResult>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModeResult {
    /// 1-based, ascending frequency.
    pub index: usize,
    pub frequency_hz: f64,
    /// Relative eigen-residual `|K phi - w^2 M phi| / (|K phi| + w^2 |M phi|)`.
    pub residual: f64,
    pub class: ModeClassResult,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModeClassResult {
    /// e.g. `torsion 1 (77 % torsion, 23 % bending-x)`.
    pub label: String,
    pub dominant: String,
    /// Ordinal among the reported modes of the same dominant class.
    pub ordinal: usize,
    /// Sign changes of the dominant motion along the boom (a heavy tip load acts as one).
    pub nodes: Option<usize>,
    pub shares: Shares,
}

/// Mass-weighted shares of the mode's motion (they add up to 1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Shares {
    pub bending_x: f64,
    pub bending_z: f64,
    pub axial: f64,
    pub torsion: f64,
    pub section_rotation: f64,
    pub distortion: f64,
    pub warping: f64,
}

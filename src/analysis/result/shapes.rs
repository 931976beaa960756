//! Mode shapes in the result: surface meshes with real and imaginary displacements.

use super::*;

/// The modes at one spin rate sampled on a surface mesh (docs/theory.md section 8).
///
/// Coordinates are in the boom frame: `y` along the boom from the clamped root, `x`, `z` in the
/// section about its centroid [m] (the root is at `r0` from the spin axis).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ModeShapeSet {
    /// `satellite`: the coupled satellite's modes (hub and every boom, satellite frame [m]:
    /// the request's axes and origin; index 1.. the boom modes of
    /// `satellite.spin_points[].modes[].index`, then the nutation and the tilt where the hub
    /// spins freely, named in their labels). Absent: the boom clamped at its mount (boom frame).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<ModeShapeModel>,
    pub spin_rad_s: f64,
    pub mesh: SurfaceMesh,
    pub modes: Vec<ModeShape>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SurfaceMesh {
    /// Mid-surface points of the boom [m], station-major: point `i * across + j`.
    pub boom_points_m: Vec<[f64; 3]>,
    /// Quadrilaterals of `boom_points_m` (0-based indices, counter-clockwise).
    pub boom_quads: Vec<[usize; 4]>,
    /// The tip body's 8 corners [m] and its 6 faces; empty without a tip load.
    pub tip_points_m: Vec<[f64; 3]>,
    pub tip_quads: Vec<[usize; 4]>,
    /// The coupled satellite's mesh (`model: satellite`, satellite frame): the hub as a box
    /// (8 corners, 6 faces; the uniform box of the hub's mass and principal inertias, about
    /// its centre of mass), and the boom (0-based, `satellite.booms`) of each boom quad and
    /// tip quad, every boom's surface and tip body being in `boom_*` and `tip_*`. Empty for
    /// the clamped boom.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub hub_points_m: Vec<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub hub_quads: Vec<[usize; 4]>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub boom_of_quad: Vec<usize>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub boom_of_tip_quad: Vec<usize>,
}

/// One mode on the mesh: the displacement at time t is `Re((re + i im) e^{i w t})`.
/// Normalized so that the largest displacement modulus over boom and tip body is 1, with the
/// phase that makes that component real.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ModeShape {
    pub index: usize,
    pub frequency_hz: f64,
    pub label: String,
    pub boom_re: Vec<[f64; 3]>,
    pub boom_im: Vec<[f64; 3]>,
    pub tip_re: Vec<[f64; 3]>,
    pub tip_im: Vec<[f64; 3]>,
    /// The hub's rigid displacement at its box corners (coupled satellite; empty otherwise).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub hub_re: Vec<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub hub_im: Vec<[f64; 3]>,
}

//! Rotation about a hub axis: spin softening, Coriolis and centrifugal prestress, assembled as
//! spin-independent matrices (docs/theory.md section 4).
//!
//! The equation of motion in the rotating frame is
//! `M q'' + Omega G_1 q' + (K_e + Omega^2 K_2) q = 0` with `K_2 = K_sigma/Omega^2 + K_soft/Omega^2`:
//! every spin rate is a linear combination of matrices assembled once, so a sweep never
//! reassembles.
//!
//! This module implements the paper's *analytic* prestress (axial tension `T(y)` of the
//! centrifugal load outboard of each station). The consistent prestress and the rigid tip
//! body of theory.md sections 4-5 build on it.

use super::assembly::{element_product, BandedPattern};
use super::eigen::{combine, lowest_modes, EigenError, EigenOptions, Modes};
use super::element::AxialIntegrals;
use super::model::BeamModel;
use faer::sparse::SparseColMat;

/// Where the boom sits on the hub and how the hub spins.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hub {
    /// Distance from the spin axis to the clamped root, along the boom axis [m].
    pub base_radius_m: f64,
    /// Unit spin axis in the hub frame; default `e_x` (out of the rotation plane).
    pub axis: [f64; 3],
}

impl Default for Hub {
    fn default() -> Self {
        Hub {
            base_radius_m: 0.0,
            axis: [1.0, 0.0, 0.0],
        }
    }
}

/// `K_2` and `G_1` of one model and hub; `K_e` and `M` are the model's own (borrowed, not copied).
pub struct RotatingMatrices<'a> {
    pub model: &'a BeamModel,
    /// Spin softening plus axial-prestress geometric stiffness per `Omega^2` [N/m / (rad/s)^2].
    pub k2: SparseColMat<usize, f64>,
    /// Coriolis matrix per `Omega` (skew-symmetric) [kg / (rad/s) * rad/s].
    pub g1: SparseColMat<usize, f64>,
}

/// `(I - n n^T)` and `n~` (cross-product matrix) of a unit axis.
fn axis_matrices(n: [f64; 3]) -> ([[f64; 3]; 3], [[f64; 3]; 3]) {
    let mut p = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            p[i][j] = if i == j { 1.0 } else { 0.0 } - n[i] * n[j];
        }
    }
    let cross = [[0.0, -n[2], n[1]], [n[2], 0.0, -n[0]], [-n[1], n[0], 0.0]];
    (p, cross)
}

/// Axial tension per `Omega^2` at station `y` (paper eq. 15-16 without a tip load):
/// `T(y) / Omega^2 = rho A (r0 (L - y) + (L^2 - y^2) / 2)` [kg m].
pub fn analytic_tension_per_omega2(mass_per_length: f64, r0: f64, length: f64, y: f64) -> f64 {
    mass_per_length * (r0 * (length - y) + 0.5 * (length * length - y * y))
}

pub fn assemble<'a>(model: &'a BeamModel, hub: &Hub) -> RotatingMatrices<'a> {
    let norm = hub.axis.iter().map(|a| a * a).sum::<f64>().sqrt();
    let n = hub.axis.map(|a| a / norm);
    let (perp, cross) = axis_matrices(n);
    let softening = perp.map(|row| row.map(|v| -v));
    let coriolis = cross.map(|row| row.map(|v| 2.0 * v));
    let identity = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let pattern: &BandedPattern = &model.pattern;
    let mut k2 = pattern.zeros();
    let mut g1 = pattern.zeros();
    let si = &model.integrals;
    let area = model.properties.area_m2;
    // sigma_yy = T / A on a homogeneous section: <F F> sigma = (<F F> / A) T.
    let area_gram_per_area = faer::Mat::from_fn(si.m, si.m, |i, j| si.area[(i, j)] / area);
    let (mpl, r0, length) = (
        si.mass_per_length_kg_m,
        hub.base_radius_m,
        model.spec.length_m,
    );
    for e in 0..model.mesh.elements() {
        let map = model.dofs.element_map(&model.mesh, e);
        let axial = AxialIntegrals::new(model.spec.element_kind, model.mesh.element_length(e));
        pattern.add(
            &mut k2,
            &map,
            &element_product(&si.mass, &axial, 0, &softening),
        );
        pattern.add(
            &mut g1,
            &map,
            &element_product(&si.mass, &axial, 0, &coriolis),
        );
        let tension = AxialIntegrals::weighted_yy(
            model.spec.element_kind,
            model.mesh.ends[e],
            model.mesh.ends[e + 1],
            &|y| analytic_tension_per_omega2(mpl, r0, length, y),
        );
        pattern.add(
            &mut k2,
            &map,
            &element_product(&area_gram_per_area, &tension, 3, &identity),
        );
    }
    RotatingMatrices {
        model,
        k2: pattern.to_sparse_pruned(&k2),
        g1: pattern.to_sparse_pruned(&g1),
    }
}

impl RotatingMatrices<'_> {
    /// `K(Omega) = K_e + Omega^2 K_2`.
    pub fn stiffness_at(&self, spin_rad_s: f64) -> Result<SparseColMat<usize, f64>, EigenError> {
        combine(
            &self.model.stiffness,
            &[(spin_rad_s * spin_rad_s, &self.k2)],
        )
    }

    /// Lowest modes of the undamped problem (`coriolis: false`) at one spin rate.
    pub fn undamped_modes(
        &self,
        spin_rad_s: f64,
        opts: &EigenOptions,
    ) -> Result<Modes, EigenError> {
        lowest_modes(&self.stiffness_at(spin_rad_s)?, &self.model.mass, opts)
    }
}

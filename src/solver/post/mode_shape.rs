//! Mode-shape meshes (docs/theory.md section 8): the displacement
//! `u = F_tau(x, z) N_i(y) q_tau_i` sampled on a surface grid of the boom (mid-surface points
//! across the section x stations along y) and the rigid motion of the tip body's box.
//!
//! Coordinates are in the boom frame: `y` from the clamped root, `(x, z)` about the section
//! centroid [m].

use crate::solver::discretization::model::BeamModel;
use crate::solver::discretization::section::SectionShape;
use crate::solver::spinning::rigid_body::TipBody;
use nalgebra::{Vector3, Vector6};

/// Points and quadrilaterals of a surface, with a displacement to be attached per point.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Surface {
    pub points: Vec<[f64; 3]>,
    pub quads: Vec<[usize; 4]>,
}

/// Mid-surface curve of the section in centroidal coordinates: `points` samples, and whether
/// it closes on itself.
pub fn section_curve(model: &BeamModel, points: usize) -> (Vec<(f64, f64)>, bool) {
    let section = &model.spec.section;
    let placement = model.quadrature.placement;
    let place = |x: f64, z: f64| placement.place(x, z);
    let n = points.max(2);
    match section.shape {
        SectionShape::OpenArc {
            radius_m,
            angle_rad,
            ..
        } => (
            (0..n)
                .map(|j| {
                    let phi = -0.5 * angle_rad + angle_rad * j as f64 / (n - 1) as f64;
                    place(radius_m * phi.sin(), radius_m * phi.cos())
                })
                .collect(),
            false,
        ),
        SectionShape::ClosedTube { radius_m, .. } => (
            (0..n)
                .map(|j| {
                    let phi = 2.0 * std::f64::consts::PI * j as f64 / n as f64;
                    place(radius_m * phi.sin(), radius_m * phi.cos())
                })
                .collect(),
            true,
        ),
        SectionShape::Rectangle { width_m, .. } => (
            (0..n)
                .map(|j| place(-0.5 * width_m + width_m * j as f64 / (n - 1) as f64, 0.0))
                .collect(),
            false,
        ),
    }
}

/// The boom's surface grid: station-major points (`i * across + j`) and their quads.
pub fn boom_surface(model: &BeamModel, stations: usize, across: usize) -> Surface {
    let (curve, closed) = section_curve(model, across);
    let length = model.spec.length_m;
    let ns = stations.max(2);
    let na = curve.len();
    let mut points = Vec::with_capacity(ns * na);
    for i in 0..ns {
        let y = length * i as f64 / (ns - 1) as f64;
        for &(x, z) in &curve {
            points.push([x, y, z]);
        }
    }
    let mut quads = Vec::new();
    let segments = if closed { na } else { na - 1 };
    for i in 0..ns - 1 {
        for j in 0..segments {
            let j1 = (j + 1) % na;
            quads.push([i * na + j, i * na + j1, (i + 1) * na + j1, (i + 1) * na + j]);
        }
    }
    Surface { points, quads }
}

/// The expansion and shape functions tabulated at a surface's points, so that the
/// displacement of any number of vectors costs one dot product per point and component.
pub struct BoomSampler {
    m: usize,
    /// Per point: its element and the shape-function values.
    elements: Vec<(usize, Vec<f64>)>,
    /// Per point: `F_tau(x, z)`, `M` values.
    basis: Vec<Vec<f64>>,
}

impl BoomSampler {
    /// Tabulates the model's functions at the surface points.
    pub fn new(model: &BeamModel, surface: &Surface) -> BoomSampler {
        let kind = model.mesh.kind;
        let mut elements = Vec::with_capacity(surface.points.len());
        let mut basis = Vec::with_capacity(surface.points.len());
        for &[x, y, z] in &surface.points {
            let e = element_of(&model.mesh.ends, y);
            let (ya, yb) = (model.mesh.ends[e], model.mesh.ends[e + 1]);
            let xi = (2.0 * (y - ya) / (yb - ya) - 1.0).clamp(-1.0, 1.0);
            elements.push((e, kind.shape(xi).0));
            basis.push(model.basis.evaluate(x, z).0);
        }
        BoomSampler {
            m: model.basis.len,
            elements,
            basis,
        }
    }

    /// Displacement of a model-DOF vector at the surface points.
    pub fn displacement(&self, model: &BeamModel, q: &[f64]) -> Vec<[f64; 3]> {
        let nodes = model.node_coefficients(q);
        let m = self.m;
        self.elements
            .iter()
            .zip(&self.basis)
            .map(|((e, nv), f)| {
                let mut u = [0.0; 3];
                for (i, node) in model.mesh.element_nodes(*e).enumerate() {
                    let coef = &nodes[node];
                    for tau in 0..m {
                        let w = nv[i] * f[tau];
                        for (comp, uc) in u.iter_mut().enumerate() {
                            *uc += w * coef[tau * 3 + comp];
                        }
                    }
                }
                u
            })
            .collect()
    }
}

fn element_of(ends: &[f64], y: f64) -> usize {
    let last = ends.len() - 2;
    ends.windows(2)
        .position(|w| y <= w[1])
        .unwrap_or(last)
        .min(last)
}

/// The six outward faces of a box whose corner `k` is at `(+-x, +-y, +-z)` with bit 0 of `k`
/// for `x`, bit 1 for `y`, bit 2 for `z` (set: the `+` side).
pub const BOX_QUADS: [[usize; 4]; 6] = [
    [0, 2, 3, 1],
    [4, 5, 7, 6],
    [0, 1, 5, 4],
    [2, 6, 7, 3],
    [0, 4, 6, 2],
    [1, 3, 7, 5],
];

/// The tip body's box: 8 corners and 6 outward faces, beyond the tip section at `y = L`.
pub fn tip_box(body: &TipBody, edges_yxz_m: [f64; 3], length_m: f64) -> Surface {
    let [ly, lx, lz] = edges_yxz_m;
    let c = body.centre_m;
    let mut points = Vec::with_capacity(8);
    for k in 0..8 {
        let sx = if k & 1 == 0 { -0.5 } else { 0.5 };
        let sy = if k & 2 == 0 { -0.5 } else { 0.5 };
        let sz = if k & 4 == 0 { -0.5 } else { 0.5 };
        points.push([c[0] + sx * lx, length_m + c[1] + sy * ly, c[2] + sz * lz]);
    }
    Surface {
        points,
        quads: BOX_QUADS.to_vec(),
    }
}

/// Rigid-body displacement `a + v x p` of the box points (`p` from the tip-section centroid).
pub fn tip_displacement(surface: &Surface, masters: &Vector6<f64>, length_m: f64) -> Vec<[f64; 3]> {
    let a = masters.fixed_rows::<3>(0).into_owned();
    let v = masters.fixed_rows::<3>(3).into_owned();
    surface
        .points
        .iter()
        .map(|pt| {
            let u = a + v.cross(&Vector3::new(pt[0], pt[1] - length_m, pt[2]));
            [u.x, u.y, u.z]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::discretization::element::Grading;
    use crate::solver::discretization::model::ModelSpec;

    #[test]
    fn a_rigid_translation_is_sampled_exactly_everywhere() {
        let model = BeamModel::build(&ModelSpec::paper_boom(3, 4, Grading::Root)).expect("model");
        // Coefficients of u_z = 1 on every free node.
        let one = model.basis.coefficients_of_linear_field(1.0, 0.0, 0.0);
        let mut q = vec![0.0; model.dof_count()];
        for node in 1..model.mesh.nodes() {
            for (tau, c) in one.iter().enumerate() {
                if let Some(d) = model.dofs.dof(node, tau, 2) {
                    q[d] = *c;
                }
            }
        }
        let surface = boom_surface(&model, 9, 7);
        assert_eq!(surface.points.len(), 63);
        assert_eq!(surface.quads.len(), 8 * 6);
        let u = BoomSampler::new(&model, &surface).displacement(&model, &q);
        for (pt, d) in surface.points.iter().zip(&u) {
            let expected = if pt[1] == 0.0 { 0.0 } else { 1.0 };
            if pt[1] > 0.2 {
                assert!((d[2] - expected).abs() < 1e-9, "{pt:?}: {d:?}");
            }
            assert!(d[0].abs() < 1e-9 && d[1].abs() < 1e-9);
        }
    }

    #[test]
    fn tip_box_rotation_moves_corners_by_v_cross_p() {
        let body = TipBody::cuboid(1.0, [0.02, 0.04, 0.06], [0.0; 3]);
        let surface = tip_box(&body, [0.02, 0.04, 0.06], 1.0);
        let u = tip_displacement(&surface, &Vector6::new(0.0, 0.0, 0.0, 0.0, 1.0, 0.0), 1.0);
        for (p, d) in surface.points.iter().zip(&u) {
            // Rotation about y: (z, 0, -x).
            assert!((d[0] - p[2]).abs() < 1e-15 && (d[2] + p[0]).abs() < 1e-15);
        }
    }
}

//! Mode shapes of the coupled satellite (docs/satellite.md section 8): the hub as a box in its
//! rigid motion and every boom's surface and tip body, in the satellite frame, for each boom
//! mode of one spin rate and the rigid roots.
//!
//! A coupled mode `y` holds the hub's rotation `theta` (about the principal axes, columns of
//! `Layout::principal`) and each boom's coordinates `eta_b` in its component basis; the hub's
//! translation is `a = A y` (the centre of mass held). A point `p` of the hub, or of a boom
//! root frame, moves rigidly by `a + (Q theta) x (p - c)`; a boom point at `x` in its own frame
//! (`p = r_b + F_b x`) moves by that plus `F_b u_b(x)`, `u_b` the boom's elastic field of
//! `V eta_b` (the clamped boom's sampler). The tip body moves with its masters, rotated
//! the same way.
//!
//! Invariant: the same assembled satellite and root selection as the sweep
//! (`satellite::assemble`, `satellite::point_roots`), the basis anchored at the one spin rate
//! (as the clamped `mode_shapes_at`).

use super::plan::Plan;
use super::request::{AnalysisRequest, ModeShapeOutput};
use super::result::{ModeShape, ModeShapeModel, ModeShapeSet, SurfaceMesh};
use super::satellite::{assemble, coupled_classes, point_roots};
use super::shapes::normalize_shape;
use super::stages::{RunError, RunSettings};
use crate::solver::cancel::checkpoint;
use crate::solver::post::mode_shape::{
    boom_surface, tip_box, tip_displacement, BoomSampler, BOX_QUADS,
};
use crate::solver::satellite::{symmetry_family, SatelliteMode};
use faer::c64;
use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use std::f64::consts::PI;

/// A hub box edge is at least this fraction of the longest (a flat or thin hub whose
/// principal inertias give an edge of zero, or a negative square from a hub that is not a
/// uniform box, is drawn as a plate, not as nothing).
const MIN_EDGE_FRACTION: f64 = 0.02;

/// The coupled modes of `req`'s satellite at `spin_rad_s` on the mesh `output` asks for.
pub fn satellite_shapes_at(
    req: &AnalysisRequest,
    spin_rad_s: f64,
    output: &ModeShapeOutput,
    settings: &RunSettings,
) -> Result<ModeShapeSet, RunError> {
    crate::solver::cancel::scope(&settings.cancel, || {
        let Some(sat) = &req.satellite else {
            return Err(RunError::Unavailable(
                "this analysis has no satellite: its mode shapes are the clamped boom's"
                    .to_string(),
            ));
        };
        let a = assemble(req, sat, settings, &[spin_rad_s], false)?;
        let (modes, rigid, kept) = point_roots(&a.built.system, spin_rad_s, req.output.modes)?;
        let sys = &a.built.system;
        let centre = a.layout.centre_m;

        // The mesh: hub box, then every boom's surface and tip box in the satellite frame.
        let (hub_points, hub_quads) = hub_box(&a.hub);
        let mut mesh = SurfaceMesh {
            boom_points_m: Vec::new(),
            boom_quads: Vec::new(),
            tip_points_m: Vec::new(),
            tip_quads: Vec::new(),
            hub_points_m: hub_points,
            hub_quads,
            boom_of_quad: Vec::new(),
            boom_of_tip_quad: Vec::new(),
        };
        // Per boom: its surface and sampler (per component), its tip box, where they start.
        struct Part {
            component: usize,
            boom_start: usize,
            boom_len: usize,
            tip_local: Vec<[f64; 3]>,
            tip_start: usize,
        }
        let surfaces: Vec<_> = a
            .models
            .iter()
            .map(|m| {
                let s = boom_surface(m, output.stations_along_boom, output.points_across_section);
                let sampler = BoomSampler::new(m, &s);
                (s, sampler)
            })
            .collect();
        let tips: Vec<_> = a
            .models
            .iter()
            .enumerate()
            .map(|(k, m)| {
                a.tips[k].map(|t| {
                    let edges = Plan::new(&a.requests[k], settings).tip_edges();
                    tip_box(&t, edges, m.spec.length_m)
                })
            })
            .collect();
        let mut parts = Vec::with_capacity(a.booms.len());
        for (b, boom) in a.booms.iter().enumerate() {
            let c = a.kind_of[b];
            let (surface, _) = &surfaces[c];
            let to_sat = |x: &[f64; 3]| -> [f64; 3] {
                (boom.mount.root_m + boom.mount.frame * Vector3::from(*x)).into()
            };
            let boom_start = mesh.boom_points_m.len();
            mesh.boom_points_m.extend(surface.points.iter().map(to_sat));
            mesh.boom_quads
                .extend(surface.quads.iter().map(|q| q.map(|i| i + boom_start)));
            mesh.boom_of_quad
                .extend(std::iter::repeat_n(b, surface.quads.len()));
            let tip_start = mesh.tip_points_m.len();
            let tip_local = match &tips[c] {
                Some(t) => {
                    mesh.tip_points_m.extend(t.points.iter().map(to_sat));
                    mesh.tip_quads
                        .extend(t.quads.iter().map(|q| q.map(|i| i + tip_start)));
                    mesh.boom_of_tip_quad
                        .extend(std::iter::repeat_n(b, t.quads.len()));
                    t.points.clone()
                }
                None => Vec::new(),
            };
            parts.push(Part {
                component: c,
                boom_start,
                boom_len: surface.points.len(),
                tip_local,
                tip_start,
            });
        }

        // The roots drawn: the kept boom modes, then the nutation and the tilt.
        // Each boom mode's class as the sweep names it (`satellite::coupled_classes`).
        let kept_modes: Vec<(usize, &SatelliteMode)> =
            kept.iter().map(|&i| (i, &modes.modes[i])).collect();
        let families: Vec<Option<usize>> = kept_modes
            .iter()
            .map(|(_, m)| symmetry_family(sys, &a.built.components, &m.vector))
            .collect();
        let classes = coupled_classes(&a.built, &kept_modes, &families);
        let mut roots: Vec<(usize, String)> = kept_modes
            .iter()
            .zip(&classes)
            .enumerate()
            .map(|(k, ((i, m), class))| {
                let class = class.as_ref().map_or("coupled", |c| c.1.as_str());
                let (hub_share, _, _) = sys.hub_body_shares(&a.hub, &m.vector);
                (
                    *i,
                    format!(
                        "coupled mode {}: {class}; hub {:.1} % of the kinetic energy",
                        k + 1,
                        100.0 * hub_share
                    ),
                )
            })
            .collect();
        for (name, root) in [("nutation", rigid.nutation), ("tilt", rigid.tilt)] {
            if let Some(i) = root {
                roots.push((i, format!("{name} (rigid root of the free satellite)")));
            }
        }

        let n_boom = mesh.boom_points_m.len();
        let n_tip = mesh.tip_points_m.len();
        let mut shapes = Vec::with_capacity(roots.len());
        for (k, (i, label)) in roots.into_iter().enumerate() {
            checkpoint()?;
            let m = &modes.modes[i];
            let y = &m.vector;
            // The hub's rigid motion: translation of the centre-of-mass point and rotation.
            let (a_re, a_im, w_re, w_im) = hub_motion(sys, y);
            let rigid = |p: &[f64; 3]| -> ([f64; 3], [f64; 3]) {
                let r = Vector3::from(*p) - centre;
                (
                    (a_re + w_re.cross(&r)).into(),
                    (a_im + w_im.cross(&r)).into(),
                )
            };
            let mut shape = ModeShape {
                index: k + 1,
                frequency_hz: m.lambda.im.abs() / (2.0 * PI),
                label,
                boom_re: vec![[0.0; 3]; n_boom],
                boom_im: vec![[0.0; 3]; n_boom],
                tip_re: vec![[0.0; 3]; n_tip],
                tip_im: vec![[0.0; 3]; n_tip],
                hub_re: Vec::with_capacity(8),
                hub_im: Vec::with_capacity(8),
            };
            for p in &mesh.hub_points_m {
                let (re, im) = rigid(p);
                shape.hub_re.push(re);
                shape.hub_im.push(im);
            }
            for (b, part) in parts.iter().enumerate() {
                let boom = &a.booms[b];
                let f = boom.mount.frame;
                let (_, range) = &sys.blocks[b];
                let Some(basis) = a.built.shape_bases[part.component].as_ref() else {
                    return Err(RunError::Unavailable(
                        "the coupled mode shapes need a reduced component basis".to_string(),
                    ));
                };
                let Some((q_re, q_im, tip)) = basis.lift(&y[range.clone()]) else {
                    return Err(RunError::Unavailable(
                        "a boom's coordinates do not match its component basis".to_string(),
                    ));
                };
                let model = &a.models[part.component];
                let (_, sampler) = &surfaces[part.component];
                let u_re = sampler.displacement(model, &q_re);
                let u_im = sampler.displacement(model, &q_im);
                for j in 0..part.boom_len {
                    let at = part.boom_start + j;
                    let (r_re, r_im) = rigid(&mesh.boom_points_m[at]);
                    shape.boom_re[at] = add(r_re, f * Vector3::from(u_re[j]));
                    shape.boom_im[at] = add(r_im, f * Vector3::from(u_im[j]));
                }
                if let (Some((t_re, t_im)), false) = (tip, part.tip_local.is_empty()) {
                    let local = crate::solver::post::mode_shape::Surface {
                        points: part.tip_local.clone(),
                        quads: Vec::new(),
                    };
                    let length = model.spec.length_m;
                    let d_re = tip_displacement(&local, &t_re, length);
                    let d_im = tip_displacement(&local, &t_im, length);
                    for j in 0..part.tip_local.len() {
                        let at = part.tip_start + j;
                        let (r_re, r_im) = rigid(&mesh.tip_points_m[at]);
                        shape.tip_re[at] = add(r_re, f * Vector3::from(d_re[j]));
                        shape.tip_im[at] = add(r_im, f * Vector3::from(d_im[j]));
                    }
                }
            }
            normalize_shape(&mut shape);
            shapes.push(shape);
        }
        Ok(ModeShapeSet {
            model: Some(ModeShapeModel::Satellite),
            spin_rad_s,
            mesh,
            modes: shapes,
        })
    })
}

fn add(a: [f64; 3], b: Vector3<f64>) -> [f64; 3] {
    [a[0] + b.x, a[1] + b.y, a[2] + b.z]
}

/// The hub's translation (of the point at the centre of mass) and rotation vector, real and
/// imaginary parts; zero with a prescribed spin (no hub coordinates).
fn hub_motion(
    sys: &crate::solver::satellite::SatelliteSystem,
    y: &[c64],
) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let zero = Vector3::zeros();
    if sys.hub_dofs < 3 || y.len() != sys.dim() || sys.translation.ncols() != y.len() {
        return (zero, zero, zero, zero);
    }
    let mut a = [c64::new(0.0, 0.0); 3];
    for (i, ai) in a.iter_mut().enumerate() {
        for (j, yj) in y.iter().enumerate() {
            *ai += *yj * sys.translation[(i, j)];
        }
    }
    let q = sys.layout.principal;
    let theta_re = Vector3::new(y[0].re, y[1].re, y[2].re);
    let theta_im = Vector3::new(y[0].im, y[1].im, y[2].im);
    (
        Vector3::new(a[0].re, a[1].re, a[2].re),
        Vector3::new(a[0].im, a[1].im, a[2].im),
        q * theta_re,
        q * theta_im,
    )
}

/// The hub as the uniform box of its mass and central principal inertias (edges along the
/// principal axes, `I_a = m (b^2 + c^2) / 12`), about its centre of mass: 8 corners, 6 faces.
fn hub_box(hub: &crate::solver::satellite::MassProperties) -> (Vec<[f64; 3]>, Vec<[usize; 4]>) {
    let m = hub.mass_kg.max(f64::MIN_POSITIVE);
    let j: Matrix3<f64> = hub.central_inertia_kg_m2();
    let eig = SymmetricEigen::new(j);
    let i = eig.eigenvalues;
    let sq = |a: usize, b: usize, c: usize| 6.0 * (i[b] + i[c] - i[a]) / m;
    let mut edges = [sq(0, 1, 2), sq(1, 2, 0), sq(2, 0, 1)].map(|e| e.max(0.0).sqrt());
    let longest = edges.iter().cloned().fold(0.0, f64::max).max(1e-3);
    for e in &mut edges {
        *e = e.max(MIN_EDGE_FRACTION * longest);
    }
    let c = hub.centre_m();
    let axes = eig.eigenvectors;
    let mut points = Vec::with_capacity(8);
    for k in 0..8 {
        let s = [
            if k & 1 == 0 { -0.5 } else { 0.5 },
            if k & 2 == 0 { -0.5 } else { 0.5 },
            if k & 4 == 0 { -0.5 } else { 0.5 },
        ];
        let mut p = c;
        for (d, sd) in s.iter().enumerate() {
            p += axes.column(d) * (sd * edges[d]);
        }
        points.push([p.x, p.y, p.z]);
    }
    (points, BOX_QUADS.to_vec())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::satellite::MassProperties;

    /// A 1 x 2 x 3 m box of 6 kg has the principal inertias of a 1 x 2 x 3 box back.
    #[test]
    fn the_hub_box_has_the_hub_inertia() {
        let m = 6.0;
        let (a, b, c) = (1.0f64, 2.0f64, 3.0f64);
        let j = Matrix3::from_diagonal(&Vector3::new(
            m * (b * b + c * c) / 12.0,
            m * (a * a + c * c) / 12.0,
            m * (a * a + b * b) / 12.0,
        ));
        let hub = MassProperties::from_inertia(m, Vector3::new(0.1, 0.0, 0.0), j);
        let (p, q) = hub_box(&hub);
        assert_eq!((p.len(), q.len()), (8, 6));
        let ext = |d: usize| {
            let v: Vec<f64> = p.iter().map(|x| x[d]).collect();
            v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min)
        };
        for (d, want) in [a, b, c].into_iter().enumerate() {
            assert!(
                (ext(d) - want).abs() < 1e-9,
                "edge {d}: {} vs {want}",
                ext(d)
            );
        }
        let mean_x: f64 = p.iter().map(|x| x[0]).sum::<f64>() / 8.0;
        assert!((mean_x - 0.1).abs() < 1e-12);
    }
}

//! Mode-shape meshes of one sweep point in the result's form (docs/theory.md section 8).

use super::plan::Plan;
use super::request::ModeShapeOutput;
use super::result::{ModeShape, ModeShapeSet, SurfaceMesh};
use super::stages::{RunError, Sweep};
use crate::solver::cancel::checkpoint;
use crate::solver::post::mode_shape::{boom_surface, tip_box, tip_displacement, BoomSampler};
use crate::solver::{ReducedBasis, SpinningSystem};
use std::f64::consts::PI;

/// The meshes of every mode of sweep point `p`.
pub(crate) fn shape_set(
    plan: &Plan<'_>,
    sys: &SpinningSystem<'_>,
    rb: &ReducedBasis,
    sweep: &Sweep,
    p: usize,
    out: &ModeShapeOutput,
) -> Result<ModeShapeSet, RunError> {
    let model = sys.model;
    let point = &sweep.points[p];
    let boom = boom_surface(model, out.stations_along_boom, out.points_across_section);
    let sampler = BoomSampler::new(model, &boom);
    let length = model.spec.length_m;
    let tip = sys.setup.tip.map(|b| tip_box(&b, plan.tip_edges(), length));
    let modes = point
        .modes
        .iter()
        .enumerate()
        .map(|(k, m)| {
            checkpoint()?;
            let (re, im) = rb.lift(&m.vector);
            let (tip_re, tip_im) = match (&tip, sys.tip_masters(&re), sys.tip_masters(&im)) {
                (Some(t), Some(a), Some(b)) => (
                    tip_displacement(t, &a, length),
                    tip_displacement(t, &b, length),
                ),
                _ => (Vec::new(), Vec::new()),
            };
            let mut shape = ModeShape {
                index: k + 1,
                frequency_hz: m.omega() / (2.0 * PI),
                label: sweep.classes[p][k].label(sweep.ordinals[p][k]),
                boom_re: sampler.displacement(model, &sys.expand(&re)),
                boom_im: sampler.displacement(model, &sys.expand(&im)),
                tip_re,
                tip_im,
                hub_re: Vec::new(),
                hub_im: Vec::new(),
            };
            normalize_shape(&mut shape);
            Ok(shape)
        })
        .collect::<Result<Vec<_>, RunError>>()?;
    let tip = tip.unwrap_or_default();
    Ok(ModeShapeSet {
        model: None,
        spin_rad_s: point.spin_rad_s,
        mesh: SurfaceMesh {
            boom_points_m: boom.points,
            boom_quads: boom.quads,
            tip_points_m: tip.points,
            tip_quads: tip.quads,
            hub_points_m: Vec::new(),
            hub_quads: Vec::new(),
            boom_of_quad: Vec::new(),
            boom_of_tip_quad: Vec::new(),
        },
        modes,
    })
}

/// Largest displacement modulus 1 (over boom, tip body and hub), and that component real.
pub(crate) fn normalize_shape(shape: &mut ModeShape) {
    let mut best = (0.0f64, 0.0f64, 0.0f64);
    let all_re = shape
        .boom_re
        .iter()
        .chain(&shape.tip_re)
        .chain(&shape.hub_re);
    let all_im = shape
        .boom_im
        .iter()
        .chain(&shape.tip_im)
        .chain(&shape.hub_im);
    let mut max_mod = 0.0f64;
    for (r, i) in all_re.zip(all_im) {
        let m2: f64 = (0..3).map(|c| r[c] * r[c] + i[c] * i[c]).sum();
        if m2 > max_mod {
            max_mod = m2;
            let c = (0..3)
                .max_by(|&a, &b| (r[a].hypot(i[a])).total_cmp(&r[b].hypot(i[b])))
                .unwrap_or(0);
            best = (m2.sqrt(), r[c], i[c]);
        }
    }
    if best.0 == 0.0 {
        return;
    }
    // Multiply by conj(phase) / |u|max so the dominant component becomes real positive.
    let phase = best.1.hypot(best.2);
    let (cr, ci) = if phase > 0.0 {
        (best.1 / phase, -best.2 / phase)
    } else {
        (1.0, 0.0)
    };
    let scale = 1.0 / best.0;
    let rotate = |re: &mut Vec<[f64; 3]>, im: &mut Vec<[f64; 3]>| {
        for (r, i) in re.iter_mut().zip(im.iter_mut()) {
            for c in 0..3 {
                let (a, b) = (r[c], i[c]);
                r[c] = scale * (a * cr - b * ci);
                i[c] = scale * (a * ci + b * cr);
            }
        }
    };
    rotate(&mut shape.boom_re, &mut shape.boom_im);
    rotate(&mut shape.tip_re, &mut shape.tip_im);
    rotate(&mut shape.hub_re, &mut shape.hub_im);
}

//! The satellite stage's cost (`analysis::satellite`, docs/satellite.md sections 9 and 12):
//! each distinct boom's component, then per spin point the dense coupled problem or, for
//! equal booms in a symmetric pattern, its cyclic families.

use super::{Flops, Shape, Tally, BASE_MEMORY_BYTES, BASIS_COPIES, F64, MATRIX_COPIES};
use crate::analysis::request::{AnalysisRequest, SatelliteInput, SpinModelInput};
use crate::analysis::satellite::BoomOnHub;
use crate::solver::satellite::{is_rotational_pattern, BoomMount};

/// Whether the booms are equal requests in a rotationally symmetric pattern about the spin
/// axis through the centre of mass, so that the solver takes the cyclic path
/// (`solver::satellite::CyclicSymmetry`): the build's geometric test on the same layout.
/// (The build also checks the assembled matrices; a pattern that passed here and failed
/// there would be solved densely and cost more than estimated: none is known.)
pub(crate) fn is_cyclic(sat: &SatelliteInput, booms: &[BoomOnHub]) -> bool {
    let Some(first) = booms.first() else {
        return false;
    };
    if booms.len() < 2 || booms.iter().any(|b| b.request != first.request) {
        return false;
    }
    let Ok(layout) = crate::analysis::satellite::layout(sat, booms) else {
        return false;
    };
    let mounts: Vec<BoomMount> = booms.iter().map(|b| b.mount).collect();
    is_rotational_pattern(&layout.axis, &layout.centre_m, &mounts)
}

/// Flops per spin point of the coupled satellite per `(2 d)^3`, `d` its coordinates as
/// estimated here: the undamped structure-preserving QEP with the kept pairs' restoration and
/// shares, and with damping the energy-sink verdict's inverse iteration (one complex LU of
/// `T(sigma)` and a few solves). Measured on the `cubesat` preset at 201 points, damped
/// (`cargo run --release --example satellite_cost`, docs/satellite.md section 9): 2.0 at 2
/// booms (95 coordinates), 1.6 at 4 (187), 1.2 at 8 (371); 1.5 + 0.5 bound the small sizes.
const SATELLITE_QEP_FLOPS_PER_CUBE: f64 = 1.5;
const DAMPED_EIGEN_FLOPS_PER_CUBE: f64 = 0.5;
/// Root-coupling columns per component: six per matrix (`M`, `K_2`, `G_1`), whose static
/// responses join each boom's basis.
const ROOT_COUPLINGS: f64 = 18.0;

/// The satellite stage (`analysis::satellite`): each distinct boom's clamped system and
/// component basis (as the run's own basis, plus the static responses to its root couplings),
/// then per spin point the dense QEP of the coupled model and, with damping, the damped
/// general eigen-solve of the energy-sink verdict.
pub(super) fn satellite(t: &mut Tally, req: &AnalysisRequest, matrices: f64) {
    let Some(sat) = &req.satellite else {
        return;
    };
    let booms = crate::analysis::satellite::booms(req, sat);
    let mut distinct: Vec<&AnalysisRequest> = Vec::new();
    for b in &booms {
        if !distinct.contains(&&b.request) {
            distinct.push(&b.request);
        }
    }
    let mut build = Flops::default();
    let mut coordinates = 2.0;
    let mut component_r = 0.0;
    let mut peak: f64 = 0.0;
    for d in &distinct {
        let sh = Shape::of(d);
        let wanted = (d.output.modes as f64).min(sh.n);
        let per_anchor = (wanted + 4.0).min(sh.n);
        // Anchor modes, their Coriolis and `K_2` Krylov vectors (46 vectors at 12 modes per
        // anchor on the CubeSat's boom, 18 of them root responses).
        let r = (per_anchor * 2.5 + ROOT_COUPLINGS).min(sh.n);
        let nev = (wanted + (wanted / 2.0).max(4.0)).min(sh.n);
        build.factor += 3.0 * sh.factor_flops;
        build.solve += (8.0 * nev + per_anchor * 2.5 + ROOT_COUPLINGS) * sh.solve_flops()
            + 2.0 * r * sh.nnz_l
            + 8.0 * r * sh.nnz_k;
        build.dense += 2.0 * sh.n * (4.0 * nev).powi(2) + 2.0 * sh.n * (4.0 * r).powi(2);
        build.scalar +=
            216.0 * sh.m * sh.m * sh.points + sh.elements * (3.0 * sh.k * sh.m).powi(2) * 8.0;
        if req.output.error_estimate {
            // The coupled error estimate: per coarsening (order, mesh) one factorization of
            // the coarser stiffness, `r` solves of the energy projection, and a second
            // orthonormalization and projection of the `r` vectors.
            build.factor += 2.0 * sh.factor_flops;
            build.solve +=
                2.0 * r * sh.solve_flops() + 2.0 * (2.0 * r * sh.nnz_l + 8.0 * r * sh.nnz_k);
            build.dense += 2.0 * 2.0 * sh.n * (4.0 * r).powi(2);
        }
        peak = peak.max(
            BASE_MEMORY_BYTES + MATRIX_COPIES * F64 * sh.nnz_k + BASIS_COPIES * F64 * r * sh.n,
        );
        let count = booms.iter().filter(|b| &&b.request == d).count() as f64;
        coordinates += count * r;
        component_r = r;
    }
    t.add("satellite components", build);
    // The sweep's points and the instability ranges' bisection, its budget counted in full
    // (`satellite_critical::refinement_solves_at_most`: none for a single spin rate).
    let rates = req.spin.rates().len();
    // The error estimate: both coarsened satellites at the lowest and the highest rate.
    let estimate_points = if req.output.error_estimate {
        2 * rates.min(2)
    } else {
        0
    };
    let points = (rates
        + estimate_points
        + crate::analysis::satellite_critical::refinement_solves_at_most(
            rates,
            req.output.modes + 2,
        )) as f64;
    let damped = sat.damping.is_some();
    let state = 2.0 * coordinates;
    let per_point = if is_cyclic(sat, &booms) {
        cyclic_point_flops(
            booms.len(),
            component_r,
            sat.spin == SpinModelInput::Free,
            damped,
            req.output.modes as f64,
            coordinates,
        )
    } else {
        SATELLITE_QEP_FLOPS_PER_CUBE * state.powi(3)
            + if damped {
                DAMPED_EIGEN_FLOPS_PER_CUBE * state.powi(3)
            } else {
                0.0
            }
    };
    t.add(
        "satellite sweep",
        Flops {
            dense: points * per_point,
            ..Flops::default()
        },
    );
    // The components' matrices (six `r x r` each) and the coupled model's dense matrices and
    // companion forms (about twelve of `(2 d)^2`) beside the run's own, then released.
    t.memory(matrices + peak + 12.0 * F64 * state * state);
}

/// `(2 d)^2` products per kept mode and point besides the eigen-solves, `d` the coupled
/// coordinates: the mode's hub-body shares (`y^H M y`), its `M y` for the branch tracker's
/// MACs (once per vector), its class and family, and the expansion of a family vector
/// (docs/satellite.md section 12); they are what grows with the boom count on the cyclic path.
const CYCLIC_FORMS_PER_MODE: f64 = 3.0;

/// Flops of one spin point on the cyclic path (docs/satellite.md section 12): the families
/// that carry the hub (free: `k = 0`, `r` coordinates after Routh, and `k = 1`, `2 r + 2`, or
/// `r + 2` for two booms) and, once for every other family, the clamped boom's problem (`r`),
/// each a dense QEP of [`SATELLITE_QEP_FLOPS_PER_CUBE`]; with damping the energy-sink solve
/// on family 1 only; and the forms of the kept modes on all `d` coordinates.
fn cyclic_point_flops(n: usize, r: f64, free: bool, damped: bool, modes: f64, d: f64) -> f64 {
    let cube = |size: f64| (2.0 * size).powi(3);
    let family1 = if n == 2 { r + 2.0 } else { 2.0 * r + 2.0 };
    let (hub_families, copies) = if free {
        (cube(r) + cube(family1), n.saturating_sub(3))
    } else {
        (0.0, n)
    };
    let clamped = if copies > 0 { cube(r) } else { 0.0 };
    let damping = if damped && free {
        DAMPED_EIGEN_FLOPS_PER_CUBE * cube(family1)
    } else {
        0.0
    };
    SATELLITE_QEP_FLOPS_PER_CUBE * (hub_families + clamped)
        + damping
        + CYCLIC_FORMS_PER_MODE * (modes + 2.0) * (2.0 * d).powi(2)
}

#[cfg(test)]
mod tests {
    use super::super::estimate;

    /// Sixteen equal booms in a pattern are estimated on the cyclic path: on 2001 spin points
    /// within the default limits, which the dense estimate (the same booms listed out of
    /// pattern order) is far over; the explicit list in pattern order is estimated as the
    /// pattern is.
    #[test]
    fn sixteen_equal_booms_on_2001_points_fit_the_default_limits_by_cyclic_families() {
        use crate::analysis::request::SatelliteBoomInput;
        let mut req = crate::analysis::cubesat_preset();
        req.spin.steps = Some(2001);
        let sat = req.satellite.as_mut().expect("a satellite");
        if let Some(p) = sat.boom_pattern.as_mut() {
            p.count = 16;
        }
        let limits = crate::analysis::Limits::default();
        let cyclic = estimate(&req);
        assert!(
            cyclic.work_seconds < limits.max_job_work_s,
            "{} s: {:?}",
            cyclic.work_seconds,
            cyclic.stages
        );
        assert!(crate::analysis::validate(&req, &limits).is_ok());
        // The same booms one by one: in pattern order, then with two swapped.
        let Some(sat_in) = req.satellite.clone() else {
            panic!("a satellite");
        };
        let listed: Vec<SatelliteBoomInput> = crate::analysis::satellite::booms(&req, &sat_in)
            .iter()
            .map(|b| {
                let d = b.mount.frame.column(1);
                SatelliteBoomInput {
                    root_m: [b.mount.root_m.x, b.mount.root_m.y, b.mount.root_m.z],
                    direction: [d[0], d[1], d[2]],
                    boom: None,
                    material: None,
                    tip_load: None,
                    expansion: None,
                    elements: None,
                }
            })
            .collect();
        let with_list = |list: Vec<SatelliteBoomInput>| {
            let mut r = req.clone();
            if let Some(s) = r.satellite.as_mut() {
                s.boom_pattern = None;
                s.booms = Some(list);
            }
            estimate(&r)
        };
        let in_order = with_list(listed.clone());
        assert!((in_order.work_seconds - cyclic.work_seconds).abs() < 1e-9 * cyclic.work_seconds);
        let mut swapped = listed;
        swapped.swap(1, 2);
        let dense = with_list(swapped);
        assert!(
            dense.work_seconds > 2.0 * limits.max_job_work_s,
            "{} s",
            dense.work_seconds
        );
    }
}

//! The satellite stage (docs/satellite.md): the request's `satellite` in solver terms (hub,
//! boom mounts, each boom's own model), its layout (checked at validation exactly as the run
//! sees it), the first boom's clamped request (the prescribed-spin comparison that the rest of
//! the result describes), and the coupled sweep with its verdicts.
//!
//! Invariant: like the other stages, no I/O; the solver is reached through
//! `solver::satellite`'s public items and the plan's translation of a boom's request.

use super::plan::{model_spec, tip_body, Plan};
use super::request::{AnalysisRequest, HubInput, SatelliteInput, SpinModelInput};
use super::result::{HubWhirl, SatelliteVerdict, SpinAxisKind, StabilityRule};
use super::result::{
    RigidRootResult, RootReactionResult, SatelliteBranch, SatelliteCrossing, SatelliteModeResult,
    SatellitePoint, SatelliteResult, SatelliteStability, Stability,
};
use super::satellite_accuracy::coupled_error_estimate;
use super::satellite_critical::{Probe, Ranges, Refinement, MAX_REFINED_EDGES};
use super::stages::{RunError, RunSettings};
use crate::solver::campbell::coupled::{continuations, linear_crossings};
use crate::solver::satellite::{
    boom_class, boom_properties_of_spec, boom_root_reactions, build_satellite_with_coarser,
    damping_matrix, first_order_real_part, inertial_frequency, lowest_with_rigid_roots, stability,
    symmetry_family, whirl, BoomKind, BoomMount, ComponentBasis, Damping, Layout, MassProperties,
    RigidRoots, SatelliteError, SatelliteMode, SatelliteModes, SpinModel, Whirl,
};
use crate::solver::{BeamModel, EigenOptions};
use faer::c64;
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::PI;
use std::time::Instant;

/// Clamped modes per anchor in each boom's component basis beyond the reported modes (the
/// driver's own spare modes, `stages::SPARE_ANCHOR_MODES`): the Ritz values of the wanted
/// coupled modes converge with them.
const SPARE_COMPONENT_MODES: usize = 4;

/// A mode whose share of kinetic energy in the rigid satellite's tilt is below this does not
/// tilt the hub: its whirl is undefined (measured on the CubeSat: symmetric modes at 1e-30,
/// the modes that tilt the hub at 1e-4 and above).
const TILT_SHARE_FLOOR: f64 = 1e-12;

mod branches;
mod mounts;
mod sweep;
mod verdict;

pub(crate) use branches::coupled_classes;
use branches::*;
pub(crate) use mounts::*;
use sweep::*;
use verdict::*;

/// The coupled satellite of a request, built: each distinct boom's clamped model and
/// component basis (anchored at `anchors_rad_s`), the hub, the layout. The sweep
/// ([`run_satellite`]) and the coupled mode shapes (`satellite_shapes_at`) start here.
pub(crate) struct Assembled {
    pub booms: Vec<BoomOnHub>,
    pub layout: Layout,
    /// Per distinct boom (component), its first boom; per boom, its component.
    pub firsts: Vec<usize>,
    pub kind_of: Vec<usize>,
    /// Per component: the clamped request and model, and the tip body.
    pub requests: Vec<AnalysisRequest>,
    pub models: Vec<BeamModel>,
    pub tips: Vec<Option<crate::solver::TipBody>>,
    pub built: crate::solver::satellite::Satellite,
    pub hub: MassProperties,
}

pub(crate) fn assemble(
    req: &AnalysisRequest,
    sat: &SatelliteInput,
    settings: &RunSettings,
    anchors_rad_s: &[f64],
    coarser: bool,
) -> Result<Assembled, RunError> {
    let booms = booms(req, sat);
    let layout = layout(sat, &booms).map_err(model_error)?;
    let (firsts, kind_of) = kinds(&booms, &layout);
    let requests: Vec<AnalysisRequest> = firsts
        .iter()
        .map(|&b| clamped_request(&booms[b], &layout, b))
        .collect();
    let plans: Vec<Plan<'_>> = requests.iter().map(|r| Plan::new(r, settings)).collect();
    let models = plans
        .iter()
        .map(|p| {
            crate::solver::cancel::checkpoint()?;
            Ok(BeamModel::build(&p.spec)?)
        })
        .collect::<Result<Vec<BeamModel>, RunError>>()?;
    let kinds: Vec<BoomKind<'_>> = plans
        .iter()
        .zip(&models)
        .map(|(p, m)| {
            let setup = p.spin_setup(m.boom_mass_kg());
            BoomKind {
                model: m,
                tip: setup.tip,
                prestress: setup.prestress,
            }
        })
        .collect();
    let mounts: Vec<(usize, BoomMount)> = booms
        .iter()
        .zip(&kind_of)
        .map(|(b, &k)| (k, b.mount))
        .collect();
    let wanted = req.output.modes;
    let basis = ComponentBasis::Reduced {
        anchors_rad_s: anchors_rad_s.to_vec(),
        modes: wanted + SPARE_COMPONENT_MODES,
        coriolis: true,
        opts: EigenOptions {
            par: settings.par(),
            ..plans
                .first()
                .map_or_else(EigenOptions::default, |p| p.eigen)
        },
    };
    let spin_model = match sat.spin {
        SpinModelInput::Free => SpinModel::Free,
        SpinModelInput::Prescribed => SpinModel::Prescribed,
    };
    let hub = hub_properties(sat);
    let built = build_satellite_with_coarser(
        &hub,
        &kinds,
        &mounts,
        &layout.axis,
        spin_model,
        &basis,
        settings.par(),
        coarser,
    )
    .map_err(model_error)?;
    let tips = kinds.iter().map(|k| k.tip).collect();
    Ok(Assembled {
        booms,
        layout,
        firsts,
        kind_of,
        requests,
        models,
        tips,
        built,
        hub,
    })
}

/// The roots reported at one spin rate: the lowest pairs (the boom modes asked for plus the
/// two rigid roots of a spinning free hub, searched for beyond the lowest pairs where they
/// are not among them: `solver::satellite::lowest_with_rigid_roots`), the rigid roots, and
/// the boom modes kept (indices into `modes.modes`, by frequency, at most `wanted`).
pub(crate) fn point_roots(
    system: &crate::solver::satellite::SatelliteSystem,
    spin_rad_s: f64,
    wanted: usize,
) -> Result<(SatelliteModes, RigidRoots, Vec<usize>), RunError> {
    let (modes, rigid) =
        lowest_with_rigid_roots(system, spin_rad_s, wanted).map_err(model_error)?;
    let kept = modes
        .modes
        .iter()
        .enumerate()
        .filter(|(i, m)| !rigid.contains(*i) && m.lambda.im >= 0.0)
        .map(|(i, _)| i)
        .take(wanted)
        .collect();
    Ok((modes, rigid, kept))
}

/// The satellite stage: each distinct boom's component model (anchored where the clamped
/// analysis anchored its basis), the coupled modes at every spin rate, the rigid roots, the
/// verdicts and the engine-order crossings.
pub(crate) fn run_satellite(
    req: &AnalysisRequest,
    settings: &RunSettings,
    anchors_rad_s: &[f64],
) -> Result<Option<SatelliteResult>, RunError> {
    let Some(sat) = &req.satellite else {
        return Ok(None);
    };
    let t0 = Instant::now();
    let Assembled {
        booms,
        layout,
        firsts,
        built,
        hub,
        ..
    } = assemble(req, sat, settings, anchors_rad_s, req.output.error_estimate)?;
    let wanted = req.output.modes;
    let damping = damping_of(sat);
    let d_matrix = damping.map(|d| damping_matrix(&built.system, &built.components, d));
    let build_seconds = t0.elapsed().as_secs_f64();

    let t1 = Instant::now();
    let rates = req.spin.rates();
    let mounts: Vec<BoomMount> = booms.iter().map(|b| b.mount).collect();
    let mut sweep = CoupledSweep::new(
        &built,
        &mounts,
        &hub,
        wanted,
        d_matrix.as_ref(),
        rates.len(),
    );
    for &spin in &rates {
        sweep.point(spin)?;
    }
    let CoupledSweep {
        mut points,
        short_points,
        missing_rigid,
        hybrid_points,
        unresolved_damped,
        tracker,
        growing_vectors,
        ..
    } = sweep;
    let mut notes = Vec::new();
    sweep_notes(
        &mut notes,
        wanted,
        &short_points,
        &missing_rigid,
        &unresolved_damped,
        &hybrid_points,
    );
    let branches = tracker.finish();
    let instability_ranges = instability_ranges(
        &built,
        wanted,
        d_matrix.as_ref(),
        growing_vectors,
        &points,
        &branches,
        &mut notes,
    )?;
    let sweep_seconds = t1.elapsed().as_secs_f64();
    let error_estimate = if req.output.error_estimate {
        satellite_error_estimate(&built, &mut points, wanted, &mut notes)?
    } else {
        None
    };
    let spin_axis_is = spin_axis_kind(&layout);
    let p = layout.principal;
    Ok(Some(SatelliteResult {
        spin: sat.spin,
        booms: booms.len(),
        distinct_booms: firsts.len(),
        coordinates: built.system.dim(),
        component_vectors: built.components.iter().map(|c| c.len()).collect(),
        mass_kg: layout.totals.mass_kg,
        centre_of_mass_m: [layout.centre_m.x, layout.centre_m.y, layout.centre_m.z],
        principal_inertias_kg_m2: layout.inertias_kg_m2,
        principal_axes: [0, 1, 2].map(|c| [p[(0, c)], p[(1, c)], p[(2, c)]]),
        spin_axis_is,
        rigid_nutation_ratio: layout.rigid_nutation_ratio(),
        damping: damping.map(damping_name),
        stability: verdict_over(&points, sat, spin_axis_is.as_str()),
        crossings: crossings(&points, &branches, &req.output.engine_orders),
        instability_ranges,
        branches,
        spin_points: points,
        notes,
        build_seconds,
        sweep_seconds,
        error_estimate,
    }))
}

/// The request's damping of the booms in solver terms.
fn damping_of(sat: &SatelliteInput) -> Option<Damping> {
    sat.damping.as_ref().map(|d| match d.modal_ratio {
        Some(z) => Damping::ModalRatio(z),
        None => Damping::Rayleigh {
            alpha: d.rayleigh_mass_per_s.unwrap_or(0.0),
            beta: d.rayleigh_stiffness_s.unwrap_or(0.0),
        },
    })
}

/// The damping in words, for the result.
fn damping_name(d: Damping) -> String {
    match d {
        Damping::ModalRatio(z) => format!("modal ratio {z}"),
        Damping::Rayleigh { alpha, beta } => format!("Rayleigh alpha {alpha} 1/s, beta {beta} s"),
    }
}

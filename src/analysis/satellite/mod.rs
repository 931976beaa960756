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
mod verdict;

pub(crate) use branches::coupled_classes;
use branches::*;
pub(crate) use mounts::*;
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
    pub spin_model: SpinModel,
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
        spin_model,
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
        spin_model,
        ..
    } = assemble(req, sat, settings, anchors_rad_s, req.output.error_estimate)?;
    let wanted = req.output.modes;
    let damping = sat.damping.as_ref().map(|d| match d.modal_ratio {
        Some(z) => Damping::ModalRatio(z),
        None => Damping::Rayleigh {
            alpha: d.rayleigh_mass_per_s.unwrap_or(0.0),
            beta: d.rayleigh_stiffness_s.unwrap_or(0.0),
        },
    });
    let d_matrix = damping.map(|d| damping_matrix(&built.system, &built.components, d));
    let build_seconds = t0.elapsed().as_secs_f64();

    let t1 = Instant::now();
    let rates = req.spin.rates();
    let free = spin_model == SpinModel::Free;
    let mut points = Vec::with_capacity(rates.len());
    let mut notes = Vec::new();
    let mut short_points = Vec::new();
    let mut missing_rigid = Vec::new();
    let mut hybrid_points = Vec::new();
    let mut unresolved_damped = Vec::new();
    let mut tracker = BranchTracker::new(rates.len());
    let mut growing_vectors = std::collections::HashMap::new();
    let mounts: Vec<BoomMount> = booms.iter().map(|b| b.mount).collect();
    for &spin in &rates {
        crate::solver::cancel::checkpoint()?;
        let rigid_count = if free && spin != 0.0 { 2 } else { 0 };
        let (modes, rigid, kept_indices) = point_roots(&built.system, spin, wanted)?;
        let verdict =
            stability(&built.system, &modes, &rigid, d_matrix.as_ref()).map_err(model_error)?;
        if rigid_count > 0 && (rigid.tilt.is_none() || rigid.nutation.is_none()) {
            missing_rigid.push(spin);
        }
        if rigid.hybrid {
            hybrid_points.push(spin);
        }
        if d_matrix.is_some() && rigid.nutation.is_some() && verdict.damped_nutation.is_none() {
            unresolved_damped.push(spin);
        }
        let kept: Vec<(usize, &SatelliteMode)> =
            kept_indices.iter().map(|&i| (i, &modes.modes[i])).collect();
        if kept.len() < wanted {
            short_points.push((spin, kept.len()));
        }
        let point_index = points.len();
        let vectors: Vec<Vec<c64>> = kept.iter().map(|(_, m)| m.vector.clone()).collect();
        let growing_kept: Vec<usize> = (0..kept.len())
            .filter(|&k| kept[k].1.lambda.re > modes.tolerance)
            .collect();
        let families: Vec<Option<usize>> = kept
            .iter()
            .map(|(_, m)| symmetry_family(&built.system, &built.components, &m.vector))
            .collect();
        let frequencies: Vec<f64> = kept.iter().map(|(_, m)| hz(m.lambda.im)).collect();
        let classes = coupled_classes(&built, &kept, &families);
        let hub_shares: Vec<(f64, f64, f64)> = kept
            .iter()
            .map(|(_, m)| built.system.hub_body_shares(&hub, &m.vector))
            .collect();
        let branch_of = tracker.follow(
            &built.system.m,
            point_index,
            vectors,
            &PointFacts {
                families: &families,
                frequencies: &frequencies,
                classes: &classes,
                hub_shares: &hub_shares,
            },
        );
        for k in growing_kept {
            growing_vectors.insert((point_index, branch_of[k]), kept[k].1.vector.clone());
        }
        for (label, root) in [("nutation", rigid.nutation), ("tilt", rigid.tilt)] {
            if let Some(i) = root {
                let m = &modes.modes[i];
                let (share, _, _) = built.system.hub_body_shares(&hub, &m.vector);
                tracker.rigid(label, point_index, hz(m.lambda.im.abs()), share);
            }
        }
        let growing_roots = growing_root_names(&modes, &rigid, &kept);
        let at = PointContext {
            built: &built,
            mounts: &mounts,
            hub: &hub,
            spin_rad_s: spin,
            free,
            d_matrix: d_matrix.as_ref(),
        };
        let boom_modes: Vec<SatelliteModeResult> = kept
            .iter()
            .enumerate()
            .map(|(k, (_, m))| {
                at.mode_result(
                    k,
                    m,
                    hub_shares[k],
                    branch_of[k],
                    families[k],
                    classes[k].as_ref(),
                )
            })
            .collect();
        let root = |i: usize, hybrid: bool| {
            let m = &modes.modes[i];
            let (share, _, _) = built.system.hub_body_shares(&hub, &m.vector);
            rigid_root(m, spin, share, hybrid)
        };
        points.push(SatellitePoint {
            spin_rad_s: spin,
            modes: boom_modes,
            nutation: rigid.nutation.map(|i| root(i, rigid.hybrid)),
            tilt: rigid.tilt.map(|i| root(i, false)),
            rigid_nutation_hz: (free && spin != 0.0)
                .then(|| layout.rigid_nutation_ratio().map(|r| hz(r * spin)))
                .flatten(),
            undamped_stable: !verdict.undamped_unstable,
            growing_roots,
            damped_nutation_real_part_per_s: verdict.damped_nutation.map(|l| l.re),
            damped_nutation_frequency_hz: verdict.damped_nutation.map(|l| hz(l.im.abs())),
            energy_sink_estimate_per_s: verdict.energy_sink_real_part,
        });
    }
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
        damping: damping.map(|d| match d {
            Damping::ModalRatio(z) => format!("modal ratio {z}"),
            Damping::Rayleigh { alpha, beta } => {
                format!("Rayleigh alpha {alpha} 1/s, beta {beta} s")
            }
        }),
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

/// The notes of a coupled sweep that could not give everything as asked (docs/satellite.md
/// section 5, "Nothing dropped without a word").
fn sweep_notes(
    notes: &mut Vec<String>,
    wanted: usize,
    short_points: &[(f64, usize)],
    missing_rigid: &[f64],
    unresolved_damped: &[f64],
    hybrid_points: &[f64],
) {
    if !short_points.is_empty() {
        let (spin, got) = short_points[0];
        notes.push(format!(
            "fewer coupled modes than the {wanted} asked at {} spin rate(s) (first at {spin} \
             rad/s: {got}): the component basis of the booms has no more pairs resolved there; \
             raise `output.modes` for a larger basis",
            short_points.len()
        ));
    }
    if !missing_rigid.is_empty() {
        notes.push(format!(
            "the rigid roots (tilt and nutation) were not both found among the coupled pairs at \
             {} spin rate(s) (first at {} rad/s)",
            missing_rigid.len(),
            missing_rigid[0]
        ));
    }
    if !unresolved_damped.is_empty() {
        notes.push(format!(
            "the damped nutation root did not converge at {} spin rate(s) (first at {} rad/s: \
             another damped root as near the undamped nutation); the energy-sink verdict there \
             rests on the other points",
            unresolved_damped.len(),
            unresolved_damped[0]
        ));
    }
    if !hybrid_points.is_empty() {
        notes.push(format!(
            "at {} spin rate(s) (first at {} rad/s) the nutation shares its rigid motion with a \
             boom mode that tilts the hub (rigid share below 0.5): the root called the nutation \
             is the one with more of it (docs/satellite.md section 5)",
            hybrid_points.len(),
            hybrid_points[0]
        ));
    }
}

/// The instability ranges of the coupled branches, their onsets and ends bisected on the
/// coupled model itself (`satellite_critical`); a note for the edges left unrefined.
fn instability_ranges(
    built: &crate::solver::satellite::Satellite,
    wanted: usize,
    d_matrix: Option<&faer::Mat<f64>>,
    growing_vectors: std::collections::HashMap<(usize, usize), Vec<c64>>,
    points: &[SatellitePoint],
    branches: &[SatelliteBranch],
    notes: &mut Vec<String>,
) -> Result<Vec<crate::analysis::result::InstabilityRange>, RunError> {
    // The instability ranges, their onsets and ends bisected on the coupled model.
    let solve = |spin: f64, damped: bool| -> Result<Probe, RunError> {
        let (modes, rigid, _) = point_roots(&built.system, spin, wanted)?;
        let damped_nutation = match (damped, d_matrix) {
            (true, Some(d)) => {
                stability(&built.system, &modes, &rigid, Some(d))
                    .map_err(model_error)?
                    .damped_nutation
            }
            _ => None,
        };
        Ok(Probe {
            modes,
            rigid,
            damped_nutation,
        })
    };
    let refinement = Refinement {
        mass: &built.system.m,
        solve: &solve,
        growing_vectors,
    };
    let Ranges {
        ranges: instability_ranges,
        unrefined_edges,
    } = refinement.ranges(points, branches)?;
    if unrefined_edges > 0 {
        notes.push(format!(
            "{unrefined_edges} onset(s) or end(s) of the instability ranges were not bisected \
             between sweep points (the refinement's budget of {MAX_REFINED_EDGES} edges, or \
             the root not found again between them): those ranges give their sweep points only"
        ));
    }
    Ok(instability_ranges)
}

/// The coupled error estimate from the coarsened satellites; as the clamped estimate, one
/// that fails leaves the answer without it (a note), never fails it.
fn satellite_error_estimate(
    built: &crate::solver::satellite::Satellite,
    points: &mut [SatellitePoint],
    wanted: usize,
    notes: &mut Vec<String>,
) -> Result<Option<crate::analysis::result::ErrorEstimateFacts>, RunError> {
    if built.coarser.is_empty() {
        notes.push(
            "no coupled error estimate: the coarser boom models could not be made (order 1 on \
             one element, or a factorization that failed)"
                .to_string(),
        );
        return Ok(None);
    }
    match coupled_error_estimate(&built.coarser, points, wanted) {
        Ok(facts) => Ok(facts),
        Err(e @ RunError::Cancelled { .. }) => Err(e),
        Err(e) => {
            notes.push(format!(
                "no coupled error estimate ({e}): the frequencies are reported without one"
            ));
            Ok(None)
        }
    }
}

/// Which principal axis the spin axis is (the third principal inertia is about it).
fn spin_axis_kind(layout: &Layout) -> SpinAxisKind {
    let [i1, i2, i3] = layout.inertias_kg_m2;
    let spin_axis_is = if i3 >= i1.max(i2) {
        SpinAxisKind::Major
    } else if i3 <= i1.min(i2) {
        SpinAxisKind::Minor
    } else {
        SpinAxisKind::Intermediate
    };
    spin_axis_is
}

/// The undamped roots that grow at a point, named: `nutation`, `tilt`, `coupled mode k`
/// (1-based among the reported ones) or one above them.
fn growing_root_names(
    modes: &SatelliteModes,
    rigid: &RigidRoots,
    kept: &[(usize, &SatelliteMode)],
) -> Vec<String> {
    let mut growing_roots = Vec::new();
    for (i, m) in modes.modes.iter().enumerate() {
        if m.lambda.re > modes.tolerance {
            growing_roots.push(if rigid.nutation == Some(i) {
                "nutation".to_string()
            } else if rigid.tilt == Some(i) {
                "tilt".to_string()
            } else {
                match kept.iter().position(|(k, _)| *k == i) {
                    Some(p) => format!("coupled mode {}", p + 1),
                    None => "a coupled mode above the reported ones".to_string(),
                }
            });
        }
    }
    growing_roots
}

/// What a coupled mode's result needs beyond the mode: the satellite, where its booms sit,
/// the hub, the spin rate and the damping.
struct PointContext<'a> {
    built: &'a crate::solver::satellite::Satellite,
    mounts: &'a [BoomMount],
    hub: &'a MassProperties,
    spin_rad_s: f64,
    free: bool,
    d_matrix: Option<&'a faer::Mat<f64>>,
}

impl PointContext<'_> {
    /// The result of reported coupled mode `k` (0-based) with its shares, branch, family and
    /// class: whirl, damping ratio, root reactions and the hub's motion.
    fn mode_result(
        &self,
        k: usize,
        m: &SatelliteMode,
        (hub_share, hub_tilt_share, hub_spin_share): (f64, f64, f64),
        branch: usize,
        symmetry_family: Option<usize>,
        class: Option<&(String, String)>,
    ) -> SatelliteModeResult {
        let (built, spin) = (self.built, self.spin_rad_s);
        let w = if m.tilt_share > TILT_SHARE_FLOOR {
            whirl(&m.vector, m.lambda)
        } else {
            Whirl::Undefined
        };
        let loads = boom_root_reactions(
            &built.system,
            &built.components,
            self.mounts,
            self.hub,
            spin,
            m.lambda,
            &m.vector,
        );
        let moves_hub = loads.as_ref().filter(|_| self.free);
        let damping_ratio = self.d_matrix.and_then(|d| {
            first_order_real_part(&built.system, d, spin, m.lambda, &m.vector)
                .map(|re| -re / m.lambda.norm())
        });
        SatelliteModeResult {
            index: k + 1,
            frequency_hz: hz(m.lambda.im),
            real_part_rad_s: m.lambda.re,
            stability: Stability::from(m.verdict),
            hub_share,
            hub_tilt_share,
            hub_spin_share,
            branch,
            rigid_share: m.rigid_share,
            symmetry_family,
            class: class.map(|c| c.0.clone()),
            class_label: class.map(|c| c.1.clone()),
            whirl: whirl_name(w),
            inertial_frequency_hz: inertial_frequency(m.lambda.im, spin, w).map(hz),
            error_estimate: None,
            damping_ratio,
            log_decrement: damping_ratio
                .filter(|z| z.abs() < 1.0)
                .map(|z| 2.0 * PI * z / (1.0 - z * z).sqrt()),
            boom_root_reactions: loads
                .as_ref()
                .map(|l| l.reactions.iter().map(RootReactionResult::from).collect())
                .unwrap_or_default(),
            hub_translation_m_per_m: moves_hub.map(|l| l.hub_translation_m_per_m),
            hub_rotation_rad_per_m: moves_hub.map(|l| l.hub_rotation_rad_per_m),
        }
    }
}

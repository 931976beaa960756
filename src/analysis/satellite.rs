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

/// One boom of the satellite: its own request (the request's boom with this boom's
/// overrides, no satellite, the hub to be set from the layout) and its mount.
#[derive(Clone, Debug)]
pub(crate) struct BoomOnHub {
    pub request: AnalysisRequest,
    pub mount: BoomMount,
}

fn unit(v: [f64; 3]) -> Vector3<f64> {
    let v = Vector3::from(v);
    v / v.norm()
}

/// The spin axis of the satellite (unit, satellite frame).
pub(crate) fn spin_axis(sat: &SatelliteInput) -> Vector3<f64> {
    unit(sat.spin_axis)
}

/// The direction of a pattern's first boom when the request gives none: the satellite axis
/// least aligned with the spin axis, made perpendicular to it.
pub(crate) fn default_first_direction(n: &Vector3<f64>) -> Vector3<f64> {
    let axes = [Vector3::x(), Vector3::y(), Vector3::z()];
    let e = axes
        .iter()
        .min_by(|a, b| a.dot(n).abs().total_cmp(&b.dot(n).abs()))
        .copied()
        .unwrap_or_else(Vector3::x);
    (e - n * n.dot(&e)).normalize()
}

/// The boom frame of a boom along `direction` on a satellite spinning about `n`: columns
/// `x = n` (the spin axis, the request's default `hub.spin_axis`), `y = direction`,
/// `z = x cross y`. An axial boom (`direction` along `n`, validation allows round-off only):
/// `y = +-n`, `x` the default first direction normal to `n`, `z = x cross y`.
fn frame(n: &Vector3<f64>, direction: &Vector3<f64>) -> Matrix3<f64> {
    let along = n.dot(direction);
    if (direction - n * along).norm() < 0.5 * direction.norm() {
        let y = n * along.signum();
        let x = default_first_direction(n);
        return Matrix3::from_columns(&[x, y, x.cross(&y)]);
    }
    // The direction made exactly perpendicular (validation allows round-off only).
    let d = (direction - n * along).normalize();
    Matrix3::from_columns(&[*n, d, n.cross(&d)])
}

/// The spin axis in a boom's frame as its clamped request gives it: `x` for a radial boom,
/// `+-y` for an axial one (docs/theory.md section 4.8).
fn clamped_axis(layout: &Layout, b: usize) -> [f64; 3] {
    let a = layout.axis_in_boom[b];
    if a.y.abs() > 0.5 {
        [0.0, a.y.signum(), 0.0]
    } else {
        [1.0, 0.0, 0.0]
    }
}

/// The booms of a validated satellite, in order.
pub(crate) fn booms(req: &AnalysisRequest, sat: &SatelliteInput) -> Vec<BoomOnHub> {
    let n = spin_axis(sat);
    let mut base = req.clone();
    base.satellite = None;
    base.hub = HubInput::default();
    let mut out = Vec::new();
    if let Some(list) = &sat.booms {
        for b in list {
            let mut r = base.clone();
            if let Some(x) = &b.boom {
                r.boom = x.clone();
            }
            if let Some(x) = &b.material {
                r.material = x.clone();
            }
            if let Some(x) = &b.tip_load {
                r.tip_load = x.clone();
            }
            if let Some(x) = &b.expansion {
                r.model.expansion = x.clone();
            }
            if let Some(x) = &b.elements {
                r.model.elements = x.clone();
            }
            let d = unit(b.direction);
            out.push(BoomOnHub {
                request: r,
                mount: BoomMount {
                    root_m: Vector3::from(b.root_m),
                    frame: frame(&n, &d),
                },
            });
        }
    } else if let Some(p) = &sat.boom_pattern {
        let d0 = p
            .first_direction
            .map(unit)
            .unwrap_or_else(|| default_first_direction(&n));
        let d0 = (d0 - n * n.dot(&d0)).normalize();
        let t = n.cross(&d0);
        for k in 0..p.count {
            let phi = 2.0 * PI * k as f64 / p.count as f64;
            let d = d0 * phi.cos() + t * phi.sin();
            out.push(BoomOnHub {
                request: base.clone(),
                mount: BoomMount {
                    root_m: d * p.radius_m,
                    frame: frame(&n, &d),
                },
            });
        }
    }
    out
}

/// The hub's mass properties about the satellite frame's origin.
pub(crate) fn hub_properties(sat: &SatelliteInput) -> MassProperties {
    let j = Matrix3::from_fn(|i, k| sat.hub.inertia_kg_m2[i][k]);
    // Symmetrized: validation allows round-off asymmetry only.
    let j = (j + j.transpose()) / 2.0;
    MassProperties::from_inertia(sat.hub.mass_kg, Vector3::from(sat.hub.centre_of_mass_m), j)
}

/// A boom's rigid mass properties about its root (boom frame), tip body included, without
/// building its model.
fn boom_rigid_properties(r: &AnalysisRequest) -> MassProperties {
    let spec = model_spec(r);
    let mut p = boom_properties_of_spec(&spec);
    if let Some(t) = tip_body(r, p.mass_kg) {
        p = p.plus(&MassProperties::of_tip(
            &t,
            Vector3::new(0.0, spec.length_m, 0.0),
        ));
    }
    p
}

/// The layout of the undeformed satellite (centre of mass, principal axes, each boom's base
/// radius): the principal-axis and radial checks of validation.
pub(crate) fn layout(sat: &SatelliteInput, booms: &[BoomOnHub]) -> Result<Layout, SatelliteError> {
    let parts: Vec<(MassProperties, BoomMount)> = booms
        .iter()
        .map(|b| (boom_rigid_properties(&b.request), b.mount))
        .collect();
    Layout::new(&hub_properties(sat), &parts, &spin_axis(sat))
}

/// The request of boom `b` clamped to the hub at its mount: base radius from the satellite's
/// spin axis, the spin axis in its frame (`x`). What the prescribed-spin analysis computes.
pub(crate) fn clamped_request(boom: &BoomOnHub, layout: &Layout, b: usize) -> AnalysisRequest {
    let mut r = boom.request.clone();
    r.hub = HubInput {
        base_radius_m: Some(layout.base_radius_m[b]),
        base_radius_ratio: None,
        spin_axis: clamped_axis(layout, b),
    };
    r
}

/// The request the rest of the result is computed for: itself without a satellite, or the
/// first boom clamped at its mount.
pub(crate) fn primary_request(req: &AnalysisRequest) -> Result<AnalysisRequest, RunError> {
    let Some(sat) = &req.satellite else {
        return Ok(req.clone());
    };
    let booms = booms(req, sat);
    let layout = layout(sat, &booms).map_err(model_error)?;
    let first = booms
        .first()
        .ok_or_else(|| model_error(SatelliteError::UnusedKind { kind: 0 }))?;
    Ok(clamped_request(first, &layout, 0))
}

fn model_error(e: SatelliteError) -> RunError {
    match e {
        SatelliteError::Eigen(e) => e.into(),
        e => RunError::Satellite(e),
    }
}

/// Indices of the distinct booms (equal requests at equal base radii share a component) and
/// each boom's kind.
fn kinds(booms: &[BoomOnHub], layout: &Layout) -> (Vec<usize>, Vec<usize>) {
    let mut first_of_kind: Vec<usize> = Vec::new();
    let mut kind_of = Vec::with_capacity(booms.len());
    for (b, boom) in booms.iter().enumerate() {
        let r0 = layout.base_radius_m[b];
        let same = first_of_kind.iter().position(|&f| {
            booms[f].request == boom.request
                && (layout.base_radius_m[f] - r0).abs() <= 1e-12 * r0.abs().max(1.0)
                && clamped_axis(layout, f) == clamped_axis(layout, b)
        });
        match same {
            Some(k) => kind_of.push(k),
            None => {
                kind_of.push(first_of_kind.len());
                first_of_kind.push(b);
            }
        }
    }
    (first_of_kind, kind_of)
}

fn whirl_name(w: Whirl) -> HubWhirl {
    match w {
        Whirl::Forward => HubWhirl::Forward,
        Whirl::Backward => HubWhirl::Backward,
        Whirl::Undefined => HubWhirl::Undefined,
    }
}

fn hz(w_rad_s: f64) -> f64 {
    w_rad_s / (2.0 * PI)
}

fn rigid_root(m: &SatelliteMode, spin_rad_s: f64, hub_share: f64, hybrid: bool) -> RigidRootResult {
    let w = whirl(&m.vector, m.lambda);
    RigidRootResult {
        frequency_hz: hz(m.lambda.im.abs()),
        real_part_rad_s: m.lambda.re,
        rigid_share: m.rigid_share,
        hub_share,
        hybrid,
        whirl: whirl_name(w),
        inertial_frequency_hz: inertial_frequency(m.lambda.im, spin_rad_s, w).map(hz),
        error_estimate: None,
    }
}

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
        let boom_modes: Vec<SatelliteModeResult> = kept
            .iter()
            .enumerate()
            .map(|(k, (_, m))| {
                let w = if m.tilt_share > TILT_SHARE_FLOOR {
                    whirl(&m.vector, m.lambda)
                } else {
                    Whirl::Undefined
                };
                let (hub_share, hub_tilt_share, hub_spin_share) = hub_shares[k];
                let loads = boom_root_reactions(
                    &built.system,
                    &built.components,
                    &mounts,
                    &hub,
                    spin,
                    m.lambda,
                    &m.vector,
                );
                let moves_hub = loads.as_ref().filter(|_| free);
                let damping_ratio = d_matrix.as_ref().and_then(|d| {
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
                    branch: branch_of[k],
                    rigid_share: m.rigid_share,
                    symmetry_family: families[k],
                    class: classes[k].as_ref().map(|c| c.0.clone()),
                    class_label: classes[k].as_ref().map(|c| c.1.clone()),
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
    let branches = tracker.finish();
    // The instability ranges, their onsets and ends bisected on the coupled model.
    let solve = |spin: f64, damped: bool| -> Result<Probe, RunError> {
        let (modes, rigid, _) = point_roots(&built.system, spin, wanted)?;
        let damped_nutation = match (damped, d_matrix.as_ref()) {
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
    } = refinement.ranges(&points, &branches)?;
    if unrefined_edges > 0 {
        notes.push(format!(
            "{unrefined_edges} onset(s) or end(s) of the instability ranges were not bisected \
             between sweep points (the refinement's budget of {MAX_REFINED_EDGES} edges, or \
             the root not found again between them): those ranges give their sweep points only"
        ));
    }
    let sweep_seconds = t1.elapsed().as_secs_f64();
    // As the clamped estimate: one that fails leaves the answer without it, never fails it.
    let error_estimate = if req.output.error_estimate {
        if built.coarser.is_empty() {
            notes.push(
                "no coupled error estimate: the coarser boom models could not be made (order 1 \
                 on one element, or a factorization that failed)"
                    .to_string(),
            );
            None
        } else {
            match coupled_error_estimate(&built.coarser, &mut points, wanted) {
                Ok(facts) => facts,
                Err(e @ RunError::Cancelled { .. }) => return Err(e),
                Err(e) => {
                    notes.push(format!(
                        "no coupled error estimate ({e}): the frequencies are reported without one"
                    ));
                    None
                }
            }
        }
    } else {
        None
    };
    let [i1, i2, i3] = layout.inertias_kg_m2;
    let spin_axis_is = if i3 >= i1.max(i2) {
        SpinAxisKind::Major
    } else if i3 <= i1.min(i2) {
        SpinAxisKind::Minor
    } else {
        SpinAxisKind::Intermediate
    };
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

/// What the rigid-body rule alone says (Euler's equations with the energy-sink argument).
fn rigid_body_rule(axis: &str, damped: bool, free: bool) -> &'static str {
    match (free, axis, damped) {
        (false, _, _) => "stable (the hub's rotation is imposed)",
        (true, "intermediate", _) => "unstable (intermediate axis: the rigid spin diverges)",
        (true, "minor", true) => "unstable (minor axis with dissipation: the nutation grows)",
        (true, "minor", false) => {
            "stable without dissipation (minor axis: any dissipation makes the nutation grow)"
        }
        (true, _, true) => "stable (major axis with dissipation: the nutation decays)",
        (true, _, false) => "stable (major axis)",
    }
}

/// The verdict over the sweep and the rule that decided it. The undamped rule first (any
/// growing root, named); then, with damping, the sign of the damped nutation's real part.
/// Where the verdict is not the rigid-body rule's, the explanation says which root made the
/// difference.
fn verdict_over(points: &[SatellitePoint], sat: &SatelliteInput, axis: &str) -> SatelliteStability {
    let free = sat.spin == SpinModelInput::Free;
    let damped = sat.damping.is_some();
    let rule_says = rigid_body_rule(axis, damped, free);
    let rigid_unstable = rule_says.starts_with("unstable");
    let undamped = points.iter().find(|p| !p.undamped_stable);
    // The damped nutation at the spin rate that decides: the first unstable, else the fastest
    // spinning point that has one.
    let growing = points
        .iter()
        .find(|p| p.damped_nutation_real_part_per_s.is_some_and(|re| re > 0.0));
    let decisive = growing.or_else(|| {
        points
            .iter()
            .rev()
            .find(|p| p.damped_nutation_real_part_per_s.is_some())
    });
    let nutation_re = decisive.and_then(|p| p.damped_nutation_real_part_per_s);
    // zeta = -sigma / |lambda|, delta = -2 pi sigma / omega_d = -sigma / f_d.
    let nutation_hz = decisive.and_then(|p| p.damped_nutation_frequency_hz);
    let (damping_ratio, log_decrement) = match (nutation_re, nutation_hz) {
        (Some(re), Some(f)) if f > 0.0 => {
            let modulus = re.hypot(2.0 * std::f64::consts::PI * f);
            (Some(-re / modulus), Some(-re / f))
        }
        _ => (None, None),
    };
    let base = SatelliteStability {
        verdict: SatelliteVerdict::Stable,
        rule: StabilityRule::Undamped,
        first_unstable_spin_rad_s: None,
        decided_by: None,
        rigid_body_rule: rule_says.to_string(),
        nutation_real_part_per_s: nutation_re,
        nutation_time_constant_s: nutation_re.filter(|re| *re != 0.0).map(|re| 1.0 / re.abs()),
        nutation_damping_ratio: damping_ratio,
        nutation_log_decrement: log_decrement,
        at_spin_rad_s: decisive.map(|p| p.spin_rad_s),
        explanation: String::new(),
    };
    if let Some(p) = undamped {
        let root = p
            .growing_roots
            .first()
            .cloned()
            .unwrap_or_else(|| "a coupled mode".to_string());
        let boom_mode = root.starts_with("coupled mode") || root.starts_with("a coupled");
        let flexible = if boom_mode {
            format!(
                "; it is a boom mode, not a rigid root: the flexible booms make the satellite \
                 unstable where the rigid-body rule says {rule_says}"
            )
        } else if !rigid_unstable {
            format!(
                "; the rigid-body rule says {rule_says}: two principal inertias nearly tie, \
                 and the booms' deformation under spin tips the balance"
            )
        } else {
            String::new()
        };
        return SatelliteStability {
            verdict: SatelliteVerdict::Unstable,
            rule: StabilityRule::Undamped,
            first_unstable_spin_rad_s: Some(p.spin_rad_s),
            decided_by: Some(root.clone()),
            explanation: format!(
                "the {root} of the undamped gyroscopic problem grows from {} rad/s (the spin axis \
                 is the {axis} axis of the whole satellite{}){flexible}",
                p.spin_rad_s,
                if axis == "intermediate" {
                    ": a rigid spin about it diverges"
                } else {
                    ""
                }
            ),
            ..base
        };
    }
    if !damped {
        let warning = if axis == "minor" && free {
            "; the spin axis is the minor axis: with any energy dissipation in the booms the \
             nutation grows (the energy-sink rule; give `satellite.damping` for its verdict)"
        } else {
            "; give `satellite.damping` for the energy-sink verdict of the nutation"
        };
        return SatelliteStability {
            explanation: format!(
                "no root of the undamped gyroscopic problem grows over the sweep{warning}"
            ),
            ..base
        };
    }
    let differs = |unstable: bool| {
        if unstable != rigid_unstable {
            format!(
                "; the rigid-body rule says {rule_says}: the flexible booms change the damped \
                 nutation's sign here"
            )
        } else {
            String::new()
        }
    };
    match growing {
        Some(p) => {
            let re = p.damped_nutation_real_part_per_s.unwrap_or(0.0);
            SatelliteStability {
                verdict: SatelliteVerdict::Unstable,
                rule: StabilityRule::EnergySink,
                first_unstable_spin_rad_s: Some(p.spin_rad_s),
                decided_by: Some("nutation".into()),
                explanation: format!(
                    "with the booms' damping the nutation grows (Re(lambda) = {re:.3e} 1/s at {} \
                     rad/s, time constant {:.3e} s): the spin axis is the {axis} axis and the \
                     booms dissipate energy at constant angular momentum{}",
                    p.spin_rad_s,
                    1.0 / re.abs().max(f64::MIN_POSITIVE),
                    differs(true)
                ),
                ..base
            }
        }
        None => {
            let judged = points
                .iter()
                .any(|p| p.damped_nutation_real_part_per_s.is_some());
            SatelliteStability {
                rule: if judged {
                    StabilityRule::EnergySink
                } else {
                    StabilityRule::Undamped
                },
                explanation: if judged {
                    format!(
                        "no root of the undamped problem grows, and with the booms' damping the \
                         nutation decays at every spinning point (the spin axis is the {axis} \
                         axis){}",
                        differs(false)
                    )
                } else {
                    format!(
                        "no root of the undamped problem grows; the damped nutation was not \
                         found at any spinning point (the spin axis is the {axis} axis)"
                    )
                },
                ..base
            }
        }
    }
}

/// Sign changes of `f_b(Omega) - EO Omega / 2 pi` between neighbouring points where branch `b`
/// Sign changes of `f_b(Omega) - EO Omega / 2 pi` between neighbouring points where branch `b`
/// is reported at both, located linearly (`campbell::coupled::linear_crossings`); the mode
/// index is the branch's at the first point.
fn crossings(
    points: &[SatellitePoint],
    branches: &[SatelliteBranch],
    orders: &[u32],
) -> Vec<SatelliteCrossing> {
    let spins: Vec<f64> = points.iter().map(|p| p.spin_rad_s).collect();
    let mut out = Vec::new();
    for &eo in orders {
        // The tilt is at `Omega` by definition (the angular momentum fixed in space): on EO 1
        // at every spin rate, never a resonance.
        for b in branches.iter().filter(|b| b.label != "tilt") {
            for (p, spin, frequency_hz) in linear_crossings(&spins, &b.frequency_hz, eo) {
                out.push(SatelliteCrossing {
                    engine_order: eo,
                    branch: b.id,
                    branch_label: b.label.clone(),
                    mode_index: points[p]
                        .modes
                        .iter()
                        .find(|m| m.branch == b.id)
                        .map_or(0, |m| m.index),
                    spin_rad_s: spin,
                    frequency_hz,
                });
            }
        }
    }
    out.sort_by(|a, b| a.spin_rad_s.total_cmp(&b.spin_rad_s));
    out
}

/// Each kept mode's class on the boom that moves most, as (short label, label with shares):
/// `bending-z 2` is the second mode of that class among the point's modes of the same
/// symmetry family (equal booms) or among all of them; `None` where no classifier applies.
pub(crate) fn coupled_classes(
    built: &crate::solver::satellite::Satellite,
    kept: &[(usize, &SatelliteMode)],
    families: &[Option<usize>],
) -> Vec<Option<(String, String)>> {
    let mut seen = std::collections::BTreeMap::<(Option<usize>, &'static str), usize>::new();
    kept.iter()
        .zip(families)
        .map(|((_, m), family)| {
            let c = boom_class(
                &built.system,
                &built.components,
                &built.classifiers,
                &m.vector,
            )?;
            let n = seen.entry((*family, c.class.dominant_name())).or_default();
            *n += 1;
            Some((c.class.short_label(*n), c.class.label(*n)))
        })
        .collect()
}

/// What the tracker records of one point's boom modes besides their vectors, per mode.
#[derive(Clone, Copy)]
struct PointFacts<'a> {
    families: &'a [Option<usize>],
    frequencies: &'a [f64],
    classes: &'a [Option<(String, String)>],
    hub_shares: &'a [(f64, f64, f64)],
}

/// The coupled branches as the sweep goes: each point's boom modes continue the previous
/// point's by MAC (`campbell::coupled::continuations`), the rigid roots have branches of
/// their own (identified at each point, section 5 of docs/satellite.md).
struct BranchTracker {
    points: usize,
    branches: Vec<SatelliteBranch>,
    families: Vec<Vec<usize>>,
    previous: Vec<Vec<c64>>,
    previous_hz: Vec<f64>,
    previous_branch: Vec<usize>,
    /// Per branch, the hub share of each of its points (their mean is the branch's).
    hub_shares: Vec<Vec<f64>>,
}

impl BranchTracker {
    fn new(points: usize) -> BranchTracker {
        BranchTracker {
            points,
            branches: Vec::new(),
            families: Vec::new(),
            previous: Vec::new(),
            previous_hz: Vec::new(),
            previous_branch: Vec::new(),
            hub_shares: Vec::new(),
        }
    }

    fn open(&mut self, label: String, class: String) -> usize {
        let id = self.branches.len();
        self.branches.push(SatelliteBranch {
            id,
            label,
            class,
            hub_share: 0.0,
            symmetry_family: None,
            frequency_hz: vec![None; self.points],
            min_mac: None,
        });
        self.families.push(Vec::new());
        self.hub_shares.push(Vec::new());
        id
    }

    /// The branches of one point's boom modes.
    fn follow(
        &mut self,
        m: &faer::Mat<f64>,
        point: usize,
        vectors: Vec<Vec<c64>>,
        facts: &PointFacts<'_>,
    ) -> Vec<usize> {
        let PointFacts {
            families,
            frequencies,
            classes,
            hub_shares,
        } = *facts;
        let joins = continuations(m, &self.previous, &self.previous_hz, &vectors, frequencies);
        let mut ids = Vec::with_capacity(vectors.len());
        for (k, join) in joins.iter().enumerate() {
            let id = match join {
                Some((i, mac)) => {
                    let id = self.previous_branch[*i];
                    let b = &mut self.branches[id];
                    b.min_mac = Some(b.min_mac.map_or(*mac, |x: f64| x.min(*mac)));
                    id
                }
                None => {
                    let n = self
                        .branches
                        .iter()
                        .filter(|b| b.label.starts_with("coupled"))
                        .count();
                    let class = classes[k]
                        .as_ref()
                        .map_or_else(|| "coupled".to_string(), |c| c.0.clone());
                    self.open(format!("coupled branch {}", n + 1), class)
                }
            };
            self.branches[id].frequency_hz[point] = Some(frequencies[k]);
            self.hub_shares[id].push(hub_shares[k].0);
            if let Some(f) = families[k] {
                self.families[id].push(f);
            }
            ids.push(id);
        }
        self.previous = vectors;
        self.previous_hz = frequencies.to_vec();
        self.previous_branch = ids.clone();
        ids
    }

    /// A rigid root's frequency at one point, on its own branch.
    fn rigid(&mut self, label: &str, point: usize, frequency_hz: f64, hub_share: f64) {
        let id = match self.branches.iter().position(|b| b.label == label) {
            Some(id) => id,
            None => self.open(label.to_string(), label.to_string()),
        };
        self.branches[id].frequency_hz[point] = Some(frequency_hz);
        self.hub_shares[id].push(hub_share);
    }

    /// The branches, each with its most common family in its label.
    fn finish(mut self) -> Vec<SatelliteBranch> {
        for (b, shares) in self.branches.iter_mut().zip(&self.hub_shares) {
            if !shares.is_empty() {
                b.hub_share = shares.iter().sum::<f64>() / shares.len() as f64;
            }
        }
        for (b, fams) in self.branches.iter_mut().zip(&self.families) {
            let mut counts = std::collections::BTreeMap::<usize, usize>::new();
            for f in fams {
                *counts.entry(*f).or_default() += 1;
            }
            b.symmetry_family = counts
                .iter()
                .max_by_key(|(f, c)| (**c, std::cmp::Reverse(**f)))
                .map(|(f, _)| *f);
            if let (Some(f), true) = (b.symmetry_family, b.label.starts_with("coupled")) {
                b.label = format!("{} (family {f})", b.label);
            }
        }
        self.branches
    }
}

//! The result assembled from the driver's stages: solver values converted into the result
//! schema (`From` conversions), then the notes.

use super::accuracy::Accuracy;
use super::notes;
use super::plan::torsion_min_order;
use super::plan::Plan;
use super::request::{ElementKindInput, ExpansionFamily, PrestressModel, TipLoadIntroduction};
use super::result::*;
use super::stages::{Basis, Critical, Sweep, SOLVER_VERSION};
use crate::solver::campbell::SweepPoint;
use crate::solver::post::classify::MotionClass;
use crate::solver::qep::dense::Verdict;
use crate::solver::{
    BeamModel, CentrifugalStatics, ElementKind, Grading, ModeClass, Prestress, SpinStiffnessPart,
    SpinningSystem, TipBody,
};
use std::f64::consts::PI;

pub(crate) use super::result::Timings;

/// The whole result of a run: one argument per stage's output.
#[allow(clippy::too_many_arguments)]
pub(crate) fn result(
    plan: &Plan<'_>,
    sys: &SpinningSystem<'_>,
    basis: &Basis,
    sweep: &Sweep,
    critical: &Critical,
    statics: &CentrifugalStatics,
    mode_shapes: Vec<ModeShapeSet>,
    timings: Timings,
    accuracy: Option<&Accuracy>,
) -> AnalysisResult {
    let mut spin_points: Vec<SpinPoint> = (0..sweep.points.len())
        .map(|p| spin_point(sweep, p))
        .collect();
    if let Some(a) = accuracy {
        a.annotate(&mut spin_points);
    }
    let error_estimate = accuracy.map(|a| a.facts(&spin_points));
    let branches = branches(sweep, &spin_points);
    let critical_speeds = critical_speeds(critical, sweep, &branches);
    let linearization = notes::linearization(sys.model, statics);
    let mut notes = notes::notes(plan, sys, basis, critical, &critical_speeds, &linearization);
    notes.extend(notes::tracking_notes(sweep, critical));
    notes.extend(notes::spin_sensitivity(&spin_points));
    notes.extend(error_estimate.as_ref().map(notes::error_estimate));
    let static_response = static_response(statics, linearization.is_some());
    let mut model = model_facts(plan, sys, basis, sweep, timings);
    model.error_estimate = error_estimate;
    AnalysisResult {
        solver_version: SOLVER_VERSION.to_string(),
        model,
        spin_points,
        branches,
        critical_speeds,
        static_response: Some(static_response),
        mode_shapes,
        notes,
        partial: None,
        satellite: None,
    }
}

fn static_response(s: &CentrifugalStatics, doubtful: bool) -> StaticResponse {
    let arr = |v: &nalgebra::Vector3<f64>| [v.x, v.y, v.z];
    StaticResponse {
        spin_rad_s: s.spin_rad_s,
        tip_deflection_m: arr(&s.tip_displacement_m),
        tip_deflection_transverse_m: CentrifugalStatics::transverse_m(&s.tip_displacement_m),
        tip_deflection_stiffened_m: s.stiffened_tip_displacement_m.as_ref().map(arr),
        root_reaction_force_n: arr(&s.root_force_n),
        root_reaction_moment_n_m: arr(&s.root_moment_n_m),
        linearization_doubtful: doubtful,
    }
}

fn model_facts(
    plan: &Plan<'_>,
    sys: &SpinningSystem<'_>,
    basis: &Basis,
    sweep: &Sweep,
    timings: Timings,
) -> ModelFacts {
    let model = sys.model;
    let rb = &basis.rb;
    let r0 = plan.hub.base_radius_m;
    let axis = sys.setup.hub.unit_axis();
    let (max_residual, max_residual_spin_rad_s) = basis.worst_residual;
    debug_assert_eq!(
        max_residual,
        sweep
            .points
            .iter()
            .flat_map(|p| p.residuals.iter().copied())
            .fold(0.0f64, f64::max)
    );
    ModelFacts {
        dofs: sys.dim(),
        boom_mass_kg: model.boom_mass_kg(),
        length_m: model.spec.length_m,
        section: SectionFacts::from(model),
        expansion: ExpansionFacts::from(model),
        elements: ElementFacts::from(model),
        rotation: RotationFacts {
            base_radius_m: r0,
            base_radius_ratio: r0 / model.spec.length_m,
            spin_axis: [axis.x, axis.y, axis.z],
            prestress: sys.setup.prestress.into(),
            tip_load_introduction: sys
                .setup
                .tip
                .and(tip_load_introduction(sys.setup.prestress)),
            coriolis: plan.coriolis,
            reduced_basis_vectors: rb.len(),
            reduced_basis_anchors_rad_s: rb.anchors_rad_s.clone(),
            max_residual,
            max_residual_spin_rad_s,
        },
        tip_load: sys
            .setup
            .tip
            .map(|b| TipLoadFacts::of(&b, model.boom_mass_kg(), plan.tip_edges())),
        eigen_solver: format!(
            "reduced basis ({} vectors: undamped modes by {} at {} spin rate(s){}) + \
             structure-preserving dense QEP",
            rb.len(),
            plan.eigen.method_for(sys.dim()).name(),
            rb.anchors_rad_s.len(),
            if plan.coriolis {
                ", static K_2 and Coriolis Krylov vectors"
            } else {
                ", static K_2 Krylov vectors"
            }
        ),
        timings_s: timings,
        error_estimate: None,
    }
}

impl From<&BeamModel> for SectionFacts {
    fn from(model: &BeamModel) -> Self {
        let p = &model.properties;
        SectionFacts {
            area_m2: p.area_m2,
            second_moment_x_m4: p.second_moment_x_m4,
            second_moment_z_m4: p.second_moment_z_m4,
            product_moment_xz_m4: p.product_moment_xz_m4,
            centroid_offset_m: model.quadrature.centroid_in_shape_m,
            quadrature_points: model.quadrature.len(),
        }
    }
}

impl From<&BeamModel> for ExpansionFacts {
    fn from(model: &BeamModel) -> Self {
        ExpansionFacts {
            family: ExpansionFamily::Taylor,
            order: model.spec.order,
            functions: model.basis.len,
            poisson_locking_fix_applied: model.poisson_correction,
            gram_condition: model.basis.gram_condition,
            torsion_min_order: torsion_min_order(model),
            torsion_resolved: model.spec.order >= torsion_min_order(model),
        }
    }
}

impl From<&BeamModel> for ElementFacts {
    fn from(model: &BeamModel) -> Self {
        let lengths: Vec<f64> = (0..model.mesh.elements())
            .map(|e| model.mesh.element_length(e))
            .collect();
        ElementFacts {
            count: model.spec.elements,
            kind: match model.spec.element_kind {
                ElementKind::B2 => ElementKindInput::B2,
                ElementKind::B3 => ElementKindInput::B3,
                ElementKind::B4 => ElementKindInput::B4,
            },
            grading: match model.spec.grading {
                Grading::Root => MeshGrading::Root,
                Grading::Uniform => MeshGrading::Uniform,
                Grading::Ends => MeshGrading::Ends,
            },
            nodes: model.mesh.nodes(),
            shortest_m: lengths.iter().copied().fold(f64::INFINITY, f64::min),
            longest_m: lengths.iter().copied().fold(0.0, f64::max),
        }
    }
}

impl TipLoadFacts {
    fn of(body: &TipBody, boom_mass_kg: f64, edges_yxz_m: [f64; 3]) -> Self {
        let j = body.inertia_about_centre();
        TipLoadFacts {
            mass_kg: body.mass_kg,
            mass_ratio: body.mass_kg / boom_mass_kg,
            size_m: edges_yxz_m,
            centre_of_mass_m: body.centre_m.into(),
            inertia_about_centre_kg_m2: std::array::from_fn(|r| std::array::from_fn(|c| j[(r, c)])),
        }
    }
}

impl From<Verdict> for Stability {
    fn from(v: Verdict) -> Self {
        match v {
            Verdict::Stable => Stability::Stable,
            Verdict::Divergent => Stability::Divergent,
            Verdict::Flutter => Stability::Flutter,
        }
    }
}

impl From<Prestress> for PrestressModel {
    /// Both consistent models are `consistent` (`tip_load_introduction` tells them apart).
    fn from(p: Prestress) -> Self {
        match p {
            Prestress::Analytic => PrestressModel::Analytic,
            Prestress::Consistent | Prestress::ConsistentRigidSection => PrestressModel::Consistent,
        }
    }
}

/// How the consistent prestress's static solve takes the tip body's load (none for the
/// analytic tension).
fn tip_load_introduction(p: Prestress) -> Option<TipLoadIntroduction> {
    match p {
        Prestress::Analytic => None,
        Prestress::Consistent => Some(TipLoadIntroduction::FreeSectionTraction),
        Prestress::ConsistentRigidSection => Some(TipLoadIntroduction::RigidSection),
    }
}

impl From<SpinStiffnessPart> for StiffnessPart {
    fn from(p: SpinStiffnessPart) -> Self {
        match p {
            SpinStiffnessPart::Prestress => StiffnessPart::Prestress,
            SpinStiffnessPart::SpinSoftening => StiffnessPart::SpinSoftening,
            SpinStiffnessPart::TipBody => StiffnessPart::TipBody,
        }
    }
}

impl From<&crate::solver::Shares> for Shares {
    fn from(s: &crate::solver::Shares) -> Self {
        Shares {
            bending_x: s[MotionClass::BendingX],
            bending_z: s[MotionClass::BendingZ],
            axial: s[MotionClass::Axial],
            torsion: s[MotionClass::Torsion],
            section_rotation: s[MotionClass::SectionRotation],
            distortion: s[MotionClass::Distortion],
            warping: s[MotionClass::Warping],
        }
    }
}

impl ModeClassResult {
    fn of(class: &ModeClass, ordinal: usize) -> Self {
        ModeClassResult {
            label: class.label(ordinal),
            dominant: class.dominant_name().to_string(),
            ordinal,
            nodes: class.nodes,
            shares: Shares::from(&class.shares),
        }
    }
}

/// The result entry of sweep point `p` (modes in frequency order, with class and branch).
fn spin_point(sweep: &Sweep, p: usize) -> SpinPoint {
    let point: &SweepPoint = &sweep.points[p];
    SpinPoint {
        spin_rad_s: point.spin_rad_s,
        modes: point
            .modes
            .iter()
            .enumerate()
            .map(|(k, m)| ModeResult {
                index: k + 1,
                frequency_hz: m.omega() / (2.0 * PI),
                real_part_rad_s: m.lambda.re,
                stability: point.verdicts[k].into(),
                branch: sweep.branch[p][k],
                flutter_partner_branch: point.partners[k].and_then(|j| {
                    let n = point.modes.len();
                    if j < n {
                        Some(sweep.branch[p][j])
                    } else {
                        sweep.tracking.spare_branch[p].get(j - n).copied().flatten()
                    }
                }),
                residual: point.residuals[k],
                class: ModeClassResult::of(&sweep.classes[p][k], sweep.ordinals[p][k]),
                spin_stiffness_sensitivity: sweep.sensitivities[p][k].map(|s| {
                    SpinSensitivityResult {
                        total: s.total,
                        largest_part: s.largest_part.into(),
                        largest_part_sensitivity: s.largest_part_sensitivity,
                        largest_part_over_net_stiffness: s.largest_part_over_net,
                    }
                }),
                error_estimate: None,
                whirl: sweep.whirls[p][k]
                    .map(|w| WhirlResult::of(&w, m.omega() / (2.0 * PI), point.spin_rad_s)),
                participation: sweep.participations[p][k]
                    .map(|x| ParticipationResult::of(&x, &sweep.rigid_mass)),
                root_reaction: sweep.reactions[p][k].as_ref().map(RootReactionResult::from),
            })
            .collect(),
    }
}

impl From<crate::solver::campbell::tracking::BranchEnd> for BranchEnd {
    fn from(e: crate::solver::campbell::tracking::BranchEnd) -> Self {
        use crate::solver::campbell::tracking::BranchEnd as E;
        match e {
            E::Sweep => BranchEnd::Sweep,
            E::Window => BranchEnd::Window,
            E::MacFloor => BranchEnd::MacFloor,
        }
    }
}

/// Each branch through the sweep, labelled by the short label of its first reported mode and
/// of its mode at every point.
fn branches(sweep: &Sweep, points: &[SpinPoint]) -> Vec<Branch> {
    let t = &sweep.tracking;
    (0..sweep.min_mac.len())
        .map(|b| {
            let (first, last) = (t.first_point[b], t.last_point[b]);
            let mut br = Branch {
                id: b,
                label: String::new(),
                frequency_hz: Vec::with_capacity(points.len()),
                real_part_rad_s: Vec::with_capacity(points.len()),
                mode_index: Vec::with_capacity(points.len()),
                min_mac: sweep.min_mac[b],
                labels: Vec::with_capacity(points.len()),
                join_mac: Vec::with_capacity(points.len()),
                first_point: first,
                last_point: last,
                from_rad_s: points[first].spin_rad_s,
                to_rad_s: points[last].spin_rad_s,
                starts: t.starts[b].into(),
                ends: t.ends[b].into(),
            };
            for (p, point) in points.iter().enumerate() {
                if let Some(k) = point.modes.iter().position(|m| m.branch == b) {
                    let m = &point.modes[k];
                    let short = sweep.classes[p][k].short_label(sweep.ordinals[p][k]);
                    if br.label.is_empty() {
                        br.label = short.clone();
                    }
                    br.labels.push(short);
                    br.frequency_hz.push(m.frequency_hz);
                    br.real_part_rad_s.push(m.real_part_rad_s);
                    br.mode_index.push(m.index);
                    br.join_mac.push(t.join_mac[p][k].unwrap_or(f64::NAN));
                } else {
                    br.labels.push(String::new());
                    br.frequency_hz.push(f64::NAN);
                    br.real_part_rad_s.push(f64::NAN);
                    br.mode_index.push(0);
                    br.join_mac.push(f64::NAN);
                }
            }
            br
        })
        .collect()
}

fn critical_speeds(critical: &Critical, sweep: &Sweep, branches: &[Branch]) -> CriticalSpeeds {
    let label_of_branch = |b: usize| {
        branches
            .get(b)
            .map_or_else(String::new, |br| br.label.clone())
    };
    CriticalSpeeds {
        divergence: critical
            .divergences
            .iter()
            .map(|(d, class)| DivergenceSpeed {
                spin_rad_s: d.spin_rad_s,
                label: class.label(1),
            })
            .collect(),
        resonances: critical
            .crossings
            .iter()
            .map(|c| Resonance {
                engine_order: c.engine_order,
                branch: c.branch,
                label: label_of_branch(c.branch),
                spin_rad_s: c.spin_rad_s,
                frequency_hz: c.frequency_hz,
            })
            .collect(),
        instability_ranges: critical
            .unstable
            .iter()
            .map(|r| InstabilityRange {
                kind: r.verdict.into(),
                branch: r.branch,
                from_rad_s: sweep.points[r.first].spin_rad_s,
                to_rad_s: sweep.points[r.last].spin_rad_s,
                partner_branch: r.partner,
                onset_rad_s: r.onset_rad_s,
                end_rad_s: r.end_rad_s,
                between_sweep_points: r.between_points,
            })
            .collect(),
        rejected_crossings: critical.rejected_crossings,
        divergent_modes_at_max_spin: critical.divergent_modes_at_max,
        searched_up_to_rad_s: critical.searched_up_to_rad_s,
    }
}

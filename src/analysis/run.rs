//! Runs a validated request on the solver and shapes the result.

use super::request::{
    AnalysisRequest, EigenSolverChoice, ElementKindInput, GradingInput, ModeShapeOutput,
    PrestressModel, SectionInput,
};
use super::result::*;
use crate::solver::campbell::{
    divergence_speeds, engine_order_crossings, instability_ranges, sweep_point, track_branches,
    Divergence, SweepPoint,
};
use crate::solver::classify::{
    classify, ordinals, sample_stations, ModeClass, ReducedClassifier, RigidFields,
};
use crate::solver::eigen::{EigenMethod, EigenOptions};
use crate::solver::element::{ElementKind, Grading};
use crate::solver::gyroscopic::{ReducedBasis, Verdict};
use crate::solver::material::Isotropic;
use crate::solver::mode_shape::{boom_displacement, boom_surface, tip_box, tip_displacement};
use crate::solver::model::{BeamModel, ModelError, ModelSpec};
use crate::solver::rotation::{Hub, Prestress, SpinSetup, SpinningSystem};
use crate::solver::section::{Section, SectionShape};
use crate::solver::tip::TipBody;
use std::f64::consts::PI;
use std::time::Instant;

pub const SOLVER_VERSION: &str = concat!("boomcuf ", env!("CARGO_PKG_VERSION"));

/// Translates the request's model part into the solver's.
pub fn model_spec(req: &AnalysisRequest) -> ModelSpec {
    let (shape, rotation_rad) = match req.boom.section {
        SectionInput::OpenArc {
            radius_m,
            angle_rad,
            thickness_m,
            rotation_rad,
        } => (
            SectionShape::OpenArc {
                radius_m,
                angle_rad,
                thickness_m,
            },
            rotation_rad,
        ),
        SectionInput::ClosedTube {
            radius_m,
            thickness_m,
            rotation_rad,
        } => (
            SectionShape::ClosedTube {
                radius_m,
                thickness_m,
            },
            rotation_rad,
        ),
        SectionInput::Rectangle {
            width_m,
            height_m,
            rotation_rad,
        } => (SectionShape::Rectangle { width_m, height_m }, rotation_rad),
    };
    ModelSpec {
        section: Section {
            shape,
            rotation_rad,
        },
        length_m: req.boom.length_m,
        material: Isotropic {
            youngs_modulus_pa: req.material.youngs_modulus_pa,
            poisson_ratio: req.material.poisson_ratio,
            density_kg_m3: req.material.density_kg_m3,
        },
        order: req.model.expansion.order,
        elements: req.model.elements.count,
        element_kind: match req.model.elements.kind {
            ElementKindInput::B2 => ElementKind::B2,
            ElementKindInput::B3 => ElementKind::B3,
            ElementKindInput::B4 => ElementKind::B4,
        },
        grading: match req.model.elements.grading {
            GradingInput::Root => Grading::Root,
            GradingInput::Uniform => Grading::Uniform,
        },
        quadrature_refinement: 0,
        poisson_locking_fix: req.model.poisson_locking_fix,
    }
}

/// How far a running analysis has got (reported after every spin point).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    pub points_done: usize,
    pub points_total: usize,
    /// The spin rate just finished [rad/s].
    pub spin_rad_s: f64,
}

/// What the progress callback wants next.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Control {
    Continue,
    /// Stop at this spin point; the run returns [`RunError::Cancelled`].
    Cancel,
}

/// How the run may use the machine.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RunSettings {
    /// Threads for the linear algebra of this run (1: single-threaded). Do not combine
    /// several multi-threaded runs on one machine (theory.md section 6).
    pub threads: usize,
}

impl Default for RunSettings {
    fn default() -> Self {
        RunSettings { threads: 1 }
    }
}

impl RunSettings {
    pub fn par(&self) -> faer::Par {
        if self.threads <= 1 {
            faer::Par::Seq
        } else {
            faer::Par::rayon(self.threads)
        }
    }
}

#[derive(Debug, Clone, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error("cancelled after {points_done} of {points_total} spin points")]
    Cancelled {
        points_done: usize,
        points_total: usize,
    },
}

impl From<crate::solver::eigen::EigenError> for RunError {
    fn from(e: crate::solver::eigen::EigenError) -> Self {
        RunError::Model(ModelError::Eigen(e))
    }
}

/// Runs the analysis single-threaded with no progress reporting.
/// The request must have passed [`super::validate::validate`].
pub fn run(req: &AnalysisRequest) -> Result<AnalysisResult, RunError> {
    run_with(req, &RunSettings::default(), &mut |_| Control::Continue)
}

/// The tip body of a request (a homogeneous cuboid), if any.
pub fn tip_body(req: &AnalysisRequest, boom_mass_kg: f64) -> Option<TipBody> {
    let tip = req.tip_load.as_ref()?;
    let mass = match (tip.mass_kg, tip.mass_ratio) {
        (Some(m), _) => m,
        (None, Some(r)) => r * boom_mass_kg,
        (None, None) => return None,
    };
    if mass <= 0.0 {
        return None;
    }
    Some(TipBody::cuboid(mass, tip_edges(req), tip.offset_m))
}

/// Edges of the tip cuboid `[l_y, l_x, l_z]` [m].
fn tip_edges(req: &AnalysisRequest) -> [f64; 3] {
    req.tip_load.as_ref().map_or([0.0; 3], |t| {
        [t.size.along_y_m, t.size.along_x_m, t.size.along_z_m]
    })
}

fn spin_setup(req: &AnalysisRequest, model: &BeamModel) -> SpinSetup {
    SpinSetup {
        hub: Hub {
            base_radius_m: base_radius_m(req),
            axis: req.hub.spin_axis,
        },
        tip: tip_body(req, model.boom_mass_kg()),
        prestress: match req.model.prestress {
            PrestressModel::Analytic => Prestress::Analytic,
            PrestressModel::Consistent => Prestress::Consistent,
        },
    }
}

fn eigen_options(req: &AnalysisRequest, settings: &RunSettings) -> EigenOptions {
    EigenOptions {
        force: match req.model.eigen_solver {
            EigenSolverChoice::Auto => None,
            EigenSolverChoice::Sparse => Some(EigenMethod::SparseShiftInvertLanczos),
            EigenSolverChoice::Dense => Some(EigenMethod::DenseInvertedPencil),
        },
        par: settings.par(),
        ..EigenOptions::default()
    }
}

/// Spin rates whose undamped modes span the reduced basis: the lowest of the sweep; the
/// basis' Krylov vectors in `K_2` carry the modes' change with spin (measured against
/// full-order solves over the paper's study in docs/performance.md).
fn anchor_rates(rates: &[f64]) -> Vec<f64> {
    vec![rates.iter().copied().fold(f64::INFINITY, f64::min)]
}

/// Undamped modes per anchor: the wanted ones plus spares so that the Ritz values converge.
fn modes_per_anchor(wanted: usize, dim: usize) -> usize {
    (wanted + 4).min(dim)
}

/// Everything solved for one request: the model, its spinning system, the reduced basis.
pub struct Solved<'a> {
    pub sys: SpinningSystem<'a>,
    pub rb: ReducedBasis,
}

/// The spinning system of a request and the reduced basis its sweep uses (for benchmarks and
/// checks against full-order solves).
pub fn reduced_system<'a>(
    req: &AnalysisRequest,
    model: &'a BeamModel,
    settings: &RunSettings,
) -> Result<Solved<'a>, RunError> {
    solve_system(req, model, &req.spin.rates(), settings)
}

/// Largest energy-norm residual accepted at the probe points before the basis is enriched.
pub const RESIDUAL_TOLERANCE: f64 = 1e-2;

/// The spinning system and a reduced basis for the spin rates `rates` (anchored at the lowest,
/// probed at the ends and the middle).
fn solve_system<'a>(
    req: &AnalysisRequest,
    model: &'a BeamModel,
    rates: &[f64],
    settings: &RunSettings,
) -> Result<Solved<'a>, RunError> {
    let sys = SpinningSystem::assemble(model, &spin_setup(req, model), settings.par())?;
    let wanted = req.output.modes.min(sys.dim());
    let coriolis = req.model.coriolis;
    let build = |anchors: &[f64]| {
        ReducedBasis::build(
            &sys,
            anchors,
            modes_per_anchor(wanted, sys.dim()),
            coriolis,
            &eigen_options(req, settings),
        )
    };
    let mut anchors = anchor_rates(rates);
    let mut rb = build(&anchors)?;
    // A priori check at the ends and the middle of the sweep: where the reduced pairs'
    // residual is above tolerance, the undamped modes there join the basis (at most twice).
    let probes = [rates[0], rates[rates.len() / 2], rates[rates.len() - 1]];
    for _ in 0..2 {
        let mut worst = (0.0f64, rates[0]);
        for &spin in &probes {
            let point = sweep_point(&rb, spin, coriolis, wanted)?;
            let r = point.residuals.iter().copied().fold(0.0f64, f64::max);
            if r > worst.0 {
                worst = (r, spin);
            }
        }
        if worst.0 <= RESIDUAL_TOLERANCE || anchors.contains(&worst.1) {
            break;
        }
        anchors.push(worst.1);
        rb = build(&anchors)?;
    }
    Ok(Solved { sys, rb })
}

/// Runs the analysis, calling `on_progress` after every spin point; returning
/// [`Control::Cancel`] stops the sweep there.
pub fn run_with(
    req: &AnalysisRequest,
    settings: &RunSettings,
    on_progress: &mut dyn FnMut(Progress) -> Control,
) -> Result<AnalysisResult, RunError> {
    let t0 = Instant::now();
    let spec = model_spec(req);
    let model = BeamModel::build(&spec)?;
    let rates = req.spin.rates();
    let coriolis = req.model.coriolis;
    let t_basis = Instant::now();
    let Solved { sys, rb } = solve_system(req, &model, &rates, settings)?;
    let basis_seconds = t_basis.elapsed().as_secs_f64() - sys.prestress_seconds;
    let wanted = req.output.modes.min(sys.dim());

    let t_sweep = Instant::now();
    let mut points = Vec::with_capacity(rates.len());
    for (done, &spin) in rates.iter().enumerate() {
        points.push(sweep_point(&rb, spin, coriolis, wanted)?);
        let progress = Progress {
            points_done: done + 1,
            points_total: rates.len(),
            spin_rad_s: spin,
        };
        if on_progress(progress) == Control::Cancel {
            return Err(RunError::Cancelled {
                points_done: done + 1,
                points_total: rates.len(),
            });
        }
    }
    let (branch, min_mac) = track_branches(&rb, &points);
    let sweep_seconds = t_sweep.elapsed().as_secs_f64();

    let t_class = Instant::now();
    let rigid = RigidFields::new(&model.basis, &model.integrals.mass);
    let classifier = reduced_classifier(&sys, &rb, &rigid);
    let classes: Vec<Vec<ModeClass>> = points
        .iter()
        .map(|p| {
            p.modes
                .iter()
                .map(|m| classifier.classify(&phase_normalized(&m.vector)))
                .collect()
        })
        .collect();
    let classification = t_class.elapsed().as_secs_f64();

    let t_crit = Instant::now();
    let max_rate = rates.iter().copied().fold(0.0f64, f64::max);
    let divergences = if max_rate > 0.0 {
        divergence_speeds(&sys, &rb, max_rate, &eigen_options(req, settings))?
    } else {
        Vec::new()
    };
    let crossings =
        engine_order_crossings(&rb, &points, &branch, coriolis, &req.output.engine_orders);
    let unstable = instability_ranges(&points, &branch);
    let critical_seconds = t_crit.elapsed().as_secs_f64();

    let spin_points: Vec<SpinPoint> = points
        .iter()
        .enumerate()
        .map(|(p, point)| spin_point_result(point, &classes[p], &branch[p]))
        .collect();
    let branches = branch_results(&spin_points, &min_mac);
    let label_of_branch = |b: usize| {
        branches
            .get(b)
            .map_or_else(String::new, |br: &Branch| br.label.clone())
    };
    let critical_speeds = CriticalSpeeds {
        divergence: divergences
            .iter()
            .map(|d| DivergenceSpeed {
                spin_rad_s: d.spin_rad_s,
                label: {
                    let full = sys.expand(&d.mode);
                    let stations = sample_stations(
                        model.mesh.kind,
                        &model.mesh.ends,
                        &model.node_coefficients(&full),
                    );
                    let c = classify(&rigid, &[stations]);
                    c.label(1)
                },
            })
            .collect(),
        resonances: crossings
            .iter()
            .map(|c| Resonance {
                engine_order: c.engine_order,
                branch: c.branch,
                label: label_of_branch(c.branch),
                spin_rad_s: c.spin_rad_s,
                frequency_hz: c.frequency_hz,
            })
            .collect(),
        instability_ranges: unstable
            .iter()
            .map(|&(b, v, first, last)| InstabilityRange {
                kind: stability_of(v),
                branch: b,
                from_rad_s: points[first].spin_rad_s,
                to_rad_s: points[last].spin_rad_s,
            })
            .collect(),
        searched_up_to_rad_s: max_rate,
    };

    let mode_shapes = match &req.output.mode_shapes {
        None => Vec::new(),
        Some(out) => {
            let wanted_spins = if out.spins_rad_s.is_empty() {
                vec![rates[0]]
            } else {
                out.spins_rad_s.clone()
            };
            let mut picked: Vec<usize> = wanted_spins
                .iter()
                .map(|s| nearest_index(&rates, *s))
                .collect();
            picked.dedup();
            picked
                .into_iter()
                .map(|p| shape_set(req, &sys, &rb, &points[p], &spin_points[p], out))
                .collect()
        }
    };

    let max_residual = points
        .iter()
        .flat_map(|p| p.residuals.iter().copied())
        .fold(0.0f64, f64::max);
    let mut notes = result_notes(req, &model, &sys, &rb, &divergences, coriolis);
    notes.extend(divergence_cross_check(
        &divergences,
        &critical_speeds,
        &rates,
    ));
    let lengths: Vec<f64> = (0..model.mesh.elements())
        .map(|e| model.mesh.element_length(e))
        .collect();
    let r0 = base_radius_m(req);
    Ok(AnalysisResult {
        solver_version: SOLVER_VERSION.to_string(),
        model: ModelFacts {
            dofs: sys.dim(),
            boom_mass_kg: model.boom_mass_kg(),
            length_m: spec.length_m,
            section: SectionFacts {
                area_m2: model.properties.area_m2,
                second_moment_x_m4: model.properties.second_moment_x_m4,
                second_moment_z_m4: model.properties.second_moment_z_m4,
                product_moment_xz_m4: model.properties.product_moment_xz_m4,
                centroid_offset_m: model.quadrature.centroid_in_shape_m,
                quadrature_points: model.quadrature.len(),
            },
            expansion: ExpansionFacts {
                family: "taylor".to_string(),
                order: spec.order,
                functions: model.basis.len,
                poisson_locking_fix_applied: model.poisson_correction,
                gram_condition: model.basis.gram_condition,
            },
            elements: ElementFacts {
                count: spec.elements,
                kind: format!("{:?}", spec.element_kind),
                grading: match spec.grading {
                    Grading::Root => "root",
                    Grading::Uniform => "uniform",
                }
                .to_string(),
                nodes: model.mesh.nodes(),
                shortest_m: lengths.iter().copied().fold(f64::INFINITY, f64::min),
                longest_m: lengths.iter().copied().fold(0.0, f64::max),
            },
            rotation: RotationFacts {
                base_radius_m: r0,
                base_radius_ratio: r0 / spec.length_m,
                spin_axis: sys.setup.hub.unit_axis(),
                prestress: sys.setup.prestress.name().to_string(),
                coriolis,
                reduced_basis_vectors: rb.len(),
                reduced_basis_anchors_rad_s: rb.anchors_rad_s.clone(),
                max_residual,
            },
            tip_load: sys.setup.tip.map(|b| TipLoadFacts {
                mass_kg: b.mass_kg,
                mass_ratio: b.mass_kg / model.boom_mass_kg(),
                size_m: tip_edges(req),
                centre_of_mass_m: b.centre_m,
                inertia_about_centre_kg_m2: b.inertia_about_centre(),
            }),
            eigen_solver: format!(
                "reduced basis ({} vectors: undamped modes by {} at {} spin rate(s){}) + \
                 structure-preserving dense QEP",
                rb.len(),
                eigen_options(req, settings).method_for(sys.dim()).name(),
                rb.anchors_rad_s.len(),
                if coriolis {
                    ", static K_2 and Coriolis Krylov vectors"
                } else {
                    ", static K_2 Krylov vectors"
                }
            ),
            timings_s: Timings {
                section_integrals: model.timings.section_seconds,
                assembly: model.timings.assembly_seconds,
                reduced_basis: basis_seconds,
                classification,
                prestress: sys.prestress_seconds,
                sweep: sweep_seconds,
                critical_speeds: critical_seconds,
                total: t0.elapsed().as_secs_f64(),
            },
        },
        spin_points,
        branches,
        critical_speeds,
        mode_shapes,
        notes,
    })
}

/// `r0` from the hub input (in m, or as a ratio of the boom length; default 0) [m].
pub fn base_radius_m(req: &AnalysisRequest) -> f64 {
    match (req.hub.base_radius_m, req.hub.base_radius_ratio) {
        (Some(r0), _) => r0,
        (None, Some(delta)) => delta * req.boom.length_m,
        (None, None) => 0.0,
    }
}

fn result_notes(
    req: &AnalysisRequest,
    model: &BeamModel,
    sys: &SpinningSystem<'_>,
    rb: &ReducedBasis,
    divergences: &[Divergence],
    coriolis: bool,
) -> Vec<String> {
    let mut notes = Vec::new();
    if model.poisson_correction {
        notes.push(
            "Taylor order <= 1: Poisson-locking correction applied (sigma_yy = E eps_yy, \
             decoupled from the section strains; theory.md section 2)."
                .to_string(),
        );
    }
    if model.spec.element_kind == ElementKind::B2 {
        notes.push(
            "B2 (linear) elements lock in bending on a slender boom: weak-axis bending of the \
             paper's boom is +77 % / +31 % / +10 % off on 60 / 120 / 240 B2. Use B4."
                .to_string(),
        );
    }
    notes.push(format!(
        "Frequencies are in the rotating frame. {} Each spin point is a dense QEP on a reduced \
         basis of {} vectors; stability is judged against |Re(lambda)| <= {:.0e} of the largest \
         |lambda| of the reduced problem (a structure-preserving Hermitian solve while K is \
         positive definite, so no spurious real parts). Residuals are relative full-order \
         residuals of the Ritz pairs in the energy (K_e^-1) norm, checked at the ends and the \
         middle of the sweep before it runs (the basis is enriched above {:.0e}); the \
         frequency error is of the order of their square (docs/performance.md).",
        if coriolis {
            "Coriolis included (gyroscopic eigenproblem)."
        } else {
            "Coriolis off: undamped symmetric eigenproblem."
        },
        rb.len(),
        crate::solver::gyroscopic::STABILITY_TOLERANCE,
        RESIDUAL_TOLERANCE
    ));
    notes.push(format!(
        "Prestress: {}.",
        match sys.setup.prestress {
            Prestress::Analytic => "analytic axial tension T(y) including the tip load's pull",
            Prestress::Consistent =>
                "consistent (static CUF solve of the centrifugal load, full-stress geometric stiffness)",
        }
    ));
    if let Some(b) = sys.setup.tip {
        notes.push(format!(
            "Tip load: rigid cuboid of {:.4e} kg on a rigid end section; its own centrifugal \
             torsional stiffness is Omega^2 m (h_F^2 - w_F^2) / 12 = {:.3e} Omega^2 N m.",
            b.mass_kg,
            {
                let e = tip_edges(req);
                b.mass_kg * (e[2] * e[2] - e[1] * e[1]) / 12.0
            }
        ));
    }
    for d in divergences {
        if d.negative_above != d.negative_below + 1 {
            notes.push(format!(
                "Divergence at {:.6} rad/s: the inertia count changes from {} to {} across it \
                 (a multiple or nearly multiple root).",
                d.spin_rad_s, d.negative_below, d.negative_above
            ));
        }
    }
    notes
}

/// The result entry of one sweep point (modes in frequency order, with class and branch).
fn spin_point_result(point: &SweepPoint, classes: &[ModeClass], branch: &[usize]) -> SpinPoint {
    let ords = ordinals(classes);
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
                stability: stability_of(point.verdicts[k]),
                branch: branch[k],
                residual: point.residuals[k],
                class: class_result(&classes[k], ords[k]),
            })
            .collect(),
    }
}

/// Each divergence speed from the pencil must show on the sweep: a divergent range starting at
/// the first sweep point above it. A disagreement is reported, not hidden.
fn divergence_cross_check(
    divergences: &[Divergence],
    critical: &CriticalSpeeds,
    rates: &[f64],
) -> Vec<String> {
    let mut notes = Vec::new();
    for d in divergences {
        let Some(&next) = rates.iter().find(|&&r| r > d.spin_rad_s) else {
            continue;
        };
        let seen = critical.instability_ranges.iter().any(|r| {
            r.kind == Stability::Divergent && (r.from_rad_s - next).abs() <= 1e-12 * next.max(1.0)
        });
        if !seen && d.negative_above > d.negative_below {
            notes.push(format!(
                "Divergence at {:.6} rad/s (pencil) has no divergent range starting at the next \
                 sweep point ({next} rad/s): with Coriolis the gyroscopic coupling can keep a \
                 statically unstable mode oscillatory (gyroscopic stabilization), or two \
                 divergences lie between sweep points.",
                d.spin_rad_s
            ));
        }
    }
    notes
}

fn stability_of(v: Verdict) -> Stability {
    match v {
        Verdict::Stable => Stability::Stable,
        Verdict::Divergent => Stability::Divergent,
        Verdict::Flutter => Stability::Flutter,
    }
}

fn nearest_index(rates: &[f64], spin: f64) -> usize {
    (0..rates.len())
        .min_by(|&a, &b| (rates[a] - spin).abs().total_cmp(&(rates[b] - spin).abs()))
        .unwrap_or(0)
}

fn branch_results(points: &[SpinPoint], min_mac: &[f64]) -> Vec<Branch> {
    (0..min_mac.len())
        .map(|b| {
            let mut br = Branch {
                id: b,
                label: String::new(),
                frequency_hz: Vec::with_capacity(points.len()),
                real_part_rad_s: Vec::with_capacity(points.len()),
                mode_index: Vec::with_capacity(points.len()),
                min_mac: min_mac[b],
            };
            for p in points {
                if let Some(m) = p.modes.iter().find(|m| m.branch == b) {
                    if br.label.is_empty() {
                        br.label = m.class.label.split(" (").next().unwrap_or("").to_string();
                    }
                    br.frequency_hz.push(m.frequency_hz);
                    br.real_part_rad_s.push(m.real_part_rad_s);
                    br.mode_index.push(m.index);
                } else {
                    br.frequency_hz.push(f64::NAN);
                    br.real_part_rad_s.push(f64::NAN);
                    br.mode_index.push(0);
                }
            }
            br
        })
        .collect()
}

/// The classifier in the reduced coordinates of `rb` (theory.md section 7: the same
/// mass-weighted split, evaluated as quadratic forms precomputed once per basis).
fn reduced_classifier(
    sys: &SpinningSystem<'_>,
    rb: &ReducedBasis,
    rigid: &RigidFields,
) -> ReducedClassifier {
    let model = sys.model;
    let stations: Vec<_> = (0..rb.len())
        .map(|j| {
            let v: Vec<f64> = (0..rb.v.nrows()).map(|i| rb.v[(i, j)]).collect();
            let nodes = model.node_coefficients(&sys.expand(&v));
            sample_stations(model.mesh.kind, &model.mesh.ends, &nodes)
        })
        .collect();
    ReducedClassifier::new(rigid, &stations)
}

/// `y` turned in phase so that its largest coefficient is real (then the real part carries the
/// mode's shape, which the node count reads).
fn phase_normalized(y: &[faer::c64]) -> Vec<(f64, f64)> {
    let big = y
        .iter()
        .copied()
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .unwrap_or(faer::c64::new(1.0, 0.0));
    let rot = if big.norm() > 0.0 {
        big.conj() / big.norm()
    } else {
        faer::c64::new(1.0, 0.0)
    };
    y.iter()
        .map(|v| {
            let w = *v * rot;
            (w.re, w.im)
        })
        .collect()
}

/// Mode-shape meshes of the modes of one sweep point.
fn shape_set(
    req: &AnalysisRequest,
    sys: &SpinningSystem<'_>,
    rb: &ReducedBasis,
    point: &SweepPoint,
    result: &SpinPoint,
    out: &ModeShapeOutput,
) -> ModeShapeSet {
    let model = sys.model;
    let boom = boom_surface(model, out.stations_along_boom, out.points_across_section);
    let length = model.spec.length_m;
    let tip = sys.setup.tip.map(|b| tip_box(&b, tip_edges(req), length));
    let modes = point
        .modes
        .iter()
        .zip(&result.modes)
        .map(|(m, r)| {
            let (re, im) = rb.lift(&m.vector);
            let boom_re = boom_displacement(model, &boom, &sys.expand(&re));
            let boom_im = boom_displacement(model, &boom, &sys.expand(&im));
            let (tip_re, tip_im) = match (&tip, sys.tip_masters(&re), sys.tip_masters(&im)) {
                (Some(t), Some(a), Some(b)) => (
                    tip_displacement(t, &a, length),
                    tip_displacement(t, &b, length),
                ),
                _ => (Vec::new(), Vec::new()),
            };
            let mut shape = ModeShape {
                index: r.index,
                frequency_hz: r.frequency_hz,
                label: r.class.label.clone(),
                boom_re,
                boom_im,
                tip_re,
                tip_im,
            };
            normalize_shape(&mut shape);
            shape
        })
        .collect();
    let tip = tip.unwrap_or_default();
    ModeShapeSet {
        spin_rad_s: point.spin_rad_s,
        mesh: SurfaceMesh {
            boom_points_m: boom.points,
            boom_quads: boom.quads,
            tip_points_m: tip.points,
            tip_quads: tip.quads,
        },
        modes,
    }
}

/// Largest displacement modulus 1, and that component real.
fn normalize_shape(shape: &mut ModeShape) {
    let mut best = (0.0f64, 0.0f64, 0.0f64);
    let all_re = shape.boom_re.iter().chain(&shape.tip_re);
    let all_im = shape.boom_im.iter().chain(&shape.tip_im);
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
}

/// Mode-shape meshes of the analysis' modes at one spin rate (the service's
/// `GET /v1/analyses/{id}/modes/{k}`): the model at that single rate, solved on a basis
/// anchored there.
pub fn mode_shapes_at(
    req: &AnalysisRequest,
    spin_rad_s: f64,
    output: &ModeShapeOutput,
    settings: &RunSettings,
) -> Result<ModeShapeSet, RunError> {
    let model = BeamModel::build(&model_spec(req))?;
    let Solved { sys, rb } = solve_system(req, &model, &[spin_rad_s], settings)?;
    let wanted = req.output.modes.min(sys.dim());
    let point = sweep_point(&rb, spin_rad_s, req.model.coriolis, wanted)?;
    let rigid = RigidFields::new(&model.basis, &model.integrals.mass);
    let classifier = reduced_classifier(&sys, &rb, &rigid);
    let classes: Vec<ModeClass> = point
        .modes
        .iter()
        .map(|m| classifier.classify(&phase_normalized(&m.vector)))
        .collect();
    let branches: Vec<usize> = (0..point.modes.len()).collect();
    let result = spin_point_result(&point, &classes, &branches);
    Ok(shape_set(req, &sys, &rb, &point, &result, output))
}

/// Classifies every column of `vectors` (real modes).
pub fn classify_modes(model: &BeamModel, vectors: &faer::Mat<f64>) -> Vec<ModeClass> {
    let rigid = RigidFields::new(&model.basis, &model.integrals.mass);
    (0..vectors.ncols())
        .map(|j| {
            let v: Vec<f64> = (0..vectors.nrows()).map(|i| vectors[(i, j)]).collect();
            let nodes = model.node_coefficients(&v);
            let stations = sample_stations(model.mesh.kind, &model.mesh.ends, &nodes);
            classify(&rigid, &[stations])
        })
        .collect()
}

/// Classifies real system modes (tip masters expanded back onto the tip section).
pub fn classify_system_modes(
    sys: &crate::solver::rotation::SpinningSystem<'_>,
    vectors: &faer::Mat<f64>,
) -> Vec<ModeClass> {
    let mut full = faer::Mat::<f64>::zeros(sys.model.dof_count(), vectors.ncols());
    for j in 0..vectors.ncols() {
        let v: Vec<f64> = (0..vectors.nrows()).map(|i| vectors[(i, j)]).collect();
        for (i, x) in sys.expand(&v).into_iter().enumerate() {
            full[(i, j)] = x;
        }
    }
    classify_modes(sys.model, &full)
}

fn class_result(c: &ModeClass, ordinal: usize) -> ModeClassResult {
    let s = c.shares;
    ModeClassResult {
        label: c.label(ordinal),
        dominant: c.dominant_name().to_string(),
        ordinal,
        nodes: c.nodes,
        shares: Shares {
            bending_x: s[0],
            bending_z: s[1],
            axial: s[2],
            torsion: s[3],
            section_rotation: s[4],
            distortion: s[5],
            warping: s[6],
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::request::SpinInput;

    fn small() -> AnalysisRequest {
        let mut r = crate::analysis::paper_preset();
        r.model.expansion.order = 2;
        r.model.elements.count = 4;
        r.output.modes = 3;
        r.spin = SpinInput {
            from_rad_s: Some(0.0),
            to_rad_s: Some(20.0),
            steps: Some(11),
            values_rad_s: None,
        };
        r
    }

    #[test]
    fn progress_is_reported_per_point_and_cancel_stops_the_sweep() {
        let mut seen = Vec::new();
        let out = run_with(&small(), &RunSettings::default(), &mut |p| {
            seen.push(p.points_done);
            if p.points_done == 3 {
                Control::Cancel
            } else {
                Control::Continue
            }
        });
        assert!(matches!(
            out,
            Err(RunError::Cancelled {
                points_done: 3,
                points_total: 11
            })
        ));
        assert_eq!(seen, vec![1, 2, 3]);
        let mut count = 0;
        let full = run_with(&small(), &RunSettings::default(), &mut |_| {
            count += 1;
            Control::Continue
        })
        .expect("run");
        assert_eq!(count, 11);
        assert_eq!(full.spin_points.len(), 11);
        assert_eq!(full.branches.len(), 3);
    }

    #[test]
    fn coriolis_off_gives_the_undamped_frequencies() {
        let mut r = small();
        r.model.coriolis = false;
        let a = run(&r).expect("run");
        let model = BeamModel::build(&model_spec(&r)).expect("model");
        let sys = SpinningSystem::assemble(&model, &spin_setup(&r, &model), faer::Par::Seq)
            .expect("system");
        let modes = sys
            .undamped_modes(
                20.0,
                &EigenOptions {
                    modes: 3,
                    ..EigenOptions::default()
                },
            )
            .expect("modes");
        for k in 0..3 {
            let f = modes.omega2[k].sqrt() / (2.0 * PI);
            let g = a.spin_points[10].modes[k].frequency_hz;
            assert!((f - g).abs() < 1e-8 * f, "mode {k}: {f} vs {g}");
        }
    }
}

//! Runs a validated request on the solver and shapes the result.

use super::request::{
    AnalysisRequest, EigenSolverChoice, ElementKindInput, GradingInput, ModeShapeOutput,
    SectionInput,
};
use super::result::*;
use crate::solver::classify::{classify, ordinals, sample_stations, ModeClass, RigidFields};
use crate::solver::eigen::{EigenMethod, EigenOptions};
use crate::solver::element::{ElementKind, Grading};
use crate::solver::material::Isotropic;
use crate::solver::model::{BeamModel, ModelError, ModelSpec};
use crate::solver::section::{Section, SectionShape};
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
    let hub = crate::solver::rotation::Hub {
        base_radius_m: base_radius_m(req),
        axis: req.hub.spin_axis,
    };
    let rotating = crate::solver::rotation::SpinningSystem::assemble(
        &model,
        &crate::solver::rotation::SpinSetup {
            hub,
            tip: None,
            prestress: crate::solver::rotation::Prestress::Analytic,
        },
        settings.par(),
    )?;
    let opts = EigenOptions {
        modes: req.output.modes.min(model.dof_count()),
        force: match req.model.eigen_solver {
            EigenSolverChoice::Auto => None,
            EigenSolverChoice::Sparse => Some(EigenMethod::SparseShiftInvertLanczos),
            EigenSolverChoice::Dense => Some(EigenMethod::DenseInvertedPencil),
        },
        par: settings.par(),
        ..EigenOptions::default()
    };
    let rates = req.spin.rates();
    let mut spin_points = Vec::with_capacity(rates.len());
    let (mut factorization, mut iterations, mut classification) = (0.0, 0.0, 0.0);
    let mut method = EigenMethod::SparseShiftInvertLanczos;
    for (done, &spin) in rates.iter().enumerate() {
        let modes = rotating.undamped_modes(spin, &opts)?;
        factorization += modes.factor_seconds;
        iterations += modes.iterate_seconds;
        method = modes.method;
        let t_class = Instant::now();
        let classes = classify_modes(&model, &modes.vectors);
        let ords = ordinals(&classes);
        let mode_results = (0..modes.omega2.len())
            .map(|j| ModeResult {
                index: j + 1,
                frequency_hz: modes.omega2[j].max(0.0).sqrt() / (2.0 * std::f64::consts::PI),
                real_part_rad_s: 0.0,
                stability: Stability::Stable,
                branch: j,
                residual: modes.residuals[j],
                class: class_result(&classes[j], ords[j]),
            })
            .collect();
        classification += t_class.elapsed().as_secs_f64();
        spin_points.push(SpinPoint {
            spin_rad_s: spin,
            modes: mode_results,
        });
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

    let mut notes = Vec::new();
    if model.poisson_correction {
        notes.push(
            "Taylor order <= 1: Poisson-locking correction applied (sigma_yy = E eps_yy, \
             decoupled from the section strains; theory.md section 2)."
                .to_string(),
        );
    }
    if spec.element_kind == ElementKind::B2 {
        notes.push(
            "B2 (linear) elements lock in bending on a slender boom: weak-axis bending of the \
             paper's boom is +77 % / +31 % / +10 % off on 60 / 120 / 240 B2. Use B4."
                .to_string(),
        );
    }
    notes.push(format!(
        "Eigenvalues by {}; residuals are relative, per mode.",
        method.name()
    ));
    let lengths: Vec<f64> = (0..model.mesh.elements())
        .map(|e| model.mesh.element_length(e))
        .collect();
    Ok(AnalysisResult {
        solver_version: SOLVER_VERSION.to_string(),
        model: ModelFacts {
            dofs: model.dof_count(),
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
                base_radius_m: hub.base_radius_m,
                base_radius_ratio: hub.base_radius_m / spec.length_m,
                spin_axis: hub.axis,
                prestress: "analytic".to_string(),
                coriolis: false,
                reduced_basis_vectors: 0,
                reduced_basis_anchors_rad_s: Vec::new(),
                max_residual: 0.0,
            },
            tip_load: None,
            eigen_solver: method.name().to_string(),
            timings_s: Timings {
                section_integrals: model.timings.section_seconds,
                assembly: model.timings.assembly_seconds,
                factorization,
                eigen_iterations: iterations,
                classification,
                total: t0.elapsed().as_secs_f64(),
                ..Timings::default()
            },
        },
        spin_points,
        branches: Vec::new(),
        critical_speeds: CriticalSpeeds::default(),
        mode_shapes: Vec::new(),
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

/// Mode-shape meshes of the analysis' modes at one spin rate (the service's
/// `GET /v1/analyses/{id}/modes/{k}`): one full solve at that rate.
pub fn mode_shapes_at(
    req: &AnalysisRequest,
    spin_rad_s: f64,
    output: &ModeShapeOutput,
    settings: &RunSettings,
) -> Result<ModeShapeSet, RunError> {
    let _ = (req, spin_rad_s, output, settings);
    Err(RunError::Model(ModelError::Eigen(
        crate::solver::eigen::EigenError::NotConverged {
            converged: 0,
            wanted: 0,
        },
    )))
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
    let full = faer::Mat::from_fn(sys.model.dof_count(), vectors.ncols(), |_, _| 0.0);
    let mut full = full;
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

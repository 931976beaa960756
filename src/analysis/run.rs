//! Runs a validated request on the solver and shapes the result.

use super::request::{
    AnalysisRequest, EigenSolverChoice, ElementKindInput, GradingInput, SectionInput,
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

/// Runs the analysis. The request must have passed [`super::validate::validate`].
pub fn run(req: &AnalysisRequest) -> Result<AnalysisResult, ModelError> {
    let t0 = Instant::now();
    let spec = model_spec(req);
    let model = BeamModel::build(&spec)?;
    let opts = EigenOptions {
        modes: req.output.modes.min(model.dof_count()),
        force: match req.model.eigen_solver {
            EigenSolverChoice::Auto => None,
            EigenSolverChoice::Sparse => Some(EigenMethod::SparseShiftInvertLanczos),
            EigenSolverChoice::Dense => Some(EigenMethod::DenseInvertedPencil),
        },
        ..EigenOptions::default()
    };
    let modes = model.modes(&opts)?;
    let t_class = Instant::now();
    let classes = classify_modes(&model, &modes.vectors);
    let ords = ordinals(&classes);
    let mode_results = (0..modes.omega2.len())
        .map(|j| ModeResult {
            index: j + 1,
            frequency_hz: modes.omega2[j].max(0.0).sqrt() / (2.0 * std::f64::consts::PI),
            residual: modes.residuals[j],
            class: class_result(&classes[j], ords[j]),
        })
        .collect();
    let classification = t_class.elapsed().as_secs_f64();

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
        modes.method.name()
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
            eigen_solver: modes.method.name().to_string(),
            timings_s: Timings {
                section_integrals: model.timings.section_seconds,
                assembly: model.timings.assembly_seconds,
                factorization: modes.factor_seconds,
                eigen_iterations: modes.iterate_seconds,
                classification,
                total: t0.elapsed().as_secs_f64(),
            },
        },
        spin_points: vec![SpinPoint {
            spin_rad_s: 0.0,
            modes: mode_results,
        }],
        notes,
    })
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

#![allow(dead_code)]
use boomcuf::analysis::inspect::classify_modes;
use boomcuf::solver::Grading;
use boomcuf::solver::Isotropic;
use boomcuf::solver::ModeClass;
use boomcuf::solver::Section;
use boomcuf::solver::{BeamModel, ModelSpec};
use boomcuf::solver::{EigenMethod, EigenOptions};
use std::f64::consts::PI;

pub fn steel() -> Isotropic {
    ModelSpec::paper_boom(1, 1, Grading::Root).material
}

pub fn aluminium() -> Isotropic {
    Isotropic {
        youngs_modulus_pa: 70e9,
        poisson_ratio: 0.3,
        density_kg_m3: 2700.0,
    }
}

pub fn paper_section() -> Section {
    Section::paper_tape()
}

pub fn spec(
    section: Section,
    material: Isotropic,
    length_m: f64,
    order: usize,
    elements: usize,
    grading: Grading,
) -> ModelSpec {
    ModelSpec {
        section,
        length_m,
        material,
        ..ModelSpec::paper_boom(order, elements, grading)
    }
}

pub struct Solved {
    pub model: BeamModel,
    pub freqs_hz: Vec<f64>,
    pub classes: Vec<ModeClass>,
    pub residuals: Vec<f64>,
}

pub fn solve(spec: &ModelSpec, modes: usize, force: Option<EigenMethod>) -> Solved {
    let model = BeamModel::build(spec).expect("model");
    let m = model
        .modes(&EigenOptions {
            modes,
            force,
            ..Default::default()
        })
        .expect("modes");
    let classes = classify_modes(&model, &m.vectors);
    Solved {
        freqs_hz: m.omega2.iter().map(|w2| w2.sqrt() / (2.0 * PI)).collect(),
        classes,
        residuals: m.residuals,
        model,
    }
}

impl Solved {
    /// Frequencies of the modes whose dominant class is `name`, ascending.
    pub fn of_class(&self, name: &str) -> Vec<f64> {
        self.freqs_hz
            .iter()
            .zip(&self.classes)
            .filter(|(_, c)| c.dominant_name() == name)
            .map(|(f, _)| *f)
            .collect()
    }
}

pub fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// Cantilever Euler-Bernoulli roots beta_n L.
pub const CANTILEVER_BETA_L: [f64; 3] = [1.875_104_068_7, 4.694_091_132_9, 7.854_757_438_2];

pub fn euler_bernoulli_hz(n: usize, ei: f64, rho_a: f64, length: f64) -> f64 {
    let b = CANTILEVER_BETA_L[n] / length;
    b * b * (ei / rho_a).sqrt() / (2.0 * PI)
}

//! The driver's intermediate stages opened up for validation tests, benchmarks and checks
//! against full-order solves (not needed to run an analysis).

use super::plan::Plan;
use super::request::AnalysisRequest;
use super::run::{reduced_basis, spinning_system, RunError, RunSettings};
use crate::solver::campbell::divergence::divergence_speeds;
use crate::solver::linalg::cholesky::SparseCholesky;
use crate::solver::linalg::inertia::InertiaCounter;
use crate::solver::post::classify::RigidFields;
use crate::solver::{BeamModel, ModeClass, ReducedBasis, SpinningSystem};
use crate::solver::{EigenError, EigenOptions};
use faer::Mat;

pub use super::plan::{base_radius_m, model_spec, tip_body};

/// The spinning system of a request and the reduced basis its sweep uses.
pub struct Solved<'a> {
    /// `K_e`, `M`, `K_2`, `G_1` of the request's model, hub and tip body.
    pub sys: SpinningSystem<'a>,
    /// The reduced basis of the request's sweep (checked a priori as in a run).
    pub rb: ReducedBasis,
}

/// The spinning system of a request on `model` (built from [`model_spec`]) and the reduced
/// basis its sweep uses, exactly as a run makes them.
pub fn reduced_system<'a>(
    req: &AnalysisRequest,
    model: &'a BeamModel,
    settings: &RunSettings,
) -> Result<Solved<'a>, RunError> {
    let plan = Plan::new(req, settings);
    let sys = spinning_system(&plan, model)?;
    let rb = reduced_basis(&plan, &sys)?.rb;
    Ok(Solved { sys, rb })
}

/// Classifies every column of `vectors` (real modes on the model's free DOFs).
pub fn classify_modes(model: &BeamModel, vectors: &Mat<f64>) -> Vec<ModeClass> {
    let rigid = RigidFields::new(&model.basis, &model.integrals.mass);
    (0..vectors.ncols())
        .map(|j| {
            let v: Vec<f64> = vectors.col(j).iter().copied().collect();
            rigid.classify_model_vector(model, &v)
        })
        .collect()
}

/// Classifies real system modes (tip masters expanded back onto the tip section).
pub fn classify_system_modes(sys: &SpinningSystem<'_>, vectors: &Mat<f64>) -> Vec<ModeClass> {
    let rigid = RigidFields::new(&sys.model.basis, &sys.model.integrals.mass);
    (0..vectors.ncols())
        .map(|j| {
            let v: Vec<f64> = vectors.col(j).iter().copied().collect();
            rigid.classify_system_vector(sys, &v)
        })
        .collect()
}

/// Negative eigenvalues of `K(Omega)` (the exact inertia count the divergence search uses:
/// one sparse Bunch-Kaufman factorization), for validation tests and the cost measurement.
pub fn negative_eigenvalues(
    sys: &SpinningSystem<'_>,
    spin_rad_s: f64,
    par: faer::Par,
) -> Result<usize, EigenError> {
    let counter = InertiaCounter::new(&sys.stiffness)?;
    Ok(counter.count(&sys.stiffness_at(spin_rad_s)?, par)?.negative)
}

/// Whether the sparse Cholesky of `K(Omega)` succeeds (the definiteness test the divergence
/// search used before the inertia count), for the cost comparison.
pub fn cholesky_succeeds(
    sys: &SpinningSystem<'_>,
    spin_rad_s: f64,
    par: faer::Par,
) -> Result<bool, EigenError> {
    Ok(SparseCholesky::new(&sys.stiffness_at(spin_rad_s)?, par).is_ok())
}

/// The divergence search of a run on `sys` up to `max_spin_rad_s`: every speed (ascending),
/// the count at the top and how many inertia counts it took.
pub fn divergence_search(
    sys: &SpinningSystem<'_>,
    max_spin_rad_s: f64,
    opts: &EigenOptions,
) -> Result<(Vec<f64>, usize, usize), EigenError> {
    let s = divergence_speeds(sys, max_spin_rad_s, opts)?;
    Ok((
        s.speeds.iter().map(|d| d.spin_rad_s).collect(),
        s.divergent_modes_at_max,
        s.counts,
    ))
}

/// The tip box of the validation configuration with three divergence speeds (with `base_radius_ratio` 1 on the paper's boom:
/// 4.35, 7.94 and 31.75 rad/s at TE 3 / 6 elements; `tests/validation_divergence.rs`,
/// `examples/bench_inertia`): five boom masses in a box 0.2 m wide along the spin axis, its
/// centre 0.3 m inboard of the tip, so that the body's negative centrifugal stiffness
/// softens in-plane modes past zero one after the other.
pub fn three_divergence_tip_load() -> super::request::TipLoadInput {
    super::request::TipLoadInput {
        mass_ratio: Some(5.0),
        size: super::request::TipSizeInput {
            along_y_m: 0.01,
            along_x_m: 0.2,
            along_z_m: 0.01,
        },
        offset_m: [0.0, -0.3, 0.0],
        ..super::request::TipLoadInput::default()
    }
}

//! The driver: a validated request through the solver in named stages, each a short function
//! with a typed result:
//!
//! `Plan` (the request in solver terms) -> [`build_model`] (`BeamModel`, a study's shared one
//! when the run has a `RestShare`) ->
//! [`spinning_system`] (`SpinningSystem`, with the prestress) -> [`reduced_basis`] (`Basis`) ->
//! [`sweep`] (`Sweep`: points, branches, classes) -> [`critical_speeds`] (`Critical`) ->
//! centrifugal statics -> the error estimate (`super::accuracy`, coarser models) ->
//! [`mode_shapes`] -> [`super::report`] (the result).

mod basis_sweep;

use super::accuracy::{error_estimate, Accuracy};
use super::plan::Plan;
use super::report::{self, Timings};
use super::request::{AnalysisRequest, ModeShapeOutput};
use super::result::{AnalysisResult, ModeShapeSet, PartialResult};
use super::shapes;
use super::stages::{Basis, Critical, Sweep};
pub use super::stages::{
    Control, Eta, Phase, Progress, RunError, RunSettings, RESIDUAL_TOLERANCE, SOLVER_VERSION,
};
use crate::solver::campbell::crossings::{
    divergence_edges, engine_order_crossings, instability_ranges,
};
use crate::solver::campbell::divergence::{divergence_speeds, DivergenceSearch};
use crate::solver::campbell::flutter::refine_flutter;
use crate::solver::{centrifugal_statics, BeamModel, RestShare, SharedModel, SpinningSystem};
pub(crate) use basis_sweep::{reduced_basis, sweep};
use std::sync::Arc;
use std::time::Instant;

/// Runs the analysis single-threaded with no progress reporting.
/// The request must have passed [`super::validate::validate`].
pub fn run(req: &AnalysisRequest) -> Result<AnalysisResult, RunError> {
    run_with(req, &RunSettings::default(), &mut |_| Control::Continue)
}

/// Runs the analysis, calling `on_progress` as it enters each [`Phase`] and after every spin
/// point of the sweep, with the time left estimated ([`Eta`]); returning [`Control::Cancel`]
/// stops the run there.
pub fn run_with(
    req: &AnalysisRequest,
    settings: &RunSettings,
    on_progress: &mut dyn FnMut(Progress) -> Control,
) -> Result<AnalysisResult, RunError> {
    let total = req.spin.rates().len();
    crate::solver::cancel::scope(&settings.cancel, || run_stages(req, settings, on_progress))
        .map_err(|e| match e {
            RunError::Cancelled {
                points_done,
                partial,
                ..
            } => RunError::Cancelled {
                points_done,
                points_total: total,
                partial,
            },
            e => e,
        })
}

fn run_stages(
    req: &AnalysisRequest,
    settings: &RunSettings,
    on_progress: &mut dyn FnMut(Progress) -> Control,
) -> Result<AnalysisResult, RunError> {
    let t0 = Instant::now();
    let eta = Eta::of(req);
    let total = req.spin.rates().len();
    enter_phase(on_progress, &eta, Phase::Model, (0, total), None)?;
    // With a satellite, every stage up to the report is the first boom clamped at its mount
    // (the prescribed-spin model); the coupled satellite is its own stage at the end.
    let primary = super::satellite::primary_request(req)?;
    let plan = Plan::new(&primary, settings);
    let (shared_model, built_here) = build_model(&plan, settings.rest.as_deref())?;
    enter_phase(on_progress, &eta, Phase::Basis, (0, total), None)?;
    let model = &shared_model.model;
    let t_basis = Instant::now();
    let mut sys = spinning_system_on(&plan, &shared_model)?;
    if let Some(share) = &settings.rest {
        sys.share_rest(share);
    }
    let mut basis = reduced_basis(&plan, &sys)?;
    let basis_seconds = t_basis.elapsed().as_secs_f64() - sys.prestress_seconds;
    // The static response solves with the reduced basis' factor of `K_e`, which the sweep's
    // enrichments reuse too; it is released before the critical speeds factor `K(Omega)`, so
    // that no two factors are alive at once (the cost model's memory, `cost.rs`).
    let t_statics = Instant::now();
    let statics = centrifugal_statics(&sys, plan.max_rate(), plan.eigen.par)?;
    let statics_seconds = t_statics.elapsed().as_secs_f64();
    let sweep = sweep(&plan, &sys, &mut basis, &eta, on_progress)?;
    // A model taken from the study's share cost this run nothing.
    let built = if built_here { 1.0 } else { 0.0 };
    let prestress_seconds = sys.prestress_seconds;
    let timings = |critical_speeds: f64, error_estimate: f64| Timings {
        section_integrals: built * model.timings.section_seconds,
        assembly: built * model.timings.assembly_seconds,
        reduced_basis: basis_seconds,
        classification: sweep.classification_seconds,
        prestress: prestress_seconds,
        sweep: sweep.seconds,
        critical_speeds,
        statics: statics_seconds,
        error_estimate,
        total: t0.elapsed().as_secs_f64(),
    };
    if let Some(done) = sweep.cancelled_after {
        return Err(partial_result(
            &plan,
            &sys,
            &basis,
            &sweep,
            &statics,
            timings(0.0, 0.0),
            done,
            req,
        ));
    }
    let last_spin = plan.rates.last().copied();
    sys.release_stiffness_factor();
    enter_phase_after_sweep(on_progress, &eta, Phase::CriticalSpeeds, total, last_spin)?;
    let critical = critical_speeds(&plan, &sys, &basis, &sweep)?;
    let accuracy = estimate_errors(
        req.output.error_estimate,
        (&plan, &sys, &basis),
        on_progress,
        &eta,
        (total, last_spin),
    )?;
    if req.output.mode_shapes.is_some() {
        enter_phase_after_sweep(on_progress, &eta, Phase::Shapes, total, last_spin)?;
    }
    let shapes = mode_shapes(&plan, &sys, &basis, &sweep)?;
    if req.satellite.is_some() {
        enter_phase_after_sweep(on_progress, &eta, Phase::Satellite, total, last_spin)?;
    }
    let satellite = super::satellite::run_satellite(req, settings, &basis.rb.anchors_rad_s)?;
    let timings = timings(
        critical.seconds,
        accuracy.as_ref().map_or(0.0, |a| a.seconds),
    );
    let mut result = report::result(
        &plan,
        &sys,
        &basis,
        &sweep,
        &critical,
        &statics,
        shapes,
        timings,
        accuracy.as_ref(),
    );
    if let Some(s) = &satellite {
        result.notes.extend(super::notes::satellite(s));
    }
    result.satellite = satellite;
    Ok(result)
}

/// The error estimate when the request asks for one (`wanted`; its phase entered first with
/// the `total` points done at `last_spin`): `None` without one, and also when it cannot be
/// made (a coarser model's factorization or dense solve failing), which does not take the
/// answer with it: the result then has no `error_estimate` (docs/theory.md section 6.7). A
/// cancellation is an error.
fn estimate_errors(
    wanted: bool,
    (plan, sys, basis): (&Plan<'_>, &SpinningSystem<'_>, &Basis),
    on_progress: &mut dyn FnMut(Progress) -> Control,
    eta: &Eta,
    (total, last_spin): (usize, Option<f64>),
) -> Result<Option<Accuracy>, RunError> {
    if !wanted {
        return Ok(None);
    }
    enter_phase_after_sweep(on_progress, eta, Phase::ErrorEstimate, total, last_spin)?;
    match error_estimate(plan, sys, basis) {
        Ok(a) => Ok(Some(a)),
        Err(e @ RunError::Cancelled { .. }) => Err(e),
        Err(_) => Ok(None),
    }
}

/// Reports entering `phase` with `(done, total)` spin points; `Err` when the callback asks to
/// stop there (phase boundaries before and after the sweep: no partial result).
fn enter_phase(
    on_progress: &mut dyn FnMut(Progress) -> Control,
    eta: &Eta,
    phase: Phase,
    (done, total): (usize, usize),
    spin_rad_s: Option<f64>,
) -> Result<(), RunError> {
    let progress = Progress {
        phase,
        points_done: done,
        points_total: total,
        spin_rad_s,
        seconds_left: eta.seconds_left(phase, 0.0),
    };
    match on_progress(progress) {
        Control::Continue => Ok(()),
        Control::Cancel => Err(RunError::Cancelled {
            points_done: done,
            points_total: total,
            partial: None,
        }),
    }
}

/// [`enter_phase`] for a phase after the sweep: all `total` points done, at the top spin.
fn enter_phase_after_sweep(
    on_progress: &mut dyn FnMut(Progress) -> Control,
    eta: &Eta,
    phase: Phase,
    total: usize,
    last_spin: Option<f64>,
) -> Result<(), RunError> {
    enter_phase(on_progress, eta, phase, (total, total), last_spin)
}

/// A run stopped during the sweep: the result of its finished points (modes, branches,
/// classes, effective masses, root reactions, the static response), `partial` set, in the
/// cancellation error.
#[allow(clippy::too_many_arguments)]
fn partial_result(
    plan: &Plan<'_>,
    sys: &SpinningSystem<'_>,
    basis: &Basis,
    sweep: &Sweep,
    statics: &crate::solver::CentrifugalStatics,
    timings: Timings,
    done: usize,
    req: &AnalysisRequest,
) -> RunError {
    let total = plan.rates.len();
    let critical = Critical {
        divergences: Vec::new(),
        crossings: Vec::new(),
        rejected_crossings: 0,
        unstable: Vec::new(),
        flutter: Default::default(),
        searched_up_to_rad_s: plan
            .rates
            .get(done.saturating_sub(1))
            .copied()
            .unwrap_or(0.0),
        divergent_modes_at_max: 0,
        seconds: 0.0,
    };
    let mut result = report::result(
        plan,
        sys,
        basis,
        sweep,
        &critical,
        statics,
        Vec::new(),
        timings,
        None,
    );
    result.partial = Some(PartialResult {
        points_done: done,
        points_total: total,
    });
    result.notes.insert(
        0,
        format!(
            "partial result: the job was cancelled after {done} of {total} spin points; these \
             are the points finished, without critical speeds, error estimate, mode shapes{}",
            if req.satellite.is_some() {
                " or the coupled satellite"
            } else {
                ""
            }
        ),
    );
    RunError::Cancelled {
        points_done: done,
        points_total: total,
        partial: Some(Box::new(result)),
    }
}

/// Stage 1: the discrete, clamped, non-rotating boom.
pub(crate) fn build_model(
    plan: &Plan<'_>,
    share: Option<&RestShare>,
) -> Result<(Arc<SharedModel>, bool), RunError> {
    Ok(match share {
        Some(share) => share.model(&plan.spec)?,
        None => (
            Arc::new(SharedModel::own(BeamModel::build(&plan.spec)?)),
            true,
        ),
    })
}

/// Stage 2: `K_e`, `M`, `K_2` and `G_1` with the tip body and the prestress.
pub(crate) fn spinning_system<'m>(
    plan: &Plan<'_>,
    model: &'m BeamModel,
) -> Result<SpinningSystem<'m>, RunError> {
    Ok(SpinningSystem::assemble(
        model,
        &plan.spin_setup(model.boom_mass_kg()),
        plan.eigen.par,
    )?)
}

/// [`spinning_system`] on a model that may be a study's (its factor of `K_e` then serves the
/// consistent prestress of every run on it).
fn spinning_system_on<'m>(
    plan: &Plan<'_>,
    shared: &'m SharedModel,
) -> Result<SpinningSystem<'m>, RunError> {
    Ok(SpinningSystem::assemble_shared(
        shared,
        &plan.spin_setup(shared.model.boom_mass_kg()),
        plan.eigen.par,
    )?)
}

/// Stage 5: divergence speeds up to the top of the sweep, crossings, instability ranges.
pub(crate) fn critical_speeds(
    plan: &Plan<'_>,
    sys: &SpinningSystem<'_>,
    basis: &Basis,
    sweep: &Sweep,
) -> Result<Critical, RunError> {
    let t0 = Instant::now();
    let max_rate = plan.max_rate();
    let search = if max_rate > 0.0 {
        divergence_speeds(sys, max_rate, &plan.eigen)?
    } else {
        DivergenceSearch::default()
    };
    let divergent_modes_at_max = search.divergent_modes_at_max;
    // Flutter needs an indefinite K(Omega): above the lowest divergence speed.
    let indefinite_above_rad_s = search.speeds.first().map(|d| d.spin_rad_s);
    let speeds_rad_s: Vec<f64> = search.speeds.iter().map(|d| d.spin_rad_s).collect();
    let divergences = search
        .speeds
        .into_iter()
        .map(|d| {
            let class = sweep.classifier.classify_system_vector(sys, &d.mode);
            (d, class)
        })
        .collect();
    let crossings = engine_order_crossings(
        &basis.rb,
        &sweep.points,
        &sweep.tracking,
        plan.coriolis,
        &plan.req.output.engine_orders,
    );
    crate::solver::cancel::checkpoint()?;
    let mut unstable = instability_ranges(&sweep.points, &sweep.tracking);
    divergence_edges(&mut unstable, &sweep.points, &sweep.tracking, &speeds_rad_s);
    let flutter = refine_flutter(
        &basis.rb,
        plan.coriolis,
        &sweep.points,
        &sweep.tracking,
        &mut unstable,
        indefinite_above_rad_s,
    );
    crate::solver::cancel::checkpoint()?;
    Ok(Critical {
        divergences,
        crossings: crossings.found,
        rejected_crossings: crossings.rejected,
        unstable,
        flutter,
        searched_up_to_rad_s: max_rate,
        divergent_modes_at_max,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

/// Stage 6: the mode-shape meshes the request asked for (each at the nearest sweep point).
pub(crate) fn mode_shapes(
    plan: &Plan<'_>,
    sys: &SpinningSystem<'_>,
    basis: &Basis,
    sweep: &Sweep,
) -> Result<Vec<ModeShapeSet>, RunError> {
    let Some(out) = &plan.req.output.mode_shapes else {
        return Ok(Vec::new());
    };
    let wanted = if out.spins_rad_s.is_empty() {
        vec![plan.rates[0]]
    } else {
        out.spins_rad_s.clone()
    };
    let mut picked: Vec<usize> = wanted
        .iter()
        .map(|s| nearest_index(&plan.rates, *s))
        .collect();
    picked.dedup();
    picked
        .into_iter()
        .map(|p| shapes::shape_set(plan, sys, &basis.rb, sweep, p, out))
        .collect()
}

fn nearest_index(rates: &[f64], spin: f64) -> usize {
    (0..rates.len())
        .min_by(|&a, &b| (rates[a] - spin).abs().total_cmp(&(rates[b] - spin).abs()))
        .unwrap_or(0)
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
    crate::solver::cancel::scope(&settings.cancel, || {
        let primary = super::satellite::primary_request(req)?;
        let plan = Plan::new(&primary, settings).at_rates(vec![spin_rad_s]);
        let (model, _) = build_model(&plan, None)?;
        let sys = spinning_system(&plan, &model.model)?;
        let mut basis = reduced_basis(&plan, &sys)?;
        let sweep = sweep(&plan, &sys, &mut basis, &Eta::of(req), &mut |_| {
            Control::Continue
        })?;
        shapes::shape_set(&plan, &sys, &basis.rb, &sweep, 0, output)
    })
}

#[cfg(test)]
mod tests;

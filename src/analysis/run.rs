//! The driver: a validated request through the solver in named stages, each a short function
//! with a typed result:
//!
//! `Plan` (the request in solver terms) -> [`build_model`] (`BeamModel`, a study's shared one
//! when the run has a `RestShare`) ->
//! [`spinning_system`] (`SpinningSystem`, with the prestress) -> [`reduced_basis`] (`Basis`) ->
//! [`sweep`] (`Sweep`: points, branches, classes) -> [`critical_speeds`] (`Critical`) ->
//! centrifugal statics -> the error estimate (`super::accuracy`, coarser models) ->
//! [`mode_shapes`] -> [`super::report`] (the result).

use super::accuracy::error_estimate;
use super::plan::Plan;
use super::report::{self, Timings};
use super::request::{AnalysisRequest, ModeShapeOutput};
use super::result::{AnalysisResult, ModeShapeSet, PartialResult};
use super::shapes;
use super::stages::{
    Basis, Critical, Sweep, ENRICHMENT_ROUNDS, SPARE_ANCHOR_MODES, SPARE_TRACKING_MODES,
};
pub use super::stages::{
    Control, Eta, Phase, Progress, RunError, RunSettings, RESIDUAL_TOLERANCE, SOLVER_VERSION,
};
use crate::solver::campbell::crossings::{
    divergence_edges, engine_order_crossings, instability_ranges,
};
use crate::solver::campbell::divergence::{divergence_speeds, DivergenceSearch};
use crate::solver::campbell::flutter::refine_flutter;
use crate::solver::campbell::sweep::{sweep_point, sweep_point_with_spare};
use crate::solver::campbell::tracking::track;
use crate::solver::campbell::SweepPoint;
use crate::solver::linalg::sparse::dense_transpose_times;
use crate::solver::post::classify::{ordinals, RigidFields};
use crate::solver::post::participation::ReducedParticipation;
use crate::solver::post::reduced_classifier::{basis_stations, ReducedClassifier};
use crate::solver::post::root_reaction::ReducedRootReaction;
use crate::solver::post::sensitivity::ReducedSpinParts;
use crate::solver::post::whirl::ReducedWhirl;
use crate::solver::qep::dense::Verdict;
use crate::solver::{
    centrifugal_statics, BeamModel, EigenError, ModeClass, ReducedBasis, RestShare, SharedModel,
    SpinningSystem,
};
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
    enter_phase(
        on_progress,
        &eta,
        Phase::CriticalSpeeds,
        (total, total),
        last_spin,
    )?;
    let critical = critical_speeds(&plan, &sys, &basis, &sweep)?;
    let accuracy = if req.output.error_estimate {
        enter_phase(
            on_progress,
            &eta,
            Phase::ErrorEstimate,
            (total, total),
            last_spin,
        )?;
        match error_estimate(&plan, &sys, &basis) {
            Ok(a) => Some(a),
            Err(e @ RunError::Cancelled { .. }) => return Err(e),
            // An estimate that cannot be made (a coarser model's factorization or dense solve
            // failing) does not take the answer with it: the result then has no
            // `error_estimate` (docs/theory.md section 6.7).
            Err(_) => None,
        }
    } else {
        None
    };
    if req.output.mode_shapes.is_some() {
        enter_phase(on_progress, &eta, Phase::Shapes, (total, total), last_spin)?;
    }
    let shapes = mode_shapes(&plan, &sys, &basis, &sweep)?;
    if req.satellite.is_some() {
        enter_phase(
            on_progress,
            &eta,
            Phase::Satellite,
            (total, total),
            last_spin,
        )?;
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

/// A sweep point's mode vectors (reduced coordinates), for the batched per-mode forms.
fn vectors_of(point: &SweepPoint) -> Vec<&[faer::c64]> {
    point.modes.iter().map(|m| m.vector.as_slice()).collect()
}

/// Largest residual of a sweep point's kept pairs.
fn worst_of(point: &SweepPoint) -> f64 {
    point.residuals.iter().copied().fold(0.0f64, f64::max)
}

/// Stage 3: the reduced basis for the plan's spin rates, anchored at the lowest; checked a
/// priori at the ends and the middle of the sweep: where the reduced pairs' residual is above
/// [`RESIDUAL_TOLERANCE`], the undamped modes there join the basis.
pub(crate) fn reduced_basis(plan: &Plan<'_>, sys: &SpinningSystem<'_>) -> Result<Basis, RunError> {
    let wanted = plan.modes.min(sys.dim());
    let per_anchor = (wanted + SPARE_ANCHOR_MODES).min(sys.dim());
    let rates = &plan.rates;
    let rb = ReducedBasis::build(
        sys,
        &[plan.min_rate()],
        per_anchor,
        plan.coriolis,
        &plan.eigen,
    )?;
    let mut basis = Basis {
        rb,
        wanted,
        per_anchor,
        enrichments_left: ENRICHMENT_ROUNDS,
        worst_residual: (0.0, plan.min_rate()),
    };
    let probes = [rates[0], rates[rates.len() / 2], rates[rates.len() - 1]];
    while basis.enrichments_left > 0 {
        let mut worst = (0.0f64, rates[0]);
        for &spin in &probes {
            let r = worst_of(&sweep_point(&basis.rb, spin, plan.coriolis, wanted)?);
            if r > worst.0 {
                worst = (r, spin);
            }
        }
        if worst.0 <= RESIDUAL_TOLERANCE || !basis.enrich(plan, sys, worst.1)? {
            break;
        }
    }
    Ok(basis)
}

/// Stage 4: the sweep on the reduced basis (progress after every point), MAC tracking, and
/// the classification in reduced coordinates.
pub(crate) fn sweep(
    plan: &Plan<'_>,
    sys: &SpinningSystem<'_>,
    basis: &mut Basis,
    eta: &Eta,
    on_progress: &mut dyn FnMut(Progress) -> Control,
) -> Result<Sweep, RunError> {
    let t0 = Instant::now();
    let total = plan.rates.len();
    let mut points: Vec<SweepPoint> = Vec::with_capacity(total);
    // The sweep's own enrichments, as many as before it.
    basis.enrichments_left = ENRICHMENT_ROUNDS;
    // Where the sweep was stopped with every point so far on the final basis: the points
    // done give a partial result.
    let mut cancelled_after = None;
    for (done, &spin) in plan.rates.iter().enumerate() {
        let cancelled_at = |e: EigenError| match RunError::from(e) {
            RunError::Cancelled { .. } => RunError::Cancelled {
                points_done: done,
                points_total: total,
                partial: None,
            },
            e => e,
        };
        let solve = |b: &Basis, at: f64| {
            sweep_point_with_spare(&b.rb, at, plan.coriolis, b.wanted, SPARE_TRACKING_MODES)
        };
        let mut point = match solve(basis, spin).map_err(cancelled_at) {
            Ok(p) => p,
            Err(RunError::Cancelled { .. }) if done > 0 => {
                cancelled_after = Some(done);
                break;
            }
            Err(e) => return Err(e),
        };
        // Every point is checked, not only the probes: above the tolerance its undamped modes
        // join the basis (while enrichments are left) and the points before are solved again,
        // so that the whole sweep is on one basis (progress does not go back).
        if worst_of(&point) > RESIDUAL_TOLERANCE && basis.enrich(plan, sys, spin)? {
            for (k, &s) in plan.rates[..done].iter().enumerate() {
                points[k] = solve(basis, s).map_err(cancelled_at)?;
            }
            point = solve(basis, spin).map_err(cancelled_at)?;
        }
        points.push(point);
        let progress = Progress {
            phase: Phase::Sweep,
            points_done: done + 1,
            points_total: total,
            spin_rad_s: Some(spin),
            seconds_left: eta.seconds_left(Phase::Sweep, (done + 1) as f64 / total as f64),
        };
        if on_progress(progress) == Control::Cancel {
            cancelled_after = Some(done + 1);
            break;
        }
    }
    // The post-processing of a stopped sweep's points runs to its end (it is bounded by the
    // whole sweep's, which the limits allow).
    let never = crate::solver::cancel::Cancel::never();
    let mut sweep = match cancelled_after {
        Some(_) => {
            crate::solver::cancel::scope(&never, || finish_sweep(plan, sys, basis, points, t0))?
        }
        None => finish_sweep(plan, sys, basis, points, t0)?,
    };
    sweep.cancelled_after = cancelled_after;
    Ok(sweep)
}

/// The sweep's points tracked, classified and annotated (whirl, participation, root
/// reactions, spin sensitivity).
fn finish_sweep(
    plan: &Plan<'_>,
    sys: &SpinningSystem<'_>,
    basis: &mut Basis,
    points: Vec<SweepPoint>,
    t0: Instant,
) -> Result<Sweep, RunError> {
    basis.worst_residual = plan
        .rates
        .iter()
        .zip(&points)
        .map(|(&spin, p)| (worst_of(p), spin))
        .fold((0.0, plan.min_rate()), |a, b| if b.0 > a.0 { b } else { a });
    let tracking = track(&basis.rb, &points);
    let (branch, min_mac) = (tracking.branch.clone(), tracking.min_mac.clone());
    let seconds = t0.elapsed().as_secs_f64();

    let t1 = Instant::now();
    let rigid = RigidFields::new(&sys.model.basis, &sys.model.integrals.mass);
    let stations = basis_stations(sys, &basis.rb)?;
    let reduced = ReducedClassifier::for_basis_stations(sys, &basis.rb, &rigid, &stations)?;
    let whirl = ReducedWhirl::new(&rigid, &stations, sys.setup.hub.unit_axis());
    drop(stations);
    // A cancel check per point: classifying 60 modes at 948 points took 16 s at 224 basis
    // vectors (`examples/cost_calibration`).
    let classes = points
        .iter()
        .map(|p| {
            crate::solver::cancel::checkpoint()?;
            Ok(reduced.classify_modes(&p.modes))
        })
        .collect::<Result<Vec<Vec<ModeClass>>, EigenError>>()?;
    let ordinals = classes.iter().map(|c| ordinals(c)).collect();
    // Three forms per mode and point, batched (a cancel check per point, as above).
    let whirls = points
        .iter()
        .map(|p| {
            crate::solver::cancel::checkpoint()?;
            Ok(whirl.shares_of_all(&vectors_of(p)))
        })
        .collect::<Result<Vec<_>, EigenError>>()?;
    // The free satellite's root couplings (its mass coupling is the root's rigid motions times
    // `M`): the effective masses and the root reactions (`post::root_reaction`) read them.
    let coupling = crate::solver::satellite::BoomCoupling::new(sys);
    let rigid_mass = coupling.props;
    let project =
        |c: &faer::Mat<f64>| dense_transpose_times(basis.rb.v.as_ref(), c.as_ref(), plan.eigen.par);
    let participation = ReducedParticipation::new(project(&coupling.mass), basis.rb.m.as_ref());
    let participations = points
        .iter()
        .map(|p| {
            crate::solver::cancel::checkpoint()?;
            Ok(participation.of_all(&vectors_of(p)))
        })
        .collect::<Result<Vec<_>, EigenError>>()?;
    let reaction = ReducedRootReaction::new(
        project(&coupling.mass),
        project(&coupling.g1),
        project(&coupling.k2),
        basis.rb.m.as_ref(),
        rigid_mass.mass_kg,
    );
    drop(coupling);
    let reactions = points
        .iter()
        .map(|p| {
            crate::solver::cancel::checkpoint()?;
            let modes: Vec<(faer::c64, &[faer::c64])> = p
                .modes
                .iter()
                .map(|m| (m.lambda, m.vector.as_slice()))
                .collect();
            Ok(reaction.of_all(p.spin_rad_s, &modes))
        })
        .collect::<Result<Vec<_>, EigenError>>()?;
    let parts = ReducedSpinParts::for_basis(sys, &basis.rb, plan.eigen.par);
    // A cancel check per point here too: six `r x r` forms per mode and point, 722 points x
    // 60 modes at 224 vectors went 12.8 s without one (`examples/cost_calibration`, the
    // largest work accepted).
    let sensitivities = points
        .iter()
        .map(|p| {
            crate::solver::cancel::checkpoint()?;
            let stable: Vec<bool> = p.verdicts.iter().map(|v| *v == Verdict::Stable).collect();
            Ok(parts.sensitivities(&basis.rb, p.spin_rad_s, plan.coriolis, &p.modes, &stable))
        })
        .collect::<Result<Vec<_>, EigenError>>()?;
    Ok(Sweep {
        points,
        branch,
        min_mac,
        tracking,
        classes,
        ordinals,
        whirls,
        participations,
        rigid_mass,
        reactions,
        sensitivities,
        classifier: rigid,
        seconds,
        classification_seconds: t1.elapsed().as_secs_f64(),
        cancelled_after: None,
    })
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
mod tests {
    use super::*;
    use crate::analysis::request::SpinInput;
    use crate::solver::EigenOptions;
    use std::f64::consts::PI;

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
            if p.phase == Phase::Sweep {
                seen.push(p.points_done);
            }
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
                points_total: 11,
                ..
            })
        ));
        assert_eq!(seen, vec![1, 2, 3]);
        let mut count = 0;
        let mut phases = Vec::new();
        let mut left = Vec::new();
        let full = run_with(&small(), &RunSettings::default(), &mut |p| {
            if p.phase == Phase::Sweep {
                count += 1;
            }
            if phases.last() != Some(&p.phase) {
                phases.push(p.phase);
            }
            left.push(p.seconds_left.expect("an estimate of the time left"));
            Control::Continue
        })
        .expect("run");
        assert_eq!(count, 11);
        // Each phase entered once, in order; the time left is never negative and ends below
        // where it started.
        assert!(phases.windows(2).all(|w| w[0] < w[1]), "{phases:?}");
        assert_eq!(phases[..3], [Phase::Model, Phase::Basis, Phase::Sweep]);
        assert!(phases.contains(&Phase::CriticalSpeeds));
        assert!(left.iter().all(|s| *s >= 0.0));
        assert!(left.last() < left.first(), "{left:?}");
        assert_eq!(full.spin_points.len(), 11);
        assert_eq!(full.branches.len(), 3);
    }

    #[test]
    fn coriolis_off_gives_the_undamped_frequencies() {
        let mut r = small();
        r.model.coriolis = false;
        let a = run(&r).expect("run");
        let plan = Plan::new(&r, &RunSettings::default());
        let (model, _) = build_model(&plan, None).expect("model");
        let sys = spinning_system(&plan, &model.model).expect("system");
        let modes = sys
            .undamped_modes(20.0, &EigenOptions::default().with_modes(3))
            .expect("modes");
        for k in 0..3 {
            let f = modes.omega2[k].sqrt() / (2.0 * PI);
            let g = a.spin_points[10].modes[k].frequency_hz;
            assert!((f - g).abs() < 1e-8 * f, "mode {k}: {f} vs {g}");
        }
    }

    #[test]
    fn a_rest_share_gives_every_run_the_unshared_answer_bit_for_bit() {
        use crate::analysis::request::{EigenSolverChoice, TipLoadInput};
        let share = Arc::new(RestShare::new(4));
        let shared = RunSettings {
            rest: Some(share.clone()),
            ..RunSettings::default()
        };
        // (tip-mass ratio, base-radius ratio): the first two share `K_e` and `M`.
        for (omega, delta) in [(1.0, 0.0), (1.0, 2.0), (5.0, 0.0), (1.0, 3.0)] {
            let mut r = small();
            // The modes at rest by Lanczos (the path whose modes the share holds).
            r.model.eigen_solver = EigenSolverChoice::Sparse;
            r.tip_load = Some(TipLoadInput {
                mass_ratio: Some(omega),
                ..TipLoadInput::default()
            });
            r.hub.base_radius_ratio = Some(delta);
            let alone = run(&r).expect("run");
            let with = run_with(&r, &shared, &mut |_| Control::Continue).expect("run");
            let json = |a: &AnalysisResult| {
                serde_json::to_string(&(&a.spin_points, &a.critical_speeds)).expect("json")
            };
            assert!(
                json(&alone) == json(&with),
                "omega {omega}, delta {delta}: the shared run differs"
            );
            assert!(with.spin_points[0].modes[0].error_estimate.is_some());
        }
        assert_eq!(share.len(), 2, "one entry per tip mass");
        assert_eq!(share.models(), 1, "one model for every run");
    }
}

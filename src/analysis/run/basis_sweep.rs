//! Stages 3 and 4 of the driver: the reduced basis (probed at the ends and the middle of the
//! sweep, enriched where its residual is too large) and the sweep on it, each point checked,
//! then tracked, classified and annotated in named steps.

use super::super::plan::Plan;
use super::super::stages::{
    Basis, Sweep, ENRICHMENT_ROUNDS, SPARE_ANCHOR_MODES, SPARE_TRACKING_MODES,
};
use super::{Control, Eta, Phase, Progress, RunError, RESIDUAL_TOLERANCE};
use crate::solver::campbell::sweep::{sweep_point, sweep_point_with_spare};
use crate::solver::campbell::tracking::track;
use crate::solver::campbell::SweepPoint;
use crate::solver::linalg::sparse::dense_transpose_times;
use crate::solver::post::classify::{ordinals, RigidFields};
use crate::solver::post::participation::{Participation, ReducedParticipation};
use crate::solver::post::reduced_classifier::{basis_stations, ReducedClassifier};
use crate::solver::post::root_reaction::{ReducedRootReaction, RootReaction};
use crate::solver::post::sensitivity::{ReducedSpinParts, SpinSensitivity};
use crate::solver::post::whirl::{ReducedWhirl, WhirlShares};
use crate::solver::qep::dense::Verdict;
use crate::solver::satellite::MassProperties;
use crate::solver::{EigenError, ModeClass, ReducedBasis, SpinningSystem};
use std::time::Instant;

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
    let (classes, whirls) = classes_and_whirls(sys, basis, &rigid, &points)?;
    let ordinals = classes.iter().map(|c| ordinals(c)).collect();
    let (rigid_mass, participations, reactions) = root_forms(plan, sys, basis, &points)?;
    let sensitivities = spin_sensitivities(plan, sys, basis, &points)?;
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

/// `form` of every point, with a cancel check per point: classifying 60 modes at 948 points
/// took 16 s at 224 basis vectors (`examples/cost_calibration`), and the forms below cost as
/// much.
fn per_point<T>(
    points: &[SweepPoint],
    mut form: impl FnMut(&SweepPoint) -> T,
) -> Result<Vec<T>, EigenError> {
    points
        .iter()
        .map(|p| {
            crate::solver::cancel::checkpoint()?;
            Ok(form(p))
        })
        .collect()
}

/// Each point's mode classes (in reduced coordinates) and whirl shares (three forms per mode
/// and point, batched).
type ClassesAndWhirls = (Vec<Vec<ModeClass>>, Vec<Vec<Option<WhirlShares>>>);

/// The points' classes and whirls, both read from the basis' stations.
fn classes_and_whirls(
    sys: &SpinningSystem<'_>,
    basis: &Basis,
    rigid: &RigidFields,
    points: &[SweepPoint],
) -> Result<ClassesAndWhirls, RunError> {
    let stations = basis_stations(sys, &basis.rb)?;
    let reduced = ReducedClassifier::for_basis_stations(sys, &basis.rb, rigid, &stations)?;
    let whirl = ReducedWhirl::new(rigid, &stations, sys.setup.hub.unit_axis());
    drop(stations);
    let classes = per_point(points, |p| reduced.classify_modes(&p.modes))?;
    let whirls = per_point(points, |p| whirl.shares_of_all(&vectors_of(p)))?;
    Ok((classes, whirls))
}

/// The root's rigid-body mass properties, and each point's effective masses and root
/// reactions.
type RootForms = (
    MassProperties,
    Vec<Vec<Option<Participation>>>,
    Vec<Vec<Option<RootReaction>>>,
);

/// The free satellite's root couplings (its mass coupling is the root's rigid motions times
/// `M`): the effective masses and the root reactions (`post::root_reaction`) read them.
fn root_forms(
    plan: &Plan<'_>,
    sys: &SpinningSystem<'_>,
    basis: &Basis,
    points: &[SweepPoint],
) -> Result<RootForms, RunError> {
    let coupling = crate::solver::satellite::BoomCoupling::new(sys);
    let rigid_mass = coupling.props;
    let project =
        |c: &faer::Mat<f64>| dense_transpose_times(basis.rb.v.as_ref(), c.as_ref(), plan.eigen.par);
    let participation = ReducedParticipation::new(project(&coupling.mass), basis.rb.m.as_ref());
    let participations = per_point(points, |p| participation.of_all(&vectors_of(p)))?;
    let reaction = ReducedRootReaction::new(
        project(&coupling.mass),
        project(&coupling.g1),
        project(&coupling.k2),
        basis.rb.m.as_ref(),
        rigid_mass.mass_kg,
    );
    drop(coupling);
    let reactions = per_point(points, |p| {
        let modes: Vec<(faer::c64, &[faer::c64])> = p
            .modes
            .iter()
            .map(|m| (m.lambda, m.vector.as_slice()))
            .collect();
        reaction.of_all(p.spin_rad_s, &modes)
    })?;
    Ok((rigid_mass, participations, reactions))
}

/// Each point's `d ln f / d ln s` to the parts of `K_2`. A cancel check per point here too:
/// six `r x r` forms per mode and point, 722 points x 60 modes at 224 vectors went 12.8 s
/// without one (`examples/cost_calibration`, the largest work accepted).
fn spin_sensitivities(
    plan: &Plan<'_>,
    sys: &SpinningSystem<'_>,
    basis: &Basis,
    points: &[SweepPoint],
) -> Result<Vec<Vec<Option<SpinSensitivity>>>, RunError> {
    let parts = ReducedSpinParts::for_basis(sys, &basis.rb, plan.eigen.par);
    Ok(per_point(points, |p| {
        let stable: Vec<bool> = p.verdicts.iter().map(|v| *v == Verdict::Stable).collect();
        parts.sensitivities(&basis.rb, p.spin_rad_s, plan.coriolis, &p.modes, &stable)
    })?)
}

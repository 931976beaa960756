//! What the driver's stages hand each other, and what a run is asked and answers: the
//! settings, progress and errors of a run, and the stage outputs (`Basis`, `Sweep`,
//! `Critical`) that the report, the notes, the error estimate and the mode shapes read.
//!
//! Invariant: types and their small methods only; it depends on `plan` and the solver, and
//! nothing in `analysis/` but the driver (`run.rs`) depends on the driver, so the stages that
//! read these outputs do not import it (before, `analysis/` was one import cycle through
//! `run.rs`).

use super::plan::Plan;
use crate::solver::campbell::crossings::UnstableRange;
use crate::solver::campbell::flutter::FlutterRefinement;
use crate::solver::campbell::tracking::Tracking;
use crate::solver::campbell::{Crossing, Divergence, SweepPoint};
use crate::solver::post::classify::RigidFields;
use crate::solver::post::participation::Participation;
use crate::solver::post::root_reaction::RootReaction;
use crate::solver::post::sensitivity::SpinSensitivity;
use crate::solver::post::whirl::WhirlShares;
use crate::solver::satellite::MassProperties;
use crate::solver::{
    Cancel, EigenError, ModeClass, ModelError, ReducedBasis, RestShare, SpinningSystem,
};
use std::sync::Arc;

/// `boomcuf <version>`; part of the identity of a result.
pub const SOLVER_VERSION: &str = concat!("boomcuf ", env!("CARGO_PKG_VERSION"));

/// Largest energy-norm residual accepted at the probe points before the basis is enriched.
pub const RESIDUAL_TOLERANCE: f64 = 1e-2;

/// Enrichment rounds at most (each adds the undamped modes at the worst probe point).
pub(crate) const ENRICHMENT_ROUNDS: usize = 2;

/// Undamped modes computed per anchor beyond the wanted ones, so that the Ritz values of the
/// wanted ones converge.
pub(crate) const SPARE_ANCHOR_MODES: usize = 4;

/// Pairs solved per sweep point above the reported ones, as candidates for the branch
/// tracking only (docs/validation.md, "Branch tracking"): a branch near the top of the window
/// is matched against them rather than against a mode entering the window. They come from the
/// same dense QEP (which returns all pairs of the basis), so they cost their MACs only. As many
/// as the anchors' spare modes: those are in the basis at the anchors (their Ritz vectors are
/// shapes of the model, good enough to be matched by MAC); pairs further up are combinations
/// of Krylov vectors whose shapes are not converged.
pub(crate) const SPARE_TRACKING_MODES: usize = SPARE_ANCHOR_MODES;

/// The stages a run reports as it enters them, in the order it runs them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Phase {
    /// Section integrals and assembly of the beam model.
    Model,
    /// The spinning system (prestress), the reduced basis and the static response.
    Basis,
    /// The spin sweep (reported after every point), tracking and classification.
    Sweep,
    /// Divergence speeds, crossings and the flutter refinement.
    CriticalSpeeds,
    /// The coarser models of the error estimate.
    ErrorEstimate,
    /// Mode-shape meshes.
    Shapes,
    /// The coupled satellite (components, coupled sweep, verdict).
    Satellite,
}

impl Phase {
    /// Every phase, in order.
    pub const ALL: [Phase; 7] = [
        Phase::Model,
        Phase::Basis,
        Phase::Sweep,
        Phase::CriticalSpeeds,
        Phase::ErrorEstimate,
        Phase::Shapes,
        Phase::Satellite,
    ];

    /// Its name on the wire (`progress.phase`).
    pub fn name(self) -> &'static str {
        match self {
            Phase::Model => "model",
            Phase::Basis => "basis",
            Phase::Sweep => "sweep",
            Phase::CriticalSpeeds => "critical_speeds",
            Phase::ErrorEstimate => "error_estimate",
            Phase::Shapes => "shapes",
            Phase::Satellite => "satellite",
        }
    }

    /// Its place in [`Phase::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// The cost model's stages (`analysis::cost`) this phase runs.
    fn cost_stages(self) -> &'static [&'static str] {
        match self {
            Phase::Model => &["section integrals and assembly"],
            Phase::Basis => &["prestress", "reduced basis", "static response"],
            Phase::Sweep => &["sweep", "tracking", "classification"],
            Phase::CriticalSpeeds => &["critical speeds", "flutter refinement"],
            Phase::ErrorEstimate => &["error estimate"],
            Phase::Shapes => &["mode shapes"],
            Phase::Satellite => &["satellite components", "satellite sweep"],
        }
    }
}

/// The time left of a run from the cost model (`analysis::cost`): each phase's estimated work
/// on the reference machine, rescaled by how fast this run has gone so far (the ratio of its
/// elapsed time to the estimate of the work done), so that a slower or busier machine shows
/// a longer time left. An estimate, not a promise: the cost model is an upper bound within a
/// factor of about two on the reference machine (docs/reliability.md).
#[derive(Clone, Debug)]
pub struct Eta {
    phase_seconds: [f64; 7],
    started: std::time::Instant,
}

/// Below this much estimated work done the run's own speed is not yet known [s]: the
/// reference machine's rates are used as they are.
const ETA_MIN_DONE_S: f64 = 0.05;

impl Eta {
    /// From the cost estimate of the request; the clock starts now.
    pub fn of(req: &super::request::AnalysisRequest) -> Eta {
        let cost = super::cost::estimate(req);
        let phase_seconds = Phase::ALL.map(|p| {
            cost.stages
                .iter()
                .filter(|(name, _)| p.cost_stages().contains(name))
                .map(|(_, s)| *s)
                .sum()
        });
        Eta {
            phase_seconds,
            started: std::time::Instant::now(),
        }
    }

    /// Seconds left with `fraction` (0 to 1) of `phase` done; `None` without an estimate.
    pub fn seconds_left(&self, phase: Phase, fraction: f64) -> Option<f64> {
        let total: f64 = self.phase_seconds.iter().sum();
        if total.is_nan() || total <= 0.0 {
            return None;
        }
        let i = phase.index();
        let done = self.phase_seconds[..i].iter().sum::<f64>()
            + fraction.clamp(0.0, 1.0) * self.phase_seconds[i];
        let elapsed = self.started.elapsed().as_secs_f64();
        let speed = if done > ETA_MIN_DONE_S {
            (elapsed / done).clamp(0.05, 50.0)
        } else {
            1.0
        };
        Some(((total - done) * speed).max(0.0))
    }
}

/// How far a running analysis has got: reported as it enters each phase and after every
/// spin point of the sweep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// The phase running.
    pub phase: Phase,
    /// Spin points finished.
    pub points_done: usize,
    /// Spin points of the sweep.
    pub points_total: usize,
    /// The spin rate just finished [rad/s] (none before the first point).
    pub spin_rad_s: Option<f64>,
    /// The estimated time left [s] ([`Eta`]).
    pub seconds_left: Option<f64>,
}

/// What the progress callback wants next.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Control {
    /// Go on.
    Continue,
    /// Stop at this spin point; the run returns [`RunError::Cancelled`].
    Cancel,
}

/// How the run may use the machine, and when it must stop.
#[derive(Clone, Debug)]
pub struct RunSettings {
    /// Threads for the linear algebra of this run (1: single-threaded). Do not combine
    /// several multi-threaded runs on one machine (docs/theory.md section 6).
    pub threads: usize,
    /// Polled between the solver's steps (`solver::cancel`): answering true stops the run
    /// within one step with [`RunError::Cancelled`].
    pub cancel: Cancel,
    /// Rest-state quantities shared with the other runs of a study (`solver::RestShare`:
    /// the factor of `K_e`, the modes at rest, the coarser restrictions of `K_e` and `M`),
    /// for runs whose boom and tip body are the same. Every run of one share must have the
    /// same `threads`. The service's jobs run without one (its memory limit counts one factor
    /// per job, `cost.rs`); the in-process studies (`trade::run_study`, the paper study)
    /// use one.
    pub rest: Option<Arc<RestShare>>,
}

impl PartialEq for RunSettings {
    /// Equal threads and cancel, and the same share (or none).
    fn eq(&self, other: &RunSettings) -> bool {
        self.threads == other.threads
            && self.cancel == other.cancel
            && match (&self.rest, &other.rest) {
                (None, None) => true,
                (Some(a), Some(b)) => Arc::ptr_eq(a, b),
                _ => false,
            }
    }
}

impl Default for RunSettings {
    fn default() -> Self {
        RunSettings {
            threads: 1,
            cancel: Cancel::never(),
            rest: None,
        }
    }
}

impl RunSettings {
    /// faer's parallelism for these settings.
    pub fn par(&self) -> faer::Par {
        if self.threads <= 1 {
            faer::Par::Seq
        } else {
            faer::Par::rayon(self.threads)
        }
    }
}

/// Why a run stopped without a result.
#[derive(Debug, Clone, thiserror::Error)]
pub enum RunError {
    /// The solver could not compute this model.
    #[error(transparent)]
    Model(ModelError),
    /// The satellite cannot be assembled (its layout; validation names these first).
    #[error("satellite: {0}")]
    Satellite(crate::solver::satellite::SatelliteError),
    /// The request cannot give what was asked of it (the coupled mode shapes of a request
    /// without a satellite): the reason.
    #[error("{0}")]
    Unavailable(String),
    /// The progress callback or the cancel check asked to stop.
    #[error("cancelled after {points_done} of {points_total} spin points")]
    Cancelled {
        /// Spin points finished.
        points_done: usize,
        /// Spin points of the sweep.
        points_total: usize,
        /// What the finished spin points give when the run was stopped during the sweep
        /// with at least one point done on its final basis (`AnalysisResult::partial` set):
        /// their modes, branches and classes, no critical speeds, error estimate, shapes or
        /// satellite.
        partial: Option<Box<super::result::AnalysisResult>>,
    },
}

impl From<EigenError> for RunError {
    fn from(e: EigenError) -> Self {
        match e {
            EigenError::Interrupted => RunError::Cancelled {
                points_done: 0,
                points_total: 0,
                partial: None,
            },
            e => RunError::Model(ModelError::Eigen(e)),
        }
    }
}

impl From<ModelError> for RunError {
    fn from(e: ModelError) -> Self {
        match e {
            ModelError::Eigen(e) => e.into(),
            e => RunError::Model(e),
        }
    }
}

/// The reduced basis a sweep is solved on, and how it was checked.
pub(crate) struct Basis {
    pub rb: ReducedBasis,
    /// Modes kept per spin point.
    pub wanted: usize,
    /// Undamped modes computed per anchor.
    pub(crate) per_anchor: usize,
    /// Enrichments left (before and during the sweep, [`ENRICHMENT_ROUNDS`] in all).
    pub(crate) enrichments_left: usize,
    /// The largest residual of a kept pair over the sweep and its spin rate [rad/s] (set by
    /// `run::sweep`).
    pub worst_residual: (f64, f64),
}

impl Basis {
    /// Adds the undamped modes at `spin_rad_s` to the basis (one enrichment); false when none
    /// is left or `spin_rad_s` is an anchor already.
    pub(crate) fn enrich(
        &mut self,
        plan: &Plan<'_>,
        sys: &SpinningSystem<'_>,
        spin_rad_s: f64,
    ) -> Result<bool, RunError> {
        if self.enrichments_left == 0 || self.rb.anchors_rad_s.contains(&spin_rad_s) {
            return Ok(false);
        }
        let mut anchors = self.rb.anchors_rad_s.clone();
        anchors.push(spin_rad_s);
        self.rb = ReducedBasis::build(sys, &anchors, self.per_anchor, plan.coriolis, &plan.eigen)?;
        self.enrichments_left -= 1;
        Ok(true)
    }
}

/// The sweep: one point per spin rate, the branches through it, and every mode's class.
pub(crate) struct Sweep {
    pub points: Vec<SweepPoint>,
    /// `branch[p][k]`: the branch of mode `k` of point `p`.
    pub branch: Vec<Vec<usize>>,
    /// Smallest MAC along each branch.
    pub min_mac: Vec<f64>,
    /// The whole tracking: spare modes' branches, join MACs, where branches start and end.
    pub tracking: Tracking,
    /// `classes[p][k]` and its ordinal within its class at that point.
    pub classes: Vec<Vec<ModeClass>>,
    pub ordinals: Vec<Vec<usize>>,
    /// `whirls[p][k]`: how mode `k` of point `p` splits into forward, backward and axial
    /// motion seen from the inertial frame (`None` where the boom does not move).
    pub whirls: Vec<Vec<Option<WhirlShares>>>,
    /// `participations[p][k]`: the effective masses of the root's rigid motions in mode `k`
    /// of point `p`, and the boom's and tip body's mass properties about the root-section
    /// centroid they are fractions of.
    pub participations: Vec<Vec<Option<Participation>>>,
    pub rigid_mass: MassProperties,
    /// `reactions[p][k]`: the root reaction of mode `k` of point `p` per metre of its
    /// mass-weighted RMS displacement.
    pub reactions: Vec<Vec<Option<RootReaction>>>,
    /// `sensitivities[p][k]`: how much mode `k` of point `p` hinges on the spin-dependent
    /// stiffness (`None` for a divergent or fluttering pair, and at rest).
    pub sensitivities: Vec<Vec<Option<SpinSensitivity>>>,
    pub classifier: RigidFields,
    pub seconds: f64,
    pub classification_seconds: f64,
    /// The sweep was stopped after this many points (`points` holds them): the run gives a
    /// partial result ([`RunError::Cancelled`]).
    pub cancelled_after: Option<usize>,
}

/// Critical speeds: divergence speeds from the pencil (with the buckling mode's class),
/// engine-order crossings and instability ranges on the sweep.
pub(crate) struct Critical {
    pub divergences: Vec<(Divergence, ModeClass)>,
    pub crossings: Vec<Crossing>,
    /// Sign changes not reported as crossings (across a break of the branch, or the mode lost
    /// inside the bracket).
    pub rejected_crossings: usize,
    /// Divergent and flutter ranges (flutter edges bisected between sweep points).
    pub unstable: Vec<UnstableRange>,
    /// What the flutter refinement did.
    pub flutter: FlutterRefinement,
    pub searched_up_to_rad_s: f64,
    /// Negative eigenvalues of `K` at `searched_up_to_rad_s` (inertia count).
    pub divergent_modes_at_max: usize,
    pub seconds: f64,
}

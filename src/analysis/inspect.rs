//! The driver's intermediate stages opened up for validation tests, benchmarks and checks
//! against full-order solves (not needed to run an analysis).

use super::plan::Plan;
use super::request::AnalysisRequest;
use super::run::{
    build_model, reduced_basis, spinning_system, sweep, Control, RunError, RunSettings,
};
use crate::solver::campbell::divergence::divergence_speeds;
use crate::solver::campbell::tracking::BranchEnd;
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

/// The tip box of the validation configuration with three divergence speeds (with
/// `base_radius_ratio` 1 on the paper's boom, root-graded:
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

/// The branch tracking of a request's sweep, seen from the inside (the tracking study and
/// `tests/validation_tracking.rs`).
#[derive(Clone, Debug, Default)]
pub struct TrackingCheck {
    /// The MAC of every join of a reported mode with its branch's mode at the previous point.
    pub join_macs: Vec<f64>,
    /// Where a branch leaves the reported window at point `p` and another enters it there:
    /// the MAC between the leaving branch's last reported mode (point `p - 1`) and the
    /// entering branch's first (point `p`): the join a perfect assignment on the reported
    /// modes alone would have made.
    pub forced_join_macs: Vec<f64>,
    /// Branches, and how many start or end inside the sweep by leaving the window or at the
    /// MAC floor.
    pub branches: usize,
    pub window_ends: usize,
    pub floor_ends: usize,
}

/// Runs a request's sweep (as a run does) and reports its tracking.
pub fn tracking_check(
    req: &AnalysisRequest,
    settings: &RunSettings,
) -> Result<TrackingCheck, RunError> {
    crate::solver::cancel::scope(&settings.cancel, || {
        let plan = Plan::new(req, settings);
        let (model, _) = build_model(&plan, None)?;
        let sys = spinning_system(&plan, &model.model)?;
        let mut basis = reduced_basis(&plan, &sys)?;
        let sw = sweep(
            &plan,
            &sys,
            &mut basis,
            &super::stages::Eta::of(req),
            &mut |_| Control::Continue,
        )?;
        let t = &sw.tracking;
        let mut out = TrackingCheck {
            branches: t.count(),
            ..TrackingCheck::default()
        };
        for ends in [&t.starts, &t.ends] {
            out.window_ends += ends.iter().filter(|e| **e == BranchEnd::Window).count();
            out.floor_ends += ends.iter().filter(|e| **e == BranchEnd::MacFloor).count();
        }
        out.join_macs = t.join_mac.iter().flatten().flatten().copied().collect();
        for p in 1..sw.points.len() {
            let at = |q: usize, b: usize| t.branch[q].iter().position(|&x| x == b);
            for b in (0..t.count()).filter(|&b| t.last_point[b] == p - 1) {
                for c in (0..t.count()).filter(|&c| t.first_point[c] == p) {
                    if let (Some(i), Some(j)) = (at(p - 1, b), at(p, c)) {
                        out.forced_join_macs.push(basis.rb.mac(
                            &sw.points[p - 1].modes[i].vector,
                            &sw.points[p].modes[j].vector,
                        ));
                    }
                }
            }
        }
        Ok(out)
    })
}

/// One flutter or divergent range of [`small_gyroscopic_sweep`].
#[derive(Clone, Debug, PartialEq)]
pub struct SmallRange {
    /// `true`: flutter; `false`: divergence.
    pub flutter: bool,
    pub branch: usize,
    pub partner: Option<usize>,
    /// First and last sweep point [rad/s], refined onset and end.
    pub from_rad_s: f64,
    pub to_rad_s: f64,
    pub onset_rad_s: Option<f64>,
    pub end_rad_s: Option<f64>,
    pub between_points: bool,
}

/// One mode of a point of [`small_gyroscopic_sweep`].
#[derive(Clone, Debug, PartialEq)]
pub struct SmallMode {
    /// `Re(lambda)`, `Im(lambda)` [rad/s].
    pub re: f64,
    pub im: f64,
    /// The verdict as the result writes it: `stable`, `divergent`, `flutter`.
    pub stability: &'static str,
    pub branch: usize,
    /// The flutter partner's branch.
    pub partner: Option<usize>,
}

/// What [`small_gyroscopic_sweep`] found.
#[derive(Clone, Debug, Default)]
pub struct SmallSweep {
    /// Per point, per reported mode.
    pub modes: Vec<Vec<SmallMode>>,
    pub ranges: Vec<SmallRange>,
    /// Reduced solves of the flutter refinement.
    pub refinement_solves: usize,
}

/// The sweep's stages (solve with spare modes, tracking, instability ranges, flutter
/// refinement) on the gyroscopic system `(lambda^2 M + lambda Omega G_1 + K_e + Omega^2 K_2)`
/// given by small dense matrices, as a run applies them to its reduced basis; `wanted` modes
/// reported per point, `indefinite_above_rad_s` the lowest divergence speed (where a run takes
/// it from the inertia count).
pub fn small_gyroscopic_sweep(
    ke: Mat<f64>,
    k2: Mat<f64>,
    g1: Mat<f64>,
    m: Mat<f64>,
    rates_rad_s: &[f64],
    wanted: usize,
    indefinite_above_rad_s: Option<f64>,
) -> Result<SmallSweep, EigenError> {
    use crate::solver::campbell::crossings::instability_ranges;
    use crate::solver::campbell::flutter::refine_flutter;
    use crate::solver::campbell::sweep::sweep_point_with_spare;
    use crate::solver::campbell::tracking::track;
    use crate::solver::qep::dense::Verdict;
    let rb = ReducedBasis::from_matrices(ke, k2, g1, m);
    let spare = super::stages::SPARE_TRACKING_MODES;
    let points = rates_rad_s
        .iter()
        .map(|&s| sweep_point_with_spare(&rb, s, true, wanted, spare))
        .collect::<Result<Vec<_>, _>>()?;
    let tracking = track(&rb, &points);
    let mut ranges = instability_ranges(&points, &tracking);
    let refinement = refine_flutter(
        &rb,
        true,
        &points,
        &tracking,
        &mut ranges,
        indefinite_above_rad_s,
    );
    let name = |v: Verdict| match v {
        Verdict::Stable => "stable",
        Verdict::Divergent => "divergent",
        Verdict::Flutter => "flutter",
    };
    let modes = points
        .iter()
        .enumerate()
        .map(|(p, pt)| {
            (0..pt.modes.len())
                .map(|k| {
                    let partner = pt.partners[k].and_then(|j| {
                        if j < pt.modes.len() {
                            Some(tracking.branch[p][j])
                        } else {
                            tracking.spare_branch[p]
                                .get(j - pt.modes.len())
                                .copied()
                                .flatten()
                        }
                    });
                    let l = pt.modes[k].lambda;
                    SmallMode {
                        re: l.re,
                        im: l.im,
                        stability: name(pt.verdicts[k]),
                        branch: tracking.branch[p][k],
                        partner,
                    }
                })
                .collect()
        })
        .collect();
    Ok(SmallSweep {
        modes,
        ranges: ranges
            .into_iter()
            .map(|r| SmallRange {
                flutter: r.verdict == Verdict::Flutter,
                branch: r.branch,
                partner: r.partner,
                from_rad_s: rates_rad_s[r.first],
                to_rad_s: rates_rad_s[r.last],
                onset_rad_s: r.onset_rad_s,
                end_rad_s: r.end_rad_s,
                between_points: r.between_points,
            })
            .collect(),
        refinement_solves: refinement.solves,
    })
}

/// The sweep where a branch leaves the reported window (`tests/validation_tracking.rs`,
/// `examples/tracking_study`): three modes on a hub of ten boom lengths up to 60 rad/s, TE 3
/// on 10 B4; the out-of-plane bending branch rises steeply with spin (centrifugal stiffening
/// grows with the base radius) and leaves the window of three modes while others enter it.
pub fn leaving_window_request() -> AnalysisRequest {
    let mut r = super::paper_preset();
    r.model.expansion.order = 3;
    r.model.elements.count = 10;
    r.output.modes = 3;
    r.hub.base_radius_ratio = Some(10.0);
    r.spin = super::request::SpinInput {
        from_rad_s: Some(0.0),
        to_rad_s: Some(60.0),
        steps: Some(61),
        values_rad_s: None,
    };
    r
}

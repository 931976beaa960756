//! The seed paper's study, reproduced: tip-mass ratio omega in {0, 1, 5}, base-radius ratio
//! delta in {0, 1, 2, 3}, spin 0-20 rad/s (201 points), the first five frequencies, critical
//! speeds, the prestress models compared, the tip load's shape, and the reduced basis checked
//! against full-order solves. [`PaperStudy::markdown`] is `docs/paper-reproduction.md`
//! (`cargo run --release --example paper_study`); `tests/docs_generated.rs` recomputes it and
//! fails when the committed tables differ (timings excepted).

use crate::analysis::inspect::{model_spec, reduced_system};
use crate::analysis::request::{PrestressModel, SpinInput, TipLoadInput, TipSizeInput};
use crate::analysis::{
    paper_preset, run, run_with, AnalysisRequest, AnalysisResult, Control, RunError, RunSettings,
};
use crate::solver::{full_order_qep, BeamModel, RestShare};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// The paper's tip-mass ratios `omega = m_t / m_B`.
pub const OMEGAS: [f64; 3] = [0.0, 1.0, 5.0];
/// The paper's base-radius ratios `delta = r0 / L`.
pub const DELTAS: [f64; 4] = [0.0, 1.0, 2.0, 3.0];
/// Spin points of each Campbell sweep (0-20 rad/s).
pub const POINTS: usize = 201;
/// The heading of the report's timing section (left out of the generated-artefact check).
pub const COST_HEADING: &str = "## 9. Cost";

pub(super) const PAPER_STATIC_HZ: [f64; 5] = [3.134, 5.535, 14.09, 18.01, 19.67];
pub(super) const PAPER_DROP_PERCENT: [f64; 5] = [55.07, 47.52, 54.13, 28.82, 24.50];
pub(super) const PAPER_RISE_PERCENT: [f64; 3] = [53.15, 91.89, 123.88];
/// Spin rates of the full-order check [rad/s].
const CHECK_SPINS: [f64; 3] = [0.0, 10.0, 20.0];
/// Modes compared in the full-order check.
pub(super) const CHECK_MODES: usize = 10;
/// The tip boxes of table 7: name, edges along (y, x, z) [m].
pub(super) const TIP_BOXES: [(&str, [f64; 3]); 3] = [
    ("20 x 20 x 20 (default)", [0.02, 0.02, 0.02]),
    ("10 x 100 x 10", [0.01, 0.1, 0.01]),
    ("10 x 10 x 100", [0.01, 0.01, 0.1]),
];

/// One configuration of the study and its result.
pub struct Config {
    /// Tip-mass ratio.
    pub omega: f64,
    /// Base-radius ratio.
    pub delta: f64,
    /// The 201-point sweep.
    pub result: AnalysisResult,
    /// Wall time of the analysis (single-threaded) [s].
    pub seconds: f64,
}

/// Everything the report shows.
pub struct PaperStudy {
    /// The 12 configurations, omega-major.
    pub configs: Vec<Config>,
    /// Wall time of the 12 analyses on the workers [s].
    pub study_seconds: f64,
    /// Workers the study ran on.
    pub workers: usize,
    /// omega = 0, delta = 0 at 0 and 20 rad/s: analytic and consistent prestress.
    pub prestress: [AnalysisResult; 2],
    /// The tip boxes of table 7 at 41 points.
    pub tip_boxes: Vec<AnalysisResult>,
    /// Largest relative frequency difference of the reduced basis from full-order solves.
    pub worst_reduced_error: f64,
    /// Full-order solves done and their total time [s].
    pub full_solves: usize,
    /// Total time of the full-order solves [s].
    pub full_seconds: f64,
    /// The paper preset as `boomcuf preset paper` gives it (21 points).
    pub preset: AnalysisResult,
}

/// A request of the study: the paper's boom with tip-mass ratio `omega` (a 20 mm cube),
/// base-radius ratio `delta` and `points` spin rates 0-20 rad/s.
pub fn request(omega: f64, delta: f64, points: usize) -> AnalysisRequest {
    let mut r = paper_preset();
    r.tip_load = (omega > 0.0).then(|| TipLoadInput {
        mass_ratio: Some(omega),
        ..TipLoadInput::default()
    });
    r.hub.base_radius_ratio = Some(delta);
    r.spin = SpinInput {
        from_rad_s: Some(0.0),
        to_rad_s: Some(20.0),
        steps: Some(points),
        values_rad_s: None,
    };
    r
}

impl PaperStudy {
    /// Runs the whole study; the 12 sweeps on `workers` single-threaded workers.
    pub fn run(workers: usize) -> Result<PaperStudy, RunError> {
        let pairs: Vec<(f64, f64)> = OMEGAS
            .iter()
            .flat_map(|&w| DELTAS.iter().map(move |&d| (w, d)))
            .collect();
        let t0 = Instant::now();
        let configs = run_on_workers(&pairs, workers.max(1))?;
        let study_seconds = t0.elapsed().as_secs_f64();
        let mut analytic = request(0.0, 0.0, 2);
        analytic.model.prestress = PrestressModel::Analytic;
        let prestress = [run(&analytic)?, run(&request(0.0, 0.0, 2))?];
        let tip_boxes = TIP_BOXES
            .iter()
            .map(|(_, size)| {
                let mut req = request(1.0, 0.0, 41);
                if let Some(t) = req.tip_load.as_mut() {
                    t.size = TipSizeInput {
                        along_y_m: size[0],
                        along_x_m: size[1],
                        along_z_m: size[2],
                    };
                }
                run(&req)
            })
            .collect::<Result<Vec<_>, _>>()?;
        let (worst_reduced_error, full_solves, full_seconds) = full_order_check(&pairs)?;
        Ok(PaperStudy {
            configs,
            study_seconds,
            workers,
            prestress,
            tip_boxes,
            worst_reduced_error,
            full_solves,
            full_seconds,
            preset: run(&paper_preset())?,
        })
    }

    /// The result of configuration `(omega, delta)`.
    pub fn get(&self, omega: f64, delta: f64) -> &AnalysisResult {
        self.configs
            .iter()
            .find(|c| c.omega == omega && c.delta == delta)
            .map(|c| &c.result)
            .unwrap_or(&self.configs[0].result)
    }

    /// The Markdown of `docs/paper-reproduction.md`; `image(omega, delta)` names the Campbell
    /// plot of a configuration (relative to `docs/`).
    pub fn markdown(&self, image: &dyn Fn(f64, f64) -> String) -> String {
        let mut out = String::new();
        self.intro(&mut out);
        self.static_table(&mut out);
        self.tip_drop_table(&mut out);
        self.rise_table(&mut out);
        self.critical_table(&mut out);
        self.campbell_tables(&mut out, image);
        self.prestress_table(&mut out);
        self.tip_box_table(&mut out);
        self.reduced_check(&mut out);
        self.cost(&mut out);
        self.explanation(&mut out);
        out
    }
}

/// The study's 12 analyses on `workers` threads, in the order of `pairs`.
fn run_on_workers(pairs: &[(f64, f64)], workers: usize) -> Result<Vec<Config>, RunError> {
    let mut results: Vec<Option<Result<Config, RunError>>> =
        (0..pairs.len()).map(|_| None).collect();
    // The configurations of one tip mass share `K_e` and `M` (the base radius changes the
    // prestress only): their factor of `K_e`, modes at rest and coarser restrictions are made
    // once (`RunSettings::rest`). Handed out base radius first, so that the workers' first
    // analyses are of different tip masses (none waits for another's entry).
    let settings = RunSettings {
        rest: Some(Arc::new(RestShare::new(OMEGAS.len()))),
        ..RunSettings::default()
    };
    let mut order: Vec<usize> = (0..pairs.len()).collect();
    order.sort_by(|&a, &b| pairs[a].1.total_cmp(&pairs[b].1));
    let next = AtomicUsize::new(0);
    std::thread::scope(|scope| {
        let handles: Vec<_> = (0..workers)
            .map(|_| {
                scope.spawn(|| {
                    let mut done = Vec::new();
                    while let Some(&i) = order.get(next.fetch_add(1, Ordering::SeqCst)) {
                        let t = Instant::now();
                        let (omega, delta) = pairs[i];
                        let req = request(omega, delta, POINTS);
                        let result = run_with(&req, &settings, &mut |_| Control::Continue);
                        let seconds = t.elapsed().as_secs_f64();
                        done.push((
                            i,
                            result.map(|result| Config {
                                omega,
                                delta,
                                result,
                                seconds,
                            }),
                        ));
                    }
                    done
                })
            })
            .collect();
        for h in handles {
            if let Ok(done) = h.join() {
                for (i, r) in done {
                    results[i] = Some(r);
                }
            }
        }
    });
    results
        .into_iter()
        .map(|r| {
            r.unwrap_or(Err(RunError::Cancelled {
                points_done: 0,
                points_total: POINTS,
                partial: None,
            }))
        })
        .collect()
}

/// The reduced basis of each configuration against full-order shift-invert Arnoldi solves at
/// [`CHECK_SPINS`]: the largest relative frequency difference, the solves and their time.
fn full_order_check(pairs: &[(f64, f64)]) -> Result<(f64, usize, f64), RunError> {
    let (mut worst, mut solves, mut seconds) = (0.0f64, 0, 0.0);
    for &(w, d) in pairs {
        let req = request(w, d, POINTS);
        let model = BeamModel::build(&model_spec(&req))?;
        let solved = reduced_system(&req, &model, &RunSettings::default())?;
        for spin in CHECK_SPINS {
            let (red, _) = solved.rb.solve(spin, true)?;
            let t = Instant::now();
            let full = full_order_qep(&solved.sys, spin, true, CHECK_MODES, faer::Par::Seq)?;
            seconds += t.elapsed().as_secs_f64();
            solves += 1;
            for k in 0..CHECK_MODES {
                let e = (red[k].omega() - full[k].0.im).abs() / full[k].0.im;
                worst = worst.max(e);
            }
        }
    }
    Ok((worst, solves, seconds))
}

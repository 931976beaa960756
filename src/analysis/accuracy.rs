//! The accuracy statement of a run (docs/theory.md section 6.7): an estimate of the
//! discretization error of every reported frequency, from two coarser models that are exact
//! subspaces of the run's (`solver::spinning::coarse`): Taylor order N - 1 (the hierarchical
//! basis' first functions) and the mesh with neighbouring elements merged pairwise.
//!
//! At each check spin rate ([`check_spins`]) the undamped frequencies `f_k` of the run's model
//! (Ritz values on the sweep's reduced basis) are compared index by index with the coarser
//! models' `f_k^c >= f_k` (Courant-Fischer; Ritz values of the coarser pencil on the energy
//! projections of the run's modes, upper bounds of the coarser model's own): the relative estimate of mode `k` is
//! `(f_k^order - f_k) / f_k + (f_k^mesh - f_k) / f_k`. Reading each difference as a bound on
//! the run's own error assumes the error at least halves from the coarser model to the run's
//! (one more Taylor order, twice the elements); `tests/validation_error_estimate.rs` checks
//! that it bounds the difference from a converged model on the paper's configurations.

use super::plan::Plan;
use super::result::{ErrorEstimate, ErrorEstimateFacts, SpinPoint};
use super::stages::{Basis, RunError};
use crate::solver::linalg::sparse::symmetric_times;
use crate::solver::spinning::coarse::{dense_pencil, CoarseSystem, Coarsening};
use crate::solver::SpinningSystem;
use faer::Mat;
use std::time::Instant;

/// The spin rates the coarser models are solved at: the lowest and the highest of the sweep.
/// The discretization error changes with the spin rate through the prestress and the spin
/// softening, both `Omega^2 K_2`, monotone from the lowest rate to the highest; a point in
/// between takes the larger of the two ends' values for its mode index (see [`Accuracy`]).
pub(crate) fn check_spins(plan: &Plan<'_>) -> Vec<f64> {
    let (lo, hi) = (plan.min_rate(), plan.max_rate());
    if hi > lo {
        vec![lo, hi]
    } else {
        vec![lo]
    }
}

/// The two parts of the estimate at each check spin rate, per mode index.
pub(crate) struct Accuracy {
    /// The check spin rates [rad/s].
    pub check_spins_rad_s: Vec<f64>,
    /// The coarser Taylor order (none at order 1).
    pub lower_order: Option<usize>,
    /// The coarser mesh's element count (none on one element).
    pub coarser_elements: Option<usize>,
    /// `order[c][k]`: relative order part of mode index `k` at check spin `c` (none for a
    /// divergent mode, `w^2 <= 0`).
    order: Vec<Vec<Option<f64>>>,
    /// The same for the mesh part.
    mesh: Vec<Vec<Option<f64>>>,
    /// Wall time of the estimate [s].
    pub seconds: f64,
}

impl Accuracy {
    /// The estimate of mode index `k` (0-based) of a sweep point: at every point the larger
    /// of the check spin rates' values, part by part. Conservative: between the check rates a
    /// mode index can change its physical mode (a crossing), and the value at either end then
    /// belongs to one of the two modes.
    fn parts(&self, k: usize) -> (Option<f64>, Option<f64>) {
        let worst = |table: &[Vec<Option<f64>>]| {
            table
                .iter()
                .filter_map(|row| row.get(k).copied().flatten())
                .reduce(f64::max)
        };
        (worst(&self.order), worst(&self.mesh))
    }

    /// `error_estimate` of every stable or fluttering mode of the result's points.
    pub fn annotate(&self, points: &mut [SpinPoint]) {
        for point in points {
            for (k, mode) in point.modes.iter_mut().enumerate() {
                let (order, mesh) = self.parts(k);
                if let Some(e) = estimate_of(order, mesh, mode.frequency_hz) {
                    mode.error_estimate = Some(e);
                }
            }
        }
    }

    /// The largest estimate over the annotated points, and how it was made.
    pub fn facts(&self, points: &[SpinPoint]) -> ErrorEstimateFacts {
        let mut facts = ErrorEstimateFacts {
            check_spins_rad_s: self.check_spins_rad_s.clone(),
            lower_order: self.lower_order,
            coarser_elements: self.coarser_elements,
            largest_relative: 0.0,
            largest_hz: 0.0,
            largest_mode_index: 0,
            largest_spin_rad_s: 0.0,
            largest_label: String::new(),
            seconds: self.seconds,
        };
        for point in points {
            for mode in &point.modes {
                if let Some(e) = &mode.error_estimate {
                    note_largest(&mut facts, e, mode.index, point.spin_rad_s, || {
                        mode.class.label.clone()
                    });
                }
            }
        }
        facts
    }
}

/// A frequency's estimate from its order and mesh parts (`None` for a divergent mode, 0 Hz,
/// or without either part): the two relative parts added.
pub(crate) fn estimate_of(
    order: Option<f64>,
    mesh: Option<f64>,
    frequency_hz: f64,
) -> Option<ErrorEstimate> {
    if frequency_hz <= 0.0 || (order.is_none() && mesh.is_none()) {
        return None;
    }
    let relative = order.unwrap_or(0.0) + mesh.unwrap_or(0.0);
    Some(ErrorEstimate {
        relative,
        hz: relative * frequency_hz,
        order_relative: order,
        mesh_relative: mesh,
    })
}

/// `facts` takes `e` (of mode `index` at `spin_rad_s`, labelled `label`) as its largest when it
/// is, or when it has none yet.
pub(crate) fn note_largest(
    facts: &mut ErrorEstimateFacts,
    e: &ErrorEstimate,
    index: usize,
    spin_rad_s: f64,
    label: impl FnOnce() -> String,
) {
    if e.relative > facts.largest_relative || facts.largest_mode_index == 0 {
        facts.largest_relative = e.relative;
        facts.largest_hz = e.hz;
        facts.largest_mode_index = index;
        facts.largest_spin_rad_s = spin_rad_s;
        facts.largest_label = label();
    }
}

/// Stage: the coarser models' undamped frequencies at the check spin rates against the
/// run's. The run's undamped modes there are the Ritz pairs of `K(Omega)`, `M` on the sweep's
/// reduced basis; the coarser models' frequencies are their Ritz values on the energy
/// projections of those modes ([`CoarseSystem::projected_omega2`]: upper bounds, one
/// factorization and a solve per mode instead of an eigen-solve; measured cost in
/// docs/performance.md).
pub(crate) fn error_estimate(
    plan: &Plan<'_>,
    sys: &SpinningSystem<'_>,
    basis: &Basis,
) -> Result<Accuracy, RunError> {
    let t0 = Instant::now();
    let spins = check_spins(plan);
    let par = plan.eigen.par;
    let rb = &basis.rb;
    // Per check spin: the run's undamped w^2 and M Phi of its modes.
    let mut fine = Vec::with_capacity(spins.len());
    for &s in &spins {
        let k = Mat::from_fn(rb.len(), rb.len(), |i, j| {
            rb.ke[(i, j)] + s * s * rb.k2[(i, j)]
        });
        let (omega2, y) = dense_pencil(&k, &rb.m, basis.wanted)?;
        let mut phi = Mat::<f64>::zeros(rb.v.nrows(), y.ncols());
        faer::linalg::matmul::matmul(
            phi.as_mut(),
            faer::Accum::Replace,
            rb.v.as_ref(),
            y.as_ref(),
            1.0,
            par,
        );
        fine.push((omega2, symmetric_times(&sys.mass, phi.as_ref(), par)));
    }
    let part = |coarse: Option<CoarseSystem>| -> Result<Vec<Vec<Option<f64>>>, RunError> {
        let Some(coarse) = coarse else {
            return Ok(Vec::new());
        };
        spins
            .iter()
            .zip(&fine)
            .map(|(&s, (omega2, mass_modes))| {
                let coarse_omega2 = coarse.projected_omega2(s, mass_modes.as_ref(), par)?;
                Ok(omega2
                    .iter()
                    .zip(&coarse_omega2)
                    .map(|(&w2, &w2c)| {
                        // A divergent mode (reported with frequency 0) has no relative error;
                        // the coarser value is an upper bound, so never below.
                        (w2 > 0.0).then(|| (w2c.max(w2).sqrt() - w2.sqrt()) / w2.sqrt())
                    })
                    .collect())
            })
            .collect()
    };
    let lower = CoarseSystem::lower_order(sys)?;
    let lower_order = lower.as_ref().and_then(|c| match c.coarsening {
        Coarsening::Order { order } => Some(order),
        Coarsening::Mesh { .. } => None,
    });
    let order = part(lower)?;
    let merged = CoarseSystem::coarser_mesh(sys)?;
    let coarser_elements = merged.as_ref().and_then(|c| match c.coarsening {
        Coarsening::Mesh { elements } => Some(elements),
        Coarsening::Order { .. } => None,
    });
    let mesh = part(merged)?;
    Ok(Accuracy {
        check_spins_rad_s: spins,
        lower_order,
        coarser_elements,
        order,
        mesh,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

//! The error estimate of the coupled satellite's frequencies (docs/satellite.md, "The error
//! estimate of the coupled modes"): the coupled problem solved again on the coarsened
//! satellites of `solver::satellite::build_satellite_with_coarser` (every boom's component
//! basis carried to Taylor order N - 1, and to the mesh with neighbouring elements merged, by
//! its energy projection) at the lowest and the highest spin rate of the sweep, compared
//! with the run's mode by mode in the same order (the boom modes by frequency, and the
//! nutation), as the clamped boom's estimate (`accuracy.rs`) does.
//!
//! Why the differences' size, not their sign: the coupled problem of a free satellite is
//! gyroscopic, and its frequencies are not Rayleigh quotients of one symmetric pencil, so the
//! coarser model's frequency is not an upper bound of the run's index by index (at rest it
//! is: there the spin terms vanish). Reading `|f_c - f| / f` as a bound of the run's own
//! error assumes, as for the clamped boom, that the error at least halves from the coarser
//! model to the run's; `tests/validation_satellite_request.rs` checks it against a finer
//! satellite.
//!
//! Invariant: no I/O; reaches the solver through `solver::satellite`'s public items.

use super::accuracy::{estimate_of, note_largest};
use super::result::{ErrorEstimateFacts, SatellitePoint};
use super::satellite::point_roots;
use super::stages::RunError;
use crate::solver::satellite::CoarserSatellite;
use crate::solver::spinning::coarse::Coarsening;
use std::f64::consts::PI;
use std::time::Instant;

/// The boom modes' frequencies (the roots the sweep keeps, `satellite::point_roots`, in its
/// order) and the nutation's, at one spin rate [Hz].
fn frequencies(
    sys: &crate::solver::satellite::SatelliteSystem,
    spin_rad_s: f64,
    wanted: usize,
) -> Result<(Vec<f64>, Option<f64>), RunError> {
    let (modes, rigid, kept) = point_roots(sys, spin_rad_s, wanted)?;
    let boom = kept
        .iter()
        .map(|&i| modes.modes[i].lambda.im / (2.0 * PI))
        .collect();
    let nutation = rigid
        .nutation
        .map(|i| modes.modes[i].lambda.im.abs() / (2.0 * PI));
    Ok((boom, nutation))
}

fn relative(coarse_hz: f64, fine_hz: f64) -> Option<f64> {
    (fine_hz > 0.0 && coarse_hz > 0.0).then(|| (coarse_hz - fine_hz).abs() / fine_hz)
}

/// Per check spin rate, per boom mode index: one part of the estimate; and the nutation's.
struct Part {
    modes: Vec<Vec<Option<f64>>>,
    nutation: Vec<Option<f64>>,
}

impl Part {
    fn worst_mode(&self, k: usize) -> Option<f64> {
        self.modes
            .iter()
            .filter_map(|row| row.get(k).copied().flatten())
            .reduce(f64::max)
    }

    fn worst_nutation(&self) -> Option<f64> {
        self.nutation.iter().copied().flatten().reduce(f64::max)
    }
}

/// Stage: the coarsened satellites at the sweep's lowest and highest spin rate against the
/// run's points; annotates every boom mode and nutation of `points` with its estimate (per
/// index, the larger of the two rates' values, part by part) and returns how it was made and
/// the largest. `None` when there is nothing to coarsen (order 1 on one element).
pub(crate) fn coupled_error_estimate(
    coarser: &[CoarserSatellite],
    points: &mut [SatellitePoint],
    wanted: usize,
) -> Result<Option<ErrorEstimateFacts>, RunError> {
    if coarser.is_empty() || points.is_empty() {
        return Ok(None);
    }
    let t0 = Instant::now();
    let lowest = (0..points.len())
        .min_by(|&a, &b| points[a].spin_rad_s.total_cmp(&points[b].spin_rad_s))
        .unwrap_or(0);
    let highest = (0..points.len())
        .max_by(|&a, &b| points[a].spin_rad_s.total_cmp(&points[b].spin_rad_s))
        .unwrap_or(0);
    let checks: Vec<usize> = if points[highest].spin_rad_s > points[lowest].spin_rad_s {
        vec![lowest, highest]
    } else {
        vec![lowest]
    };
    let mut order = None;
    let mut mesh = None;
    let (mut lower_order, mut coarser_elements) = (None, None);
    for c in coarser {
        let mut part = Part {
            modes: Vec::with_capacity(checks.len()),
            nutation: Vec::with_capacity(checks.len()),
        };
        for &p in &checks {
            crate::solver::cancel::checkpoint()?;
            let point = &points[p];
            let (boom, nutation) = frequencies(&c.system, point.spin_rad_s, wanted)?;
            part.modes.push(
                point
                    .modes
                    .iter()
                    .zip(&boom)
                    .map(|(m, &fc)| relative(fc, m.frequency_hz))
                    .collect(),
            );
            part.nutation.push(
                point
                    .nutation
                    .as_ref()
                    .zip(nutation)
                    .and_then(|(n, fc)| relative(fc, n.frequency_hz)),
            );
        }
        match c.coarsening {
            Coarsening::Order { order: o } => {
                lower_order = Some(o);
                order = Some(part);
            }
            Coarsening::Mesh { elements } => {
                coarser_elements = Some(elements);
                mesh = Some(part);
            }
        }
    }
    let of = |part: &Option<Part>, k: usize| part.as_ref().and_then(|p| p.worst_mode(k));
    let nutation_of = |part: &Option<Part>| part.as_ref().and_then(Part::worst_nutation);
    let mut facts = ErrorEstimateFacts {
        check_spins_rad_s: checks.iter().map(|&p| points[p].spin_rad_s).collect(),
        lower_order,
        coarser_elements,
        largest_relative: 0.0,
        largest_hz: 0.0,
        largest_mode_index: 0,
        largest_spin_rad_s: 0.0,
        largest_label: String::new(),
        seconds: 0.0,
    };
    for point in points.iter_mut() {
        for (k, mode) in point.modes.iter_mut().enumerate() {
            mode.error_estimate = estimate_of(of(&order, k), of(&mesh, k), mode.frequency_hz);
            if let Some(e) = &mode.error_estimate {
                note_largest(&mut facts, e, mode.index, point.spin_rad_s, || {
                    mode.class_label
                        .clone()
                        .unwrap_or_else(|| format!("coupled mode {}", mode.index))
                });
            }
        }
        if let Some(n) = point.nutation.as_mut() {
            n.error_estimate = estimate_of(nutation_of(&order), nutation_of(&mesh), n.frequency_hz);
        }
    }
    facts.seconds = t0.elapsed().as_secs_f64();
    Ok(Some(facts))
}

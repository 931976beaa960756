//! The coupled satellite's instability ranges (docs/satellite.md section 7): per branch, the
//! runs of sweep points where its root grows, with the onset and the end bisected between
//! sweep points on the coupled model itself, as the clamped sweep's flutter edges are.
//!
//! What grows: a boom branch's root with `Re(lambda)` above the point's tolerance (flutter, or
//! divergence for a real root); the tilt likewise; the nutation where its undamped root grows
//! (an intermediate-axis spin: a real root) or, with the request's damping, where the damped
//! nutation's `Re(lambda) > 0` (the energy-sink instability of a minor-axis spinner). At a
//! probe between two sweep points the branch's root is found again: the rigid roots by their
//! identification (`solver::satellite::identify`), a boom branch as the mode of largest
//! mass-weighted MAC with the branch's mode at the unstable point (at least
//! [`PROBE_MAC_FLOOR`]; below it the edge is left unrefined).
//!
//! Invariant: knows the satellite stage only through the point solve it is handed (no import
//! of `super::satellite`, which calls it); no I/O.

use super::result::{InstabilityRange, SatelliteBranch, SatellitePoint, Stability};
use super::stages::RunError;
use crate::solver::campbell::coupled::mac;
use crate::solver::satellite::{RigidRoots, SatelliteModes};
use faer::{c64, Mat};
use std::collections::HashMap;

/// Bisection steps per edge: the onset and the end to `1/256` of the sweep step.
pub const BISECTION_STEPS: usize = 8;

/// Edges (onsets and ends) refined per run, the lowest spin rates first (a nutation's onset
/// and one flutter band's two edges); the others keep `onset_rad_s`/`end_rad_s` absent and a
/// note says how many. With [`BISECTION_STEPS`], at most 32 coupled solves beyond the
/// sweep's, which the cost model counts in full (`analysis/cost.rs`).
pub const MAX_REFINED_EDGES: usize = 4;

/// The coupled solves the refinement may add to a sweep of `points` spin rates and
/// `branches` branches: [`BISECTION_STEPS`] per edge, an edge lies between two neighbouring
/// points of one branch, at most [`MAX_REFINED_EDGES`] of them.
pub const fn refinement_solves_at_most(points: usize, branches: usize) -> usize {
    let edges = points.saturating_sub(1).saturating_mul(branches);
    let edges = if edges < MAX_REFINED_EDGES {
        edges
    } else {
        MAX_REFINED_EDGES
    };
    edges * BISECTION_STEPS
}

/// A boom branch is found again at a probe by a MAC of at least this with its mode at the
/// unstable sweep point (the clamped sweep's tracking floor, `campbell::tracking::MAC_FLOOR`).
pub const PROBE_MAC_FLOOR: f64 = 0.5;

/// One point of the coupled model solved at a probe: its lowest pairs, the rigid roots among
/// them and, when asked, the damped nutation root.
pub(crate) struct Probe {
    pub modes: SatelliteModes,
    pub rigid: RigidRoots,
    pub damped_nutation: Option<c64>,
}

/// How a probe is solved: at a spin rate [rad/s], with the damped nutation or not.
pub(crate) type SolvePoint<'a> = dyn Fn(f64, bool) -> Result<Probe, RunError> + 'a;

/// What the coupled sweep keeps for the refinement: the coupled mass matrix (for the MAC),
/// how a point is solved, and the vector of every growing boom mode by (point, branch).
pub(crate) struct Refinement<'a> {
    pub mass: &'a Mat<f64>,
    pub solve: &'a SolvePoint<'a>,
    pub growing_vectors: HashMap<(usize, usize), Vec<c64>>,
}

/// What the instability ranges of a sweep are, and how many edges were left unrefined.
pub(crate) struct Ranges {
    pub ranges: Vec<InstabilityRange>,
    pub unrefined_edges: usize,
}

/// The branch's root at point `p` if it grows there: its kind (divergent for a real root,
/// flutter for a complex one).
fn growing(branch: &SatelliteBranch, point: &SatellitePoint) -> Option<Stability> {
    let kind = |frequency_hz: f64| {
        if frequency_hz.abs() < 1e-9 {
            Stability::Divergent
        } else {
            Stability::Flutter
        }
    };
    match branch.label.as_str() {
        "nutation" => {
            let n = point.nutation.as_ref()?;
            let undamped = point.growing_roots.iter().any(|g| g == "nutation");
            let damped = point
                .damped_nutation_real_part_per_s
                .is_some_and(|re| re > 0.0);
            (undamped || damped).then(|| kind(n.frequency_hz))
        }
        "tilt" => {
            let t = point.tilt.as_ref()?;
            point
                .growing_roots
                .iter()
                .any(|g| g == "tilt")
                .then(|| kind(t.frequency_hz))
        }
        _ => point
            .modes
            .iter()
            .find(|m| m.branch == branch.id)
            .map(|m| m.stability)
            .filter(|s| *s != Stability::Stable),
    }
}

/// Whether the branch exists at the point (its root found and reported).
fn present(branch: &SatelliteBranch, point: &SatellitePoint) -> bool {
    match branch.label.as_str() {
        "nutation" => point.nutation.is_some(),
        "tilt" => point.tilt.is_some(),
        _ => point.modes.iter().any(|m| m.branch == branch.id),
    }
}

impl Refinement<'_> {
    /// At `spin_rad_s`: `Some(true)` where the branch's root grows, `Some(false)` where it
    /// does not, `None` where it is not found again.
    fn probe(
        &self,
        branch: &SatelliteBranch,
        spin_rad_s: f64,
        reference: Option<&[c64]>,
    ) -> Result<Option<bool>, RunError> {
        crate::solver::cancel::checkpoint()?;
        let nutation = branch.label == "nutation";
        let Probe {
            modes,
            rigid,
            damped_nutation,
        } = (self.solve)(spin_rad_s, nutation)?;
        let tol = modes.tolerance;
        Ok(match branch.label.as_str() {
            "nutation" => rigid.nutation.map(|i| {
                modes.modes[i].lambda.re > tol || damped_nutation.is_some_and(|l| l.re > 0.0)
            }),
            "tilt" => rigid.tilt.map(|i| modes.modes[i].lambda.re > tol),
            _ => {
                let Some(reference) = reference else {
                    return Ok(None);
                };
                let best = modes
                    .modes
                    .iter()
                    .enumerate()
                    .filter(|(i, m)| !rigid.contains(*i) && m.lambda.im >= 0.0)
                    .map(|(_, m)| (mac(self.mass, reference, &m.vector), m))
                    .max_by(|a, b| a.0.total_cmp(&b.0));
                best.filter(|(v, _)| *v >= PROBE_MAC_FLOOR)
                    .map(|(_, m)| m.lambda.re > tol)
            }
        })
    }

    /// Bisects between a stable spin rate and a growing one; the middle of the last bracket,
    /// or `None` where the root is lost on the way.
    fn edge(
        &self,
        branch: &SatelliteBranch,
        stable_rad_s: f64,
        growing_rad_s: f64,
        reference: Option<&[c64]>,
    ) -> Result<Option<f64>, RunError> {
        let (mut lo, mut hi) = (stable_rad_s, growing_rad_s);
        for _ in 0..BISECTION_STEPS {
            let mid = 0.5 * (lo + hi);
            match self.probe(branch, mid, reference)? {
                Some(true) => hi = mid,
                Some(false) => lo = mid,
                None => return Ok(None),
            }
        }
        Ok(Some(0.5 * (lo + hi)))
    }

    /// The instability ranges of every branch over `points`, their edges refined within the
    /// budget (the lowest spin rates first: the onset that matters most).
    pub fn ranges(
        &self,
        points: &[SatellitePoint],
        branches: &[SatelliteBranch],
    ) -> Result<Ranges, RunError> {
        struct Run {
            kind: Stability,
            branch: usize,
            first: usize,
            last: usize,
        }
        let mut runs = Vec::new();
        for (b, branch) in branches.iter().enumerate() {
            let mut p = 0;
            while p < points.len() {
                let Some(kind) = growing(branch, &points[p]) else {
                    p += 1;
                    continue;
                };
                let first = p;
                while p + 1 < points.len() && growing(branch, &points[p + 1]) == Some(kind) {
                    p += 1;
                }
                runs.push(Run {
                    kind,
                    branch: b,
                    first,
                    last: p,
                });
                p += 1;
            }
        }
        runs.sort_by(|a, b| {
            points[a.first]
                .spin_rad_s
                .total_cmp(&points[b.first].spin_rad_s)
        });
        let mut budget = MAX_REFINED_EDGES;
        let mut unrefined_edges = 0;
        let mut out = Vec::with_capacity(runs.len());
        for run in runs {
            let branch = &branches[run.branch];
            // An edge is refined where the branch is there, stable, on the other side; or,
            // for a boom branch, where nothing grows on the other side: a divergence begins
            // where a pair meets at zero and leaves as a real root, so the branch that
            // tracking follows from there on is new at its first point (the CubeSat's axial
            // tape, docs/satellite.md section 5) and its probes find it by its MAC.
            let mut refine = |stable: usize, growing_at: usize| -> Result<Option<f64>, RunError> {
                let rigid = matches!(branch.label.as_str(), "nutation" | "tilt");
                let there = points.get(stable).is_some_and(|p| {
                    if present(branch, p) {
                        growing(branch, p).is_none()
                    } else {
                        !rigid && p.undamped_stable
                    }
                });
                if !there {
                    return Ok(None);
                }
                if budget == 0 {
                    unrefined_edges += 1;
                    return Ok(None);
                }
                budget -= 1;
                let reference = self
                    .growing_vectors
                    .get(&(growing_at, branch.id))
                    .map(|v| v.as_slice());
                let edge = self.edge(
                    branch,
                    points[stable].spin_rad_s,
                    points[growing_at].spin_rad_s,
                    reference,
                )?;
                if edge.is_none() {
                    unrefined_edges += 1;
                }
                Ok(edge)
            };
            let onset_rad_s = match run.first.checked_sub(1) {
                Some(before) => refine(before, run.first)?,
                None => None,
            };
            let end_rad_s = refine(run.last + 1, run.last)?;
            out.push(InstabilityRange {
                kind: run.kind,
                branch: branch.id,
                from_rad_s: points[run.first].spin_rad_s,
                to_rad_s: points[run.last].spin_rad_s,
                partner_branch: None,
                onset_rad_s,
                end_rad_s,
                between_sweep_points: false,
            });
        }
        Ok(Ranges {
            ranges: out,
            unrefined_edges,
        })
    }
}

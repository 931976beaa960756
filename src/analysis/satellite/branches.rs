//! The coupled modes followed through the sweep (MAC continuation on all coordinates), their
//! classes on the boom that moves most, and their engine-order crossings.

use super::*;

/// Sign changes of `f_b(Omega) - EO Omega / 2 pi` between neighbouring points where branch `b`
/// Sign changes of `f_b(Omega) - EO Omega / 2 pi` between neighbouring points where branch `b`
/// is reported at both, located linearly (`campbell::coupled::linear_crossings`); the mode
/// index is the branch's at the first point.
pub(super) fn crossings(
    points: &[SatellitePoint],
    branches: &[SatelliteBranch],
    orders: &[u32],
) -> Vec<SatelliteCrossing> {
    let spins: Vec<f64> = points.iter().map(|p| p.spin_rad_s).collect();
    let mut out = Vec::new();
    for &eo in orders {
        // The tilt is at `Omega` by definition (the angular momentum fixed in space): on EO 1
        // at every spin rate, never a resonance.
        for b in branches.iter().filter(|b| b.label != "tilt") {
            for (p, spin, frequency_hz) in linear_crossings(&spins, &b.frequency_hz, eo) {
                out.push(SatelliteCrossing {
                    engine_order: eo,
                    branch: b.id,
                    branch_label: b.label.clone(),
                    mode_index: points[p]
                        .modes
                        .iter()
                        .find(|m| m.branch == b.id)
                        .map_or(0, |m| m.index),
                    spin_rad_s: spin,
                    frequency_hz,
                });
            }
        }
    }
    out.sort_by(|a, b| a.spin_rad_s.total_cmp(&b.spin_rad_s));
    out
}

/// Each kept mode's class on the boom that moves most, as (short label, label with shares):
/// `bending-z 2` is the second mode of that class among the point's modes of the same
/// symmetry family (equal booms) or among all of them; `None` where no classifier applies.
pub(crate) fn coupled_classes(
    built: &crate::solver::satellite::Satellite,
    kept: &[(usize, &SatelliteMode)],
    families: &[Option<usize>],
) -> Vec<Option<(String, String)>> {
    let mut seen = std::collections::BTreeMap::<(Option<usize>, &'static str), usize>::new();
    kept.iter()
        .zip(families)
        .map(|((_, m), family)| {
            let c = boom_class(
                &built.system,
                &built.components,
                &built.classifiers,
                &m.vector,
            )?;
            let n = seen.entry((*family, c.class.dominant_name())).or_default();
            *n += 1;
            Some((c.class.short_label(*n), c.class.label(*n)))
        })
        .collect()
}

/// What the tracker records of one point's boom modes besides their vectors, per mode.
#[derive(Clone, Copy)]
pub(super) struct PointFacts<'a> {
    pub(super) families: &'a [Option<usize>],
    pub(super) frequencies: &'a [f64],
    pub(super) classes: &'a [Option<(String, String)>],
    pub(super) hub_shares: &'a [(f64, f64, f64)],
}

/// The coupled branches as the sweep goes: each point's boom modes continue the previous
/// point's by MAC (`campbell::coupled::continuations`), the rigid roots have branches of
/// their own (identified at each point, section 5 of docs/satellite.md).
pub(super) struct BranchTracker {
    points: usize,
    branches: Vec<SatelliteBranch>,
    families: Vec<Vec<usize>>,
    previous: Vec<Vec<c64>>,
    previous_hz: Vec<f64>,
    previous_branch: Vec<usize>,
    /// Per branch, the hub share of each of its points (their mean is the branch's).
    hub_shares: Vec<Vec<f64>>,
}

impl BranchTracker {
    pub(super) fn new(points: usize) -> BranchTracker {
        BranchTracker {
            points,
            branches: Vec::new(),
            families: Vec::new(),
            previous: Vec::new(),
            previous_hz: Vec::new(),
            previous_branch: Vec::new(),
            hub_shares: Vec::new(),
        }
    }

    pub(super) fn open(&mut self, label: String, class: String) -> usize {
        let id = self.branches.len();
        self.branches.push(SatelliteBranch {
            id,
            label,
            class,
            hub_share: 0.0,
            symmetry_family: None,
            frequency_hz: vec![None; self.points],
            min_mac: None,
        });
        self.families.push(Vec::new());
        self.hub_shares.push(Vec::new());
        id
    }

    /// The branches of one point's boom modes.
    pub(super) fn follow(
        &mut self,
        m: &faer::Mat<f64>,
        point: usize,
        vectors: Vec<Vec<c64>>,
        facts: &PointFacts<'_>,
    ) -> Vec<usize> {
        let PointFacts {
            families,
            frequencies,
            classes,
            hub_shares,
        } = *facts;
        let joins = continuations(m, &self.previous, &self.previous_hz, &vectors, frequencies);
        let mut ids = Vec::with_capacity(vectors.len());
        for (k, join) in joins.iter().enumerate() {
            let id = match join {
                Some((i, mac)) => {
                    let id = self.previous_branch[*i];
                    let b = &mut self.branches[id];
                    b.min_mac = Some(b.min_mac.map_or(*mac, |x: f64| x.min(*mac)));
                    id
                }
                None => {
                    let n = self
                        .branches
                        .iter()
                        .filter(|b| b.label.starts_with("coupled"))
                        .count();
                    let class = classes[k]
                        .as_ref()
                        .map_or_else(|| "coupled".to_string(), |c| c.0.clone());
                    self.open(format!("coupled branch {}", n + 1), class)
                }
            };
            self.branches[id].frequency_hz[point] = Some(frequencies[k]);
            self.hub_shares[id].push(hub_shares[k].0);
            if let Some(f) = families[k] {
                self.families[id].push(f);
            }
            ids.push(id);
        }
        self.previous = vectors;
        self.previous_hz = frequencies.to_vec();
        self.previous_branch = ids.clone();
        ids
    }

    /// A rigid root's frequency at one point, on its own branch.
    pub(super) fn rigid(&mut self, label: &str, point: usize, frequency_hz: f64, hub_share: f64) {
        let id = match self.branches.iter().position(|b| b.label == label) {
            Some(id) => id,
            None => self.open(label.to_string(), label.to_string()),
        };
        self.branches[id].frequency_hz[point] = Some(frequency_hz);
        self.hub_shares[id].push(hub_share);
    }

    /// The branches, each with its most common family in its label.
    pub(super) fn finish(mut self) -> Vec<SatelliteBranch> {
        for (b, shares) in self.branches.iter_mut().zip(&self.hub_shares) {
            if !shares.is_empty() {
                b.hub_share = shares.iter().sum::<f64>() / shares.len() as f64;
            }
        }
        for (b, fams) in self.branches.iter_mut().zip(&self.families) {
            let mut counts = std::collections::BTreeMap::<usize, usize>::new();
            for f in fams {
                *counts.entry(*f).or_default() += 1;
            }
            b.symmetry_family = counts
                .iter()
                .max_by_key(|(f, c)| (**c, std::cmp::Reverse(**f)))
                .map(|(f, _)| *f);
            if let (Some(f), true) = (b.symmetry_family, b.label.starts_with("coupled")) {
                b.label = format!("{} (family {f})", b.label);
            }
        }
        self.branches
    }
}

//! The coupled sweep's steps: one spin point (its roots, verdicts, branches and result), the
//! notes of what could not be given, the instability ranges and the error estimate.

use super::*;

/// The notes of a coupled sweep that could not give everything as asked (docs/satellite.md
/// section 5, "Nothing dropped without a word").
pub(super) fn sweep_notes(
    notes: &mut Vec<String>,
    wanted: usize,
    short_points: &[(f64, usize)],
    missing_rigid: &[f64],
    unresolved_damped: &[f64],
    hybrid_points: &[f64],
) {
    if !short_points.is_empty() {
        let (spin, got) = short_points[0];
        notes.push(format!(
            "fewer coupled modes than the {wanted} asked at {} spin rate(s) (first at {spin} \
             rad/s: {got}): the component basis of the booms has no more pairs resolved there; \
             raise `output.modes` for a larger basis",
            short_points.len()
        ));
    }
    if !missing_rigid.is_empty() {
        notes.push(format!(
            "the rigid roots (tilt and nutation) were not both found among the coupled pairs at \
             {} spin rate(s) (first at {} rad/s)",
            missing_rigid.len(),
            missing_rigid[0]
        ));
    }
    if !unresolved_damped.is_empty() {
        notes.push(format!(
            "the damped nutation root did not converge at {} spin rate(s) (first at {} rad/s: \
             another damped root as near the undamped nutation); the energy-sink verdict there \
             rests on the other points",
            unresolved_damped.len(),
            unresolved_damped[0]
        ));
    }
    if !hybrid_points.is_empty() {
        notes.push(format!(
            "at {} spin rate(s) (first at {} rad/s) the nutation shares its rigid motion with a \
             boom mode that tilts the hub (rigid share below 0.5): the root called the nutation \
             is the one with more of it (docs/satellite.md section 5)",
            hybrid_points.len(),
            hybrid_points[0]
        ));
    }
}

/// The instability ranges of the coupled branches, their onsets and ends bisected on the
/// coupled model itself (`satellite_critical`); a note for the edges left unrefined.
pub(super) fn instability_ranges(
    built: &crate::solver::satellite::Satellite,
    wanted: usize,
    d_matrix: Option<&faer::Mat<f64>>,
    growing_vectors: std::collections::HashMap<(usize, usize), Vec<c64>>,
    points: &[SatellitePoint],
    branches: &[SatelliteBranch],
    notes: &mut Vec<String>,
) -> Result<Vec<crate::analysis::result::InstabilityRange>, RunError> {
    // The instability ranges, their onsets and ends bisected on the coupled model.
    let solve = |spin: f64, damped: bool| -> Result<Probe, RunError> {
        let (modes, rigid, _) = point_roots(&built.system, spin, wanted)?;
        let damped_nutation = match (damped, d_matrix) {
            (true, Some(d)) => {
                stability(&built.system, &modes, &rigid, Some(d))
                    .map_err(model_error)?
                    .damped_nutation
            }
            _ => None,
        };
        Ok(Probe {
            modes,
            rigid,
            damped_nutation,
        })
    };
    let refinement = Refinement {
        mass: &built.system.m,
        solve: &solve,
        growing_vectors,
    };
    let Ranges {
        ranges: instability_ranges,
        unrefined_edges,
    } = refinement.ranges(points, branches)?;
    if unrefined_edges > 0 {
        notes.push(format!(
            "{unrefined_edges} onset(s) or end(s) of the instability ranges were not bisected \
             between sweep points (the refinement's budget of {MAX_REFINED_EDGES} edges, or \
             the root not found again between them): those ranges give their sweep points only"
        ));
    }
    Ok(instability_ranges)
}

/// The coupled error estimate from the coarsened satellites; as the clamped estimate, one
/// that fails leaves the answer without it (a note), never fails it.
pub(super) fn satellite_error_estimate(
    built: &crate::solver::satellite::Satellite,
    points: &mut [SatellitePoint],
    wanted: usize,
    notes: &mut Vec<String>,
) -> Result<Option<crate::analysis::result::ErrorEstimateFacts>, RunError> {
    if built.coarser.is_empty() {
        notes.push(
            "no coupled error estimate: the coarser boom models could not be made (order 1 on \
             one element, or a factorization that failed)"
                .to_string(),
        );
        return Ok(None);
    }
    match coupled_error_estimate(&built.coarser, points, wanted) {
        Ok(facts) => Ok(facts),
        Err(e @ RunError::Cancelled { .. }) => Err(e),
        Err(e) => {
            notes.push(format!(
                "no coupled error estimate ({e}): the frequencies are reported without one"
            ));
            Ok(None)
        }
    }
}

/// Which principal axis the spin axis is (the third principal inertia is about it).
pub(super) fn spin_axis_kind(layout: &Layout) -> SpinAxisKind {
    let [i1, i2, i3] = layout.inertias_kg_m2;
    if i3 >= i1.max(i2) {
        SpinAxisKind::Major
    } else if i3 <= i1.min(i2) {
        SpinAxisKind::Minor
    } else {
        SpinAxisKind::Intermediate
    }
}

/// The undamped roots that grow at a point, named: `nutation`, `tilt`, `coupled mode k`
/// (1-based among the reported ones) or one above them.
pub(super) fn growing_root_names(
    modes: &SatelliteModes,
    rigid: &RigidRoots,
    kept: &[(usize, &SatelliteMode)],
) -> Vec<String> {
    let mut growing_roots = Vec::new();
    for (i, m) in modes.modes.iter().enumerate() {
        if m.lambda.re > modes.tolerance {
            growing_roots.push(if rigid.nutation == Some(i) {
                "nutation".to_string()
            } else if rigid.tilt == Some(i) {
                "tilt".to_string()
            } else {
                match kept.iter().position(|(k, _)| *k == i) {
                    Some(p) => format!("coupled mode {}", p + 1),
                    None => "a coupled mode above the reported ones".to_string(),
                }
            });
        }
    }
    growing_roots
}

/// What a coupled mode's result needs beyond the mode: the satellite, where its booms sit,
/// the hub, the spin rate and the damping.
pub(super) struct PointContext<'a> {
    pub(super) built: &'a crate::solver::satellite::Satellite,
    pub(super) mounts: &'a [BoomMount],
    pub(super) hub: &'a MassProperties,
    pub(super) spin_rad_s: f64,
    pub(super) free: bool,
    pub(super) d_matrix: Option<&'a faer::Mat<f64>>,
}

impl PointContext<'_> {
    /// The result of reported coupled mode `k` (0-based) with its shares, branch, family and
    /// class: whirl, damping ratio, root reactions and the hub's motion.
    pub(super) fn mode_result(
        &self,
        k: usize,
        m: &SatelliteMode,
        (hub_share, hub_tilt_share, hub_spin_share): (f64, f64, f64),
        branch: usize,
        symmetry_family: Option<usize>,
        class: Option<&(String, String)>,
    ) -> SatelliteModeResult {
        let (built, spin) = (self.built, self.spin_rad_s);
        let w = if m.tilt_share > TILT_SHARE_FLOOR {
            whirl(&m.vector, m.lambda)
        } else {
            Whirl::Undefined
        };
        let loads = boom_root_reactions(
            &built.system,
            &built.components,
            self.mounts,
            self.hub,
            spin,
            m.lambda,
            &m.vector,
        );
        let moves_hub = loads.as_ref().filter(|_| self.free);
        let damping_ratio = self.d_matrix.and_then(|d| {
            first_order_real_part(&built.system, d, spin, m.lambda, &m.vector)
                .map(|re| -re / m.lambda.norm())
        });
        SatelliteModeResult {
            index: k + 1,
            frequency_hz: hz(m.lambda.im),
            real_part_rad_s: m.lambda.re,
            stability: Stability::from(m.verdict),
            hub_share,
            hub_tilt_share,
            hub_spin_share,
            branch,
            rigid_share: m.rigid_share,
            symmetry_family,
            class: class.map(|c| c.0.clone()),
            class_label: class.map(|c| c.1.clone()),
            whirl: whirl_name(w),
            inertial_frequency_hz: inertial_frequency(m.lambda.im, spin, w).map(hz),
            error_estimate: None,
            damping_ratio,
            log_decrement: damping_ratio
                .filter(|z| z.abs() < 1.0)
                .map(|z| 2.0 * PI * z / (1.0 - z * z).sqrt()),
            boom_root_reactions: loads
                .as_ref()
                .map(|l| l.reactions.iter().map(RootReactionResult::from).collect())
                .unwrap_or_default(),
            hub_translation_m_per_m: moves_hub.map(|l| l.hub_translation_m_per_m),
            hub_rotation_rad_per_m: moves_hub.map(|l| l.hub_rotation_rad_per_m),
        }
    }
}

/// The coupled sweep as it goes: what each point needs, and what the points found.
pub(super) struct CoupledSweep<'a> {
    pub(super) built: &'a crate::solver::satellite::Satellite,
    pub(super) mounts: &'a [BoomMount],
    pub(super) hub: &'a MassProperties,
    pub(super) layout: &'a Layout,
    pub(super) free: bool,
    pub(super) wanted: usize,
    pub(super) d_matrix: Option<&'a faer::Mat<f64>>,
    pub(super) points: Vec<SatellitePoint>,
    pub(super) short_points: Vec<(f64, usize)>,
    pub(super) missing_rigid: Vec<f64>,
    pub(super) hybrid_points: Vec<f64>,
    pub(super) unresolved_damped: Vec<f64>,
    pub(super) tracker: BranchTracker,
    pub(super) growing_vectors: std::collections::HashMap<(usize, usize), Vec<c64>>,
}

impl<'a> CoupledSweep<'a> {
    /// An empty sweep of `rates` spin rates of the satellite `built` (booms at `mounts` on
    /// `hub`).
    pub(super) fn new(
        built: &'a crate::solver::satellite::Satellite,
        mounts: &'a [BoomMount],
        hub: &'a MassProperties,
        wanted: usize,
        d_matrix: Option<&'a faer::Mat<f64>>,
        rates: usize,
    ) -> Self {
        CoupledSweep {
            built,
            mounts,
            hub,
            layout: &built.system.layout,
            free: built.system.spin == SpinModel::Free,
            wanted,
            d_matrix,
            points: Vec::with_capacity(rates),
            short_points: Vec::new(),
            missing_rigid: Vec::new(),
            hybrid_points: Vec::new(),
            unresolved_damped: Vec::new(),
            tracker: BranchTracker::new(rates),
            growing_vectors: std::collections::HashMap::new(),
        }
    }

    /// One spin rate: its roots, the rigid ones identified, the verdicts, the boom modes
    /// continued on their branches, the point's result.
    /// What the point could not give as asked, for the sweep's notes: the rigid roots not
    /// both found, a hybrid nutation, a damped nutation that did not converge, fewer modes.
    fn remember_shortfalls(&mut self, spin: f64, rigid: &RigidRoots, damped: bool, kept: usize) {
        if self.free && spin != 0.0 && (rigid.tilt.is_none() || rigid.nutation.is_none()) {
            self.missing_rigid.push(spin);
        }
        if rigid.hybrid {
            self.hybrid_points.push(spin);
        }
        if self.d_matrix.is_some() && rigid.nutation.is_some() && !damped {
            self.unresolved_damped.push(spin);
        }
        if kept < self.wanted {
            self.short_points.push((spin, kept));
        }
    }

    pub(super) fn point(&mut self, spin: f64) -> Result<(), RunError> {
        let (built, hub, layout) = (self.built, self.hub, self.layout);
        let (free, wanted, d_matrix) = (self.free, self.wanted, self.d_matrix);
        crate::solver::cancel::checkpoint()?;
        let (modes, rigid, kept_indices) = point_roots(&built.system, spin, wanted)?;
        let verdict = stability(&built.system, &modes, &rigid, d_matrix).map_err(model_error)?;
        let kept: Vec<(usize, &SatelliteMode)> =
            kept_indices.iter().map(|&i| (i, &modes.modes[i])).collect();
        self.remember_shortfalls(spin, &rigid, verdict.damped_nutation.is_some(), kept.len());
        let point_index = self.points.len();
        let vectors: Vec<Vec<c64>> = kept.iter().map(|(_, m)| m.vector.clone()).collect();
        let growing_kept: Vec<usize> = (0..kept.len())
            .filter(|&k| kept[k].1.lambda.re > modes.tolerance)
            .collect();
        let families: Vec<Option<usize>> = kept
            .iter()
            .map(|(_, m)| symmetry_family(&built.system, &built.components, &m.vector))
            .collect();
        let frequencies: Vec<f64> = kept.iter().map(|(_, m)| hz(m.lambda.im)).collect();
        let classes = coupled_classes(built, &kept, &families);
        let hub_shares: Vec<(f64, f64, f64)> = kept
            .iter()
            .map(|(_, m)| built.system.hub_body_shares(hub, &m.vector))
            .collect();
        let branch_of = self.tracker.follow(
            &built.system.m,
            point_index,
            vectors,
            &PointFacts {
                families: &families,
                frequencies: &frequencies,
                classes: &classes,
                hub_shares: &hub_shares,
            },
        );
        for k in growing_kept {
            self.growing_vectors
                .insert((point_index, branch_of[k]), kept[k].1.vector.clone());
        }
        for (label, root) in [("nutation", rigid.nutation), ("tilt", rigid.tilt)] {
            if let Some(i) = root {
                let m = &modes.modes[i];
                let (share, _, _) = built.system.hub_body_shares(hub, &m.vector);
                self.tracker
                    .rigid(label, point_index, hz(m.lambda.im.abs()), share);
            }
        }
        let growing_roots = growing_root_names(&modes, &rigid, &kept);
        let at = PointContext {
            built,
            mounts: self.mounts,
            hub,
            spin_rad_s: spin,
            free,
            d_matrix,
        };
        let boom_modes: Vec<SatelliteModeResult> = kept
            .iter()
            .enumerate()
            .map(|(k, (_, m))| {
                at.mode_result(
                    k,
                    m,
                    hub_shares[k],
                    branch_of[k],
                    families[k],
                    classes[k].as_ref(),
                )
            })
            .collect();
        let root = |i: usize, hybrid: bool| {
            let m = &modes.modes[i];
            let (share, _, _) = built.system.hub_body_shares(hub, &m.vector);
            rigid_root(m, spin, share, hybrid)
        };
        self.points.push(SatellitePoint {
            spin_rad_s: spin,
            modes: boom_modes,
            nutation: rigid.nutation.map(|i| root(i, rigid.hybrid)),
            tilt: rigid.tilt.map(|i| root(i, false)),
            rigid_nutation_hz: (free && spin != 0.0)
                .then(|| layout.rigid_nutation_ratio().map(|r| hz(r * spin)))
                .flatten(),
            undamped_stable: !verdict.undamped_unstable,
            growing_roots,
            damped_nutation_real_part_per_s: verdict.damped_nutation.map(|l| l.re),
            damped_nutation_frequency_hz: verdict.damped_nutation.map(|l| hz(l.im.abs())),
            energy_sink_estimate_per_s: verdict.energy_sink_real_part,
        });
        Ok(())
    }
}

//! The coupled satellite's view: `result.satellite` in the clamped branches' shape (its boom
//! modes, the nutation and the tilt as drawn roots), with its instability ranges, caption and
//! spin-stability verdict.

use super::{
    branch_over, drawn, instability_ranges, linear_crossings, percent, short, Frame, ModeExtra,
    Model, View,
};
use crate::analysis::result::{
    AnalysisResult, Branch, CriticalSpeeds, ModeClassResult, ModeResult, SatellitePoint,
    SatelliteResult, SatelliteStability, Shares, SpinPoint, Stability,
};
use std::borrow::Cow;

/// A drawn root of the coupled model before it becomes a [`ModeResult`].
struct Root {
    index: usize,
    frequency_hz: f64,
    real_part_rad_s: f64,
    stability: Stability,
    branch: usize,
    label: String,
    extra: ModeExtra,
}

/// The coupled satellite's view in `frame`: its points' drawn roots ([`point_roots`]) as
/// modes, its branches in the clamped shape, its instability ranges and the engine-order
/// crossings, the caption and the verdict.
pub(super) fn satellite_view<'a>(
    result: &'a AnalysisResult,
    sat: &SatelliteResult,
    frame: Frame,
    engine_orders: &[u32],
) -> View<'a> {
    let inertial = frame == Frame::Inertial;
    let mut points = Vec::with_capacity(sat.spin_points.len());
    let mut extras = Vec::with_capacity(sat.spin_points.len());
    for p in &sat.spin_points {
        let roots = point_roots(sat, p, inertial);
        extras.push(roots.iter().map(|r| r.extra.clone()).collect());
        points.push(SpinPoint {
            spin_rad_s: p.spin_rad_s,
            modes: roots.into_iter().map(Root::into_mode).collect(),
        });
    }
    let branches: Vec<Branch> = sat
        .branches
        .iter()
        .map(|b| view_branch(b, &points))
        .collect();
    let critical_speeds = critical_speeds(sat, &branches, &points);
    let mut view = drawn(result, points, branches, critical_speeds);
    view.critical_speeds.resonances = linear_crossings(&view, engine_orders);
    let caption = format!(
        "coupled satellite: hub and {} boom{}, {} spin; {} frame",
        sat.booms,
        if sat.booms == 1 { "" } else { "s" },
        sat.spin,
        frame.name()
    );
    View {
        result: Cow::Owned(view),
        model: Model::Satellite,
        frame,
        caption,
        verdict: Some(verdict(&sat.stability)),
        extras,
    }
}

/// One point's drawn roots, by frequency: its boom modes, then its nutation and tilt on
/// their branches (in the inertial frame only the roots seen there).
fn point_roots(sat: &SatelliteResult, p: &SatellitePoint, inertial: bool) -> Vec<Root> {
    let branch_of = |label: &str| sat.branches.iter().position(|b| b.label == label);
    let mut roots: Vec<Root> = Vec::with_capacity(p.modes.len() + 2);
    for m in &p.modes {
        let f = if inertial {
            m.inertial_frequency_hz
        } else {
            Some(m.frequency_hz)
        };
        let Some(f) = f else { continue };
        let class = m.class_label.clone().unwrap_or_else(|| "coupled".into());
        roots.push(Root {
            index: m.index,
            frequency_hz: f,
            real_part_rad_s: m.real_part_rad_s,
            stability: m.stability,
            branch: m.branch,
            label: format!(
                "coupled mode {}: {class}; hub {}; {} whirl",
                m.index,
                percent(m.hub_share),
                m.whirl
            ),
            extra: ModeExtra {
                hub_share: Some(m.hub_share),
                whirl: Some(m.whirl.to_string()),
            },
        });
    }
    for (name, root) in [("nutation", &p.nutation), ("tilt", &p.tilt)] {
        let (Some(r), Some(branch)) = (root, branch_of(name)) else {
            continue;
        };
        let f = if inertial {
            r.inertial_frequency_hz
        } else {
            Some(r.frequency_hz)
        };
        let Some(f) = f else { continue };
        let grows = p.growing_roots.iter().any(|g| g == name);
        roots.push(Root {
            index: 0,
            frequency_hz: f,
            real_part_rad_s: r.real_part_rad_s,
            // A growing real root (intermediate axis: frequency 0) is a divergence, a
            // growing complex one a flutter-like growth.
            stability: match (grows, r.frequency_hz.abs() < 1e-9) {
                (false, _) => Stability::Stable,
                (true, true) => Stability::Divergent,
                (true, false) => Stability::Flutter,
            },
            branch,
            label: format!(
                "{name} (rigid root): hub {}; {} whirl",
                percent(r.hub_share),
                r.whirl
            ),
            extra: ModeExtra {
                hub_share: Some(r.hub_share),
                whirl: Some(r.whirl.to_string()),
            },
        });
    }
    roots.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    roots
}

impl Root {
    /// The root as a clamped mode's fields: no residual, shares or per-mode extras (those
    /// are the view's [`ModeExtra`]).
    fn into_mode(self) -> ModeResult {
        ModeResult {
            index: self.index,
            frequency_hz: self.frequency_hz,
            real_part_rad_s: self.real_part_rad_s,
            stability: self.stability,
            branch: self.branch,
            flutter_partner_branch: None,
            residual: f64::NAN,
            class: ModeClassResult {
                dominant: self.label.split_whitespace().next().unwrap_or("").into(),
                label: self.label,
                ordinal: self.index,
                nodes: None,
                shares: Shares {
                    bending_x: 0.0,
                    bending_z: 0.0,
                    axial: 0.0,
                    torsion: 0.0,
                    section_rotation: 0.0,
                    distortion: 0.0,
                    warping: 0.0,
                },
            },
            error_estimate: None,
            spin_stiffness_sensitivity: None,
            whirl: None,
            participation: None,
            root_reaction: None,
        }
    }
}

/// The view's critical speeds: the satellite section's own instability ranges (onsets and
/// ends bisected on the coupled model); a result made before they were reported: the runs
/// of growing points. No divergence speeds or resonances (the crossings are the view's).
fn critical_speeds(
    sat: &SatelliteResult,
    branches: &[Branch],
    points: &[SpinPoint],
) -> CriticalSpeeds {
    let top = points.last().map_or(0.0, |p| p.spin_rad_s);
    CriticalSpeeds {
        divergence: Vec::new(),
        divergent_modes_at_max_spin: 0,
        resonances: Vec::new(),
        rejected_crossings: 0,
        instability_ranges: if sat.instability_ranges.is_empty() {
            instability_ranges(branches, points)
        } else {
            sat.instability_ranges.clone()
        },
        searched_up_to_rad_s: top,
    }
}

/// The spin-stability verdict in words: the verdict and its rule, the root that decided it
/// when that is not the damped nutation, and the damped nutation's sense and time constant.
fn verdict(st: &SatelliteStability) -> String {
    let mut verdict = format!("{} ({} rule", st.verdict, st.rule);
    match (&st.decided_by, st.nutation_time_constant_s) {
        (Some(by), Some(_)) if by == "nutation" => {}
        (Some(by), _) => verdict.push_str(&format!(": the {by} grows")),
        _ => {}
    }
    if let Some(tau) = st.nutation_time_constant_s {
        let sense = if st.nutation_real_part_per_s.unwrap_or(0.0) > 0.0 {
            "grows"
        } else {
            "decays"
        };
        let sep = if verdict.ends_with("rule") {
            ": "
        } else {
            "; "
        };
        verdict.push_str(&format!(
            "{sep}the damped nutation {sense}, time constant {} s",
            short(tau)
        ));
    }
    verdict.push(')');
    verdict
}

/// A coupled branch in the clamped branches' shape, over the view's points.
fn view_branch(b: &crate::analysis::result::SatelliteBranch, points: &[SpinPoint]) -> Branch {
    let mut label = b.class.clone();
    if label.is_empty() {
        label = "coupled".into();
    }
    if let Some(f) = b.symmetry_family {
        label.push_str(&format!(" · family {f}"));
    }
    label.push_str(&format!(" · hub {}", percent(b.hub_share)));
    let mut branch = branch_over(b.id, label, points);
    branch.min_mac = b.min_mac.unwrap_or(1.0);
    branch
}

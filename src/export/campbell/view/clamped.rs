//! The clamped model in the inertial frame: each mode's forward, backward and along-axis parts
//! ([`WhirlResult`](crate::analysis::result::WhirlResult)) on branches of their own.

use super::super::OptionError;
use super::{
    branch_over, drawn, instability_ranges, linear_crossings, percent, Frame, ModeExtra, Model,
    View,
};
use crate::analysis::result::{AnalysisResult, Branch, ModeResult, SpinPoint};
use std::borrow::Cow;

/// The smallest share of a clamped mode's motion drawn as a line of its own in the inertial
/// frame: a lag mode (half forward, half backward) is two lines, a flap mode one; a part
/// below a tenth is left out so that the picture is not a cloud of faint copies.
pub const INERTIAL_DRAW_SHARE: f64 = 0.1;

/// The parts of a clamped mode's motion in the inertial frame
/// ([`WhirlResult`](crate::analysis::result::WhirlResult)).
const PARTS: [&str; 3] = ["forward", "backward", "along axis"];

/// The clamped model in the inertial frame: every mode at the frequencies its parts are seen
/// at (`f + Omega/2pi` forward, `|f - Omega/2pi|` backward, `f` along the spin axis), each
/// part of at least [`INERTIAL_DRAW_SHARE`] of the motion on a branch of its own (the
/// clamped branch and the part).
pub(super) fn clamped_inertial_view<'a>(
    result: &'a AnalysisResult,
    comparison: bool,
    engine_orders: &[u32],
) -> Result<View<'a>, OptionError> {
    let has_whirl = result
        .spin_points
        .iter()
        .flat_map(|p| &p.modes)
        .any(|m| m.whirl.is_some());
    if !has_whirl {
        return Err(OptionError {
            field: "frame",
            message: "this result has no whirl shares (it was made before they were reported):                       run the analysis again for its inertial frame; allowed here: rotating"
                .into(),
            conflicts: true,
        });
    }
    // The drawn (clamped branch, part) pairs, numbered in that order.
    let mut present = std::collections::BTreeSet::new();
    for m in result.spin_points.iter().flat_map(|p| &p.modes) {
        for (part, _, _) in parts_of(m) {
            present.insert((m.branch, part));
        }
    }
    let ids: PartIds = present
        .iter()
        .enumerate()
        .map(|(id, key)| (*key, id))
        .collect();
    let (points, extras) = inertial_points(result, &ids);
    let branches = inertial_branches(result, &present, &points);
    let mut critical_speeds = result.critical_speeds.clone();
    critical_speeds.instability_ranges = instability_ranges(&branches, &points);
    let mut view = drawn(result, points, branches, critical_speeds);
    view.critical_speeds.resonances = linear_crossings(&view, engine_orders);
    let what = if comparison {
        "clamped comparison: the first boom clamped at its mount, spin prescribed (not the free \
         satellite)"
    } else {
        "one boom clamped at a hub of prescribed spin"
    };
    Ok(View {
        caption: format!(
            "{what}; inertial frame: each mode at f + Omega/2pi (forward whirl), |f - Omega/2pi| \
             (backward) and f (along the spin axis) where that part is {} of its motion or more",
            percent(INERTIAL_DRAW_SHARE)
        ),
        verdict: None,
        extras,
        result: Cow::Owned(view),
        model: Model::Clamped,
        frame: Frame::Inertial,
    })
}

/// The drawn parts of a mode, `(part, share, frequency)`: those of at least
/// [`INERTIAL_DRAW_SHARE`] of its motion seen at a finite frequency (none without whirl
/// shares).
fn parts_of(m: &ModeResult) -> Vec<(usize, f64, f64)> {
    let Some(w) = &m.whirl else {
        return Vec::new();
    };
    [
        (0, w.forward_share, w.forward_frequency_hz),
        (1, w.backward_share, w.backward_frequency_hz),
        (2, w.along_axis_share, m.frequency_hz),
    ]
    .into_iter()
    .filter(|(_, share, f)| *share >= INERTIAL_DRAW_SHARE && f.is_finite())
    .collect()
}

/// The drawn (clamped branch, part) pairs, each with its view branch's id.
type PartIds = std::collections::BTreeMap<(usize, usize), usize>;

/// Each point's drawn parts as modes on their view branches (`ids`), by frequency, and
/// their extras.
fn inertial_points(
    result: &AnalysisResult,
    ids: &PartIds,
) -> (Vec<SpinPoint>, Vec<Vec<ModeExtra>>) {
    let mut points = Vec::with_capacity(result.spin_points.len());
    let mut extras = Vec::with_capacity(result.spin_points.len());
    for p in &result.spin_points {
        let mut roots: Vec<(ModeResult, ModeExtra)> = Vec::new();
        for m in &p.modes {
            for (part, share, f) in parts_of(m) {
                let Some(&id) = ids.get(&(m.branch, part)) else {
                    continue;
                };
                let mut mode = m.clone();
                mode.frequency_hz = f;
                mode.branch = id;
                mode.flutter_partner_branch = m
                    .flutter_partner_branch
                    .and_then(|b| ids.get(&(b, part)).copied());
                mode.class.label =
                    format!("{} · {} {}", m.class.label, PARTS[part], percent(share));
                roots.push((
                    mode,
                    ModeExtra {
                        hub_share: None,
                        whirl: Some(PARTS[part].replace(' ', "_")),
                    },
                ));
            }
        }
        roots.sort_by(|a, b| a.0.frequency_hz.total_cmp(&b.0.frequency_hz));
        extras.push(roots.iter().map(|r| r.1.clone()).collect());
        points.push(SpinPoint {
            spin_rad_s: p.spin_rad_s,
            modes: roots.into_iter().map(|r| r.0).collect(),
        });
    }
    (points, extras)
}

/// The view's branches, one per drawn (clamped branch, part) pair of `present`, in order,
/// labelled and ended as their clamped branch.
fn inertial_branches(
    result: &AnalysisResult,
    present: &std::collections::BTreeSet<(usize, usize)>,
    points: &[SpinPoint],
) -> Vec<Branch> {
    present
        .iter()
        .enumerate()
        .map(|(id, &(b, part))| {
            let source = result.branches.iter().find(|x| x.id == b);
            let label = match source {
                Some(x) => format!("{} · {}", x.label, PARTS[part]),
                None => format!("branch {b} · {}", PARTS[part]),
            };
            let mut branch = branch_over(id, label, points);
            if let Some(x) = source {
                branch.min_mac = x.min_mac;
                branch.starts = x.starts;
                branch.ends = x.ends;
            }
            branch
        })
        .collect()
}

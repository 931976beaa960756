//! Which model and frame a diagram shows, as one shape: a result whose `spin_points`,
//! `branches` and `critical_speeds` are the ones to draw, and a caption saying what they are.
//!
//! With a satellite the diagram is of the coupled satellite (hub and every boom) unless
//! `model=clamped` asks for the comparison section (the first boom clamped at its mount at a
//! prescribed spin, the rest of the result). The coupled view is built from
//! `result.satellite` as it is: its boom modes keep their index (`satellite.spin_points[].
//! modes[].index`), the nutation and the tilt are modes of index 0 on branches of their own
//! (always drawn, whatever `modes` selects), each branch is labelled by its class on the
//! boom that moves most (`bending-z 1 · family 1 · hub 3 %`, `nutation · hub 91 %`), and its
//! unstable ranges are `satellite.instability_ranges`.
//!
//! Frames: `rotating` (the frequencies the solver computes, `Im(lambda) / 2 pi` in the frame
//! spinning with the hub) and, for the coupled satellite, `inertial`: a mode that tilts the
//! hub whirls about the spin axis, forward at `f + Omega / 2 pi`, backward at
//! `|f - Omega / 2 pi|` (the tilt root at 0: the angular momentum is fixed in space); a mode
//! that does not tilt the hub has no whirl and is left out of that frame. A boom clamped at a
//! hub of prescribed spin has no single whirl: each of its modes splits into a part circling
//! with the spin (seen at `f + Omega / 2 pi`), one circling against it (`|f - Omega / 2 pi|`)
//! and one along the spin axis (`f`), `ModeResult::whirl`; the clamped model's inertial frame
//! draws each part of at least [`INERTIAL_DRAW_SHARE`] on a branch of its own (a lag mode is
//! two lines, a flap mode one).

use super::{CampbellOptions, OptionError};
use crate::analysis::result::{
    AnalysisResult, Branch, BranchEnd, CriticalSpeeds, InstabilityRange, ModeClassResult,
    ModeResult, Resonance, SatelliteResult, Shares, SpinPoint, Stability,
};
use std::borrow::Cow;

/// Which model a diagram shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Model {
    /// The first boom clamped at its mount, spin prescribed (a result without a satellite has
    /// only this one).
    Clamped,
    /// The coupled satellite: hub and every boom, free spin or prescribed as requested.
    Satellite,
}

/// The query's spellings of [`Model`].
pub const MODELS: &[&str] = &["satellite", "clamped"];

impl Model {
    pub fn parse(s: &str) -> Option<Model> {
        match s {
            "satellite" => Some(Model::Satellite),
            "clamped" => Some(Model::Clamped),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Model::Clamped => "clamped",
            Model::Satellite => "satellite",
        }
    }
}

/// The frame of the frequencies.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Frame {
    #[default]
    Rotating,
    Inertial,
}

/// The query's spellings of [`Frame`].
pub const FRAMES: &[&str] = &["rotating", "inertial"];

impl Frame {
    pub fn parse(s: &str) -> Option<Frame> {
        match s {
            "rotating" => Some(Frame::Rotating),
            "inertial" => Some(Frame::Inertial),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Frame::Rotating => "rotating",
            Frame::Inertial => "inertial",
        }
    }
}

/// What one drawn mode is beyond a clamped mode's fields (the coupled model only).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ModeExtra {
    /// The hub body's share of the kinetic energy (0 to 1).
    pub hub_share: Option<f64>,
    /// `forward`, `backward` or `undefined`.
    pub whirl: Option<String>,
}

/// A diagram's data.
#[derive(Clone, Debug)]
pub struct View<'a> {
    /// `spin_points`, `branches` and `critical_speeds` to draw (the rest is the result's).
    pub result: Cow<'a, AnalysisResult>,
    pub model: Model,
    pub frame: Frame,
    /// What the diagram shows, in words (the picture's caption and title).
    pub caption: String,
    /// The satellite's spin-stability verdict in words (`stable`/`unstable`, the rule, the
    /// damped nutation's time constant); `None` for the clamped model.
    pub verdict: Option<String>,
    /// Per spin point, per drawn mode (the order of `result.spin_points[p].modes`).
    pub extras: Vec<Vec<ModeExtra>>,
}

/// The model drawn when none is asked: the satellite where the result has one.
pub fn default_model(result: &AnalysisResult) -> Model {
    if result.satellite.is_some() {
        Model::Satellite
    } else {
        Model::Clamped
    }
}

/// The view of `result` in `options.model` (`None`: [`default_model`]) and `options.frame`;
/// an error names `model` or `frame` when the result cannot be shown so (`conflicts`: the
/// value is valid alone).
pub fn view<'a>(
    result: &'a AnalysisResult,
    options: &CampbellOptions,
) -> Result<View<'a>, OptionError> {
    let frame = options.frame;
    let model = options.model.unwrap_or_else(|| default_model(result));
    match (model, &result.satellite) {
        (Model::Satellite, None) => Err(OptionError {
            field: "model",
            message: "this result has no satellite (the request had no `satellite`): the one \
                      model is `clamped`"
                .into(),
            conflicts: true,
        }),
        (Model::Satellite, Some(sat)) => {
            Ok(satellite_view(result, sat, frame, &options.engine_orders))
        }
        (Model::Clamped, sat) if frame == Frame::Inertial => {
            clamped_inertial_view(result, sat.is_some(), &options.engine_orders)
        }
        (Model::Clamped, sat) => Ok(View {
            caption: if sat.is_some() {
                "clamped comparison: the first boom clamped at its mount, spin prescribed (not \
                 the free satellite); rotating frame"
                    .to_string()
            } else {
                "one boom clamped at a hub of prescribed spin; rotating frame".to_string()
            },
            verdict: None,
            extras: result
                .spin_points
                .iter()
                .map(|p| vec![ModeExtra::default(); p.modes.len()])
                .collect(),
            result: Cow::Borrowed(result),
            model,
            frame,
        }),
    }
}

/// The smallest share of a clamped mode's motion drawn as a line of its own in the inertial
/// frame: a lag mode (half forward, half backward) is two lines, a flap mode one; a part
/// below a tenth is left out so that the picture is not a cloud of faint copies.
pub const INERTIAL_DRAW_SHARE: f64 = 0.1;

/// The parts of a clamped mode's motion in the inertial frame ([`WhirlResult`]).
const PARTS: [&str; 3] = ["forward", "backward", "along axis"];

/// The clamped model in the inertial frame: every mode at the frequencies its parts are seen
/// at (`f + Omega/2pi` forward, `|f - Omega/2pi|` backward, `f` along the spin axis), each
/// part of at least [`INERTIAL_DRAW_SHARE`] of the motion on a branch of its own (the
/// clamped branch and the part).
fn clamped_inertial_view<'a>(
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
    let parts_of = |m: &ModeResult| -> Vec<(usize, f64, f64)> {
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
    };
    // The drawn (clamped branch, part) pairs, numbered in that order.
    let mut present = std::collections::BTreeSet::new();
    for m in result.spin_points.iter().flat_map(|p| &p.modes) {
        for (part, _, _) in parts_of(m) {
            present.insert((m.branch, part));
        }
    }
    let ids: std::collections::BTreeMap<(usize, usize), usize> = present
        .iter()
        .enumerate()
        .map(|(id, key)| (*key, id))
        .collect();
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
    let branches: Vec<Branch> = present
        .iter()
        .enumerate()
        .map(|(id, &(b, part))| {
            let source = result.branches.iter().find(|x| x.id == b);
            let label = match source {
                Some(x) => format!("{} · {}", x.label, PARTS[part]),
                None => format!("branch {b} · {}", PARTS[part]),
            };
            let mut branch = branch_over(id, label, &points);
            if let Some(x) = source {
                branch.min_mac = x.min_mac;
                branch.starts = x.starts;
                branch.ends = x.ends;
            }
            branch
        })
        .collect();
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

/// The result a view draws: `result`'s identity and model facts with these points, branches
/// and critical speeds (no shapes, notes or satellite section: the caption says the rest).
fn drawn(
    result: &AnalysisResult,
    spin_points: Vec<SpinPoint>,
    branches: Vec<Branch>,
    critical_speeds: CriticalSpeeds,
) -> AnalysisResult {
    AnalysisResult {
        solver_version: result.solver_version.clone(),
        model: result.model.clone(),
        spin_points,
        branches,
        critical_speeds,
        static_response: None,
        mode_shapes: Vec::new(),
        notes: Vec::new(),
        partial: None,
        satellite: None,
    }
}

/// A branch `id` over the view's points: the frequencies of its modes where it has one.
fn branch_over(id: usize, label: String, points: &[SpinPoint]) -> Branch {
    let n = points.len();
    let mut frequency_hz = vec![f64::NAN; n];
    let mut real_part_rad_s = vec![f64::NAN; n];
    let mut mode_index = vec![0; n];
    let mut labels = vec![String::new(); n];
    for (p, point) in points.iter().enumerate() {
        if let Some(m) = point.modes.iter().find(|m| m.branch == id) {
            frequency_hz[p] = m.frequency_hz;
            real_part_rad_s[p] = m.real_part_rad_s;
            mode_index[p] = m.index;
            labels[p] = m.class.dominant.clone();
        }
    }
    let first = frequency_hz.iter().position(|f| f.is_finite()).unwrap_or(0);
    let last = frequency_hz
        .iter()
        .rposition(|f| f.is_finite())
        .unwrap_or(0);
    let spin = |p: usize| points.get(p).map_or(0.0, |x| x.spin_rad_s);
    Branch {
        id,
        label,
        frequency_hz,
        real_part_rad_s,
        mode_index,
        min_mac: 1.0,
        labels,
        join_mac: vec![f64::NAN; n],
        first_point: first,
        last_point: last,
        from_rad_s: spin(first),
        to_rad_s: spin(last),
        starts: BranchEnd::Sweep,
        ends: BranchEnd::Sweep,
    }
}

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

fn satellite_view<'a>(
    result: &'a AnalysisResult,
    sat: &SatelliteResult,
    frame: Frame,
    engine_orders: &[u32],
) -> View<'a> {
    let inertial = frame == Frame::Inertial;
    let branch_of = |label: &str| sat.branches.iter().position(|b| b.label == label);
    let mut points = Vec::with_capacity(sat.spin_points.len());
    let mut extras = Vec::with_capacity(sat.spin_points.len());
    for p in &sat.spin_points {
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
        extras.push(roots.iter().map(|r| r.extra.clone()).collect());
        points.push(SpinPoint {
            spin_rad_s: p.spin_rad_s,
            modes: roots
                .into_iter()
                .map(|r| ModeResult {
                    index: r.index,
                    frequency_hz: r.frequency_hz,
                    real_part_rad_s: r.real_part_rad_s,
                    stability: r.stability,
                    branch: r.branch,
                    flutter_partner_branch: None,
                    residual: f64::NAN,
                    class: ModeClassResult {
                        dominant: r.label.split_whitespace().next().unwrap_or("").into(),
                        label: r.label,
                        ordinal: r.index,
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
                })
                .collect(),
        });
    }
    let branches: Vec<Branch> = sat
        .branches
        .iter()
        .map(|b| view_branch(b, &points))
        .collect();
    let top = points.last().map_or(0.0, |p| p.spin_rad_s);
    let critical_speeds = CriticalSpeeds {
        divergence: Vec::new(),
        divergent_modes_at_max_spin: 0,
        resonances: Vec::new(),
        rejected_crossings: 0,
        // The satellite section's own ranges (onsets and ends bisected on the coupled model);
        // a result made before they were reported: the runs of growing points.
        instability_ranges: if sat.instability_ranges.is_empty() {
            instability_ranges(&branches, &points)
        } else {
            sat.instability_ranges.clone()
        },
        searched_up_to_rad_s: top,
    };
    let mut view = drawn(result, points, branches, critical_speeds);
    view.critical_speeds.resonances = linear_crossings(&view, engine_orders);
    let st = &sat.stability;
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
        verdict: Some(verdict),
        extras,
    }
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

/// Per branch, the runs of sweep points where its root is not stable.
fn instability_ranges(branches: &[Branch], points: &[SpinPoint]) -> Vec<InstabilityRange> {
    let mut out = Vec::new();
    for b in branches {
        let state = |p: usize| {
            points[p]
                .modes
                .iter()
                .find(|m| m.branch == b.id)
                .map(|m| m.stability)
                .filter(|s| *s != Stability::Stable)
        };
        let mut p = 0;
        while p < points.len() {
            let Some(kind) = state(p) else {
                p += 1;
                continue;
            };
            let start = p;
            while p + 1 < points.len() && state(p + 1) == Some(kind) {
                p += 1;
            }
            out.push(InstabilityRange {
                kind,
                branch: b.id,
                from_rad_s: points[start].spin_rad_s,
                to_rad_s: points[p].spin_rad_s,
                partner_branch: None,
                onset_rad_s: None,
                end_rad_s: None,
                between_sweep_points: false,
            });
            p += 1;
        }
    }
    out
}

/// Crossings of the view's branches with the engine-order lines `f = EO Omega / 2 pi`,
/// located linearly between neighbouring points where the branch is drawn at both (the rule
/// of `satellite.crossings`, so the rotating frame's are those).
pub fn linear_crossings(result: &AnalysisResult, orders: &[u32]) -> Vec<Resonance> {
    let spins: Vec<f64> = result.spin_points.iter().map(|p| p.spin_rad_s).collect();
    let mut out = Vec::new();
    for &eo in orders {
        // The tilt runs along EO 1 exactly (the angular momentum fixed in space): never a
        // resonance.
        for b in result
            .branches
            .iter()
            .filter(|b| !b.label.starts_with("tilt"))
        {
            let f: Vec<Option<f64>> = b
                .frequency_hz
                .iter()
                .map(|v| v.is_finite().then_some(*v))
                .collect();
            for (_, spin, frequency_hz) in
                crate::solver::campbell::coupled::linear_crossings(&spins, &f, eo)
            {
                out.push(Resonance {
                    engine_order: eo,
                    branch: b.id,
                    label: b.label.clone(),
                    spin_rad_s: spin,
                    frequency_hz,
                });
            }
        }
    }
    out.sort_by(|a, b| a.spin_rad_s.total_cmp(&b.spin_rad_s));
    out
}

/// `12 %`, `0.3 %`, `<0.1 %`.
fn percent(share: f64) -> String {
    let p = 100.0 * share;
    if p >= 9.5 {
        format!("{p:.0} %")
    } else if p >= 0.1 {
        format!("{p:.1} %")
    } else {
        "<0.1 %".into()
    }
}

/// A time [s] to four significant figures (`1313`, `12.35`, `0.5000`, `1.234e6`).
fn short(v: f64) -> String {
    let a = v.abs();
    if (1e-2..1e4).contains(&a) {
        let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
        format!("{v:.decimals$}")
    } else {
        format!("{v:.3e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::request::SpinInput;
    use crate::analysis::{cubesat_preset, run};
    use crate::export::campbell::branch_selected;

    /// The CubeSat at 0, 10, 20 rad/s, three boom modes (about a second).
    fn cubesat() -> AnalysisResult {
        let mut r = cubesat_preset();
        r.spin = SpinInput {
            values_rad_s: Some(vec![0.0, 10.0, 20.0]),
            ..SpinInput::default()
        };
        r.output.modes = 3;
        r.output.error_estimate = false;
        run(&r).expect("the cubesat solves")
    }

    #[test]
    fn the_coupled_view_is_the_satellite_section_in_the_clamped_shape() {
        let r = cubesat();
        let sat = r.satellite.as_ref().expect("satellite");
        let options = CampbellOptions {
            engine_orders: vec![1, 2, 3],
            ..CampbellOptions::default()
        };
        let v = view(&r, &options).expect("view");
        assert_eq!((v.model, v.frame), (Model::Satellite, Frame::Rotating));
        assert!(v
            .caption
            .starts_with("coupled satellite: hub and 2 booms, free spin"));
        assert!(v
            .verdict
            .as_deref()
            .is_some_and(|t| t.starts_with("stable (energy_sink rule")));
        assert_eq!(v.result.branches.len(), sat.branches.len());
        // Every coupled mode at its branch and point, with its frequency.
        for (p, point) in sat.spin_points.iter().enumerate() {
            for m in &point.modes {
                assert_eq!(v.result.branches[m.branch].frequency_hz[p], m.frequency_hz);
                assert_eq!(v.result.branches[m.branch].mode_index[p], m.index);
            }
        }
        // The rigid roots on their own branches, always drawn.
        let nutation = sat
            .branches
            .iter()
            .position(|b| b.label == "nutation")
            .expect("nutation");
        let b = &v.result.branches[nutation];
        assert!(b.label.starts_with("nutation · hub "), "{}", b.label);
        assert!(b.frequency_hz[0].is_nan(), "no nutation at rest");
        assert_eq!(
            b.frequency_hz[2],
            sat.spin_points[2]
                .nutation
                .as_ref()
                .expect("nutation")
                .frequency_hz
        );
        let one = CampbellOptions {
            modes: Some(1),
            ..options.clone()
        };
        assert!(branch_selected(b, &one));
        // The crossings are the satellite section's (the same rule).
        let mine: Vec<(u32, usize, f64)> = v
            .result
            .critical_speeds
            .resonances
            .iter()
            .map(|c| (c.engine_order, c.branch, c.spin_rad_s))
            .collect();
        let theirs: Vec<(u32, usize, f64)> = sat
            .crossings
            .iter()
            .map(|c| (c.engine_order, c.branch, c.spin_rad_s))
            .collect();
        assert_eq!(mine, theirs);
    }

    #[test]
    fn the_inertial_view_draws_the_whirling_modes_seen_from_space() {
        let r = cubesat();
        let sat = r.satellite.as_ref().expect("satellite");
        let options = CampbellOptions {
            frame: Frame::Inertial,
            ..CampbellOptions::default()
        };
        let v = view(&r, &options).expect("view");
        let top = &sat.spin_points[2];
        let tilt = sat
            .branches
            .iter()
            .position(|b| b.label == "tilt")
            .expect("tilt");
        // The angular momentum is fixed in space: the tilt is at 0 Hz there.
        assert!(v.result.branches[tilt].frequency_hz[2].abs() < 1e-9);
        let nutation = sat
            .branches
            .iter()
            .position(|b| b.label == "nutation")
            .expect("nutation");
        let n = top.nutation.as_ref().expect("nutation");
        assert_eq!(
            Some(v.result.branches[nutation].frequency_hz[2]),
            n.inertial_frequency_hz
        );
        // A mode without a whirl is a gap in this frame.
        for m in &top.modes {
            let f = v.result.branches[m.branch].frequency_hz[2];
            match m.inertial_frequency_hz {
                Some(fi) => assert_eq!(f, fi),
                None => assert!(f.is_nan()),
            }
        }
    }

    #[test]
    fn the_clamped_model_in_the_inertial_frame_draws_each_part_of_a_mode_where_it_is_seen() {
        let r = crate::export::campbell::fixture::result();
        let inertial = CampbellOptions {
            frame: Frame::Inertial,
            ..CampbellOptions::default()
        };
        let v = view(&r, &inertial).expect("the clamped model's inertial frame");
        assert_eq!((v.model, v.frame), (Model::Clamped, Frame::Inertial));
        assert!(v.caption.contains("inertial frame"), "{}", v.caption);
        let (mut lag, mut flap) = (0, 0);
        for (p, point) in r.spin_points.iter().enumerate() {
            let spin_hz = point.spin_rad_s / (2.0 * std::f64::consts::PI);
            for m in &point.modes {
                let w = m
                    .whirl
                    .as_ref()
                    .expect("every mode of the boom has a whirl");
                let sum = w.forward_share + w.backward_share + w.along_axis_share;
                assert!((sum - 1.0).abs() < 1e-12, "{w:?}");
                assert!((w.forward_frequency_hz - (m.frequency_hz + spin_hz)).abs() < 1e-12);
                // Each part of a tenth or more is drawn at its frequency, with its name.
                for (share, f, name) in [
                    (w.forward_share, w.forward_frequency_hz, "forward"),
                    (w.backward_share, w.backward_frequency_hz, "backward"),
                    (w.along_axis_share, m.frequency_hz, "along axis"),
                ] {
                    let drawn = v.result.spin_points[p].modes.iter().any(|d| {
                        d.index == m.index && d.frequency_hz == f && d.class.label.contains(name)
                    });
                    assert_eq!(drawn, share >= INERTIAL_DRAW_SHARE, "{name} of {m:?}");
                }
                if point.spin_rad_s > 0.0 && m.class.dominant == "bending-z" {
                    // Lag (in the rotation plane, planar): half forward, half backward, no
                    // single inertial frequency.
                    assert!(w.forward_share > 0.4 && w.backward_share > 0.4, "{w:?}");
                    assert_eq!(
                        (w.dominant.as_str(), w.inertial_frequency_hz),
                        ("mixed", None)
                    );
                    lag += 1;
                }
                if m.class.dominant == "bending-x" {
                    // Flap (along the spin axis): seen at its own frequency.
                    assert!(w.along_axis_share > 0.99, "{w:?}");
                    assert_eq!(w.inertial_frequency_hz, Some(m.frequency_hz));
                    flap += 1;
                }
            }
        }
        assert!(lag > 0 && flap > 0, "lag {lag}, flap {flap}");
        // Branches numbered as drawn, every drawn mode on its own.
        for (id, b) in v.result.branches.iter().enumerate() {
            assert_eq!(b.id, id);
        }
        for (p, point) in v.result.spin_points.iter().enumerate() {
            for m in &point.modes {
                assert_eq!(v.result.branches[m.branch].frequency_hz[p], m.frequency_hz);
            }
        }
        // A result made before the whirl was reported is refused in that frame, naming it.
        let mut old = r.clone();
        for m in old.spin_points.iter_mut().flat_map(|p| p.modes.iter_mut()) {
            m.whirl = None;
        }
        let e = view(&old, &inertial).expect_err("refused");
        assert_eq!((e.field, e.conflicts), ("frame", true));
    }

    #[test]
    fn a_result_without_a_satellite_has_only_the_clamped_model() {
        let r = crate::export::campbell::fixture::result();
        let sat = CampbellOptions {
            model: Some(Model::Satellite),
            ..CampbellOptions::default()
        };
        assert_eq!(view(&r, &sat).expect_err("refused").field, "model");
        let v = view(&r, &CampbellOptions::default()).expect("clamped");
        assert_eq!(v.model, Model::Clamped);
        assert!(v.verdict.is_none());
    }

    #[test]
    fn times_have_four_figures() {
        assert_eq!(short(1312.71), "1313");
        assert_eq!(short(12.345), "12.35");
        assert_eq!(short(0.5), "0.5000");
        assert_eq!(short(1.014e7), "1.014e7");
    }
}

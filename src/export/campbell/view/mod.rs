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
    AnalysisResult, Branch, BranchEnd, CriticalSpeeds, InstabilityRange, Resonance, SpinPoint,
    Stability,
};
use std::borrow::Cow;

mod clamped;
mod satellite;

use clamped::clamped_inertial_view;
pub use clamped::INERTIAL_DRAW_SHARE;
use satellite::satellite_view;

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
mod tests;

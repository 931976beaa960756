//! The Campbell diagram of a result as pictures and tables: [`svg`] (the plot) and [`csv`]
//! (the same data, one row per spin point and branch).
//!
//! Both read only the result JSON's `spin_points`, `branches` and `critical_speeds` (and the
//! request's engine orders), as they are: a branch point whose frequency is `null` in the JSON
//! (the branch is not among the reported modes there: outside the window, before its start or
//! after its end; NaN once read), not finite, or that a branch does not have (a shorter
//! vector), is a gap, never an error: the plot breaks the branch's path there and the CSV
//! leaves the point's cells empty. An instability range is drawn over its bisected
//! `onset_rad_s`..`end_rad_s` where the result has them (flutter), over its sweep points
//! `from_rad_s`..`to_rad_s` otherwise ([`range_extent`]). How branches are made (tracking) is
//! not known here.

pub mod csv;
pub mod svg;
pub mod view;

pub use view::{view, Frame, Model, View, FRAMES, MODELS};

use crate::analysis::result::{AnalysisResult, Branch, InstabilityRange, ModeResult};
use std::f64::consts::PI;

/// rad/s to rpm: `60 / 2 pi`.
pub const RPM_PER_RAD_S: f64 = 60.0 / (2.0 * PI);

/// The spin-rate unit of the abscissa (the CSV has both).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SpinUnit {
    #[default]
    RadPerS,
    Rpm,
}

impl SpinUnit {
    /// `rad_s` or `rpm` (the query's spelling).
    pub fn parse(s: &str) -> Option<SpinUnit> {
        match s {
            "rad_s" | "rad/s" => Some(SpinUnit::RadPerS),
            "rpm" => Some(SpinUnit::Rpm),
            _ => None,
        }
    }

    /// A spin rate [rad/s] in this unit.
    pub fn of(self, spin_rad_s: f64) -> f64 {
        match self {
            SpinUnit::RadPerS => spin_rad_s,
            SpinUnit::Rpm => spin_rad_s * RPM_PER_RAD_S,
        }
    }

    /// The axis unit as printed.
    pub fn symbol(self) -> &'static str {
        match self {
            SpinUnit::RadPerS => "rad/s",
            SpinUnit::Rpm => "rpm",
        }
    }
}

/// What to draw or tabulate.
#[derive(Clone, Debug, PartialEq)]
pub struct CampbellOptions {
    /// The model drawn (`None`: the coupled satellite where the result has one, else the
    /// clamped boom; [`view`]).
    pub model: Option<Model>,
    /// The frame of the frequencies ([`view::Frame`]).
    pub frame: Frame,
    pub spin_unit: SpinUnit,
    /// Frequency axis [Hz]; `None`: from 0 (frequencies are `|Im lambda| / 2 pi`, never
    /// negative), and to the highest drawn frequency with 5 % headroom, rounded up to a tick.
    pub frequency_min_hz: Option<f64>,
    pub frequency_max_hz: Option<f64>,
    /// Spin axis [rad/s, whatever `spin_unit` draws]; `None`: the sweep's lowest and highest
    /// rate. Curves outside are clipped (the dashboard's zoom and pan ask for these).
    pub spin_min_rad_s: Option<f64>,
    pub spin_max_rad_s: Option<f64>,
    /// Only the branches holding one of the `modes` lowest modes at some spin point
    /// (`None`: every branch).
    pub modes: Option<usize>,
    /// Engine orders of the excitation lines `f = EO Omega / 2 pi` (the request's
    /// `output.engine_orders`).
    pub engine_orders: Vec<u32>,
    /// Picture size [px] (the SVG's `width`/`height`; it scales, the text stays this size
    /// relative to it).
    pub width_px: f64,
    pub height_px: f64,
}

/// Default picture size [px]. The text is 11 px in picture units whatever the size, so a
/// picture asked for at the dashboard's tile size (`width=480&height=320`) keeps 11 px text;
/// the 720 x 480 default shown in a 480 px tile scales it to 7.3 px (docs/service.md, "Plots
/// and files", has both rendered).
pub const DEFAULT_WIDTH_PX: f64 = 720.0;
pub const DEFAULT_HEIGHT_PX: f64 = 480.0;
/// Allowed picture sizes [px] (below, the labels overlap the curves; above, nothing gains).
pub const MIN_SIZE_PX: f64 = 240.0;
pub const MAX_SIZE_PX: f64 = 4000.0;
/// Allowed ends of the frequency axis [Hz]: the top at least 0.001 Hz, both at most 1e6 Hz
/// (a boom's modes lie far inside), and the span at least [`MIN_SPAN_FRACTION`] of the top.
pub const MIN_FREQUENCY_MAX_HZ: f64 = 1e-3;
pub const MAX_FREQUENCY_HZ: f64 = 1e6;
pub const MIN_SPAN_FRACTION: f64 = 1e-6;
/// Allowed ends of the spin axis [rad/s]: `0..=1e6` (a request's spin rates lie far inside),
/// the span at least [`MIN_SPAN_FRACTION`] of the top and [`MIN_SPIN_SPAN_RAD_S`].
pub const MAX_SPIN_AXIS_RAD_S: f64 = 1e6;
pub const MIN_SPIN_SPAN_RAD_S: f64 = 1e-6;

impl Default for CampbellOptions {
    fn default() -> Self {
        CampbellOptions {
            model: None,
            frame: Frame::Rotating,
            spin_unit: SpinUnit::RadPerS,
            frequency_min_hz: None,
            frequency_max_hz: None,
            spin_min_rad_s: None,
            spin_max_rad_s: None,
            modes: None,
            engine_orders: vec![1, 2, 3],
            width_px: DEFAULT_WIDTH_PX,
            height_px: DEFAULT_HEIGHT_PX,
        }
    }
}

/// A bad option: the field (query parameter name) and what it allows.
#[derive(Clone, Debug, PartialEq)]
pub struct OptionError {
    pub field: &'static str,
    pub message: String,
    /// True when the value is valid alone but not with this result or another option
    /// (more modes than the result has, `f_max_hz <= f_min_hz`): the service answers `422`
    /// for these, `400` for a value out of its own range.
    pub conflicts: bool,
}

impl std::fmt::Display for OptionError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "`{}`: {}", self.field, self.message)
    }
}

impl CampbellOptions {
    /// Checks the options against the result: a model and frame it can be shown in, sizes in
    /// range, a frequency range that is an interval of finite non-negative numbers, a mode
    /// count the diagram has.
    pub fn check(&self, result: &AnalysisResult) -> Result<(), OptionError> {
        let shown = view(result, self)?;
        let size = |field, v: f64| {
            if (MIN_SIZE_PX..=MAX_SIZE_PX).contains(&v) {
                Ok(())
            } else {
                Err(OptionError {
                    field,
                    message: format!(
                        "{v} px is out of range: allowed {MIN_SIZE_PX}..={MAX_SIZE_PX}"
                    ),
                    conflicts: false,
                })
            }
        };
        size("width", self.width_px)?;
        size("height", self.height_px)?;
        for (field, v) in [
            ("f_min_hz", self.frequency_min_hz),
            ("f_max_hz", self.frequency_max_hz),
        ] {
            if let Some(v) = v {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(OptionError {
                        field,
                        message: format!("`{}` is not a frequency >= 0 Hz", short_number(v)),
                        conflicts: false,
                    });
                }
            }
        }
        // A valid number can still make no axis: 5e-324 Hz asked for ticks no vector holds.
        let axis = |field, v: Option<f64>, lo: f64| match v {
            Some(v) if !(lo..=MAX_FREQUENCY_HZ).contains(&v) => Err(OptionError {
                field,
                message: format!(
                    "{} Hz is out of range: allowed {lo}..={MAX_FREQUENCY_HZ} Hz",
                    short_number(v)
                ),
                conflicts: true,
            }),
            _ => Ok(()),
        };
        axis("f_min_hz", self.frequency_min_hz, 0.0)?;
        axis("f_max_hz", self.frequency_max_hz, MIN_FREQUENCY_MAX_HZ)?;
        if let (Some(lo), Some(hi)) = (self.frequency_min_hz, self.frequency_max_hz) {
            if hi <= lo {
                return Err(OptionError {
                    field: "f_max_hz",
                    message: format!(
                        "{} Hz is not above f_min_hz = {} Hz",
                        short_number(hi),
                        short_number(lo)
                    ),
                    conflicts: true,
                });
            }
            let least = (MIN_SPAN_FRACTION * hi).max(MIN_FREQUENCY_MAX_HZ);
            if hi - lo < least {
                return Err(OptionError {
                    field: "f_max_hz",
                    message: format!(
                        "the axis {lo}..{hi} Hz is too narrow: f_max_hz - f_min_hz must be at \
                         least {least} Hz (1e-6 of f_max_hz, and 0.001 Hz)"
                    ),
                    conflicts: true,
                });
            }
        }
        self.check_spin_axis()?;
        // The boom modes' indices (the coupled view's rigid roots have index 0).
        let available = shown
            .result
            .spin_points
            .iter()
            .flat_map(|p| p.modes.iter().map(|m| m.index))
            .max()
            .unwrap_or(0);
        if let Some(n) = self.modes {
            if n == 0 || n > available {
                return Err(OptionError {
                    field: "modes",
                    message: format!("{n} is out of range: this result has modes 1..={available}"),
                    conflicts: n > 0,
                });
            }
        }
        Ok(())
    }
}

impl CampbellOptions {
    /// The spin axis' ends: finite, in `0..=1e6` rad/s, the top above the bottom by a span a
    /// picture can tick.
    fn check_spin_axis(&self) -> Result<(), OptionError> {
        for (field, v) in [
            ("spin_min_rad_s", self.spin_min_rad_s),
            ("spin_max_rad_s", self.spin_max_rad_s),
        ] {
            if let Some(v) = v {
                if !(v.is_finite() && (0.0..=MAX_SPIN_AXIS_RAD_S).contains(&v)) {
                    return Err(OptionError {
                        field,
                        message: format!(
                            "`{}` is out of range: allowed 0..={MAX_SPIN_AXIS_RAD_S} rad/s",
                            short_number(v)
                        ),
                        conflicts: false,
                    });
                }
            }
        }
        if let (Some(lo), Some(hi)) = (self.spin_min_rad_s, self.spin_max_rad_s) {
            let least = (MIN_SPAN_FRACTION * hi).max(MIN_SPIN_SPAN_RAD_S);
            if hi - lo < least {
                return Err(OptionError {
                    field: "spin_max_rad_s",
                    message: format!(
                        "the axis {}..{} rad/s is too narrow: spin_max_rad_s - spin_min_rad_s \
                         must be at least {least} rad/s (1e-6 of spin_max_rad_s, and 1e-6 rad/s)",
                        short_number(lo),
                        short_number(hi)
                    ),
                    conflicts: true,
                });
            }
        }
        Ok(())
    }
}

/// A number as a message shows it: as written where it is short, in exponent form where
/// Rust's shortest form would print hundreds of digits (`5.48e248`, not 249 digits; found by
/// schemathesis' default run).
fn short_number(v: f64) -> String {
    let plain = v.to_string();
    if plain.len() <= 24 {
        plain
    } else {
        format!("{v:e}")
    }
}

/// One point of a branch that is drawn: sweep point `p`, spin [rad/s], frequency [Hz].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BranchPoint {
    pub branch: usize,
    pub point: usize,
    pub spin_rad_s: f64,
    pub frequency_hz: f64,
    pub real_part_rad_s: f64,
    /// 1-based mode index at that point (0: unknown).
    pub mode_index: usize,
}

/// The class of a branch: its label's first word (`bending-z 1` -> `bending-z`).
pub fn class_of(label: &str) -> &str {
    label.split_whitespace().next().unwrap_or("")
}

/// Whether the branch is shown under `options.modes`: it holds one of the `modes` lowest
/// modes somewhere, or it is a rigid root's (every point it has is of index 0: the coupled
/// view's nutation and tilt, always drawn).
pub fn branch_selected(branch: &Branch, options: &CampbellOptions) -> bool {
    match options.modes {
        None => true,
        Some(n) => branch.mode_index.iter().any(|&k| (1..=n).contains(&k)) || is_rigid_root(branch),
    }
}

/// A branch all of whose points are modes of index 0 (a rigid root of the coupled view).
pub fn is_rigid_root(branch: &Branch) -> bool {
    let mut drawn = branch
        .frequency_hz
        .iter()
        .zip(&branch.mode_index)
        .filter(|(f, _)| f.is_finite())
        .peekable();
    drawn.peek().is_some() && drawn.all(|(_, &k)| k == 0)
}

/// The branch's point at sweep point `p`, or `None` for a gap (no value, or not finite).
pub fn branch_point(result: &AnalysisResult, branch: &Branch, p: usize) -> Option<BranchPoint> {
    let spin = result.spin_points.get(p)?.spin_rad_s;
    let f = *branch.frequency_hz.get(p)?;
    if !(f.is_finite() && spin.is_finite()) {
        return None;
    }
    Some(BranchPoint {
        branch: branch.id,
        point: p,
        spin_rad_s: spin,
        frequency_hz: f,
        real_part_rad_s: branch.real_part_rad_s.get(p).copied().unwrap_or(f64::NAN),
        mode_index: branch.mode_index.get(p).copied().unwrap_or(0),
    })
}

/// The spin rates [rad/s] an instability range covers: the bisected onset and end where the
/// result has them (finite), each end falling back to the range's sweep point
/// (`from_rad_s`, `to_rad_s`) otherwise (at the ends of the sweep, for divergence, or where
/// the refinement's budget ran out).
pub fn range_extent(range: &InstabilityRange) -> (f64, f64) {
    let or = |v: Option<f64>, sweep: f64| v.filter(|v| v.is_finite()).unwrap_or(sweep);
    (
        or(range.onset_rad_s, range.from_rad_s),
        or(range.end_rad_s, range.to_rad_s),
    )
}

/// The mode of the branch's point, if the sweep point lists it (a rigid root, index 0, by
/// its branch).
pub fn mode_at<'a>(result: &'a AnalysisResult, point: &BranchPoint) -> Option<&'a ModeResult> {
    let at = mode_position(result, point)?;
    result.spin_points.get(point.point)?.modes.get(at)
}

/// Where [`mode_at`]'s mode stands in its sweep point's `modes` (a view's per-mode extras
/// follow that order).
pub fn mode_position(result: &AnalysisResult, point: &BranchPoint) -> Option<usize> {
    result
        .spin_points
        .get(point.point)?
        .modes
        .iter()
        .position(|m| m.index == point.mode_index && (m.index != 0 || m.branch == point.branch))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::result::Stability;

    fn range(onset: Option<f64>, end: Option<f64>) -> InstabilityRange {
        InstabilityRange {
            kind: Stability::Flutter,
            branch: 0,
            from_rad_s: 2.0,
            to_rad_s: 4.0,
            partner_branch: Some(1),
            onset_rad_s: onset,
            end_rad_s: end,
            between_sweep_points: false,
        }
    }

    #[test]
    fn huge_frequencies_are_named_in_exponent_form() {
        let r = fixture::result();
        let o = CampbellOptions {
            frequency_max_hz: Some(5.48e248),
            ..CampbellOptions::default()
        };
        let e = o.check(&r).expect_err("out of range");
        assert_eq!(e.field, "f_max_hz");
        assert!(
            e.message.starts_with("5.48e248 Hz is out of range"),
            "{}",
            e.message
        );
        assert_eq!(short_number(12.5), "12.5");
    }

    #[test]
    fn range_extent_prefers_the_bisected_ends() {
        assert_eq!(range_extent(&range(Some(1.5), Some(4.5))), (1.5, 4.5));
        assert_eq!(range_extent(&range(None, Some(4.5))), (2.0, 4.5));
        assert_eq!(range_extent(&range(Some(1.5), None)), (1.5, 4.0));
        assert_eq!(range_extent(&range(Some(f64::NAN), None)), (2.0, 4.0));
    }

    #[test]
    fn a_null_frequency_read_back_is_a_gap() {
        let r = fixture::result();
        let json = serde_json::to_string(&r).expect("the result serializes");
        let back: AnalysisResult = serde_json::from_str(&json).expect("and reads back");
        assert!(back.branches[2].frequency_hz[2].is_nan());
        assert_eq!(branch_point(&back, &back.branches[2], 2), None);
        assert!(branch_point(&back, &back.branches[2], 1).is_some());
    }
}

#[cfg(test)]
pub(crate) mod fixture {
    //! A real result of a small model (TE 1 on 4 B4 elements, 3 modes, 5 spin points; a few
    //! milliseconds), with a gap put into branch 2 and a divergence speed, a resonance, a
    //! divergent range and a flutter range (with its partner and bisected onset and end)
    //! added, so that every mark is drawn.
    use crate::analysis::result::*;
    use crate::analysis::{parse_request, run};

    pub const SMALL: &str = r#"{"boom":{"length_m":1.0,"section":{"kind":"rectangle","width_m":0.01,"height_m":0.005}},"model":{"expansion":{"order":1},"elements":{"count":4}},"spin":{"from_rad_s":0,"to_rad_s":10,"steps":5},"output":{"modes":3}}"#;

    pub fn result() -> AnalysisResult {
        let request = parse_request(SMALL).expect("the small request parses");
        let mut r = run(&request).expect("the small model solves");
        r.branches[2].frequency_hz[2] = f64::NAN;
        r.branches[1].frequency_hz.truncate(4);
        r.critical_speeds.divergence.push(DivergenceSpeed {
            spin_rad_s: 8.25,
            label: "bending-z 1 (100 % bending-z)".into(),
        });
        r.critical_speeds.resonances.push(Resonance {
            engine_order: 2,
            branch: 0,
            label: r.branches[0].label.clone(),
            spin_rad_s: 6.0,
            frequency_hz: r.branches[0].frequency_hz[3],
        });
        r.critical_speeds.instability_ranges.push(InstabilityRange {
            kind: Stability::Divergent,
            branch: 0,
            from_rad_s: 7.5,
            to_rad_s: 10.0,
            partner_branch: None,
            onset_rad_s: None,
            end_rad_s: None,
            between_sweep_points: false,
        });
        r.critical_speeds.instability_ranges.push(InstabilityRange {
            kind: Stability::Flutter,
            branch: 1,
            from_rad_s: 2.5,
            to_rad_s: 5.0,
            partner_branch: Some(2),
            onset_rad_s: Some(1.75),
            end_rad_s: Some(5.5),
            between_sweep_points: false,
        });
        r
    }
}

//! The Campbell diagram's data as CSV (RFC 4180: comma-separated, CRLF line ends, text fields
//! quoted when they hold a comma, a quote or a line break): one row per spin point and
//! branch, in spin order, then branch order.
//!
//! Columns ([`COLUMNS`]):
//!
//! | column | meaning |
//! |---|---|
//! | `spin_rad_s` | spin rate [rad/s] |
//! | `spin_rpm` | the same [rpm] |
//! | `branch` | branch id (`branches[].id`) |
//! | `branch_label` | the branch's label, e.g. `bending-z 1` |
//! | `class` | the branch's class (the label's first word; the plot's colour) |
//! | `mode_index` | 1-based mode at this point (`spin_points[].modes[].index`); empty in a gap |
//! | `frequency_hz` | rotating-frame frequency [Hz]; empty in a gap |
//! | `real_part_rad_s` | `Re(lambda)` [rad/s]; empty in a gap |
//! | `stability` | `stable`, `divergent` or `flutter`; empty in a gap |
//! | `mode_label` | the mode's own class label at this point, with its shares |
//! | `model` | `satellite` (the coupled satellite) or `clamped` (the first boom clamped at its mount) |
//! | `frame` | `rotating` or `inertial` (the frame of `frequency_hz`) |
//! | `hub_share` | the coupled mode's hub share of its kinetic energy (0 to 1); empty for the clamped model and in a gap |
//! | `whirl` | `forward`, `backward` or `undefined` (coupled model); in the clamped model's inertial frame the part of the mode the row draws: `forward`, `backward` or `along_axis`; empty otherwise |
//!
//! In the coupled model the rigid roots (nutation, tilt) have `mode_index` 0 and their name
//! in `mode_label`; the boom modes keep `satellite.spin_points[].modes[].index`.
//!
//! A gap is a spin point where the branch has no point: its `frequency_hz` is `null` in the
//! result JSON (the branch is outside the reported modes there, has not started or has
//! ended), not finite, or missing; the row is still written, with the five cells from
//! `mode_index` to `mode_label` and the last two empty (never a 0).
//! Numbers are written in Rust's shortest round-trip form (they read back bit for bit).
//! The options' `modes` selects branches as the plot does; the frequency range and the spin
//! unit do not filter rows (both units are columns).

use super::{
    branch_point, branch_selected, class_of, mode_position, CampbellOptions, SpinUnit, View,
};
use crate::analysis::result::{AnalysisResult, Stability};
use crate::export::csv_quote::csv_field as field;
use std::fmt::Write as _;

/// The header row's names, in order.
pub const COLUMNS: &[&str] = &[
    "spin_rad_s",
    "spin_rpm",
    "branch",
    "branch_label",
    "class",
    "mode_index",
    "frequency_hz",
    "real_part_rad_s",
    "stability",
    "mode_label",
    "model",
    "frame",
    "hub_share",
    "whirl",
];

/// The CSV text of a diagram's branches (`super::view` of a result).
pub fn campbell_csv(view: &View<'_>, options: &CampbellOptions) -> String {
    let result: &AnalysisResult = &view.result;
    let (model, frame) = (view.model.name(), view.frame.name());
    let mut out =
        String::with_capacity(128 * result.spin_points.len() * result.branches.len().max(1));
    out.push_str(&COLUMNS.join(","));
    out.push_str("\r\n");
    let branches: Vec<_> = result
        .branches
        .iter()
        .filter(|b| branch_selected(b, options))
        .collect();
    for (p, point) in result.spin_points.iter().enumerate() {
        for b in &branches {
            let _ = write!(
                out,
                "{},{},{},{},{},",
                point.spin_rad_s,
                SpinUnit::Rpm.of(point.spin_rad_s),
                b.id,
                field(&b.label),
                field(class_of(&b.label))
            );
            match branch_point(result, b, p) {
                Some(pt) => {
                    // The mode and its place in the point (the view's extras follow it).
                    let at = mode_position(result, &pt);
                    let mode = at.map(|i| &point.modes[i]);
                    let extra = at.and_then(|i| view.extras.get(p)?.get(i));
                    let _ = write!(
                        out,
                        "{},{},{},{},{},{model},{frame},{},{}",
                        pt.mode_index,
                        pt.frequency_hz,
                        finite(pt.real_part_rad_s),
                        mode.map_or("", |m| stability(m.stability)),
                        field(mode.map_or("", |m| m.class.label.as_str())),
                        extra
                            .and_then(|e| e.hub_share)
                            .map_or(String::new(), |h| h.to_string()),
                        extra.and_then(|e| e.whirl.as_deref()).unwrap_or(""),
                    );
                }
                None => {
                    let _ = write!(out, ",,,,,{model},{frame},,");
                }
            }
            out.push_str("\r\n");
        }
    }
    out
}

fn stability(s: Stability) -> &'static str {
    match s {
        Stability::Stable => "stable",
        Stability::Divergent => "divergent",
        Stability::Flutter => "flutter",
    }
}

fn finite(v: f64) -> String {
    if v.is_finite() {
        v.to_string()
    } else {
        String::new()
    }
}

#[cfg(test)]
mod tests {
    use super::super::fixture;
    use super::*;

    /// Splits one RFC 4180 line into its fields.
    fn split(line: &str) -> Vec<String> {
        let mut fields = vec![String::new()];
        let mut quoted = false;
        let mut chars = line.chars().peekable();
        while let Some(c) = chars.next() {
            match (c, quoted) {
                ('"', true) if chars.peek() == Some(&'"') => {
                    chars.next();
                    fields.last_mut().expect("a field").push('"');
                }
                ('"', _) => quoted = !quoted,
                (',', false) => fields.push(String::new()),
                (c, _) => fields.last_mut().expect("a field").push(c),
            }
        }
        fields
    }

    #[test]
    fn one_row_per_point_and_branch_with_gaps_empty() {
        let r = fixture::result();
        let options = CampbellOptions::default();
        let text = campbell_csv(&super::super::view(&r, &options).expect("a view"), &options);
        let lines: Vec<&str> = text.split("\r\n").filter(|l| !l.is_empty()).collect();
        assert_eq!(lines[0], COLUMNS.join(","));
        let rows: Vec<Vec<String>> = lines[1..].iter().map(|l| split(l)).collect();
        assert_eq!(rows.len(), r.spin_points.len() * r.branches.len());
        for row in &rows {
            assert_eq!(row.len(), COLUMNS.len(), "{row:?}");
        }
        // Spin point 2, branch 2 is the gap; branch 1 has no point 4.
        let at = |p: usize, b: usize| &rows[p * r.branches.len() + b];
        assert_eq!(at(2, 2)[6], "");
        assert_eq!(at(4, 1)[6], "");
        // Values read back bit for bit.
        let f: f64 = at(1, 0)[6].parse().expect("frequency");
        assert_eq!(f, r.branches[0].frequency_hz[1]);
        let rpm: f64 = at(4, 0)[1].parse().expect("rpm");
        assert!((rpm - 10.0 * 60.0 / (2.0 * std::f64::consts::PI)).abs() < 1e-9);
        // The mode label (with commas) survives the quoting.
        let m = &r.spin_points[0].modes[0].class.label;
        assert_eq!(&at(0, 0)[9], m);
        assert_eq!(at(0, 0)[8], "stable");
    }

    #[test]
    fn quoting() {
        assert_eq!(field("a, b"), "\"a, b\"");
        assert_eq!(field("say \"x\""), "\"say \"\"x\"\"\"");
        assert_eq!(field("plain"), "plain");
        assert_eq!(split("1,\"a, \"\"b\"\"\",c"), ["1", "a, \"b\"", "c"]);
    }
}

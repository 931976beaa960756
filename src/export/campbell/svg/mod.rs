//! The Campbell diagram as SVG: rotating-frame frequency against spin rate, one curve per
//! branch coloured by its class and labelled at its end, the engine-order lines labelled with
//! their order, the divergence speeds (vertical dashed lines), the resonance crossings
//! (circles) and the unstable ranges (shaded bands) marked, axes with units.
//!
//! Coordinates are written with two decimals (sub-pixel: the curves are smooth at any zoom).
//! Only presentation attributes are used (no `style`), so the picture may be inlined into a
//! page whose Content-Security-Policy forbids inline styles. The root element carries the
//! plot box and the axis ranges as `data-*` attributes, so that a page can map a mouse
//! position to a spin rate and a frequency (the dashboard's hover).

use super::{
    branch_point, branch_selected, class_of, is_rigid_root, range_extent, BranchPoint,
    CampbellOptions, View,
};
use crate::analysis::result::{AnalysisResult, Branch, Stability};
use std::f64::consts::PI;
use std::fmt::Write as _;

mod frame;
pub(crate) use frame::escape;
use frame::{num, px, Frame};

/// The colour of each class (the first word of a branch label), Tableau 10 hues; red is kept
/// for the critical-speed marks. Documented in docs/service.md, "Campbell diagram".
pub const CLASS_COLOURS: &[(&str, &str)] = &[
    ("bending-x", "#1f77b4"),
    ("bending-z", "#ff7f0e"),
    ("torsion", "#2ca02c"),
    ("axial", "#8c564b"),
    ("section-rotation", "#9467bd"),
    ("distortion", "#e377c2"),
    ("warping", "#17becf"),
    // The coupled satellite's rigid roots.
    ("nutation", "#bcbd22"),
    ("tilt", "#393b79"),
];
/// A class not in [`CLASS_COLOURS`] (e.g. one a later classifier adds).
pub const OTHER_COLOUR: &str = "#7f7f7f";
/// Divergence speeds and divergent ranges.
pub const DIVERGENCE_COLOUR: &str = "#d62728";
/// Flutter ranges.
pub const FLUTTER_COLOUR: &str = "#6a3d9a";
const ENGINE_ORDER_COLOUR: &str = "#555555";
const GRID_COLOUR: &str = "#e4e4e4";

/// Text size [px]: 11 px stays legible when a 720 px picture is shown at 480 px.
const FONT_PX: f64 = 11.0;
/// Plot margins [px]: left (tick labels and the axis title), right (curve labels), top, bottom.
const MARGIN_LEFT_PX: f64 = 54.0;
const MARGIN_RIGHT_PX: f64 = 98.0;
/// A curve label's width per character [px] at 11 px (sans-serif, measured on DejaVu Sans:
/// `torsion 2 · family 1 · hub 3.2 %`, 32 characters, 190 px): the right margin grows to the
/// longest label drawn, up to [`MAX_MARGIN_RIGHT_FRACTION`] of the picture's width.
const LABEL_PX_PER_CHAR: f64 = 6.0;
const MAX_MARGIN_RIGHT_FRACTION: f64 = 0.35;
/// The top margin holds the caption (which model, which frame) and, for the satellite, the
/// verdict on a second line.
const MARGIN_TOP_PX: f64 = 34.0;
const MARGIN_BOTTOM_PX: f64 = 40.0;
/// Smallest vertical distance between two curve labels [px] (the text height).
const LABEL_SPACING_PX: f64 = FONT_PX + 1.0;
/// Headroom above the highest frequency drawn when the range is automatic.
const HEADROOM: f64 = 1.05;
/// Without `f_max_hz` (or `modes`) the axis ends above the branches of this many lowest modes,
/// the rigid roots and the resonance crossings: on the paper's boom every reported mode puts
/// the top at 100 Hz and the engine-order lines, the crossings and a divergence in its bottom
/// tenth; five branches (to about 22 Hz there) show them. The branches above are still drawn
/// up to the box and counted in the legend.
pub const DEFAULT_VIEW_MODES: usize = 5;
/// About this many ticks per axis (the step is 1, 2 or 5 times a power of ten).
const TICKS_X: f64 = 6.0;
const TICKS_Y: f64 = 5.0;

/// The colour of a class name.
pub fn colour_of(class: &str) -> &'static str {
    CLASS_COLOURS
        .iter()
        .find(|(c, _)| *c == class)
        .map_or(OTHER_COLOUR, |(_, colour)| colour)
}

/// The SVG document of a Campbell diagram (`super::view` of a result, with the options
/// checked by [`CampbellOptions::check`]).
pub fn campbell_svg(view: &View<'_>, options: &CampbellOptions) -> String {
    let result: &AnalysisResult = &view.result;
    let frame = Frame::new(result, options);
    let mut out = String::with_capacity(16 * 1024);
    frame.open(&mut out, view);
    frame.axes(&mut out);
    let _ = write!(out, "<g clip-path=\"url(#cb-plot)\">");
    instability_bands(&mut out, &frame, result);
    engine_order_lines(&mut out, &frame);
    let mut ends = branch_curves(&mut out, &frame, result, options);
    divergence_lines(&mut out, &frame, result);
    resonance_marks(&mut out, &frame, result);
    out.push_str("</g>");
    // The engine-order lines that leave through the right edge are labelled in the right
    // margin, in the same stack as the branches, so that no two labels overlap; those that
    // leave through the top inside the box below it.
    ends.extend(engine_order_margin_ends(&frame));
    curve_labels(&mut out, &frame, ends);
    engine_order_labels(&mut out, &frame);
    let above = branches_above(&frame, result, options);
    legend(&mut out, &frame, result, above);
    out.push_str("</svg>\n");
    out
}

/// A branch the automatic frequency axis makes room for: one holding one of the
/// `modes` (default [`DEFAULT_VIEW_MODES`]) lowest modes at some spin point, or a rigid root.
pub(super) fn in_default_view(branch: &Branch, options: &CampbellOptions) -> bool {
    let n = options.modes.unwrap_or(DEFAULT_VIEW_MODES);
    branch.mode_index.iter().any(|&k| (1..=n).contains(&k)) || is_rigid_root(branch)
}

/// How many drawn branches rise above the axis' top somewhere (the legend says so, with the
/// option that shows them).
fn branches_above(frame: &Frame, result: &AnalysisResult, options: &CampbellOptions) -> usize {
    result
        .branches
        .iter()
        .filter(|b| branch_selected(b, options))
        .filter(|b| {
            (0..b.frequency_hz.len())
                .filter_map(|p| branch_point(result, b, p))
                .any(|p| p.frequency_hz > frame.f1)
        })
        .count()
}

fn instability_bands(out: &mut String, frame: &Frame, result: &AnalysisResult) {
    for r in &result.critical_speeds.instability_ranges {
        let (from, to) = range_extent(r);
        let (x0, x1) = (frame.x(from), frame.x(to));
        // A range of one sweep point is still seen: 4 px wide about it.
        let (x0, x1) = if x1 - x0 < 4.0 {
            ((x0 + x1) / 2.0 - 2.0, (x0 + x1) / 2.0 + 2.0)
        } else {
            (x0, x1)
        };
        let (colour, what) = match r.kind {
            Stability::Flutter => (FLUTTER_COLOUR, "flutter"),
            _ => (DIVERGENCE_COLOUR, "divergent"),
        };
        let label_of = |id: usize| {
            result
                .branches
                .get(id)
                .map_or(String::new(), |b| b.label.clone())
        };
        let partner = r.partner_branch.map_or(String::new(), |p| {
            format!(" with branch {p} {}", escape(&label_of(p)))
        });
        let between = if r.between_sweep_points {
            " (between sweep points)"
        } else {
            ""
        };
        let _ = write!(
            out,
            "<rect class=\"unstable\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{colour}\" fill-opacity=\"0.12\">\
             <title>{what}: branch {} {}{partner} from {} to {} {}{between}</title></rect>",
            px(x0),
            px(frame.top),
            px(x1 - x0),
            px(frame.plot_h),
            r.branch,
            escape(&label_of(r.branch)),
            num(frame.unit.of(from)),
            num(frame.unit.of(to)),
            frame.unit.symbol(),
        );
    }
}

fn engine_order_lines(out: &mut String, frame: &Frame) {
    for &eo in &frame.engine_orders {
        let Some((x1, y1)) = frame.engine_order_end(eo) else {
            continue;
        };
        let (x0, y0) = (
            frame.x(frame.spin_rad_s(frame.s0)),
            frame.y(f64::from(eo) / (2.0 * PI) * frame.spin_rad_s(frame.s0)),
        );
        let _ = write!(
            out,
            "<line class=\"engine-order\" data-engine-order=\"{eo}\" x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" \
             stroke=\"{ENGINE_ORDER_COLOUR}\" stroke-width=\"1\" stroke-dasharray=\"5 3\"/>",
            px(x0),
            px(y0),
            px(x1),
            px(y1)
        );
    }
}

/// The labels of the engine-order lines that leave through the right edge, for the margin's
/// label stack.
fn engine_order_margin_ends(frame: &Frame) -> Vec<CurveEnd> {
    frame
        .engine_orders
        .iter()
        .filter_map(|&eo| {
            let (x, y) = frame.engine_order_end(eo)?;
            (x >= frame.right() - 0.5).then(|| CurveEnd {
                y,
                colour: ENGINE_ORDER_COLOUR,
                label: format!("EO {eo}"),
                class: "engine-order-label",
            })
        })
        .collect()
}

fn engine_order_labels(out: &mut String, frame: &Frame) {
    // The lines that leave through the top: inside the box, just below and left of where each
    // leaves it; labels close together get stacked downwards.
    let mut labels: Vec<(u32, f64, f64)> = frame
        .engine_orders
        .iter()
        .filter_map(|&eo| {
            let (x, y) = frame.engine_order_end(eo)?;
            if x >= frame.right() - 0.5 {
                return None;
            }
            Some((
                eo,
                (x - 3.0).min(frame.right() - 2.0),
                (y + FONT_PX + 1.0).min(frame.bottom() - 3.0),
            ))
        })
        .collect();
    labels.sort_by(|a, b| b.1.total_cmp(&a.1));
    let mut previous: Option<(f64, f64)> = None;
    for (eo, x, y) in &mut labels {
        if let Some((px_, py)) = previous {
            if (*x - px_).abs() < 40.0 && *y < py + LABEL_SPACING_PX {
                *y = py + LABEL_SPACING_PX;
            }
        }
        previous = Some((*x, *y));
        let _ = write!(
            out,
            "<text class=\"engine-order-label\" x=\"{}\" y=\"{}\" text-anchor=\"end\" fill=\"{ENGINE_ORDER_COLOUR}\">EO {eo}</text>",
            px(*x),
            px(*y),
        );
    }
}

/// A curve's last drawn point: (pixel y, colour, label, the label's class).
struct CurveEnd {
    y: f64,
    colour: &'static str,
    label: String,
    class: &'static str,
}

/// One path per selected branch, broken at gaps; the ends for the labels.
fn branch_curves(
    out: &mut String,
    frame: &Frame,
    result: &AnalysisResult,
    options: &CampbellOptions,
) -> Vec<CurveEnd> {
    let mut ends = Vec::new();
    for b in result
        .branches
        .iter()
        .filter(|b| branch_selected(b, options))
    {
        let class = class_of(&b.label);
        let colour = colour_of(class);
        let mut d = String::new();
        let mut pen_down = false;
        let mut last_inside: Option<BranchPoint> = None;
        for p in 0..result.spin_points.len() {
            match branch_point(result, b, p) {
                Some(pt) => {
                    let _ = write!(
                        d,
                        "{}{} {}",
                        if pen_down { " L" } else { " M" },
                        px(frame.x(pt.spin_rad_s)),
                        px(frame.y(pt.frequency_hz))
                    );
                    pen_down = true;
                    if (frame.f0..=frame.f1).contains(&pt.frequency_hz) {
                        last_inside = Some(pt);
                    }
                }
                None => pen_down = false,
            }
        }
        if d.is_empty() {
            continue;
        }
        let _ = write!(
            out,
            "<path class=\"branch\" data-branch=\"{}\" data-class=\"{}\" d=\"{}\" fill=\"none\" stroke=\"{colour}\" \
             stroke-width=\"1.8\" stroke-linejoin=\"round\" stroke-linecap=\"round\"><title>branch {}: {}</title></path>",
            b.id,
            escape(class),
            d.trim_start(),
            b.id,
            escape(&b.label)
        );
        if let Some(pt) = last_inside {
            ends.push(CurveEnd {
                y: frame.y(pt.frequency_hz),
                colour,
                label: b.label.clone(),
                class: "branch-label",
            });
        }
    }
    ends
}

/// Each curve's label right of the box at the height of its last point, pushed apart so
/// that no two overlap (and kept inside the picture).
fn curve_labels(out: &mut String, frame: &Frame, mut ends: Vec<CurveEnd>) {
    ends.sort_by(|a, b| a.y.total_cmp(&b.y));
    let mut placed: Vec<f64> = Vec::with_capacity(ends.len());
    for e in &ends {
        let floor = placed
            .last()
            .map_or(f64::NEG_INFINITY, |y| y + LABEL_SPACING_PX);
        placed.push(e.y.max(floor));
    }
    // Push back up from the bottom if the stack ran out of the picture.
    let limit = frame.height - 4.0;
    for i in (0..placed.len()).rev() {
        let ceiling = placed.get(i + 1).map_or(limit, |y| y - LABEL_SPACING_PX);
        placed[i] = placed[i].min(ceiling);
    }
    for (e, y) in ends.iter().zip(placed) {
        let _ = write!(
            out,
            "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{}\" stroke-width=\"1\"/>\
             <text class=\"{}\" x=\"{}\" y=\"{}\" fill=\"{}\">{}</text>",
            px(frame.right()),
            px(e.y),
            px(frame.right() + 5.0),
            px(y),
            e.colour,
            e.class,
            px(frame.right() + 7.0),
            px(y + FONT_PX * 0.35),
            e.colour,
            escape(&e.label)
        );
    }
}

fn divergence_lines(out: &mut String, frame: &Frame, result: &AnalysisResult) {
    for d in &result.critical_speeds.divergence {
        let x = frame.x(d.spin_rad_s);
        let v = num(frame.unit.of(d.spin_rad_s));
        let _ = write!(
            out,
            "<g class=\"divergence\"><line x1=\"{x}\" y1=\"{t}\" x2=\"{x}\" y2=\"{b}\" stroke=\"{DIVERGENCE_COLOUR}\" \
             stroke-width=\"1.5\" stroke-dasharray=\"7 4\"/>\
             <text x=\"{tx}\" y=\"{ty}\" fill=\"{DIVERGENCE_COLOUR}\" transform=\"rotate(-90 {tx} {ty})\" text-anchor=\"end\">divergence {v}</text>\
             <title>divergence speed {v} {u}: {l}</title></g>",
            x = px(x),
            t = px(frame.top),
            b = px(frame.bottom()),
            tx = px(x - 3.0),
            ty = px(frame.top + 4.0),
            u = frame.unit.symbol(),
            l = escape(&d.label),
        );
    }
}

fn resonance_marks(out: &mut String, frame: &Frame, result: &AnalysisResult) {
    for r in &result.critical_speeds.resonances {
        if !(r.spin_rad_s.is_finite() && r.frequency_hz.is_finite()) {
            continue;
        }
        let _ = write!(
            out,
            "<circle class=\"resonance\" cx=\"{}\" cy=\"{}\" r=\"3.5\" fill=\"#ffffff\" stroke=\"#000000\" stroke-width=\"1.2\">\
             <title>resonance: EO {} crosses branch {} {} at {} {}, {} Hz</title></circle>",
            px(frame.x(r.spin_rad_s)),
            px(frame.y(r.frequency_hz)),
            r.engine_order,
            r.branch,
            escape(&r.label),
            num(frame.unit.of(r.spin_rad_s)),
            frame.unit.symbol(),
            num(r.frequency_hz),
        );
    }
}

/// A key to the marks present, top left inside the box.
fn legend(out: &mut String, frame: &Frame, result: &AnalysisResult, above: usize) {
    let cs = &result.critical_speeds;
    let mut items: Vec<(&str, String)> = Vec::new();
    if !cs.resonances.is_empty() {
        items.push(("resonance", "<circle cx=\"5\" cy=\"-3.5\" r=\"3.5\" fill=\"#ffffff\" stroke=\"#000000\" stroke-width=\"1.2\"/>".into()));
    }
    if !cs.divergence.is_empty() {
        items.push(("divergence speed", format!("<line x1=\"5\" y1=\"-9\" x2=\"5\" y2=\"2\" stroke=\"{DIVERGENCE_COLOUR}\" stroke-width=\"1.5\" stroke-dasharray=\"7 4\"/>")));
    }
    if !cs.instability_ranges.is_empty() {
        items.push(("unstable", format!("<rect x=\"0\" y=\"-9\" width=\"10\" height=\"10\" fill=\"{DIVERGENCE_COLOUR}\" fill-opacity=\"0.25\"/>")));
    }
    if !frame.engine_orders.is_empty() {
        items.push(("engine order", format!("<line x1=\"0\" y1=\"-3.5\" x2=\"10\" y2=\"-3.5\" stroke=\"{ENGINE_ORDER_COLOUR}\" stroke-dasharray=\"3 2\"/>")));
    }
    let above_text;
    if above > 0 {
        above_text = format!(
            "{above} branch{} above {} Hz (f_max_hz)",
            if above == 1 { "" } else { "es" },
            num(frame.f1)
        );
        items.push((above_text.as_str(), String::new()));
    }
    out.push_str("<g class=\"legend\">");
    for (i, (text, symbol)) in items.iter().enumerate() {
        let _ = write!(
            out,
            "<g transform=\"translate({} {})\">{symbol}<text x=\"14\" y=\"0\">{text}</text></g>",
            px(frame.left + 6.0),
            px(frame.top + 14.0 + i as f64 * LABEL_SPACING_PX),
        );
    }
    out.push_str("</g>");
}

#[cfg(test)]
mod tests;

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
    branch_point, branch_selected, class_of, range_extent, BranchPoint, CampbellOptions, SpinUnit,
    View,
};
use crate::analysis::result::{AnalysisResult, Stability};
use std::f64::consts::PI;
use std::fmt::Write as _;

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
    let ends = branch_curves(&mut out, &frame, result, options);
    divergence_lines(&mut out, &frame, result);
    resonance_marks(&mut out, &frame, result);
    out.push_str("</g>");
    curve_labels(&mut out, &frame, ends);
    engine_order_labels(&mut out, &frame);
    legend(&mut out, &frame, result);
    out.push_str("</svg>\n");
    out
}

/// The plot box and the maps from data to pixels.
struct Frame {
    width: f64,
    height: f64,
    left: f64,
    top: f64,
    plot_w: f64,
    plot_h: f64,
    unit: SpinUnit,
    /// Abscissa range in `unit`.
    s0: f64,
    s1: f64,
    f0: f64,
    f1: f64,
    engine_orders: Vec<u32>,
    /// `rotating` or `inertial` (the frequency axis' title).
    frame_name: &'static str,
}

impl Frame {
    fn new(result: &AnalysisResult, options: &CampbellOptions) -> Frame {
        let unit = options.spin_unit;
        let longest = result
            .branches
            .iter()
            .filter(|b| branch_selected(b, options))
            .map(|b| b.label.chars().count())
            .max()
            .unwrap_or(0);
        // Never below the fixed margin, so the cap is at least that (a 240 px picture's 35 %
        // is 84 px: `clamp` with its ends crossed panics, which schemathesis found).
        let cap = (MAX_MARGIN_RIGHT_FRACTION * options.width_px).max(MARGIN_RIGHT_PX);
        let margin_right = (LABEL_PX_PER_CHAR * longest as f64 + 12.0).clamp(MARGIN_RIGHT_PX, cap);
        let spins = result.spin_points.iter().map(|p| p.spin_rad_s);
        let (lo, hi) = min_max(spins).unwrap_or((0.0, 1.0));
        let (s0, s1) = widen(unit.of(lo), unit.of(hi));
        let f0 = options.frequency_min_hz.unwrap_or(0.0);
        let top_f = result
            .branches
            .iter()
            .filter(|b| branch_selected(b, options))
            .flat_map(|b| (0..b.frequency_hz.len()).filter_map(|p| branch_point(result, b, p)))
            .map(|p| p.frequency_hz)
            .fold(f64::NEG_INFINITY, f64::max);
        let f1 = match options.frequency_max_hz {
            Some(f) => f,
            None if top_f.is_finite() && top_f > f0 => nice_ceiling(f0 + (top_f - f0) * HEADROOM),
            None => f0 + 1.0,
        };
        let (f0, f1) = widen(f0, f1);
        Frame {
            width: options.width_px,
            height: options.height_px,
            left: MARGIN_LEFT_PX,
            top: MARGIN_TOP_PX,
            plot_w: (options.width_px - MARGIN_LEFT_PX - margin_right).max(1.0),
            plot_h: (options.height_px - MARGIN_TOP_PX - MARGIN_BOTTOM_PX).max(1.0),
            unit,
            s0,
            s1,
            f0,
            f1,
            engine_orders: options.engine_orders.clone(),
            frame_name: options.frame.name(),
        }
    }

    /// Pixel abscissa of a spin rate [rad/s].
    fn x(&self, spin_rad_s: f64) -> f64 {
        self.x_unit(self.unit.of(spin_rad_s))
    }

    fn x_unit(&self, s: f64) -> f64 {
        self.left + (s - self.s0) / (self.s1 - self.s0) * self.plot_w
    }

    fn y(&self, f_hz: f64) -> f64 {
        self.top + self.plot_h - (f_hz - self.f0) / (self.f1 - self.f0) * self.plot_h
    }

    fn right(&self) -> f64 {
        self.left + self.plot_w
    }

    fn bottom(&self) -> f64 {
        self.top + self.plot_h
    }

    fn open(&self, out: &mut String, view: &View<'_>) {
        let _ = write!(
            out,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" \
             viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\" font-size=\"{FONT_PX}\" \
             role=\"img\" aria-labelledby=\"cb-title\" class=\"campbell\" \
             data-model=\"{model}\" data-frame=\"{frame}\" \
             data-plot-left=\"{l}\" data-plot-top=\"{t}\" data-plot-width=\"{pw}\" \
             data-plot-height=\"{ph}\" data-spin-min=\"{s0}\" data-spin-max=\"{s1}\" \
             data-spin-unit=\"{u}\" data-frequency-min-hz=\"{f0}\" data-frequency-max-hz=\"{f1}\">",
            w = px(self.width),
            h = px(self.height),
            l = px(self.left),
            t = px(self.top),
            pw = px(self.plot_w),
            ph = px(self.plot_h),
            s0 = self.s0,
            s1 = self.s1,
            u = self.unit.symbol(),
            f0 = self.f0,
            f1 = self.f1,
            model = view.model.name(),
            frame = view.frame.name(),
        );
        let _ = write!(
            out,
            "<title id=\"cb-title\">Campbell diagram, {cap}{verdict}: frequency in the {fr} frame against spin rate</title>\
             <defs><clipPath id=\"cb-plot\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/></clipPath></defs>\
             <rect x=\"0\" y=\"0\" width=\"{}\" height=\"{}\" fill=\"#ffffff\"/>",
            px(self.left),
            px(self.top),
            px(self.plot_w),
            px(self.plot_h),
            px(self.width),
            px(self.height),
            cap = escape(&view.caption),
            verdict = view
                .verdict
                .as_ref()
                .map_or(String::new(), |v| format!("; {}", escape(v))),
            fr = view.frame.name(),
        );
        let _ = write!(
            out,
            "<text class=\"caption\" x=\"{}\" y=\"{}\" fill=\"#222222\">{}</text>",
            px(self.left),
            px(FONT_PX + 2.0),
            escape(&view.caption)
        );
        if let Some(v) = &view.verdict {
            let colour = if v.starts_with("stable") {
                "#2ca02c"
            } else {
                DIVERGENCE_COLOUR
            };
            let _ = write!(
                out,
                "<text class=\"verdict\" x=\"{}\" y=\"{}\" fill=\"{colour}\" font-weight=\"bold\">{}</text>",
                px(self.left),
                px(2.0 * FONT_PX + 5.0),
                escape(v)
            );
        }
    }

    /// Grid, ticks with their values, the box and the axis titles with units.
    fn axes(&self, out: &mut String) {
        out.push_str("<g class=\"axes\">");
        for s in ticks(self.s0, self.s1, TICKS_X) {
            let x = self.x_unit(s);
            let _ = write!(
                out,
                "<line x1=\"{x}\" y1=\"{t}\" x2=\"{x}\" y2=\"{b}\" stroke=\"{GRID_COLOUR}\" stroke-width=\"1\"/>\
                 <text x=\"{x}\" y=\"{ty}\" text-anchor=\"middle\">{v}</text>",
                x = px(x),
                t = px(self.top),
                b = px(self.bottom()),
                ty = px(self.bottom() + FONT_PX + 3.0),
                v = tick_label(s),
            );
        }
        for f in ticks(self.f0, self.f1, TICKS_Y) {
            let y = self.y(f);
            let _ = write!(
                out,
                "<line x1=\"{l}\" y1=\"{y}\" x2=\"{r}\" y2=\"{y}\" stroke=\"{GRID_COLOUR}\" stroke-width=\"1\"/>\
                 <text x=\"{tx}\" y=\"{ty}\" text-anchor=\"end\">{v}</text>",
                l = px(self.left),
                r = px(self.right()),
                y = px(y),
                tx = px(self.left - 4.0),
                ty = px(y + FONT_PX * 0.35),
                v = tick_label(f),
            );
        }
        let _ = write!(
            out,
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#333333\" stroke-width=\"1\"/>",
            px(self.left),
            px(self.top),
            px(self.plot_w),
            px(self.plot_h)
        );
        let _ = write!(
            out,
            "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">spin rate \u{3a9} [{}]</text>",
            px(self.left + self.plot_w / 2.0),
            px(self.height - 6.0),
            self.unit.symbol()
        );
        let (cx, cy) = (14.0, self.top + self.plot_h / 2.0);
        let _ = write!(
            out,
            "<text x=\"{x}\" y=\"{y}\" text-anchor=\"middle\" transform=\"rotate(-90 {x} {y})\">frequency, {f} frame [Hz]</text>",
            x = px(cx),
            y = px(cy),
            f = self.frame_name
        );
        out.push_str("</g>");
    }

    /// Where the engine-order line `f = EO Omega / 2 pi` leaves the plot box (its label's
    /// place), or `None` when it does not cross the box.
    fn engine_order_end(&self, eo: u32) -> Option<(f64, f64)> {
        let slope = f64::from(eo) / (2.0 * PI); // Hz per rad/s
        let spin_max = self.spin_rad_s(self.s1);
        let f_end = slope * spin_max;
        if eo == 0 || f_end < self.f0 {
            return None;
        }
        Some(if f_end <= self.f1 {
            (self.x(spin_max), self.y(f_end))
        } else {
            (self.x(self.f1 / slope), self.y(self.f1))
        })
    }

    /// A spin rate in the axis unit back in rad/s.
    fn spin_rad_s(&self, s: f64) -> f64 {
        s / self.unit.of(1.0)
    }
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

fn engine_order_labels(out: &mut String, frame: &Frame) {
    // Inside the box, just below and left of where each line leaves it; lines that leave
    // close together (low orders at the right edge) get their labels stacked upwards.
    let mut labels: Vec<(u32, f64, f64)> = frame
        .engine_orders
        .iter()
        .filter_map(|&eo| {
            let (x, y) = frame.engine_order_end(eo)?;
            Some((
                eo,
                (x - 3.0).min(frame.right() - 2.0),
                (y + FONT_PX + 1.0).min(frame.bottom() - 3.0),
            ))
        })
        .collect();
    labels.sort_by(|a, b| b.2.total_cmp(&a.2));
    let mut previous: Option<(f64, f64)> = None;
    for (eo, x, y) in &mut labels {
        if let Some((px_, py)) = previous {
            if (*x - px_).abs() < 40.0 && *y > py - LABEL_SPACING_PX {
                *y = py - LABEL_SPACING_PX;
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

/// A curve's last drawn point: (pixel y, colour, label).
struct CurveEnd {
    y: f64,
    colour: &'static str,
    label: String,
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
             <text class=\"branch-label\" x=\"{}\" y=\"{}\" fill=\"{}\">{}</text>",
            px(frame.right()),
            px(e.y),
            px(frame.right() + 5.0),
            px(y),
            e.colour,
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
             stroke-width=\"1.5\" stroke-dasharray=\"2 2\"/>\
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
fn legend(out: &mut String, frame: &Frame, result: &AnalysisResult) {
    let cs = &result.critical_speeds;
    let mut items: Vec<(&str, String)> = Vec::new();
    if !cs.resonances.is_empty() {
        items.push(("resonance", "<circle cx=\"5\" cy=\"-3.5\" r=\"3.5\" fill=\"#ffffff\" stroke=\"#000000\" stroke-width=\"1.2\"/>".into()));
    }
    if !cs.divergence.is_empty() {
        items.push(("divergence speed", format!("<line x1=\"5\" y1=\"-9\" x2=\"5\" y2=\"2\" stroke=\"{DIVERGENCE_COLOUR}\" stroke-width=\"1.5\" stroke-dasharray=\"2 2\"/>")));
    }
    if !cs.instability_ranges.is_empty() {
        items.push(("unstable", format!("<rect x=\"0\" y=\"-9\" width=\"10\" height=\"10\" fill=\"{DIVERGENCE_COLOUR}\" fill-opacity=\"0.25\"/>")));
    }
    if !frame.engine_orders.is_empty() {
        items.push(("engine order", format!("<line x1=\"0\" y1=\"-3.5\" x2=\"10\" y2=\"-3.5\" stroke=\"{ENGINE_ORDER_COLOUR}\" stroke-dasharray=\"3 2\"/>")));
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

fn min_max(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// A range of positive length (a single value gets +-1, or +-10 %).
fn widen(lo: f64, hi: f64) -> (f64, f64) {
    if hi > lo {
        (lo, hi)
    } else {
        let d = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
        (lo - d, lo + d)
    }
}

/// The step 1, 2 or 5 times a power of ten giving about `target` ticks over `span`.
fn tick_step(span: f64, target: f64) -> f64 {
    let raw = span / target;
    let mag = 10f64.powf(raw.log10().floor());
    let m = raw / mag;
    mag * if m < 1.5 {
        1.0
    } else if m < 3.0 {
        2.0
    } else if m < 7.0 {
        5.0
    } else {
        10.0
    }
}

/// The tick values in `[lo, hi]`.
fn ticks(lo: f64, hi: f64, target: f64) -> Vec<f64> {
    let step = tick_step(hi - lo, target);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last).map(|i| i as f64 * step).collect()
}

/// `v` rounded up to a tick step of its own size.
fn nice_ceiling(v: f64) -> f64 {
    let step = tick_step(v, TICKS_Y);
    (v / step).ceil() * step
}

fn tick_label(v: f64) -> String {
    let s = format!("{:.6}", v);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// A pixel coordinate: two decimals.
fn px(v: f64) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// A value in a tooltip: four significant digits.
fn num(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (3 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.digits$}")
}

/// Text and attribute escaping.
pub(crate) fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c if c.is_control() => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::{fixture, RPM_PER_RAD_S};
    use super::*;
    use quick_xml::events::Event;
    use quick_xml::{Reader, XmlVersion};

    type Element = (String, Vec<(String, String)>, String);

    /// Every element with its attributes and the text inside it (a well-formed document or a
    /// panic naming the position).
    fn elements(svg: &str) -> Vec<Element> {
        let mut reader = Reader::from_str(svg);
        let mut out: Vec<Element> = Vec::new();
        let mut open: Vec<usize> = Vec::new();
        let mut depth_ok = true;
        loop {
            let event = reader.read_event();
            let (e, empty) = match event {
                Ok(Event::Start(e)) => (e, false),
                Ok(Event::Empty(e)) => (e, true),
                Ok(Event::End(_)) => {
                    depth_ok &= open.pop().is_some();
                    continue;
                }
                Ok(Event::Text(t)) => {
                    if let Some(&i) = open.last() {
                        out[i].2.push_str(&t.xml10_content());
                    }
                    continue;
                }
                Ok(Event::Eof) => break,
                Ok(_) => continue,
                Err(e) => panic!("not XML at {}: {e}", reader.buffer_position()),
            };
            let name = e.name().0.to_string();
            let attrs = e
                .attributes()
                .map(|a| {
                    let a = a.expect("attribute");
                    (
                        a.key.0.to_string(),
                        a.normalized_value(XmlVersion::Implicit1_0)
                            .expect("value")
                            .into_owned(),
                    )
                })
                .collect();
            out.push((name, attrs, String::new()));
            if !empty {
                open.push(out.len() - 1);
            }
        }
        assert!(depth_ok && open.is_empty(), "unbalanced elements");
        out
    }

    fn attr<'a>(e: &'a Element, name: &str) -> Option<&'a str> {
        e.1.iter().find(|(k, _)| k == name).map(|(_, v)| v.as_str())
    }

    fn with_class<'a>(els: &'a [Element], class: &str) -> Vec<&'a Element> {
        els.iter()
            .filter(|e| attr(e, "class") == Some(class))
            .collect()
    }

    #[test]
    fn the_diagram_has_every_curve_mark_and_label() {
        let r = fixture::result();
        let opts = CampbellOptions::default();
        let svg = campbell_svg(&super::super::view(&r, &opts).expect("a view"), &opts);
        let els = elements(&svg);
        assert_eq!(els[0].0, "svg");
        // One path per branch, coloured by its class, with its label at its end.
        let paths = with_class(&els, "branch");
        assert_eq!(paths.len(), r.branches.len(), "{svg}");
        for (p, b) in paths.iter().zip(&r.branches) {
            assert_eq!(attr(p, "stroke"), Some(colour_of(class_of(&b.label))));
            assert_eq!(attr(p, "data-branch"), Some(b.id.to_string().as_str()));
        }
        let labels: Vec<&str> = with_class(&els, "branch-label")
            .iter()
            .map(|e| e.2.as_str())
            .collect();
        for b in &r.branches {
            assert!(
                labels.contains(&b.label.as_str()),
                "{labels:?} lacks {}",
                b.label
            );
        }
        // The gap at point 2 of branch 2 breaks its path in two; branch 1 stops at point 3.
        let d2 = attr(paths[2], "d").expect("d");
        assert_eq!(d2.matches('M').count(), 2, "{d2}");
        assert_eq!(attr(paths[1], "d").expect("d").matches('L').count(), 3);
        // Sub-pixel coordinates: some have decimals, none more than two.
        let coords: Vec<&str> = d2
            .split([' ', 'M', 'L'])
            .filter(|s| !s.is_empty())
            .collect();
        assert!(coords.iter().any(|c| c.contains('.')), "{d2}");
        assert!(coords
            .iter()
            .all(|c| c.split('.').nth(1).map_or(0, str::len) <= 2));
        // Engine-order lines and their labels.
        let eo: Vec<&str> = with_class(&els, "engine-order-label")
            .iter()
            .map(|e| e.2.as_str())
            .collect();
        let mut eo = eo;
        eo.sort_unstable();
        assert_eq!(eo, ["EO 1", "EO 2", "EO 3"]);
        assert_eq!(with_class(&els, "engine-order").len(), 3);
        // The critical-speed marks.
        let cs = &r.critical_speeds;
        assert_eq!(with_class(&els, "divergence").len(), cs.divergence.len());
        assert_eq!(with_class(&els, "resonance").len(), cs.resonances.len());
        assert_eq!(
            with_class(&els, "unstable").len(),
            cs.instability_ranges.len()
        );
        assert!(!cs.divergence.is_empty() && !cs.resonances.is_empty());
        // Axis titles with units.
        assert!(els.iter().any(|e| e.2 == "spin rate \u{3a9} [rad/s]"));
        assert!(els.iter().any(|e| e.2 == "frequency, rotating frame [Hz]"));
    }

    #[test]
    fn marks_sit_where_the_data_says() {
        let r = fixture::result();
        let opts = CampbellOptions::default();
        let frame = Frame::new(&r, &opts);
        let svg = campbell_svg(&super::super::view(&r, &opts).expect("a view"), &opts);
        let els = elements(&svg);
        let res = &r.critical_speeds.resonances[0];
        let c = with_class(&els, "resonance")[0];
        let cx: f64 = attr(c, "cx").expect("cx").parse().expect("number");
        let cy: f64 = attr(c, "cy").expect("cy").parse().expect("number");
        // Within the 0.005 px of the two-decimal rounding.
        assert!((cx - frame.x(res.spin_rad_s)).abs() <= 0.005);
        assert!((cy - frame.y(res.frequency_hz)).abs() <= 0.005);
        // The mapping the root element publishes is the one drawn with.
        let root = &els[0];
        let left: f64 = attr(root, "data-plot-left")
            .expect("left")
            .parse()
            .expect("n");
        let width: f64 = attr(root, "data-plot-width")
            .expect("w")
            .parse()
            .expect("n");
        let s0: f64 = attr(root, "data-spin-min").expect("s0").parse().expect("n");
        let s1: f64 = attr(root, "data-spin-max").expect("s1").parse().expect("n");
        let back = s0 + (cx - left) / width * (s1 - s0);
        assert!((back - res.spin_rad_s).abs() < 1e-3 * (s1 - s0), "{back}");
        // The flutter band spans its bisected onset and end, not its sweep points, and names
        // its partner; the divergent range (no onset or end) spans its sweep points.
        let bands = with_class(&els, "unstable");
        for (band, range) in bands.iter().zip(&r.critical_speeds.instability_ranges) {
            let x: f64 = attr(band, "x").expect("x").parse().expect("n");
            let w: f64 = attr(band, "width").expect("w").parse().expect("n");
            let (from, to) = match range.kind {
                Stability::Flutter => (
                    range.onset_rad_s.expect("the fixture's onset"),
                    range.end_rad_s.expect("the fixture's end"),
                ),
                _ => (range.from_rad_s, range.to_rad_s),
            };
            assert!((x - frame.x(from)).abs() <= 0.005, "{x} vs {from}");
            assert!((x + w - frame.x(to)).abs() <= 0.01, "{w} vs {to}");
        }
        assert!(svg.contains("flutter: branch 1 "), "{svg}");
        assert!(svg.contains(" with branch 2 "), "{svg}");
    }

    /// Long labels widen the right margin up to 35 % of the width, never below the fixed
    /// margin: at the smallest width (240 px, where 35 % is less than it) the picture is drawn.
    #[test]
    fn long_labels_at_the_smallest_width() {
        let mut r = fixture::result();
        r.branches[0].label = "bending-z 1 · family 1 · hub 12 % and more".into();
        for width in [MIN_SIZE_PX_TEST, 720.0] {
            let opts = CampbellOptions {
                width_px: width,
                height_px: 240.0,
                ..CampbellOptions::default()
            };
            opts.check(&r).expect("valid options");
            let svg = campbell_svg(&super::super::view(&r, &opts).expect("a view"), &opts);
            assert!(svg.contains("bending-z 1 · family 1"), "{width}");
        }
    }

    const MIN_SIZE_PX_TEST: f64 = super::super::MIN_SIZE_PX;

    #[test]
    fn rpm_modes_and_range_options() {
        let r = fixture::result();
        let opts = CampbellOptions {
            spin_unit: SpinUnit::Rpm,
            modes: Some(1),
            frequency_min_hz: Some(0.5),
            frequency_max_hz: Some(50.0),
            width_px: 480.0,
            height_px: 320.0,
            ..CampbellOptions::default()
        };
        opts.check(&r).expect("valid options");
        let svg = campbell_svg(&super::super::view(&r, &opts).expect("a view"), &opts);
        let els = elements(&svg);
        assert_eq!(attr(&els[0], "width"), Some("480"));
        assert_eq!(attr(&els[0], "data-spin-unit"), Some("rpm"));
        let top: f64 = attr(&els[0], "data-spin-max")
            .expect("max")
            .parse()
            .expect("n");
        assert!((top - 10.0 * RPM_PER_RAD_S).abs() < 1e-9, "{top}");
        assert!(els.iter().any(|e| e.2 == "spin rate \u{3a9} [rpm]"));
        // Only the branch holding mode 1.
        assert_eq!(with_class(&els, "branch").len(), 1);
        assert_eq!(attr(&els[0], "data-frequency-min-hz"), Some("0.5"));
    }

    #[test]
    fn bad_options_name_their_field() {
        let r = fixture::result();
        let bad = |o: CampbellOptions| o.check(&r).expect_err("invalid").field;
        let d = CampbellOptions::default;
        assert_eq!(
            bad(CampbellOptions {
                modes: Some(0),
                ..d()
            }),
            "modes"
        );
        assert_eq!(
            bad(CampbellOptions {
                modes: Some(4),
                ..d()
            }),
            "modes"
        );
        assert_eq!(
            bad(CampbellOptions {
                width_px: 10.0,
                ..d()
            }),
            "width"
        );
        assert_eq!(
            bad(CampbellOptions {
                frequency_min_hz: Some(5.0),
                frequency_max_hz: Some(1.0),
                ..d()
            }),
            "f_max_hz"
        );
        assert_eq!(
            bad(CampbellOptions {
                frequency_min_hz: Some(f64::NAN),
                ..d()
            }),
            "f_min_hz"
        );
    }

    #[test]
    fn labels_are_escaped_and_ticks_are_round() {
        assert_eq!(escape("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
        assert_eq!(ticks(0.0, 20.0, 6.0), [0.0, 5.0, 10.0, 15.0, 20.0]);
        assert_eq!(tick_label(0.30000000000000004), "0.3");
        assert_eq!(nice_ceiling(13.2), 14.0);
        assert_eq!(px(12.0), "12");
        assert_eq!(px(12.3456), "12.35");
    }
}

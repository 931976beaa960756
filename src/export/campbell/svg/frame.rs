//! The plot box of a Campbell picture, the maps from data to pixels, its axes and caption,
//! and the number formats of its ticks, coordinates and tooltips.

use super::{
    branch_point, branch_selected, in_default_view, View, DIVERGENCE_COLOUR, FONT_PX, GRID_COLOUR,
    HEADROOM, LABEL_PX_PER_CHAR, MARGIN_BOTTOM_PX, MARGIN_LEFT_PX, MARGIN_RIGHT_PX, MARGIN_TOP_PX,
    MAX_MARGIN_RIGHT_FRACTION, TICKS_X, TICKS_Y,
};
use crate::analysis::result::AnalysisResult;
use crate::export::campbell::{CampbellOptions, SpinUnit};
use std::f64::consts::PI;
use std::fmt::Write as _;

/// The plot box and the maps from data to pixels.
pub(super) struct Frame {
    pub(super) width: f64,
    pub(super) height: f64,
    pub(super) left: f64,
    pub(super) top: f64,
    pub(super) plot_w: f64,
    pub(super) plot_h: f64,
    pub(super) unit: SpinUnit,
    /// Abscissa range in `unit`.
    pub(super) s0: f64,
    pub(super) s1: f64,
    pub(super) f0: f64,
    pub(super) f1: f64,
    pub(super) engine_orders: Vec<u32>,
    /// `rotating` or `inertial` (the frequency axis' title).
    pub(super) frame_name: &'static str,
}

impl Frame {
    pub(super) fn new(result: &AnalysisResult, options: &CampbellOptions) -> Frame {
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
        let (lo, hi) = match (options.spin_min_rad_s, options.spin_max_rad_s) {
            (Some(a), Some(b)) => (a, b),
            (Some(a), None) => (a, hi.max(a + 1.0)),
            (None, Some(b)) => (lo.min(b - 1.0).max(0.0), b),
            (None, None) => (lo, hi),
        };
        let (s0, s1) = widen(unit.of(lo), unit.of(hi));
        let f0 = options.frequency_min_hz.unwrap_or(0.0);
        let top_f = result
            .branches
            .iter()
            .filter(|b| branch_selected(b, options) && in_default_view(b, options))
            .flat_map(|b| (0..b.frequency_hz.len()).filter_map(|p| branch_point(result, b, p)))
            .map(|p| p.frequency_hz)
            .chain(
                result
                    .critical_speeds
                    .resonances
                    .iter()
                    .map(|r| r.frequency_hz)
                    .filter(|f| f.is_finite()),
            )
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
    pub(super) fn x(&self, spin_rad_s: f64) -> f64 {
        self.x_unit(self.unit.of(spin_rad_s))
    }

    pub(super) fn x_unit(&self, s: f64) -> f64 {
        self.left + (s - self.s0) / (self.s1 - self.s0) * self.plot_w
    }

    pub(super) fn y(&self, f_hz: f64) -> f64 {
        self.top + self.plot_h - (f_hz - self.f0) / (self.f1 - self.f0) * self.plot_h
    }

    pub(super) fn right(&self) -> f64 {
        self.left + self.plot_w
    }

    pub(super) fn bottom(&self) -> f64 {
        self.top + self.plot_h
    }

    pub(super) fn open(&self, out: &mut String, view: &View<'_>) {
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
    pub(super) fn axes(&self, out: &mut String) {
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
    pub(super) fn engine_order_end(&self, eo: u32) -> Option<(f64, f64)> {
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
    pub(super) fn spin_rad_s(&self, s: f64) -> f64 {
        s / self.unit.of(1.0)
    }
}

pub(super) fn min_max(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// A range of positive length (a single value gets +-1, or +-10 %).
pub(super) fn widen(lo: f64, hi: f64) -> (f64, f64) {
    if hi > lo {
        (lo, hi)
    } else {
        let d = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
        (lo - d, lo + d)
    }
}

/// The step 1, 2 or 5 times a power of ten giving about `target` ticks over `span`.
pub(super) fn tick_step(span: f64, target: f64) -> f64 {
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
pub(super) fn ticks(lo: f64, hi: f64, target: f64) -> Vec<f64> {
    let step = tick_step(hi - lo, target);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last).map(|i| i as f64 * step).collect()
}

/// `v` rounded up to a tick step of its own size.
pub(super) fn nice_ceiling(v: f64) -> f64 {
    let step = tick_step(v, TICKS_Y);
    (v / step).ceil() * step
}

pub(super) fn tick_label(v: f64) -> String {
    let s = format!("{:.6}", v);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// A pixel coordinate: two decimals.
pub(super) fn px(v: f64) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// A value in a tooltip: four significant digits.
pub(super) fn num(v: f64) -> String {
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

//! The Markdown of `docs/paper-reproduction.md`, section by section.

use super::paper::{
    PaperStudy, CHECK_MODES, COST_HEADING, PAPER_DROP_PERCENT, PAPER_RISE_PERCENT, PAPER_STATIC_HZ,
    POINTS, TIP_BOXES,
};
use crate::analysis::result::Resonance;
use crate::analysis::AnalysisResult;
use std::fmt::Write;

pub(super) fn freqs(r: &AnalysisResult, point: usize) -> Vec<f64> {
    r.spin_points[point]
        .modes
        .iter()
        .map(|m| m.frequency_hz)
        .collect()
}

/// The first `n` frequencies of a spin point, `a / b / c` [Hz].
fn freq_cell(r: &AnalysisResult, point: usize, n: usize) -> String {
    freqs(r, point)[..n]
        .iter()
        .map(|f| format!("{f:.3}"))
        .collect::<Vec<_>>()
        .join(" / ")
}

/// The class label without its shares: `torsion 1`.
pub(super) fn short(label: &str) -> &str {
    label.split(" (").next().unwrap_or("")
}

/// The divergence speeds with their class, `digits` decimals [rad/s].
fn divergence_cell(r: &AnalysisResult, digits: usize) -> String {
    let div: Vec<String> = r
        .critical_speeds
        .divergence
        .iter()
        .map(|d| format!("{:.digits$} ({})", d.spin_rad_s, short(&d.label)))
        .collect();
    if div.is_empty() {
        "none below 20".into()
    } else {
        div.join(", ")
    }
}

fn crossings(r: &AnalysisResult, eo: u32) -> Vec<&Resonance> {
    r.critical_speeds
        .resonances
        .iter()
        .filter(|x| x.engine_order == eo)
        .collect()
}

fn crossing_cell(r: &AnalysisResult, eo: u32) -> String {
    let v: Vec<String> = crossings(r, eo)
        .iter()
        .map(|x| format!("{:.3} ({})", x.spin_rad_s, x.label))
        .collect();
    if v.is_empty() {
        "none".into()
    } else {
        v.join(", ")
    }
}

/// The first crossing of engine order `eo` by a branch whose label starts with `class`
/// [rad/s] (NaN if none).
pub(super) fn first_crossing(r: &AnalysisResult, eo: u32, class: &str) -> f64 {
    crossings(r, eo)
        .iter()
        .find(|x| x.label.starts_with(class))
        .map_or(f64::NAN, |x| x.spin_rad_s)
}

impl PaperStudy {
    pub(super) fn intro(&self, out: &mut String) {
        let _ = writeln!(
            out,
            "# The seed paper's study, reproduced\n\nProduced by `cargo run --release --example \
             paper_study > docs/paper-reproduction.md` (plots in `docs/img/`; \
             `tests/docs_generated.rs` checks every table but the timings). Model: the paper's \
             boom (L = 1.2 m, r1 = 13.3 mm, theta = 1.85 rad, h = 0.1 mm, steel), TE 6 on 20 \
             B4 elements (graded at the root, and at both ends with a tip load), consistent \
             prestress, Coriolis on, tip load a 20 mm cube \
             of mass omega m_B (m_B = {:.4} g) on a rigid end section, spin axis x (out of the \
             rotation plane), {POINTS} spin rates 0-20 rad/s. No parameter was tuned to the \
             paper.\n",
            self.get(0.0, 0.0).model.boom_mass_kg * 1e3
        );
    }

    pub(super) fn static_table(&self, out: &mut String) {
        let r = self.get(0.0, 0.0);
        let f = freqs(r, 0);
        let _ = writeln!(out, "## 1. Non-rotating boom, no tip load\n");
        let _ = writeln!(
            out,
            "| mode | paper [Hz] | ours [Hz] | difference | ours: class |"
        );
        let _ = writeln!(out, "|---|---|---|---|---|");
        for k in 0..5 {
            let _ = writeln!(
                out,
                "| {} | {} | {:.4} | {:+.2} % | {} |",
                k + 1,
                PAPER_STATIC_HZ[k],
                f[k],
                100.0 * (f[k] / PAPER_STATIC_HZ[k] - 1.0),
                r.spin_points[0].modes[k].class.label
            );
        }
    }

    pub(super) fn tip_drop_table(&self, out: &mut String) {
        let f00 = freqs(self.get(0.0, 0.0), 0);
        let r = self.get(1.0, 0.0);
        let f = freqs(r, 0);
        let _ = writeln!(
            out,
            "\n## 2. Tip load omega = 1, non-rotating: drop of each frequency\n"
        );
        let _ = writeln!(
            out,
            "| mode | paper drop | ours [Hz] | our drop (same order) | ours: class |"
        );
        let _ = writeln!(out, "|---|---|---|---|---|");
        for k in 0..5 {
            let _ = writeln!(
                out,
                "| {} | {} % | {:.4} | {:.2} % | {} |",
                k + 1,
                PAPER_DROP_PERCENT[k],
                f[k],
                100.0 * (1.0 - f[k] / f00[k]),
                r.spin_points[0].modes[k].class.label
            );
        }
    }

    /// The rise of f1 at 20 rad/s with delta: `(delta, f1, rise %)`.
    pub fn rises(&self) -> Vec<(f64, f64, f64)> {
        let base = freqs(self.get(0.0, 0.0), POINTS - 1)[0];
        [1.0, 2.0, 3.0]
            .iter()
            .map(|&d| {
                let f = freqs(self.get(0.0, d), POINTS - 1)[0];
                (d, f, 100.0 * (f / base - 1.0))
            })
            .collect()
    }

    pub(super) fn rise_table(&self, out: &mut String) {
        let base = freqs(self.get(0.0, 0.0), POINTS - 1)[0];
        let _ = writeln!(
            out,
            "\n## 3. omega = 0, Omega = 20 rad/s: rise of the first frequency with delta\n"
        );
        let _ = writeln!(
            out,
            "| delta | paper rise | ours f1 [Hz] | our rise | difference |"
        );
        let _ = writeln!(out, "|---|---|---|---|---|");
        let _ = writeln!(out, "| 0 | - | {base:.4} | - | - |");
        for (k, (d, f, rise)) in self.rises().into_iter().enumerate() {
            let _ = writeln!(
                out,
                "| {d} | {} % | {f:.4} | {rise:.2} % | {:+.2} points |",
                PAPER_RISE_PERCENT[k],
                rise - PAPER_RISE_PERCENT[k]
            );
        }
    }

    pub(super) fn critical_table(&self, out: &mut String) {
        let _ = writeln!(out, "\n## 4. Critical velocities\n");
        let _ = writeln!(
            out,
            "Paper (section 9 of docs/theory.md; its text is internally inconsistent): omega = \
             1: 10.2 (delta 0), 13.2 (delta 1), above 20 (delta 2, 3) rad/s; omega = 5: 4.4 \
             (delta 0), 4.6 (delta 1) rad/s.\n"
        );
        let _ = writeln!(
            out,
            "| omega | delta | divergence speeds [rad/s] | EO 1 crossings [rad/s] | EO 2 \
             crossings [rad/s] | unstable ranges |"
        );
        let _ = writeln!(out, "|---|---|---|---|---|---|");
        for c in &self.configs {
            let r = &c.result;
            let un: Vec<String> = r
                .critical_speeds
                .instability_ranges
                .iter()
                .map(|x| format!("{:?} {:.1}-{:.1}", x.kind, x.from_rad_s, x.to_rad_s))
                .collect();
            let _ = writeln!(
                out,
                "| {} | {} | {} | {} | {} | {} |",
                c.omega,
                c.delta,
                divergence_cell(r, 3),
                crossing_cell(r, 1),
                crossing_cell(r, 2),
                if un.is_empty() {
                    "none".into()
                } else {
                    un.join(", ")
                }
            );
        }
    }

    pub(super) fn campbell_tables(&self, out: &mut String, image: &dyn Fn(f64, f64) -> String) {
        let _ = writeln!(
            out,
            "\n## 5. Campbell data: first five frequencies [Hz] (order-sorted, rotating frame)\n"
        );
        let _ = writeln!(
            out,
            "| omega | delta | Omega = 0 | 5 | 10 | 15 | 20 rad/s |"
        );
        let _ = writeln!(out, "|---|---|---|---|---|---|---|");
        let step = (POINTS - 1) / 4;
        for c in &self.configs {
            let cells: Vec<String> = (0..5).map(|i| freq_cell(&c.result, i * step, 5)).collect();
            let _ = writeln!(out, "| {} | {} | {} |", c.omega, c.delta, cells.join(" | "));
        }
        let _ = writeln!(out);
        for c in &self.configs {
            let _ = writeln!(
                out,
                "![Campbell diagram, omega = {}, delta = {}]({})",
                c.omega,
                c.delta,
                image(c.omega, c.delta)
            );
        }
    }

    /// `(label, analytic f at 20 rad/s, consistent f, analytic rise, consistent rise)` [Hz]
    /// of the first five modes.
    pub fn prestress_rows(&self) -> Vec<(String, f64, f64, f64, f64)> {
        let [ra, rc] = &self.prestress;
        (0..5)
            .map(|k| {
                let f = |r: &AnalysisResult, p: usize| r.spin_points[p].modes[k].frequency_hz;
                (
                    short(&rc.spin_points[1].modes[k].class.label).to_string(),
                    f(ra, 1),
                    f(rc, 1),
                    f(ra, 1) - f(ra, 0),
                    f(rc, 1) - f(rc, 0),
                )
            })
            .collect()
    }

    pub(super) fn prestress_table(&self, out: &mut String) {
        let _ = writeln!(
            out,
            "\n## 6. Analytic vs consistent prestress (omega = 0, delta = 0, Omega = 20 rad/s)\n"
        );
        let _ = writeln!(
            out,
            "| mode | class | analytic [Hz] | consistent [Hz] | spin rise, analytic | spin \
             rise, consistent |"
        );
        let _ = writeln!(out, "|---|---|---|---|---|---|");
        for (k, (label, a1, c1, ra, rc)) in self.prestress_rows().into_iter().enumerate() {
            let _ = writeln!(
                out,
                "| {} | {label} | {a1:.5} | {c1:.5} | {ra:+.5} Hz | {rc:+.5} Hz |",
                k + 1
            );
        }
    }

    pub(super) fn tip_box_table(&self, out: &mut String) {
        let _ = writeln!(out, "\n## 7. The tip load's shape (omega = 1, delta = 0)\n");
        let _ = writeln!(
            out,
            "The paper does not give the load's size. Its own centrifugal torsional stiffness \
             is Omega^2 m (h_F^2 - w_F^2) / 12 (w_F along the spin axis x, h_F in the rotation \
             plane z): zero for the default cube, negative for a box wide along x.\n"
        );
        let _ = writeln!(
            out,
            "| box l_F x w_F x h_F [mm] | f1, f2, f3 at 0 rad/s [Hz] | at 10 rad/s [Hz] | \
             divergence speeds [rad/s] |"
        );
        let _ = writeln!(out, "|---|---|---|---|");
        for ((name, _), r) in TIP_BOXES.iter().zip(&self.tip_boxes) {
            let _ = writeln!(
                out,
                "| {name} | {} | {} | {} |",
                freq_cell(r, 0, 3),
                freq_cell(r, 20, 3),
                divergence_cell(r, 4)
            );
        }
    }

    pub(super) fn reduced_check(&self, out: &mut String) {
        let _ = writeln!(out, "\n## 8. Reduced basis against full-order solves\n");
        let _ = writeln!(
            out,
            "Checked points: Omega = 0, 10, 20 rad/s in each of the 12 configurations, \
             {CHECK_MODES} modes each, against a full-order shift-invert Arnoldi solve of the \
             linearized gyroscopic problem ({} DOFs with the tip body). Largest relative \
             frequency difference: **{:.2e}** (target < 1e-3).\n",
            self.get(1.0, 0.0).model.dofs,
            self.worst_reduced_error
        );
    }

    pub(super) fn cost(&self, out: &mut String) {
        let sum: f64 = self.configs.iter().map(|c| c.seconds).sum();
        let n = self.configs.len() as f64;
        let per_full = self.full_seconds / self.full_solves.max(1) as f64;
        let baseline = per_full * n * POINTS as f64;
        let _ = writeln!(out, "{COST_HEADING}\n");
        let _ = writeln!(out, "| what | time |");
        let _ = writeln!(out, "|---|---|");
        let _ = writeln!(
            out,
            "| full study, 12 configurations x {POINTS} spin rates, {} worker threads (the \
             four base radii of a tip mass sharing its rest state, `RunSettings::rest`) | \
             {:.2} s |",
            self.workers, self.study_seconds
        );
        let _ = writeln!(
            out,
            "| sum of the 12 single-threaded analyses | {sum:.2} s (mean {:.2} s per \
             {POINTS}-point sweep) |",
            sum / n
        );
        let _ = writeln!(
            out,
            "| one full-order gyroscopic solve ({CHECK_MODES} modes) | {per_full:.3} s (mean of \
             {}) |",
            self.full_solves
        );
        let _ = writeln!(
            out,
            "| baseline: full-order solve at every spin rate, 12 x {POINTS} points | \
             {baseline:.0} s |"
        );
        let _ = writeln!(
            out,
            "| speed-up of the reduced basis over that baseline | {:.0}x |",
            baseline / sum
        );
    }

    pub(super) fn explanation(&self, out: &mut String) {
        let f00 = freqs(self.get(0.0, 0.0), 0);
        let f10 = freqs(self.get(1.0, 0.0), 0);
        let drop = |k: usize| 100.0 * (1.0 - f10[k] / f00[k]);
        let worst_static = (0..5)
            .map(|k| (f00[k] / PAPER_STATIC_HZ[k] - 1.0).abs() * 100.0)
            .fold(0.0f64, f64::max);
        let worst_rise = self
            .rises()
            .iter()
            .zip(PAPER_RISE_PERCENT)
            .map(|((_, _, r), p)| (r - p).abs())
            .fold(0.0f64, f64::max);
        let c = |w: f64, d: f64, eo: u32, class: &str| first_crossing(self.get(w, d), eo, class);
        let torsion = &self.prestress_rows()[1];
        let wide_box = self.tip_boxes[1]
            .critical_speeds
            .divergence
            .first()
            .map_or(f64::NAN, |d| d.spin_rad_s);
        let _ = write!(
            out,
            include_str!("paper_explanation.md"),
            worst_static = worst_static,
            drop1 = drop(0),
            drop2 = drop(1),
            worst_rise = worst_rise,
            eo1_w1_d0 = c(1.0, 0.0, 1, "bending-z"),
            eo2_w0_d1 = c(0.0, 1.0, 2, "bending-z"),
            eo1_w5_d0 = c(5.0, 0.0, 1, "bending-z"),
            eo2_w5_d0_t = c(5.0, 0.0, 2, "torsion"),
            eo2_w5_d1 = c(5.0, 1.0, 2, "bending-z"),
            eo2_w5_d1_t = c(5.0, 1.0, 2, "torsion"),
            wide_box = wide_box,
            rise_consistent = torsion.4,
            rise_analytic = torsion.3,
            under = 100.0 * (1.0 - torsion.3 / torsion.4),
        );
    }
}

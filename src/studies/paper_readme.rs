//! The README's blocks generated from the paper study.

use super::paper::{PaperStudy, PAPER_RISE_PERCENT, PAPER_STATIC_HZ};
use super::paper_report::first_crossing;
use std::fmt::Write;

/// The README's blocks generated from a run: `(name, Markdown)`. The README holds each between
/// `<!-- generated:NAME -->` and `<!-- end:NAME -->`.
impl PaperStudy {
    /// Every generated README block.
    pub fn readme_blocks(&self) -> Vec<(&'static str, String)> {
        vec![
            ("static", self.readme_static()),
            ("spinning", self.readme_spinning()),
            ("service-run", self.readme_service_run()),
        ]
    }

    fn readme_static(&self) -> String {
        let r = self.get(0.0, 0.0);
        let mut out = String::new();
        let _ = writeln!(
            out,
            "| mode | paper [Hz] | boomcuf, TE 6 / 20 graded B4 | class |"
        );
        let _ = writeln!(out, "|---|---|---|---|");
        for (k, m) in r.spin_points[0].modes.iter().take(5).enumerate() {
            let _ = writeln!(
                out,
                "| {} | {} | {:.4} | {} |",
                k + 1,
                PAPER_STATIC_HZ[k],
                m.frequency_hz,
                m.class.label
            );
        }
        out
    }

    fn readme_spinning(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "| at 20 rad/s, no tip load | delta = 1 | delta = 2 | delta = 3 |"
        );
        let _ = writeln!(out, "|---|---|---|---|");
        let rises = self.rises();
        let cells = |f: &dyn Fn(usize) -> String| -> String {
            (0..3).map(f).collect::<Vec<_>>().join(" | ")
        };
        let _ = writeln!(
            out,
            "| rise of f1, paper | {} |",
            cells(&|k| format!("{} %", PAPER_RISE_PERCENT[k]))
        );
        let _ = writeln!(
            out,
            "| rise of f1, boomcuf | {} |",
            cells(&|k| format!("{:.2} %", rises[k].2))
        );
        let _ = writeln!(out);
        let _ = writeln!(
            out,
            "| paper's critical velocity | boomcuf: nearest engine-order crossing |"
        );
        let _ = writeln!(out, "|---|---|");
        let c = |w: f64, d: f64, eo: u32| first_crossing(self.get(w, d), eo, "bending-z");
        let _ = writeln!(
            out,
            "| omega = 1, delta = 0: 10.2 rad/s | EO 1 at {:.2} rad/s |",
            c(1.0, 0.0, 1)
        );
        let _ = writeln!(
            out,
            "| omega = 5, delta = 0: 4.4 rad/s | EO 1 at {:.2} rad/s |",
            c(5.0, 0.0, 1)
        );
        // Nothing of omega = 1, delta = 1 is at the paper's 13.2 rad/s: say so, with that
        // configuration's own crossing nearest to it, before the other configuration's that is.
        let own = self
            .get(1.0, 1.0)
            .critical_speeds
            .resonances
            .iter()
            .min_by(|a, b| {
                (a.spin_rad_s - 13.2)
                    .abs()
                    .total_cmp(&(b.spin_rad_s - 13.2).abs())
            })
            .map_or("no engine-order crossing below 20 rad/s".to_string(), |x| {
                format!(
                    "its crossing nearest to 13.2 rad/s is EO {} of {} at {:.2} rad/s",
                    x.engine_order, x.label, x.spin_rad_s
                )
            });
        let _ = writeln!(
            out,
            "| 13.2 rad/s (quoted for omega = 1, delta = 1) | nothing there for omega = 1, delta = 1 ({own}); the nearest is another configuration's, omega = 0, delta = 1: EO 2 at {:.2} rad/s |",
            c(0.0, 1.0, 2)
        );
        out
    }

    fn readme_service_run(&self) -> String {
        let r = &self.preset;
        let mut out = String::new();
        let _ = writeln!(out, "| spin [rad/s] | f1 | f2 | f3 | f4 | f5 |");
        let _ = writeln!(out, "|---|---|---|---|---|---|");
        for p in r
            .spin_points
            .iter()
            .filter(|p| [0.0, 10.0, 20.0].contains(&p.spin_rad_s))
        {
            let f: Vec<String> = p
                .modes
                .iter()
                .take(5)
                .map(|m| format!("{:.4}", m.frequency_hz))
                .collect();
            let _ = writeln!(out, "| {} | {} |", p.spin_rad_s, f.join(" | "));
        }
        out
    }
}

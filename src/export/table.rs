//! The result as text a person reads at a terminal (`boomcuf analyze --format table`, the
//! default when standard output is a terminal): the model in one line, the Campbell table
//! (each branch's frequency at up to [`MAX_COLUMNS`] spin rates, labelled), the critical
//! speeds, the satellite's verdict and its coupled table, and the notes, each shortened to its
//! first sentence.
//!
//! Invariant: a pure function of the result (as `campbell::view` draws it); no I/O.

use super::campbell::{view, CampbellOptions, Model, View};
use crate::analysis::result::{AnalysisResult, Branch};
use std::fmt::Write as _;

/// Spin rates shown as columns at most (evenly spread, first and last included): a table
/// wider than about 120 characters wraps in a terminal.
pub const MAX_COLUMNS: usize = 7;
/// Branches shown as rows at most per table (the lowest first).
pub const MAX_ROWS: usize = 24;
/// Width of the label column [characters].
const LABEL_WIDTH: usize = 40;

/// The whole text report.
pub fn table(result: &AnalysisResult) -> String {
    let mut out = String::with_capacity(8 * 1024);
    let m = &result.model;
    let _ = writeln!(
        out,
        "{}: boom {} m, {} DOFs, {} {} elements, {} order {}, mass {} kg{}",
        result.solver_version,
        fig(m.length_m),
        m.dofs,
        m.elements.count,
        m.elements.kind,
        m.expansion.family,
        m.expansion.order,
        fig(m.boom_mass_kg),
        m.tip_load.as_ref().map_or(String::new(), |t| format!(
            ", tip body {} kg",
            fig(t.mass_kg)
        ))
    );
    if let Some(sat) = &result.satellite {
        let st = &sat.stability;
        let _ = writeln!(
            out,
            "\nSATELLITE ({} spin, {} booms, spin axis the {} axis): {} by the {} rule{}",
            sat.spin,
            sat.booms,
            sat.spin_axis_is,
            st.verdict.as_str().to_uppercase(),
            st.rule,
            st.decided_by
                .as_ref()
                .map_or(String::new(), |b| format!(", decided by the {b}"))
        );
        if let (Some(re), Some(tau)) = (st.nutation_real_part_per_s, st.nutation_time_constant_s) {
            let _ = writeln!(
                out,
                "  damped nutation: Re(lambda) = {} 1/s, time constant {} s ({})",
                fig(re),
                fig(tau),
                if re > 0.0 { "grows" } else { "decays" }
            );
        }
        let _ = writeln!(out, "  rigid-body rule: {}", st.rigid_body_rule);
        if let Ok(v) = view(result, &CampbellOptions::default()) {
            campbell(&mut out, &v);
        }
        let _ = writeln!(
            out,
            "\nThe rest is the clamped comparison: the first boom clamped at its mount, spin prescribed."
        );
    }
    let clamped = CampbellOptions {
        model: Some(Model::Clamped),
        ..CampbellOptions::default()
    };
    if let Ok(v) = view(result, &clamped) {
        campbell(&mut out, &v);
    }
    critical(&mut out, result);
    let notes: Vec<&String> = result
        .notes
        .iter()
        .chain(result.satellite.iter().flat_map(|s| &s.notes))
        .collect();
    if !notes.is_empty() {
        let _ = writeln!(
            out,
            "\nNotes ({}; the full text in the JSON's `notes`):",
            notes.len()
        );
        for n in notes {
            let _ = writeln!(out, "  - {}", first_sentence(n));
        }
    }
    out
}

/// The Campbell table of a view: one row per branch (lowest first), one column per shown
/// spin rate.
fn campbell(out: &mut String, v: &View<'_>) {
    let r: &AnalysisResult = &v.result;
    let n = r.spin_points.len();
    let columns = spread(n, MAX_COLUMNS);
    let _ = writeln!(out, "\nCampbell table, {}: frequency [Hz]", v.caption);
    if columns.len() < n {
        let _ = writeln!(
            out,
            "  ({} of {} spin rates; every one in `--format json` or `--plots DIR`)",
            columns.len(),
            n
        );
    }
    let _ = write!(out, "  {:<LABEL_WIDTH$}", "branch \\ spin [rad/s]");
    for &p in &columns {
        let _ = write!(out, "{:>11}", fig(r.spin_points[p].spin_rad_s));
    }
    out.push('\n');
    let mut rows: Vec<&Branch> = r.branches.iter().collect();
    rows.sort_by(|a, b| lowest(a).total_cmp(&lowest(b)));
    for b in rows.iter().take(MAX_ROWS) {
        let label: String = b.label.chars().take(LABEL_WIDTH - 1).collect();
        let _ = write!(out, "  {label:<LABEL_WIDTH$}");
        for &p in &columns {
            let f = b.frequency_hz.get(p).copied().unwrap_or(f64::NAN);
            let unstable = grows(r, b, p);
            let cell = if f.is_finite() {
                format!("{}{}", fig(f), if unstable { "*" } else { "" })
            } else {
                "-".to_string()
            };
            let _ = write!(out, "{cell:>11}");
        }
        out.push('\n');
    }
    if rows.len() > MAX_ROWS {
        let _ = writeln!(out, "  ... {} more branches", rows.len() - MAX_ROWS);
    }
    if r.branches.iter().any(|b| (0..n).any(|p| grows(r, b, p))) {
        let _ = writeln!(out, "  * unstable there (divergent or flutter)");
    }
    if v.model == Model::Satellite {
        let cs = &r.critical_speeds;
        if cs.resonances.is_empty() {
            out.push_str("  engine-order crossings: none\n");
        }
        for c in &cs.resonances {
            let _ = writeln!(
                out,
                "  crossing EO {} at {} rad/s: {} at {} Hz",
                c.engine_order,
                fig(c.spin_rad_s),
                c.label,
                fig(c.frequency_hz)
            );
        }
    }
}

/// Whether the branch's mode at point `p` is judged unstable (its verdict, not the sign of a
/// real part at round-off).
fn grows(r: &AnalysisResult, b: &Branch, p: usize) -> bool {
    r.spin_points.get(p).is_some_and(|point| {
        point
            .modes
            .iter()
            .any(|m| m.branch == b.id && m.stability != crate::analysis::result::Stability::Stable)
    })
}

/// The critical speeds of the clamped analysis and the satellite's crossings.
fn critical(out: &mut String, r: &AnalysisResult) {
    let cs = &r.critical_speeds;
    let _ = writeln!(
        out,
        "\nCritical speeds (clamped boom, searched up to {} rad/s):",
        fig(cs.searched_up_to_rad_s)
    );
    let mut any = false;
    for d in &cs.divergence {
        any = true;
        let _ = writeln!(
            out,
            "  divergence at {} rad/s: {}",
            fig(d.spin_rad_s),
            d.label
        );
    }
    for u in &cs.instability_ranges {
        any = true;
        let (from, to) = super::campbell::range_extent(u);
        let _ = writeln!(
            out,
            "  {:?} range {}..{} rad/s, branch {}",
            u.kind,
            fig(from),
            fig(to),
            u.branch
        );
    }
    for c in &cs.resonances {
        any = true;
        let _ = writeln!(
            out,
            "  resonance EO {} at {} rad/s: {} at {} Hz",
            c.engine_order,
            fig(c.spin_rad_s),
            c.label,
            fig(c.frequency_hz)
        );
    }
    if !any {
        out.push_str("  none\n");
    }
}

/// The branch's lowest drawn frequency (its sort key; NaN last).
fn lowest(b: &Branch) -> f64 {
    b.frequency_hz
        .iter()
        .copied()
        .filter(|f| f.is_finite())
        .fold(f64::INFINITY, f64::min)
}

/// Up to `k` indices of `0..n`, evenly spread, the first and the last included.
fn spread(n: usize, k: usize) -> Vec<usize> {
    if n <= k {
        return (0..n).collect();
    }
    let mut v: Vec<usize> = (0..k)
        .map(|i| ((i as f64) * (n - 1) as f64 / (k - 1) as f64).round() as usize)
        .collect();
    v.dedup();
    v
}

/// Four significant figures, without a trailing run of zeros (`1.234`, `12.35`, `0.0696`,
/// `1.014e7`).
fn fig(v: f64) -> String {
    if !v.is_finite() {
        return "-".to_string();
    }
    let a = v.abs();
    if a == 0.0 {
        return "0".to_string();
    }
    if (1e-3..1e5).contains(&a) {
        let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{v:.3e}")
    }
}

/// A note's first sentence (up to `. ` or `: `), at most 160 characters.
fn first_sentence(note: &str) -> String {
    let end = note
        .find(". ")
        .map(|i| i + 1)
        .unwrap_or(note.len())
        .min(note.len());
    let s: String = note[..end].chars().take(160).collect();
    if s.len() < note.len() && !s.ends_with('.') {
        format!("{s}...")
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figures_and_spreads() {
        assert_eq!(fig(1.23456), "1.235");
        assert_eq!(fig(12.0), "12");
        assert_eq!(fig(0.0696), "0.0696");
        assert_eq!(fig(1.014e7), "1.014e7");
        assert_eq!(spread(3, 7), [0, 1, 2]);
        assert_eq!(spread(201, 7), [0, 33, 67, 100, 133, 167, 200]);
        assert_eq!(
            first_sentence("Prestress: consistent. More."),
            "Prestress: consistent."
        );
    }

    #[test]
    fn the_table_of_a_small_result_has_every_branch_and_its_frequencies() {
        let r = crate::export::campbell::fixture::result();
        let t = table(&r);
        assert!(t.contains("Campbell table, one boom clamped at a hub of prescribed spin"));
        for b in &r.branches {
            assert!(t.contains(&b.label), "{} missing:\n{t}", b.label);
        }
        assert!(t.contains(&fig(r.branches[0].frequency_hz[0])));
        assert!(t.contains("divergence at 8.25 rad/s"), "{t}");
        assert!(t.contains("resonance EO 2 at 6 rad/s"), "{t}");
    }
}

#![allow(clippy::needless_range_loop)]
//! The seed paper's study, reproduced (`boomcuf::studies::paper`): writes the Campbell plots to
//! `docs/img/` and prints `docs/paper-reproduction.md`.
//!
//! `cargo run --release --example paper_study > docs/paper-reproduction.md`
//! (timings also go to stderr).

use boomcuf::analysis::AnalysisResult;
use boomcuf::studies::paper::PaperStudy;
use plotters::prelude::*;
use std::f64::consts::PI;

fn image(omega: f64, delta: f64) -> String {
    format!("img/campbell_w{omega}_d{delta}.svg")
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // As the `boomcuf` binary does: freed memory kept for the next solve (src/heap.rs).
    boomcuf::heap::keep_freed_memory();
    std::fs::create_dir_all("docs/img")?;
    let study = PaperStudy::run(2)?;
    for c in &study.configs {
        plot(
            &format!("docs/{}", image(c.omega, c.delta)),
            &c.result,
            c.omega,
            c.delta,
        )?;
    }
    print!("{}", study.markdown(&image));
    eprintln!(
        "study {:.2} s on {} workers, worst reduced error {:.2e}",
        study.study_seconds, study.workers, study.worst_reduced_error
    );
    Ok(())
}

fn plot(path: &str, r: &AnalysisResult, w: f64, d: f64) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::new(path, (640, 420)).into_drawing_area();
    root.fill(&WHITE)?;
    let spins: Vec<f64> = r.spin_points.iter().map(|p| p.spin_rad_s).collect();
    let fmax = r
        .spin_points
        .iter()
        .flat_map(|p| p.modes.iter().take(5).map(|m| m.frequency_hz))
        .fold(0.0f64, f64::max)
        * 1.05;
    let mut chart = ChartBuilder::on(&root)
        .caption(format!("omega = {w}, delta = {d}"), ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(45)
        .build_cartesian_2d(0.0..20.0, 0.0..fmax)?;
    chart
        .configure_mesh()
        .x_desc("spin rate [rad/s]")
        .y_desc("frequency, rotating frame [Hz]")
        .draw()?;
    let colors = [BLUE, RED, GREEN, MAGENTA, BLACK];
    for k in 0..5 {
        let pts: Vec<(f64, f64)> = spins
            .iter()
            .zip(&r.spin_points)
            .map(|(s, p)| (*s, p.modes[k].frequency_hz))
            .collect();
        chart
            .draw_series(LineSeries::new(pts, colors[k].stroke_width(2)))?
            .label(format!("order {}", k + 1))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 15, y)], colors[k]));
    }
    for eo in 1..=3 {
        let pts: Vec<(f64, f64)> = vec![(0.0, 0.0), (20.0, eo as f64 * 20.0 / (2.0 * PI))];
        chart.draw_series(LineSeries::new(pts, BLACK.mix(0.3)))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

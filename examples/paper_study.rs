#![allow(clippy::needless_range_loop)]
//! The seed paper's study, reproduced (`boomcuf::studies::paper`): writes the Campbell plots to
//! `docs/img/` and prints `docs/paper-reproduction.md`.
//!
//! `cargo run --release --example paper_study > docs/paper-reproduction.md`
//! (timings also go to stderr).

use boomcuf::analysis::AnalysisResult;
use boomcuf::export::campbell::svg::campbell_svg;
use boomcuf::export::campbell::{view, CampbellOptions};
use boomcuf::studies::paper::PaperStudy;

fn image(omega: f64, delta: f64) -> String {
    format!("img/campbell_w{omega}_d{delta}.svg")
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // As the `boomcuf` binary does: freed memory kept for the next solve (src/heap.rs).
    boomcuf::heap::keep_freed_memory();
    std::fs::create_dir_all("docs/img")?;
    let study = PaperStudy::run(2)?;
    for c in &study.configs {
        plot(&format!("docs/{}", image(c.omega, c.delta)), &c.result)?;
    }
    print!("{}", study.markdown(&image));
    eprintln!(
        "study {:.2} s on {} workers, worst reduced error {:.2e}",
        study.study_seconds, study.workers, study.worst_reduced_error
    );
    Ok(())
}

/// The configuration's Campbell diagram as the product draws it (`boomcuf analyze --plots`,
/// the service's `campbell.svg`): the branches of the five lowest modes, the request's
/// engine orders, the critical speeds; the docs show what users get.
fn plot(path: &str, r: &AnalysisResult) -> Result<(), Box<dyn std::error::Error>> {
    let options = CampbellOptions {
        modes: Some(5),
        ..CampbellOptions::default()
    };
    let shown = view(r, &options).map_err(|e| e.to_string())?;
    std::fs::write(path, campbell_svg(&shown, &options))?;
    Ok(())
}

//! Where the paper study's time goes: its 12 analyses (201 spin rates each) run one after the
//! other on one thread, and the sum of each stage's time (`model.timings_s`) printed. With
//! `off`, the same without the error estimate (`output.error_estimate: false`).
//!
//! `cargo run --release --example study_stages [-- off]`

use boomcuf::studies::paper::{request, DELTAS, OMEGAS, POINTS};
use std::collections::BTreeMap;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let estimate = std::env::args().nth(1).as_deref() != Some("off");
    let mut sums = BTreeMap::<String, f64>::new();
    for &omega in &OMEGAS {
        for &delta in &DELTAS {
            let mut req = request(omega, delta, POINTS);
            req.output.error_estimate = estimate;
            let result = boomcuf::analysis::run(&req)?;
            let timings = serde_json::to_value(&result.model.timings_s)?;
            for (stage, seconds) in timings.as_object().into_iter().flatten() {
                *sums.entry(stage.clone()).or_default() += seconds.as_f64().unwrap_or(0.0);
            }
        }
    }
    println!("| stage | seconds, sum of the 12 analyses |");
    println!("|---|---|");
    for (stage, seconds) in &sums {
        println!("| {stage} | {seconds:.3} |");
    }
    Ok(())
}

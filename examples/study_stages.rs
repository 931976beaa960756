//! Where the paper study's time goes: its 12 analyses (201 spin rates each) run one after the
//! other on one thread, and the sum of each stage's time (`model.timings_s`) printed. With
//! `off`, the same without the error estimate (`output.error_estimate: false`); with `share`,
//! the analyses share their rest-state quantities (`RunSettings::rest`, as the paper study's
//! workers do: the four base radii of a tip mass share `K_e` and `M`).
//!
//! `cargo run --release --example study_stages [-- off] [-- share]`

use boomcuf::analysis::{run_with, Control, RunSettings};
use boomcuf::solver::RestShare;
use boomcuf::studies::paper::{request, DELTAS, OMEGAS, POINTS};
use std::collections::BTreeMap;
use std::sync::Arc;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // As the `boomcuf` binary does: freed memory kept for the next solve (src/heap.rs).
    boomcuf::heap::keep_freed_memory();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let estimate = !args.iter().any(|a| a == "off");
    let settings = RunSettings {
        rest: args
            .iter()
            .any(|a| a == "share")
            .then(|| Arc::new(RestShare::new(OMEGAS.len()))),
        ..RunSettings::default()
    };
    let share = settings.rest.clone();
    let mut sums = BTreeMap::<String, f64>::new();
    for &omega in &OMEGAS {
        for &delta in &DELTAS {
            let mut req = request(omega, delta, POINTS);
            req.output.error_estimate = estimate;
            let result = run_with(&req, &settings, &mut |_| Control::Continue)?;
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
    if let Some(share) = share {
        println!(
            "\nshared rest-state entries: {}, {:.0} MB",
            share.len(),
            share.bytes() as f64 / 1e6
        );
    }
    Ok(())
}

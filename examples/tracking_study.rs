//! The evidence for the branch tracking's MAC floor (docs/validation.md, "Branch tracking"):
//! the MACs of the joins the tracking makes on the paper's twelve configurations (201 points,
//! 0-20 rad/s, 10 modes reported), and on a sweep where branches leave the window (3 modes,
//! base radius 10 L, 0-60 rad/s) the MACs of the joins a perfect assignment on the reported
//! modes alone would have forced between a branch leaving and one entering.
//!
//! `cargo run --release --example tracking_study`

use boomcuf::analysis::inspect::{leaving_window_request, tracking_check, TrackingCheck};
use boomcuf::analysis::RunSettings;
use boomcuf::studies::paper::{request, DELTAS, OMEGAS, POINTS};

fn summary(name: &str, c: &TrackingCheck) {
    let min = c.join_macs.iter().copied().fold(f64::INFINITY, f64::min);
    let below = |x: f64| c.join_macs.iter().filter(|m| **m < x).count();
    let forced_max = c.forced_join_macs.iter().copied().fold(0.0f64, f64::max);
    println!(
        "| {name} | {} | {} | {min:.4} | {} | {} | {} | {} | {} |",
        c.branches,
        c.join_macs.len(),
        below(0.9),
        below(0.99),
        c.window_ends,
        c.floor_ends,
        if c.forced_join_macs.is_empty() {
            "-".to_string()
        } else {
            format!("{} (max {forced_max:.4})", c.forced_join_macs.len())
        }
    );
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // As the `boomcuf` binary does: freed memory kept for the next solve (src/heap.rs).
    boomcuf::heap::keep_freed_memory();
    let settings = RunSettings::default();
    println!(
        "| sweep | branches | joins | smallest join MAC | joins < 0.9 | joins < 0.99 | \
         window starts/ends | floor starts/ends | forced joins (largest MAC) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for omega in OMEGAS {
        for delta in DELTAS {
            let c = tracking_check(&request(omega, delta, POINTS), &settings)?;
            summary(&format!("paper omega {omega}, delta {delta}"), &c);
        }
    }
    let r = leaving_window_request();
    let c = tracking_check(&r, &settings)?;
    summary("3 modes, delta 10, 0-60 rad/s (TE 3, 10 B4)", &c);
    Ok(())
}

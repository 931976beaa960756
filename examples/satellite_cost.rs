//! The cost model of the satellite stage (`boomcuf::analysis::cost`, "satellite components"
//! and "satellite sweep") against measurements: the `cubesat` preset with 2, 4 and 8 booms on
//! 201 spin points, single-threaded. Prints the estimated and measured seconds of the
//! satellite's build and sweep and of the whole run, and the coupled model's size. Recorded
//! in docs/satellite.md section 9 (and 12: equal booms in a pattern take the cyclic path),
//! with the run's estimate at 2001 points.
//!
//! `cargo run --release --example satellite_cost [-- BOOMS...]`

use boomcuf::analysis::cost::estimate;
use boomcuf::analysis::request::SpinInput;
use boomcuf::analysis::{cubesat_preset, run, validate, Limits};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // As the `boomcuf` binary does: freed memory kept for the next solve (src/heap.rs).
    boomcuf::heap::keep_freed_memory();
    // faer's convenience solvers (`eigen`, `llt`) follow its global parallelism, Rayon on
    // every core by default: single-threaded, as a service worker's run is meant to be.
    faer::set_global_parallelism(faer::Par::Seq);
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let booms = if args.is_empty() { vec![2, 4, 8] } else { args };
    println!("| booms | coordinates | components est. / measured [s] | sweep est. / measured [s] | run est. / measured [s] | run est. at 2001 points [s] |");
    println!("|---|---|---|---|---|---|");
    for n in booms {
        let mut r = cubesat_preset();
        r.spin = SpinInput {
            from_rad_s: Some(0.0),
            to_rad_s: Some(20.0),
            steps: Some(201),
            values_rad_s: None,
        };
        if let Some(p) = r.satellite.as_mut().and_then(|s| s.boom_pattern.as_mut()) {
            p.count = n;
        }
        if let Err(e) = validate(&r, &Limits::unlimited()) {
            println!("| {n} | invalid: {e:?} |");
            continue;
        }
        let cost = estimate(&r);
        let mut long = r.clone();
        long.spin.steps = Some(2001);
        let long_estimate = estimate(&long).work_seconds;
        let stage = |name: &str| {
            cost.stages
                .iter()
                .find(|(s, _)| *s == name)
                .map_or(0.0, |(_, t)| *t)
        };
        let t0 = Instant::now();
        let result = run(&r)?;
        let total = t0.elapsed().as_secs_f64();
        let Some(s) = result.satellite else {
            continue;
        };
        println!(
            "| {n} | {} | {:.2} / {:.2} | {:.2} / {:.2} | {:.2} / {:.2} | {long_estimate:.1} |",
            s.coordinates,
            stage("satellite components"),
            s.build_seconds,
            stage("satellite sweep"),
            s.sweep_seconds,
            cost.work_seconds,
            total
        );
    }
    Ok(())
}

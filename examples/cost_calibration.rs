//! The cost model (`boomcuf::analysis::cost`) against measurements: each case runs in a
//! child process of its own (so that its peak RSS is its own), and the table prints the
//! estimated and measured work per stage and in all, and the estimated and measured peak
//! memory, and the longest step: the longest time between two polls of the cancel check,
//! which bounds how long a cancellation waits. Recorded in docs/reliability.md.
//!
//! `cargo run --release --example cost_calibration [-- CASE...]` (cases by number; default
//! all but the three largest, `--all` for every one). The last two cases are found by
//! search: the requests the default limits accept with the largest estimated memory (order
//! 10, the most modes, the most elements accepted) and the largest estimated work (order 10,
//! 60 modes, mode shapes at 5 spins, the paper's 20 elements, the most spin points accepted;
//! mode shapes at 50 spins, as in the reliability review's request, exceed the mesh limit of one answer).

use boomcuf::analysis::cost::estimate;
use boomcuf::analysis::request::{ModeShapeOutput, SpinInput};
use boomcuf::analysis::{
    paper_preset, run_with, validate, AnalysisRequest, Control, Limits, RunSettings,
};
use boomcuf::solver::Cancel;
use std::process::Command;
use std::sync::{Arc, Mutex};
use std::time::Instant;

#[path = "common/mod.rs"]
mod common;

/// `(name, order, elements, modes, spin points, mode-shape spins)`.
const CASES: [(&str, usize, usize, usize, usize, usize); 9] = [
    ("paper preset", 6, 20, 10, 21, 0),
    ("paper, 201 points", 6, 20, 10, 201, 0),
    ("TE 3 / 10 B4, 201 points", 3, 10, 10, 201, 0),
    ("TE 8 / 40 B4, 21 points", 8, 40, 10, 21, 0),
    ("TE 6 / 20 B4, 40 modes, 101 points", 6, 20, 40, 101, 0),
    ("TE 10 / 40 B4, 20 modes, 21 points", 10, 40, 20, 21, 0),
    ("TE 6 / 20 B4, 10 modes, 2001 points", 6, 20, 10, 2001, 0),
    ("TE 6 / 20 B4, shapes at 5 spins", 6, 20, 10, 21, 5),
    ("TE 10 / 101 B4, 60 modes, 201 points", 10, 101, 60, 201, 0),
];

/// What a searched case grows until the default limits refuse it.
#[derive(Clone, Copy)]
enum Grow {
    /// The element count (the memory grows with it).
    Elements,
    /// The spin points, at the paper's 20 elements (the sweep's work grows with them).
    SpinPoints,
}

/// The searched cases after [`CASES`]: `(name, order, modes, spin points, mode-shape spins,
/// what grows)`; the grown parameter is the largest the default limits accept.
const LARGEST: [(&str, usize, usize, usize, usize, Grow); 2] = [
    (
        "largest memory accepted: TE 10, 60 modes, 21 points",
        10,
        60,
        21,
        0,
        Grow::Elements,
    ),
    (
        "largest work accepted: TE 10, 60 modes, shapes at 5 spins",
        10,
        60,
        2001,
        5,
        Grow::SpinPoints,
    ),
];

fn case_count() -> usize {
    CASES.len() + LARGEST.len()
}

fn name(case: usize) -> String {
    match case.checked_sub(CASES.len()) {
        None => CASES[case].0.to_string(),
        Some(i) => {
            let r = request(case);
            format!(
                "{} ({} B4, {} points)",
                LARGEST[i].0,
                r.model.elements.count,
                r.spin.steps.unwrap_or(0)
            )
        }
    }
}

fn request(case: usize) -> AnalysisRequest {
    let Some(i) = case.checked_sub(CASES.len()) else {
        let (_, order, elements, modes, points, shapes) = CASES[case];
        return build(order, elements, modes, points, shapes);
    };
    let (_, order, modes, points, shapes, grow) = LARGEST[i];
    let limits = Limits::default();
    let ok = |r: &AnalysisRequest| validate(r, &limits).is_ok();
    // Cost grows with the parameter: the last value accepted.
    match grow {
        Grow::Elements => {
            let e = (1..=limits.max_elements)
                .rev()
                .find(|&e| ok(&build(order, e, modes, points, shapes)))
                .unwrap_or(1);
            build(order, e, modes, points, shapes)
        }
        Grow::SpinPoints => {
            let p = (2..=points)
                .rev()
                .find(|&p| ok(&build(order, 20, modes, p, shapes)))
                .unwrap_or(2);
            build(order, 20, modes, p, shapes)
        }
    }
}

fn build(
    order: usize,
    elements: usize,
    modes: usize,
    points: usize,
    shapes: usize,
) -> AnalysisRequest {
    let mut r = paper_preset();
    r.model.expansion.order = order;
    r.model.elements.count = elements;
    r.output.modes = modes;
    r.spin = SpinInput {
        from_rad_s: Some(0.0),
        to_rad_s: Some(20.0),
        steps: Some(points),
        values_rad_s: None,
    };
    if shapes > 0 {
        r.output.mode_shapes = Some(ModeShapeOutput {
            spins_rad_s: (0..shapes)
                .map(|i| 20.0 * i as f64 / shapes as f64)
                .collect(),
            ..ModeShapeOutput::default()
        });
    }
    r
}

/// The child: runs one case, prints `stage seconds` lines and the peak RSS.
fn child(case: usize) -> Result<(), Box<dyn std::error::Error>> {
    // The request first: the searched cases validate many candidates (8 ms each at order
    // 10), which is the example's work, not the job's.
    let req = request(case);
    let t0 = std::time::Instant::now();
    // Every poll of the cancel check is timed: the longest gap between two is the longest a
    // cancellation can wait (the check never answers true here).
    let polls = Arc::new(Mutex::new((t0, 0.0f64)));
    let probe = polls.clone();
    let settings = RunSettings {
        cancel: Cancel::when(move || {
            if let Ok(mut p) = probe.lock() {
                let now = Instant::now();
                p.1 = p.1.max(now.duration_since(p.0).as_secs_f64());
                p.0 = now;
            }
            false
        }),
        ..RunSettings::default()
    };
    let r = run_with(&req, &settings, &mut |_| Control::Continue)?;
    if let Ok(p) = polls.lock() {
        println!("gap {}", p.1);
    }
    let t = &r.model.timings_s;
    println!("section {}", t.section_integrals + t.assembly);
    println!("prestress {}", t.prestress);
    println!("basis {}", t.reduced_basis);
    println!("classification {}", t.classification);
    println!("sweep {}", t.sweep);
    println!("critical {}", t.critical_speeds);
    println!("total {}", t0.elapsed().as_secs_f64());
    println!("rss {}", common::peak_rss_bytes());
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // As the `boomcuf` binary does: freed memory kept for the next solve (src/heap.rs).
    boomcuf::heap::keep_freed_memory();
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("--child") {
        let case: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(0);
        return child(case);
    }
    let all = args.iter().any(|a| a == "--all");
    let mut cases: Vec<usize> = args.iter().filter_map(|a| a.parse().ok()).collect();
    if cases.is_empty() {
        cases = (0..case_count())
            .filter(|&c| all || c + 3 < case_count())
            .collect();
    }
    let exe = std::env::current_exe()?;
    println!("| case | DOFs | basis | work est. [s] | measured [s] | ratio | memory est. [MB] | peak RSS [MB] | ratio | longest step [s] |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for c in cases {
        // A searched case must be accepted (the fixed ones may exceed the limits: they
        // measure the model beyond them).
        if let (true, Err(e)) = (c >= CASES.len(), validate(&request(c), &Limits::default())) {
            println!("| {} | refused by the default limits: {} |", name(c), e[0]);
            continue;
        }
        let cost = estimate(&request(c));
        let out = Command::new(&exe)
            .args(["--child", &c.to_string()])
            .output()?;
        let text = String::from_utf8_lossy(&out.stdout);
        let value = |key: &str| -> f64 {
            text.lines()
                .find_map(|l| l.strip_prefix(key).and_then(|v| v.trim().parse().ok()))
                .unwrap_or(f64::NAN)
        };
        let (secs, rss) = (value("total "), value("rss "));
        println!(
            "| {} | {} | {} | {:.2} | {:.2} | {:.2} | {:.0} | {:.0} | {:.2} | {:.2} |",
            name(c),
            cost.dofs,
            cost.basis_vectors,
            cost.work_seconds,
            secs,
            secs / cost.work_seconds,
            cost.memory_bytes / 1e6,
            rss / 1e6,
            rss / cost.memory_bytes,
            value("gap ")
        );
        let stages: Vec<String> = cost
            .stages
            .iter()
            .map(|(name, s)| format!("{name} {s:.2}"))
            .collect();
        let measured: Vec<String> = [
            "section",
            "prestress",
            "basis",
            "classification",
            "sweep",
            "critical",
        ]
        .iter()
        .map(|k| format!("{k} {:.2}", value(&format!("{k} "))))
        .collect();
        eprintln!(
            "  estimated: {}\n  measured:  {}",
            stages.join(", "),
            measured.join(", ")
        );
    }
    Ok(())
}

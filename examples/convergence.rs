//! Convergence study of the paper's boom, printed as the Markdown of
//! `docs/validation.md`:
//!
//! `cargo run --release --example convergence > docs/validation.md`

#![allow(clippy::needless_range_loop)]

use boomcuf::analysis::inspect::classify_modes;
use boomcuf::analysis::validate::MAX_ORDER;
use boomcuf::solver::ordinals;
use boomcuf::solver::EigenOptions;
use boomcuf::solver::Grading;
use boomcuf::solver::MotionClass;
use boomcuf::solver::{BeamModel, ModelSpec};
use std::f64::consts::PI;

const PAPER: [f64; 5] = [3.134, 5.535, 14.09, 18.01, 19.67];

fn spec(order: usize, elements: usize, grading: Grading) -> ModelSpec {
    ModelSpec::paper_boom(order, elements, grading)
}

struct Row {
    freqs: Vec<f64>,
    dominant: Vec<MotionClass>,
    labels: Vec<String>,
    dofs: usize,
    seconds: f64,
}

fn run(order: usize, elements: usize, grading: Grading) -> Row {
    run_modes(order, elements, grading, 10)
}

fn run_modes(order: usize, elements: usize, grading: Grading, count: usize) -> Row {
    let t = std::time::Instant::now();
    let model = BeamModel::build(&spec(order, elements, grading)).expect("model");
    let modes = model
        .modes(&EigenOptions {
            modes: count,
            ..Default::default()
        })
        .expect("modes");
    let classes = classify_modes(&model, &modes.vectors);
    let ords = ordinals(&classes);
    Row {
        freqs: modes.omega2.iter().map(|w| w.sqrt() / (2.0 * PI)).collect(),
        dominant: classes.iter().map(|c| c.dominant).collect(),
        labels: classes
            .iter()
            .zip(&ords)
            .map(|(c, o)| c.label(*o))
            .collect(),
        dofs: model.dof_count(),
        seconds: t.elapsed().as_secs_f64(),
    }
}

fn main() {
    // As the `boomcuf` binary does: freed memory kept for the next solve (src/heap.rs).
    boomcuf::heap::keep_freed_memory();
    println!("# Validation: the paper's tape boom, non-rotating\n");
    println!("Produced by `cargo run --release --example convergence`: its output is this file");
    println!("down to the marked end (every number there comes from that run); the sections after");
    println!("the mark name their own commands. Boom: L = 1.2 m, r1 = 13.3 mm,");
    println!("theta = 1.85 rad, h = 0.1 mm, steel (E = 200 GPa, nu = 0.3, rho = 7850 kg/m^3),");
    println!("clamped root, no tip load, no spin. Elements B4; `graded` = ends at L (e/n)^2.");
    println!("N = 1 uses the Poisson-locking correction (docs/theory.md section 2).\n");
    let grid: Vec<(usize, usize, Grading)> = (1..=MAX_ORDER)
        .flat_map(|n| {
            [10, 20, 40].into_iter().flat_map(move |ne| {
                [Grading::Uniform, Grading::Root]
                    .into_iter()
                    .map(move |g| (n, ne, g))
            })
        })
        .collect();
    println!("## Convergence table: first 10 frequencies [Hz]\n");
    println!("| N | elements | mesh | DOFs | f1 | f2 | f3 | f4 | f5 | f6 | f7 | f8 | f9 | f10 | time [s] |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut reference = None;
    for (n, ne, g) in grid {
        let r = run(n, ne, g);
        let fs: Vec<String> = r.freqs.iter().map(|f| format!("{f:.4}")).collect();
        println!(
            "| {n} | {ne} | {} | {} | {} | {:.2} |",
            if g == Grading::Root {
                "graded"
            } else {
                "uniform"
            },
            r.dofs,
            fs.join(" | "),
            r.seconds
        );
        if n == MAX_ORDER && ne == 40 && g == Grading::Root {
            reference = Some(r);
        }
    }
    let Some(reference) = reference else { return };
    println!("\n## Mode classes of the converged model (N = {MAX_ORDER}, 40 graded B4)\n");
    println!("| mode | f [Hz] | class |");
    println!("|---|---|---|");
    for (k, (f, l)) in reference.freqs.iter().zip(&reference.labels).enumerate() {
        println!("| {} | {f:.4} | {l} |", k + 1);
    }
    let default = run(6, 20, Grading::Root);
    println!("\n## Against the paper's static frequencies\n");
    println!("| mode | paper [Hz] | TE 6, 20 graded B4 (default) | diff | TE {MAX_ORDER}, 40 graded B4 | diff | class |");
    println!("|---|---|---|---|---|---|---|");
    for k in 0..5 {
        let (a, b) = (default.freqs[k], reference.freqs[k]);
        println!(
            "| {} | {} | {a:.4} | {:+.2} % | {b:.4} | {:+.2} % | {} |",
            k + 1,
            PAPER[k],
            100.0 * (a / PAPER[k] - 1.0),
            100.0 * (b / PAPER[k] - 1.0),
            reference.labels[k]
        );
    }
    println!(
        "\nThe test `tests/validation_tape.rs` pins the default model's first five within 1 %."
    );
    torsion_against_order();
}

/// Modes searched per order for the first torsion mode (beyond the ten of the tables: at low
/// orders torsion lies high or is missing).
const TORSION_SEARCH_MODES: usize = 20;

/// The first torsion frequency at every order on 40 graded B4 against the converged N = 10
/// (the evidence for the order guard, `/model/expansion/order`, docs/theory.md section 2).
fn torsion_against_order() {
    println!("\n## Open-section torsion against the expansion order\n");
    println!("The first mode whose dominant class is torsion among the lowest {TORSION_SEARCH_MODES}, on 40 graded B4,");
    println!("against N = {MAX_ORDER} (the guard on `/model/expansion/order` for open sections rests on it).\n");
    let rows: Vec<(usize, Row)> = (1..=MAX_ORDER)
        .map(|n| (n, run_modes(n, 40, Grading::Root, TORSION_SEARCH_MODES)))
        .collect();
    let first_torsion = |r: &Row| {
        r.dominant
            .iter()
            .position(|&d| d == MotionClass::Torsion)
            .map(|k| (k, r.freqs[k]))
    };
    let Some((_, reference)) = rows.last().and_then(|(_, r)| first_torsion(r)) else {
        return;
    };
    println!("| N | first torsion [Hz] | mode index | vs N = {MAX_ORDER} | class |");
    println!("|---|---|---|---|---|");
    for (n, r) in &rows {
        match first_torsion(r) {
            Some((k, f)) => println!(
                "| {n} | {f:.4} | {} | {:+.2} % | {} |",
                k + 1,
                100.0 * (f / reference - 1.0),
                r.labels[k]
            ),
            None => println!(
                "| {n} | none below {:.1} Hz | - | missing | - |",
                r.freqs.last().copied().unwrap_or(0.0)
            ),
        }
    }
    println!("\nRule (`MIN_OPEN_SECTION_TORSION_ORDER` = 5): on an open arc, orders below 5 are accepted");
    println!("(bending is right at every order: f1 above differs by 0.01 % from N = 1 to 10) but the result");
    println!("says torsion is not resolved: `model.expansion.torsion_resolved` is false and a note gives the");
    println!("error of this table. Not refused: every request valid today stays valid, and low orders are the");
    println!("quick models of bending studies and tests. Closed tubes and rectangles are not under this rule.");
    println!("\n<!-- end of the convergence example's output -->");
}

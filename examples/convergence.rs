//! Convergence study of the paper's boom (issue 2), printed as the Markdown of
//! `docs/validation.md`:
//!
//! `cargo run --release --example convergence > docs/validation.md`

#![allow(clippy::needless_range_loop)]

use boomcuf::analysis::inspect::classify_modes;
use boomcuf::analysis::validate::MAX_ORDER;
use boomcuf::solver::ordinals;
use boomcuf::solver::EigenOptions;
use boomcuf::solver::Grading;
use boomcuf::solver::{BeamModel, ModelSpec};
use std::f64::consts::PI;

const PAPER: [f64; 5] = [3.134, 5.535, 14.09, 18.01, 19.67];

fn spec(order: usize, elements: usize, grading: Grading) -> ModelSpec {
    ModelSpec::paper_boom(order, elements, grading)
}

struct Row {
    freqs: Vec<f64>,
    labels: Vec<String>,
    dofs: usize,
    seconds: f64,
}

fn run(order: usize, elements: usize, grading: Grading) -> Row {
    let t = std::time::Instant::now();
    let model = BeamModel::build(&spec(order, elements, grading)).expect("model");
    let modes = model
        .modes(&EigenOptions {
            modes: 10,
            ..Default::default()
        })
        .expect("modes");
    let classes = classify_modes(&model, &modes.vectors);
    let ords = ordinals(&classes);
    Row {
        freqs: modes.omega2.iter().map(|w| w.sqrt() / (2.0 * PI)).collect(),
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
    println!("# Validation: the paper's tape boom, non-rotating\n");
    println!("Produced by `cargo run --release --example convergence > docs/validation.md`");
    println!("(every number below comes from that run). Boom: L = 1.2 m, r1 = 13.3 mm,");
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
}

//! Convergence of the paper's boom with a tip body: Taylor order x element
//! count x grading, the undamped frequencies of the spinning system at 0 and 20 rad/s,
//! printed as the Markdown section "Tip body: convergence with the mesh" of
//! `docs/validation.md`:
//!
//! `cargo run --release --example convergence_tip`

use boomcuf::analysis::inspect::{base_radius_m, model_spec, tip_body};
use boomcuf::solver::{
    BeamModel, EigenOptions, Grading, Hub, Prestress, SpinSetup, SpinningSystem,
};
use boomcuf::studies::paper::request;
use nalgebra::Vector3;
use std::f64::consts::PI;

/// Spin rates of the table [rad/s].
const SPINS: [f64; 2] = [0.0, 20.0];
/// Modes per spin rate.
const MODES: usize = 5;

fn frequencies(omega: f64, order: usize, elements: usize, grading: Grading) -> (Vec<f64>, usize) {
    let req = request(omega, 0.0, 2);
    let mut spec = model_spec(&req);
    spec.order = order;
    spec.elements = elements;
    spec.grading = grading;
    let model = BeamModel::build(&spec).expect("model");
    let setup = SpinSetup {
        hub: Hub {
            base_radius_m: base_radius_m(&req),
            axis: Vector3::x(),
        },
        tip: tip_body(&req, model.boom_mass_kg()),
        prestress: Prestress::Consistent,
    };
    let sys = SpinningSystem::assemble(&model, &setup, faer::Par::Seq).expect("system");
    let mut out = Vec::new();
    for spin in SPINS {
        let modes = sys
            .undamped_modes(spin, &EigenOptions::default().with_modes(MODES))
            .expect("modes");
        out.extend(modes.omega2.iter().map(|w| w.max(0.0).sqrt() / (2.0 * PI)));
    }
    (out, sys.dim())
}

fn name(g: Grading) -> &'static str {
    match g {
        Grading::Uniform => "uniform",
        Grading::Root => "root",
        Grading::Ends => "ends",
    }
}

fn main() {
    // As the `boomcuf` binary does: freed memory kept for the next solve (src/heap.rs).
    boomcuf::heap::keep_freed_memory();
    // N = 10 appears as the reference only (its rows at 10-40 elements cost more than the
    // whole table on the shared 2-core machine; N = 8 on 80 is within 0.014 % of it).
    let orders = [6, 8];
    let counts = [10, 20, 40, 80];
    let gradings = [Grading::Root, Grading::Ends];
    println!("## Tip body: convergence with the mesh\n");
    println!("Produced by `cargo run --release --example convergence_tip`. The paper's boom with");
    println!("its tip body (a 20 mm cube of mass omega m_B on a rigid end section), consistent");
    println!("prestress, delta = 0: the undamped frequencies of `K(Omega) phi = w^2 M phi` at 0");
    println!("and 20 rad/s. `root`: ends at L (e/n)^2; `ends`: mirrored at both ends, 2 L (e/n)^2");
    println!("up to the middle. Deviation: the largest of the ten frequencies from the reference");
    println!("(N = 10, 80 elements, `ends`).\n");
    for omega in [1.0] {
        let reference = frequencies(omega, 10, 80, Grading::Ends).0;
        println!("### omega = {omega}\n");
        println!("| N | elements | grading | DOFs | f1..f5 at 0 rad/s [Hz] | f1..f5 at 20 rad/s [Hz] | largest deviation | mode |");
        println!("|---|---|---|---|---|---|---|---|");
        for &n in &orders {
            for &ne in &counts {
                for &g in &gradings {
                    let (f, dofs) = if n == 10 && ne == 80 && g == Grading::Ends {
                        (reference.clone(), 0)
                    } else {
                        frequencies(omega, n, ne, g)
                    };
                    let dev: Vec<f64> =
                        f.iter().zip(&reference).map(|(a, b)| (a - b) / b).collect();
                    let (worst, k) = dev
                        .iter()
                        .enumerate()
                        .map(|(k, d)| (d.abs(), k))
                        .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a });
                    let fmt = |s: &[f64]| {
                        s.iter()
                            .map(|x| format!("{x:.4}"))
                            .collect::<Vec<_>>()
                            .join(" / ")
                    };
                    let dofs = if dofs == 0 {
                        "reference".to_string()
                    } else {
                        dofs.to_string()
                    };
                    println!(
                        "| {n} | {ne} | {} | {dofs} | {} | {} | {:+.3} % | {} at {} rad/s |",
                        name(g),
                        fmt(&f[..MODES]),
                        fmt(&f[MODES..]),
                        100.0 * dev[k].signum() * worst,
                        k % MODES + 1,
                        SPINS[k / MODES]
                    );
                }
            }
        }
        println!();
    }
}

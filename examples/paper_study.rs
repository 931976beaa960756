#![allow(clippy::needless_range_loop)]
//! The seed paper's study, reproduced: tip-mass ratio omega in {0, 1, 5}, base-radius ratio
//! delta in {0, 1, 2, 3}, spin 0-20 rad/s (201 points), first 5 frequencies; Campbell plots;
//! the reduced-basis error against full-order solves; the prestress models compared.
//!
//! `cargo run --release --example paper_study > docs/paper-reproduction.md`
//! (writes the plots to `docs/img/`; timings go to stderr).

use boomcuf::analysis::request::TipLoadInput;
use boomcuf::analysis::request::{PrestressModel, SpinInput};
use boomcuf::analysis::run::{model_spec, reduced_system};
use boomcuf::analysis::{paper_preset, run, AnalysisRequest, AnalysisResult, RunSettings};
use boomcuf::solver::gyroscopic::full_order_qep;
use boomcuf::solver::model::BeamModel;
use plotters::prelude::*;
use std::f64::consts::PI;
use std::time::Instant;

const OMEGAS: [f64; 3] = [0.0, 1.0, 5.0];
const DELTAS: [f64; 4] = [0.0, 1.0, 2.0, 3.0];

fn request(omega: f64, delta: f64, points: usize) -> AnalysisRequest {
    let mut r = paper_preset();
    r.tip_load = (omega > 0.0).then(|| TipLoadInput {
        mass_ratio: Some(omega),
        ..TipLoadInput::default()
    });
    r.hub.base_radius_ratio = Some(delta);
    r.spin = SpinInput {
        from_rad_s: Some(0.0),
        to_rad_s: Some(20.0),
        steps: Some(points),
        values_rad_s: None,
    };
    r
}

fn freqs(r: &AnalysisResult, point: usize) -> Vec<f64> {
    r.spin_points[point]
        .modes
        .iter()
        .map(|m| m.frequency_hz)
        .collect()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all("docs/img")?;
    let configs: Vec<(f64, f64)> = OMEGAS
        .iter()
        .flat_map(|&w| DELTAS.iter().map(move |&d| (w, d)))
        .collect();

    // The full study: 12 configurations on two worker threads (single-threaded solves).
    let t0 = Instant::now();
    let mut results: Vec<Option<(AnalysisResult, f64)>> = vec![None; configs.len()];
    std::thread::scope(|scope| {
        let chunks: Vec<Vec<usize>> = (0..2)
            .map(|w| (0..configs.len()).filter(|i| i % 2 == w).collect())
            .collect();
        let handles: Vec<_> = chunks
            .into_iter()
            .map(|idx| {
                let configs = &configs;
                scope.spawn(move || {
                    idx.into_iter()
                        .map(|i| {
                            let t = Instant::now();
                            let (w, d) = configs[i];
                            let r = run(&request(w, d, 201)).expect("analysis");
                            (i, r, t.elapsed().as_secs_f64())
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        for h in handles {
            for (i, r, t) in h.join().expect("worker") {
                results[i] = Some((r, t));
            }
        }
    });
    let study_seconds = t0.elapsed().as_secs_f64();
    let results: Vec<(AnalysisResult, f64)> = results.into_iter().flatten().collect();
    let get = |w: f64, d: f64| -> &AnalysisResult {
        let i = configs.iter().position(|c| *c == (w, d)).expect("config");
        &results[i].0
    };

    println!("# The seed paper's study, reproduced\n");
    println!("Produced by `cargo run --release --example paper_study > docs/paper-reproduction.md` \
        (plots in `docs/img/`). Model: the paper's boom (L = 1.2 m, r1 = 13.3 mm, theta = 1.85 rad, \
        h = 0.1 mm, steel), TE 6 on 20 root-graded B4 elements, consistent prestress, Coriolis on, \
        tip load a 20 mm cube of mass omega m_B (m_B = {:.4} g) on a rigid end section, spin axis x \
        (out of the rotation plane), 201 spin rates 0-20 rad/s. No parameter was tuned to the paper.\n",
        get(0.0, 0.0).model.boom_mass_kg * 1e3);

    // Static frequencies.
    let paper_static = [3.134, 5.535, 14.09, 18.01, 19.67];
    let f00 = freqs(get(0.0, 0.0), 0);
    println!("## 1. Non-rotating boom, no tip load\n");
    println!("| mode | paper [Hz] | ours [Hz] | difference | ours: class |");
    println!("|---|---|---|---|---|");
    for k in 0..5 {
        println!(
            "| {} | {} | {:.4} | {:+.2} % | {} |",
            k + 1,
            paper_static[k],
            f00[k],
            100.0 * (f00[k] / paper_static[k] - 1.0),
            get(0.0, 0.0).spin_points[0].modes[k].class.label
        );
    }

    // Tip load omega = 1 lowering.
    let paper_drop = [55.07, 47.52, 54.13, 28.82, 24.50];
    let f10 = freqs(get(1.0, 0.0), 0);
    println!("\n## 2. Tip load omega = 1, non-rotating: drop of each frequency\n");
    println!("| mode | paper drop | ours [Hz] | our drop (same order) | ours: class |");
    println!("|---|---|---|---|---|");
    for k in 0..5 {
        println!(
            "| {} | {} % | {:.4} | {:.2} % | {} |",
            k + 1,
            paper_drop[k],
            f10[k],
            100.0 * (1.0 - f10[k] / f00[k]),
            get(1.0, 0.0).spin_points[0].modes[k].class.label
        );
    }

    // Base radius rise.
    let paper_rise = [53.15, 91.89, 123.88];
    let base = freqs(get(0.0, 0.0), 200)[0];
    println!("\n## 3. omega = 0, Omega = 20 rad/s: rise of the first frequency with delta\n");
    println!("| delta | paper rise | ours f1 [Hz] | our rise | difference |");
    println!("|---|---|---|---|---|");
    println!("| 0 | - | {base:.4} | - | - |");
    for (k, d) in [1.0, 2.0, 3.0].iter().enumerate() {
        let f = freqs(get(0.0, *d), 200)[0];
        let rise = 100.0 * (f / base - 1.0);
        println!(
            "| {d} | {} % | {f:.4} | {rise:.2} % | {:+.2} points |",
            paper_rise[k],
            rise - paper_rise[k]
        );
    }

    // Critical speeds.
    println!("\n## 4. Critical velocities\n");
    println!(
        "Paper (section 9 of theory.md; its text is internally inconsistent): omega = 1: 10.2 \
        (delta 0), 13.2 (delta 1), above 20 (delta 2, 3) rad/s; omega = 5: 4.4 (delta 0), 4.6 \
        (delta 1) rad/s.\n"
    );
    println!("| omega | delta | divergence speeds [rad/s] | EO 1 crossings [rad/s] | EO 2 crossings [rad/s] | unstable ranges |");
    println!("|---|---|---|---|---|---|");
    for &(w, d) in &configs {
        let r = get(w, d);
        let c = &r.critical_speeds;
        let eo = |k: u32| -> String {
            let v: Vec<String> = c
                .resonances
                .iter()
                .filter(|x| x.engine_order == k)
                .map(|x| format!("{:.3} ({})", x.spin_rad_s, x.label))
                .collect();
            if v.is_empty() {
                "none".into()
            } else {
                v.join(", ")
            }
        };
        let un: Vec<String> = c
            .instability_ranges
            .iter()
            .map(|x| format!("{:?} {:.1}-{:.1}", x.kind, x.from_rad_s, x.to_rad_s))
            .collect();
        println!(
            "| {w} | {d} | {} | {} | {} | {} |",
            divergence_cell(r, 3),
            eo(1),
            eo(2),
            if un.is_empty() {
                "none".into()
            } else {
                un.join(", ")
            }
        );
    }

    // Campbell tables (order curves) at a few spin rates.
    println!("\n## 5. Campbell data: first five frequencies [Hz] (order-sorted, rotating frame)\n");
    println!("| omega | delta | Omega = 0 | 5 | 10 | 15 | 20 rad/s |");
    println!("|---|---|---|---|---|---|---|");
    for &(w, d) in &configs {
        let r = get(w, d);
        let cells: Vec<String> = [0usize, 50, 100, 150, 200]
            .iter()
            .map(|&p| freq_cell(r, p, 5))
            .collect();
        println!("| {w} | {d} | {} |", cells.join(" | "));
    }
    println!();
    for &(w, d) in &configs {
        let name = format!("campbell_w{w}_d{d}.svg");
        plot(&format!("docs/img/{name}"), get(w, d), w, d)?;
        println!("![Campbell diagram, omega = {w}, delta = {d}](img/{name})");
    }

    // Prestress models.
    println!("\n## 6. Analytic vs consistent prestress (omega = 0, delta = 0, Omega = 20 rad/s)\n");
    let mut an = request(0.0, 0.0, 2);
    an.model.prestress = PrestressModel::Analytic;
    let ra = run(&an)?;
    let rc = run(&request(0.0, 0.0, 2))?;
    println!("| mode | class | analytic [Hz] | consistent [Hz] | spin rise, analytic | spin rise, consistent |");
    println!("|---|---|---|---|---|---|");
    for k in 0..5 {
        let (a0, a1) = (
            ra.spin_points[0].modes[k].frequency_hz,
            ra.spin_points[1].modes[k].frequency_hz,
        );
        let (c0, c1) = (
            rc.spin_points[0].modes[k].frequency_hz,
            rc.spin_points[1].modes[k].frequency_hz,
        );
        println!(
            "| {} | {} | {a1:.5} | {c1:.5} | {:+.5} Hz | {:+.5} Hz |",
            k + 1,
            rc.spin_points[1].modes[k]
                .class
                .label
                .split(" (")
                .next()
                .unwrap_or(""),
            a1 - a0,
            c1 - c0
        );
    }

    // The tip load's shape.
    println!("\n## 7. The tip load's shape (omega = 1, delta = 0)\n");
    println!(
        "The paper does not give the load's size. Its own centrifugal torsional stiffness is \
        Omega^2 m (h_F^2 - w_F^2) / 12 (w_F along the spin axis x, h_F in the rotation plane z): \
        zero for the default cube, negative for a box wide along x.\n"
    );
    println!("| box l_F x w_F x h_F [mm] | f1, f2, f3 at 0 rad/s [Hz] | at 10 rad/s [Hz] | divergence speeds [rad/s] |");
    println!("|---|---|---|---|");
    for (name, size) in [
        ("20 x 20 x 20 (default)", [0.02, 0.02, 0.02]),
        ("10 x 100 x 10", [0.01, 0.1, 0.01]),
        ("10 x 10 x 100", [0.01, 0.01, 0.1]),
    ] {
        let mut req = request(1.0, 0.0, 41);
        if let Some(t) = req.tip_load.as_mut() {
            t.size = boomcuf::analysis::request::TipSizeInput {
                along_y_m: size[0],
                along_x_m: size[1],
                along_z_m: size[2],
            };
        }
        let r = run(&req)?;
        println!(
            "| {name} | {} | {} | {} |",
            freq_cell(&r, 0, 3),
            freq_cell(&r, 20, 3),
            divergence_cell(&r, 4)
        );
    }

    // Reduced basis vs full-order, and the baseline cost.
    println!("\n## 8. Reduced basis against full-order solves\n");
    let mut worst = 0.0f64;
    let mut full_seconds = 0.0;
    let mut full_solves = 0;
    for &(w, d) in &configs {
        let req = request(w, d, 201);
        let model = BeamModel::build(&model_spec(&req))?;
        let solved = reduced_system(&req, &model, &RunSettings::default())?;
        for spin in [0.0, 10.0, 20.0] {
            let (red, _) = solved.rb.solve(spin, true)?;
            let t = Instant::now();
            let Ok(full) = full_order_qep(&solved.sys, spin, true, 10, faer::Par::Seq) else {
                println!("- omega {w}, delta {d}, {spin} rad/s: K indefinite, no full-order check");
                continue;
            };
            full_seconds += t.elapsed().as_secs_f64();
            full_solves += 1;
            for k in 0..10 {
                let e = (red[k].omega() - full[k].0.im).abs() / full[k].0.im;
                worst = worst.max(e);
            }
        }
    }
    let per_full = full_seconds / full_solves.max(1) as f64;
    println!("Checked points: Omega = 0, 10, 20 rad/s in each of the 12 configurations, 10 modes \
        each, against a full-order shift-invert Arnoldi solve of the linearized gyroscopic problem \
        (5,040 + 6 DOFs). Largest relative frequency difference: **{worst:.2e}** (target < 1e-3).\n");
    let study_sum: f64 = results.iter().map(|r| r.1).sum();
    println!("## 9. Cost\n");
    println!("| what | time |");
    println!("|---|---|");
    println!("| full study, 12 configurations x 201 spin rates, 2 worker threads | {study_seconds:.2} s |");
    println!("| sum of the 12 single-threaded analyses | {study_sum:.2} s (mean {:.2} s per 201-point sweep) |", study_sum / 12.0);
    println!(
        "| one full-order gyroscopic solve (10 modes) | {per_full:.3} s (mean of {full_solves}) |"
    );
    println!("| baseline: full-order solve at every spin rate, 12 x 201 points | {:.0} s (= {full_solves}-solve mean x 2412) |", per_full * 2412.0);
    println!(
        "| speed-up of the reduced basis over that baseline | {:.0}x |",
        per_full * 2412.0 / study_sum
    );
    println!("{}", EXPLANATION);
    eprintln!("study {study_seconds:.2} s, worst reduced error {worst:.2e}");
    Ok(())
}

/// The first `n` frequencies of a spin point, `a / b / c` [Hz].
fn freq_cell(r: &AnalysisResult, point: usize, n: usize) -> String {
    freqs(r, point)[..n]
        .iter()
        .map(|f| format!("{f:.3}"))
        .collect::<Vec<_>>()
        .join(" / ")
}

/// The divergence speeds with their class, `digits` decimals [rad/s].
fn divergence_cell(r: &AnalysisResult, digits: usize) -> String {
    let div: Vec<String> = r
        .critical_speeds
        .divergence
        .iter()
        .map(|d| {
            format!(
                "{:.digits$} ({})",
                d.spin_rad_s,
                d.label.split(" (").next().unwrap_or("")
            )
        })
        .collect();
    if div.is_empty() {
        "none below 20".into()
    } else {
        div.join(", ")
    }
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

const EXPLANATION: &str = r#"
## 10. The differences, explained

* **Static frequencies (table 1)** agree within 0.31 %: the same physics (steel is the
  documented material choice; the paper does not state its material). The residual is the
  paper's coarser model; ours is converged (docs/validation.md).
* **Tip load omega = 1 (table 2).** The first drop (56.2 % against 55.07 %) is close to the
  Euler-Bernoulli tip-mass value (55 %); the others differ by 2-5 points. The paper does not
  give the load's size and extrapolates the last two nodes' displacement into the load (its
  eq. 8), which makes its answer mesh-dependent; we model a rigid 20 mm cube on a rigid end
  section (theory.md section 5). The torsion modes (orders 2 and 4) depend on the load's
  rotary inertia about the boom axis, which the paper's point-like load does not have: that
  is where the largest differences are (52.2 % against 47.5 %).
* **Base radius (table 3)** is reproduced within 0.25 percentage points. It holds only with
  the weak bending direction in the rotation plane (the default orientation, theory.md
  section 1): the first mode is in-plane bending, stiffened by the centrifugal tension and
  softened by -Omega^2.
* **Critical velocities (table 4).** With the default cube there is **no divergence** below
  20 rad/s in any configuration: every branch stays stable, which the structure-preserving
  solve states without spurious real parts. The paper's "frequencies dropping to about zero"
  are best matched by **resonance crossings** of the first branches with engine-order lines,
  i.e. where the frequency seen in a frame rotating at a multiple of the spin rate vanishes:
  omega = 1, delta = 0: EO 1 crossing of in-plane bending at 9.53 rad/s (paper 10.2);
  omega = 0, delta = 1: EO 2 crossing at 13.10 rad/s (paper's 13.2, quoted for omega = 1);
  omega = 5, delta = 0: EO 1 crossing at 4.63 rad/s and EO 2 crossing of torsion at 4.54 rad/s
  (paper 4.4); omega = 5, delta = 1: EO 2 crossings at 2.59 and 5.26 rad/s (paper 4.6). For
  delta = 2, 3 with omega = 1 the EO 1 line is never crossed (paper: "above 20 rad/s"). The
  paper's numbers are qualitative (its text contradicts itself, theory.md section 9); ours
  come from the physics with nothing tuned.
* **A real divergence** appears when the tip body is wider along the spin axis than in the
  rotation plane: its own centrifugal torsional stiffness Omega^2 m (h_F^2 - w_F^2) / 12 is then
  negative. `boomcuf preset paper --tip-mass-ratio 1 --tip-size 0.01,0.1,0.01 --spin 0:20:81`
  diverges in torsion at 6.0035 rad/s (table 7); the speed from the pencil equals the zero of
  the branch on the sweep (tests/validation_spinning.rs). Turned by 90 degrees (wide in the
  rotation plane) the same box stiffens torsion instead. The paper's load size is unknown, so
  this is one plausible reading of its divergences; we keep the neutral cube as the default.
* **Prestress models (table 6).** The consistent model adds the section's self-balanced
  stress from the in-plane centrifugal load, a torsional stiffness +rho Omega^2 <z^2> per unit
  length that the analytic model lacks: the first torsion frequency rises 0.348 Hz from 0 to
  20 rad/s instead of 0.310 Hz, the analytic model under-predicting the rise by 11 % (theory.md
  section 4 measured about 11 % against a converged shell model); the bending modes agree to
  1e-5 Hz. For the tip load, the static solve applies the body's pull
  as beam-theory tractions on a free tip section: through the rigid end section its ~1 mm
  Poisson boundary layer smeared over a 6 cm element added a spurious, mesh-dependent
  torsional stiffness (+290 % on the first torsion frequency at 5 rad/s for a 0.1 m wide box,
  halving with each mesh doubling).
"#;

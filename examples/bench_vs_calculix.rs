//! Cross-check of boomcuf against CalculiX (ccx 2.20) on the paper's boom: frequencies,
//! a ccx mesh-convergence study, the tip-body modelling, and the cost of a Campbell curve.
//!
//! `cargo run --release --example bench_vs_calculix` (needs `ccx` on PATH, or BOOMCUF_CCX;
//! without it, prints a note and exits 0). Both codes run single-threaded. Output: Markdown.

use boomcuf::analysis::request::{SpinInput, TipLoadInput};
use boomcuf::analysis::{paper_preset, run, AnalysisRequest};
use boomcuf::export::calculix::{write_deck, DeckOptions};
use boomcuf::export::ccx_run::{find_ccx, run_deck, run_deck_two_pass, CcxRun};
use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

const SPINS_RAD_S: [f64; 3] = [0.0, 10.0, 20.0];
/// Modes compared; the decks ask ccx for more (its Coriolis step can miss one).
const MODES: usize = 5;
const CCX_MODES: usize = 10;

fn request(tip: bool, poisson: Option<f64>) -> AnalysisRequest {
    let mut r = paper_preset();
    r.tip_load = tip.then(TipLoadInput::default);
    if let Some(nu) = poisson {
        r.material.poisson_ratio = nu;
    }
    r.spin = SpinInput {
        values_rad_s: Some(SPINS_RAD_S.to_vec()),
        ..SpinInput::default()
    };
    r.output.modes = MODES;
    r
}

fn ccx_opts() -> DeckOptions {
    DeckOptions {
        modes: Some(CCX_MODES),
        ..DeckOptions::default()
    }
}

/// Runs every deck of `req` with `opts` (two-pass: with the rigid joint's geometric stiffness;
/// one-pass: the deck as written); returns the runs in spin order.
fn run_ccx(
    ccx: &Path,
    dir: &Path,
    req: &AnalysisRequest,
    opts: &DeckOptions,
    two_pass: bool,
) -> Result<(Vec<CcxRun>, String), String> {
    let deck = write_deck(req, opts).map_err(|e| e.to_string())?;
    let m = &deck.mesh;
    let mesh = format!(
        "{} {} ({} along x {} across), {} boom nodes{}",
        m.boom_elements,
        m.element_type,
        m.counts.along,
        m.counts.across,
        m.boom_nodes,
        if m.tip_elements > 0 {
            format!(", tip block {} C3D20R", m.tip_elements)
        } else {
            String::new()
        }
    );
    let runs = deck
        .files
        .iter()
        .map(|f| {
            if two_pass {
                run_deck_two_pass(ccx, dir, f, 1)
            } else {
                run_deck(ccx, dir, f, 1)
            }
            .map_err(|e| e.to_string())
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok((runs, mesh))
}

fn fmt_list(v: &[f64]) -> String {
    v.iter()
        .map(|f| format!("{f:.4}"))
        .collect::<Vec<_>>()
        .join(" / ")
}

/// Ambiguity of matching mode `k` by order: a neighbour within 1 % in either code.
fn ambiguous(a: &[f64], b: &[f64], k: usize) -> bool {
    let close = |v: &[f64]| {
        let f = v[k];
        (k > 0 && (f - v[k - 1]).abs() < 0.01 * f)
            || (k + 1 < v.len() && (v[k + 1] - f).abs() < 0.01 * f)
    };
    close(a) || close(b)
}

struct CaseTimes {
    name: &'static str,
    ccx_per_point_s: f64,
    boomcuf_points_s: f64,
}

fn compare(
    ccx: &Path,
    dir: &Path,
    name: &'static str,
    req: &AnalysisRequest,
) -> Result<CaseTimes, String> {
    let t = Instant::now();
    let ours = run(req).map_err(|e| e.to_string())?;
    let boomcuf_points_s = t.elapsed().as_secs_f64();
    let (runs, mesh) = run_ccx(ccx, dir, req, &ccx_opts(), true)?;
    let tip = req.tip_load.is_some();
    // With a tip body, also the deck as written (one pass, no joint correction).
    let plain = if tip {
        Some(run_ccx(ccx, dir, req, &ccx_opts(), false)?.0)
    } else {
        None
    };
    println!("### {name}\n\nccx mesh: {mesh}.\n");
    if tip {
        println!("ccx [Hz]: two-pass run, the rigid joint's geometric stiffness added; one-pass: the deck as written.\n");
        println!("| spin [rad/s] | mode | boomcuf [Hz] | boomcuf class | ccx [Hz] | difference | ccx one-pass [Hz] | difference | note |");
        println!("|---|---|---|---|---|---|---|---|---|");
    } else {
        println!(
            "| spin [rad/s] | mode | boomcuf [Hz] | boomcuf class | ccx [Hz] | difference | note |"
        );
        println!("|---|---|---|---|---|---|---|");
    }
    let mut notes = Vec::new();
    for (i, (p, r)) in ours.spin_points.iter().zip(&runs).enumerate() {
        let a: Vec<f64> = p.modes.iter().map(|m| m.frequency_hz).collect();
        let b = r.frequencies.best_hz();
        if p.spin_rad_s > 0.0 && r.frequencies.gyroscopic_hz.len() < CCX_MODES {
            notes.push(format!(
                "at {} rad/s the Coriolis step returned {} of {CCX_MODES} modes",
                p.spin_rad_s,
                r.frequencies.gyroscopic_hz.len()
            ));
        }
        // ccx's Coriolis step can skip a member of a close pair and return a higher mode in
        // its place: every compared undamped mode should have a gyroscopic one within 1 %.
        let g = &r.frequencies.gyroscopic_hz;
        if !g.is_empty() {
            for &u in r.frequencies.undamped_hz.iter().take(MODES) {
                if !g.iter().any(|&x| (x - u).abs() < 0.01 * u) {
                    notes.push(format!(
                        "at {} rad/s the Coriolis step has no mode near the undamped {u:.4} Hz: the order match below is off from there",
                        p.spin_rad_s
                    ));
                }
            }
        }
        for (k, m) in p.modes.iter().enumerate() {
            let (fc, diff, note) = match b.get(k) {
                Some(&fc) => {
                    let amb = k < b.len() && ambiguous(&a, b, k);
                    (
                        format!("{fc:.4}"),
                        format!("{:+.2} %", 100.0 * (fc - m.frequency_hz) / m.frequency_hz),
                        if amb {
                            "close modes: order match ambiguous"
                        } else {
                            ""
                        },
                    )
                }
                None => ("-".into(), "-".into(), "missing in ccx"),
            };
            let label: String = m.class.label.split(" (").next().unwrap_or("").to_string();
            let one_pass = plain
                .as_ref()
                .and_then(|runs| runs.get(i))
                .and_then(|r| r.frequencies.best_hz().get(k).copied())
                .map(|f| {
                    format!(
                        " {f:.4} | {:+.2} % |",
                        100.0 * (f - m.frequency_hz) / m.frequency_hz
                    )
                })
                .unwrap_or_default();
            println!(
                "| {} | {} | {:.4} | {} | {} | {} |{} {} |",
                p.spin_rad_s,
                k + 1,
                m.frequency_hz,
                label,
                fc,
                diff,
                one_pass,
                note
            );
        }
    }
    for n in notes {
        println!("\nNote: {n}.");
    }
    if let Some(k) = runs.last().and_then(|r| r.joint_stiffness) {
        println!(
            "\nThe joint's geometric stiffness at {} rad/s (diagonal, about x, y, z): {:.3e}, {:.3e}, {:.3e} N m/rad.",
            SPINS_RAD_S[SPINS_RAD_S.len() - 1],
            k[0][0],
            k[1][1],
            k[2][2]
        );
    }
    let ccx_total: f64 = runs.iter().map(|r| r.wall_time_s).sum();
    let per_point: Vec<String> = runs
        .iter()
        .zip(SPINS_RAD_S)
        .map(|(r, w)| format!("{w} rad/s: {:.2} s", r.wall_time_s))
        .collect();
    println!(
        "\nTimes{}: ccx {} (total {:.2} s); boomcuf {:.2} s for the {} points together ({:.3} s per point).\n",
        if tip { " (ccx two-pass)" } else { "" },
        per_point.join(", "),
        ccx_total,
        boomcuf_points_s,
        SPINS_RAD_S.len(),
        boomcuf_points_s / SPINS_RAD_S.len() as f64
    );
    // A spinning point costs ccx three steps; the mean over the spinning points is the cost of
    // a Campbell-curve point.
    let spinning: Vec<f64> = runs
        .iter()
        .zip(SPINS_RAD_S)
        .filter(|(_, w)| *w > 0.0)
        .map(|(r, _)| r.wall_time_s)
        .collect();
    Ok(CaseTimes {
        name,
        ccx_per_point_s: spinning.iter().sum::<f64>() / spinning.len().max(1) as f64,
        boomcuf_points_s,
    })
}

fn convergence(ccx: &Path, dir: &Path, tip: bool, spin_rad_s: f64) -> Result<(), String> {
    let mut req = request(tip, None);
    req.spin = SpinInput {
        values_rad_s: Some(vec![spin_rad_s]),
        ..SpinInput::default()
    };
    let ours = run(&req).map_err(|e| e.to_string())?;
    let a: Vec<f64> = ours.spin_points[0]
        .modes
        .iter()
        .map(|m| m.frequency_hz)
        .collect();
    println!(
        "### {}, {spin_rad_s} rad/s\n",
        if tip {
            "tip body (two-pass)"
        } else {
            "bare boom"
        }
    );
    println!("| mesh (along x across) | nodes | f1..f5 [Hz] | largest change to the finest | largest difference to boomcuf | ccx time [s] |");
    println!("|---|---|---|---|---|---|");
    let meshes = [(20, 8), (40, 16), (80, 24)];
    let mut rows = Vec::new();
    for (along, across) in meshes {
        let opts = DeckOptions {
            elements_along: Some(along),
            elements_across: Some(across),
            ..ccx_opts()
        };
        let deck = write_deck(&req, &opts).map_err(|e| e.to_string())?;
        let r = run_deck_two_pass(ccx, dir, &deck.files[0], 1).map_err(|e| e.to_string())?;
        let f: Vec<f64> = r
            .frequencies
            .best_hz()
            .iter()
            .take(MODES)
            .copied()
            .collect();
        rows.push((along, across, deck.mesh.boom_nodes, f, r.wall_time_s));
    }
    let finest = rows.last().map(|r| r.3.clone()).unwrap_or_default();
    for (along, across, nodes, f, t) in &rows {
        let change = f
            .iter()
            .zip(&finest)
            .map(|(x, y)| ((x - y) / y).abs())
            .fold(0.0, f64::max);
        let vs = f
            .iter()
            .zip(&a)
            .map(|(x, y)| ((x - y) / y).abs())
            .fold(0.0, f64::max);
        println!(
            "| {along} x {across} | {nodes} | {} | {:.3} % | {:.3} % | {t:.2} |",
            fmt_list(f),
            100.0 * change,
            100.0 * vs
        );
    }
    println!(
        "\nboomcuf (TE 6, 20 graded B4): {}. Default ccx mesh: 40 x 16.\n",
        fmt_list(&a)
    );
    Ok(())
}

fn campbell_cost(cases: &[CaseTimes]) -> Result<(), String> {
    println!("## Cost of one Campbell curve (21 spin points, 0-20 rad/s, single-threaded)\n");
    println!("| case | ccx per spinning point [s] | ccx, 21 points [s] | boomcuf, whole 21-point sweep [s] | ratio |");
    println!("|---|---|---|---|---|");
    for c in cases {
        let mut req = request(c.name.contains("tip"), None);
        req.spin = paper_preset().spin;
        let t = Instant::now();
        run(&req).map_err(|e| e.to_string())?;
        let sweep = t.elapsed().as_secs_f64();
        let ccx = 21.0 * c.ccx_per_point_s;
        println!(
            "| {} | {:.2} | {:.1} | {:.2} | {:.0}x |",
            c.name,
            c.ccx_per_point_s,
            ccx,
            sweep,
            ccx / sweep
        );
        let _ = c.boomcuf_points_s;
    }
    println!();
    Ok(())
}

fn main() -> ExitCode {
    // As the `boomcuf` binary does: freed memory kept for the next solve (src/heap.rs).
    boomcuf::heap::keep_freed_memory();
    let Some(ccx) = find_ccx() else {
        println!(
            "ccx (CalculiX) is not on PATH: nothing to compare (apt-get install calculix-ccx)"
        );
        return ExitCode::SUCCESS;
    };
    let dir = match tempfile::tempdir() {
        Ok(d) => d,
        Err(e) => {
            eprintln!("cannot make a temporary directory: {e}");
            return ExitCode::from(1);
        }
    };
    let started = Instant::now();
    println!("# boomcuf vs CalculiX ({})\n", ccx.display());
    println!("boomcuf: TE 6, 20 B4 in the default grading (toward the root for the bare boom, toward both ends with the tip body), consistent prestress, Coriolis. ccx: default deck (S8R), linear static + perturbed *FREQUENCY ({} modes) + *COMPLEX FREQUENCY, CORIOLIS ({CCX_MODES} modes); modes matched by frequency order.\n", 2 * CCX_MODES);
    let result = (|| -> Result<(), String> {
        println!("## Frequencies\n");
        let bare = compare(&ccx, dir.path(), "bare boom", &request(false, None))?;
        let tip = compare(
            &ccx,
            dir.path(),
            "tip body (omega = 1, 20 mm cube)",
            &request(true, None),
        )?;
        let cases = [bare, tip];
        compare(
            &ccx,
            dir.path(),
            "tip body, nu = 0 (both codes)",
            &request(true, Some(0.0)),
        )?;
        println!("## ccx mesh convergence (S8R; along x across)\n");
        convergence(&ccx, dir.path(), false, 0.0)?;
        convergence(&ccx, dir.path(), true, 0.0)?;
        convergence(&ccx, dir.path(), true, 20.0)?;
        campbell_cost(&cases)?;
        Ok(())
    })();
    match result {
        Ok(()) => {
            eprintln!("done in {:.1} s", started.elapsed().as_secs_f64());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("bench_vs_calculix: {e}");
            ExitCode::from(1)
        }
    }
}

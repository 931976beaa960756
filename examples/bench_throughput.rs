//! Service throughput: which use of the cores finishes more analyses per second?
//!
//! * `sequential`: one job at a time, its linear algebra on all cores
//!   (`RunSettings { threads: cores }`; `boomcuf serve --solver-threads CORES`);
//! * `parallel`: `cores` jobs at a time, each single-threaded
//!   (`RunSettings { threads: 1 }`; `boomcuf serve --workers CORES`, the default).
//!
//! Usage (release build):
//!
//!     cargo run --release --example bench_throughput -- [--jobs N] [--spin FROM:TO:STEPS]
//!         [--order N] [--elements N] [--modes N] [--cores N]
//!
//! Defaults: the paper preset (TE 6, 20 graded B4, 10 modes), spin 0:20:21, jobs = 2 x cores.
//! Prints wall time and jobs/s for both modes and checks they computed the same frequencies.

use boomcuf::analysis::{paper_preset, run_with, validate, AnalysisRequest, Control, Limits};
use boomcuf::analysis::{request::SpinInput, RunSettings};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

struct Opts {
    jobs: usize,
    cores: usize,
    request: AnalysisRequest,
}

fn parse() -> Result<Opts, String> {
    let mut request = paper_preset();
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    let mut opts = Opts {
        jobs: 0,
        cores,
        request: paper_preset(),
    };
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut it = args.iter();
    while let Some(flag) = it.next() {
        let value = it
            .next()
            .ok_or_else(|| format!("{flag} needs a value"))?
            .as_str();
        let num = |v: &str| v.parse::<usize>().map_err(|e| format!("{flag} {v}: {e}"));
        match flag.as_str() {
            "--jobs" => opts.jobs = num(value)?,
            "--cores" => opts.cores = num(value)?,
            "--order" => request.model.expansion.order = num(value)?,
            "--elements" => request.model.elements.count = num(value)?,
            "--modes" => request.output.modes = num(value)?,
            "--spin" => {
                let p: Vec<&str> = value.split(':').collect();
                let [a, b, n] = p.as_slice() else {
                    return Err(format!("--spin {value}: expected FROM:TO:STEPS"));
                };
                let f = |v: &str| v.parse::<f64>().map_err(|e| format!("--spin {v}: {e}"));
                request.spin = SpinInput {
                    from_rad_s: Some(f(a)?),
                    to_rad_s: Some(f(b)?),
                    steps: Some(num(n)?),
                    values_rad_s: None,
                };
            }
            _ => return Err(format!("unknown flag {flag}")),
        }
    }
    if opts.jobs == 0 {
        opts.jobs = 2 * opts.cores;
    }
    validate(&request, &Limits::default()).map_err(|e| {
        e.iter()
            .map(|f| f.to_string())
            .collect::<Vec<_>>()
            .join("; ")
    })?;
    opts.request = request;
    Ok(opts)
}

/// Runs `jobs` copies on `workers` threads with `threads` each; returns (seconds, f1 of each).
fn measure(req: &AnalysisRequest, jobs: usize, workers: usize, threads: usize) -> (f64, Vec<f64>) {
    let next = AtomicUsize::new(0);
    let settings = RunSettings {
        threads,
        ..RunSettings::default()
    };
    let t0 = Instant::now();
    let f1: Vec<f64> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..workers)
            .map(|_| {
                s.spawn(|| {
                    let mut out = Vec::new();
                    while next.fetch_add(1, Ordering::SeqCst) < jobs {
                        let r = run_with(req, &settings, &mut |_| Control::Continue)
                            .expect("analysis failed");
                        let last = r.spin_points.last().expect("no spin point");
                        out.push(last.modes[0].frequency_hz);
                    }
                    out
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("worker panicked"))
            .collect()
    });
    (t0.elapsed().as_secs_f64(), f1)
}

fn main() {
    // As the `boomcuf` binary does: freed memory kept for the next solve (src/heap.rs).
    boomcuf::heap::keep_freed_memory();
    let opts = match parse() {
        Ok(o) => o,
        Err(e) => {
            eprintln!("bench_throughput: {e}");
            std::process::exit(2);
        }
    };
    let req = &opts.request;
    let points = req.spin.rates().len();
    println!(
        "model: TE {} / {} {:?} elements, {} DOFs, {} modes, {} spin points; {} jobs, {} cores",
        req.model.expansion.order,
        req.model.elements.count,
        req.model.elements.kind,
        boomcuf::analysis::validate::dof_count(req).unwrap_or(0),
        req.output.modes,
        points,
        opts.jobs,
        opts.cores
    );
    // Warm-up (page faults, rayon pool start).
    let _ = measure(req, 1, 1, opts.cores);
    let (t_seq, f_seq) = measure(req, opts.jobs, 1, opts.cores);
    let (t_par, f_par) = measure(req, opts.jobs, opts.cores, 1);
    let spread = f_seq
        .iter()
        .chain(&f_par)
        .map(|f| (f / f_seq[0] - 1.0).abs())
        .fold(0.0, f64::max);
    println!("{:<44} {:>9} {:>9}", "mode", "wall [s]", "jobs/s");
    println!(
        "{:<44} {:>9.2} {:>9.3}",
        format!("sequential: 1 job x {} threads", opts.cores),
        t_seq,
        opts.jobs as f64 / t_seq
    );
    println!(
        "{:<44} {:>9.2} {:>9.3}",
        format!("parallel: {} jobs x 1 thread", opts.cores),
        t_par,
        opts.jobs as f64 / t_par
    );
    println!(
        "parallel / sequential throughput: {:.2}; max |f1/f1_ref - 1| over all runs: {spread:.1e}",
        t_seq / t_par
    );
}

//! Benchmark of the non-rotating solve of the paper's boom: time split, DOFs, peak
//! memory, and the dense inverted-pencil solve of the same model as baseline.
//!
//! `cargo run --release --example bench_static [-- ORDER ELEMENTS REPEATS]`

use boomcuf::solver::Grading;
use boomcuf::solver::{BeamModel, ModelSpec};
use boomcuf::solver::{EigenMethod, EigenOptions};
use std::time::Instant;

#[path = "common/mod.rs"]
mod common;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// One build and sparse modal solve [s].
fn solve_seconds(spec: &ModelSpec) -> f64 {
    let t = Instant::now();
    let model = BeamModel::build(spec).expect("model");
    model
        .modes(&EigenOptions {
            modes: 10,
            force: Some(EigenMethod::SparseShiftInvertLanczos),
            ..Default::default()
        })
        .expect("modes");
    t.elapsed().as_secs_f64()
}

/// The calling thread's minor page faults so far (`/proc/thread-self/stat`, field 10), where
/// the system has it.
fn thread_minor_faults() -> Option<u64> {
    let stat = std::fs::read_to_string("/proc/thread-self/stat").ok()?;
    // Fields after the command name, which is in parentheses and may hold spaces.
    let rest = stat.rsplit_once(')')?.1;
    rest.split_whitespace().nth(7)?.parse().ok()
}

fn main() {
    // As the `boomcuf` binary does: freed memory kept for the next solve (src/heap.rs).
    boomcuf::heap::keep_freed_memory();
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let order = args.first().copied().unwrap_or(6);
    let elements = args.get(1).copied().unwrap_or(20);
    let repeats = args.get(2).copied().unwrap_or(5);
    let spec = ModelSpec::paper_boom(order, elements, Grading::Root);
    let (mut sec, mut asm, mut fac, mut it, mut tot) = (vec![], vec![], vec![], vec![], vec![]);
    let mut last = None;
    for _ in 0..repeats {
        let t = Instant::now();
        let model = BeamModel::build(&spec).expect("model");
        let modes = model
            .modes(&EigenOptions {
                modes: 10,
                force: Some(EigenMethod::SparseShiftInvertLanczos),
                ..Default::default()
            })
            .expect("modes");
        tot.push(t.elapsed().as_secs_f64());
        sec.push(model.timings.section_seconds);
        asm.push(model.timings.assembly_seconds);
        fac.push(modes.factor_seconds);
        it.push(modes.iterate_seconds);
        last = Some((model, modes));
    }
    let Some((model, sparse)) = last else { return };
    let rss_sparse = common::peak_rss_bytes() / (1024.0 * 1024.0);
    // The service runs each solve on a worker thread, whose allocations glibc serves from
    // the thread's own arena, where `keep_freed_memory`'s thresholds do not keep a freed heap
    // (docs/performance.md): the same solves there, with the
    // thread's minor page faults.
    let on_worker = std::thread::spawn(move || {
        let faults0 = thread_minor_faults();
        let times: Vec<f64> = (0..repeats).map(|_| solve_seconds(&spec)).collect();
        let faults = thread_minor_faults().zip(faults0).map(|(b, a)| b - a);
        (median(times), faults.map(|f| f / repeats as u64))
    })
    .join();
    println!(
        "paper boom, TE {order}, {elements} root-graded B4, 10 lowest modes, median of {repeats}"
    );
    println!("DOFs                    {}", model.dof_count());
    println!("section integrals       {:8.2} ms", 1e3 * median(sec));
    println!("assembly                {:8.2} ms", 1e3 * median(asm));
    println!("factorization           {:8.2} ms", 1e3 * median(fac));
    println!("Lanczos iterations      {:8.2} ms", 1e3 * median(it));
    println!(
        "total (build + modes)   {:8.2} ms",
        1e3 * median(tot.clone())
    );
    println!("operator applications   {:8}", sparse.operator_applications);
    println!(
        "max residual            {:8.1e}",
        sparse.residuals.iter().copied().fold(0.0, f64::max)
    );
    println!("peak RSS (sparse only)  {rss_sparse:8.1} MiB");
    if let Ok((seconds, faults)) = on_worker {
        let faults = faults.map_or("-".to_string(), |f| f.to_string());
        println!(
            "total on a worker thread{:8.2} ms, {faults} minor page faults per solve",
            1e3 * seconds
        );
    }

    let t = Instant::now();
    let dense = model
        .modes(&EigenOptions {
            modes: 10,
            force: Some(EigenMethod::DenseInvertedPencil),
            ..Default::default()
        })
        .expect("dense modes");
    let dense_s = t.elapsed().as_secs_f64();
    let eig_sparse = median(tot) - model.timings.section_seconds - model.timings.assembly_seconds;
    println!(
        "dense inverted pencil   {:8.2} ms (eigen part only)",
        1e3 * dense_s
    );
    println!(
        "speed-up sparse/dense   {:8.1} x (eigen part)",
        dense_s / eig_sparse
    );
    let worst = sparse
        .omega2
        .iter()
        .zip(&dense.omega2)
        .map(|(a, b)| ((a.sqrt() - b.sqrt()) / b.sqrt()).abs())
        .fold(0.0, f64::max);
    println!("max |f_sparse/f_dense-1| {worst:8.1e}");
    println!(
        "peak RSS (with dense)   {:8.1} MiB",
        common::peak_rss_bytes() / (1024.0 * 1024.0)
    );
}

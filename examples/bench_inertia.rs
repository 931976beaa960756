//! Cost of the exact inertia count (one sparse Bunch-Kaufman `L B L^T` of `K(Omega)`) against
//! the definiteness test it replaces (one sparse Cholesky `L L^T`), on the paper's model
//! (preset `paper`: TE 6, 20 root-graded B4, no tip load), at the top of the paper's
//! sweep (20 rad/s, definite) and on the three-speed configuration of
//! `tests/validation_divergence.rs` at its top (31.5 rad/s, two negative eigenvalues).
//!
//! `cargo run --release --example bench_inertia [-- REPEATS]`

use boomcuf::analysis::inspect;
use boomcuf::analysis::inspect::{
    cholesky_succeeds, model_spec, negative_eigenvalues, reduced_system,
};
use boomcuf::analysis::request::AnalysisRequest;
use boomcuf::analysis::{paper_preset, RunSettings};
use boomcuf::solver::BeamModel;
use faer::Par;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn measure(name: &str, req: &AnalysisRequest, spin_rad_s: f64, repeats: usize) {
    let model = BeamModel::build(&model_spec(req)).expect("model");
    let solved = reduced_system(req, &model, &RunSettings::default()).expect("system");
    let sys = &solved.sys;
    let (mut count_s, mut llt_s) = (Vec::new(), Vec::new());
    let (mut negative, mut definite) = (0, false);
    for _ in 0..repeats {
        let t = Instant::now();
        negative = negative_eigenvalues(sys, spin_rad_s, Par::Seq).expect("count");
        count_s.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        definite = cholesky_succeeds(sys, spin_rad_s, Par::Seq).expect("cholesky");
        llt_s.push(t.elapsed().as_secs_f64());
    }
    let (c, l) = (median(count_s), median(llt_s));
    println!(
        "{name}: {} DOFs at {spin_rad_s} rad/s: LBL^T count {:.2} ms ({negative} negative), \
         Cholesky {:.2} ms (succeeds: {definite}), ratio {:.2}, median of {repeats}",
        sys.dim(),
        1e3 * c,
        1e3 * l,
        c / l
    );
}

fn main() {
    // As the `boomcuf` binary does: freed memory kept for the next solve (src/heap.rs).
    boomcuf::heap::keep_freed_memory();
    let repeats = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(9);
    let paper = paper_preset();
    measure("paper preset", &paper, 20.0, repeats);
    let mut three = paper_preset();
    three.hub.base_radius_ratio = Some(1.0);
    three.tip_load = Some(inspect::three_divergence_tip_load());
    measure("three-speed box (TE 6 / 20)", &three, 31.5, repeats);
}

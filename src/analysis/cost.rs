//! What a request will cost before it runs: DOFs, peak memory and work (seconds on the
//! reference machine), from its parameters alone. The service refuses requests over its
//! limits at submission (`validate`), naming the fields that drive the cost.
//!
//! The estimate counts the floating-point work of each stage of the driver (docs/theory.md
//! sections 3-8) and converts it to seconds with rates measured on the reference machine
//! (2-core x86-64, `examples/cost_calibration.rs`, recorded in docs/reliability.md); the
//! memory is the sum of the arrays alive at the peak (the reduced basis' residual QR).
//! Both are meant to within a factor of about two: they bound, they do not predict.

mod satellite;

use super::plan::element_kind;
use super::request::AnalysisRequest;

/// Supernodal factorization [flop/s] (blocked, compute-bound; measured in the paper
/// study's static solve: 5e8 flops in 35 ms).
pub const RATE_FACTOR_FLOP_S: f64 = 1.0e10;
/// Triangular solves and sparse products [flop/s] (memory-bound: 4 nnz(L) flops of the paper
/// boom's factor in 2.5 ms).
pub const RATE_SOLVE_FLOP_S: f64 = 1.7e9;
/// Dense BLAS-3 work: QR, matrix products, dense eigen-solves [flop/s].
pub const RATE_DENSE_FLOP_S: f64 = 3.0e9;
/// Scalar loops: section and stress integrals, classification, mesh evaluation [flop/s].
pub const RATE_SCALAR_FLOP_S: f64 = 0.8e9;

/// Bytes of one `f64`.
const F64: f64 = 8.0;
/// Memory of the process besides the arrays counted (binary, allocator, runtime) [bytes]
/// (measured: 22 MB peak for a 900-DOF model).
const BASE_MEMORY_BYTES: f64 = 15e6;
/// Arrays of the size of `K_e` alive at the peak, in units of `K_e`'s values (measured from
/// the peak RSS of models of 5,040 and 16,200 DOFs: the model's and the spinning system's
/// matrices, the assembly's pattern vectors, `K(Omega)` copies and the factors).
const MATRIX_COPIES: f64 = 13.0;
/// Arrays of the size of the reduced basis `V` (n x r) alive at the residual QR (the
/// Krylov vectors, `V`, `M V`, `G V`, `K V`, `K_2 V`, `W = [...]`, `L^-1 P W` and the QR).
const BASIS_COPIES: f64 = 19.0;
/// Flops of one dense QEP of reduced size `r` per `(2 r)^3`, with the residuals and the
/// tracking of every point (measured: 3.4-4.5 ms per point at r = 49, 11-14 per cube; 58 ms
/// at r = 154, 6 per cube; 19 keeps the small sizes, where the sweep dominates, bounded).
const QEP_FLOPS_PER_CUBE: f64 = 19.0;

/// The dense eigen-solver's anchor solve (the whole inverted pencil formed and decomposed,
/// `linalg::pencil`) per `n^3`, in flops at [`RATE_DENSE_FLOP_S`]: calibrated, not counted.
/// Measured (`boomcuf analyze`, a closed tube on B4 elements of TE 1 with
/// `"eigen_solver": "dense"`, 1 mode, 5 spin points; the same request with `sparse` took
/// 0.03 s): 0.28 s at 1080 DOFs, 1.31 s at 2160, 4.1 to 4.7 s at 2970 (1.6e-10 s per `n^3`
/// there); 0.75 puts them at 0.31, 2.5 and 6.5 s. Before it the estimate counted no dense
/// solve and put the 2970-DOF request at most 1 s (found by
/// tests/validation_request_ranges.rs, docs/reliability.md section 25).
const DENSE_EIGEN_FLOPS_PER_CUBE: f64 = 0.75;
/// `n x n` arrays alive in the dense eigen-solve (the shifted stiffness, its factor and a copy,
/// `M`, the congruence and the eigenvectors; measured: peak RSS 113, 289 and 522 MB at 1080,
/// 2160 and 2970 DOFs, 7.4 arrays at 2970).
const DENSE_EIGEN_COPIES: f64 = 8.0;

/// The estimated cost of a request.
#[derive(Clone, Debug, PartialEq)]
pub struct Cost {
    /// Degrees of freedom of the model.
    pub dofs: usize,
    /// Reduced-basis vectors (the size of each spin point's dense problem).
    pub basis_vectors: usize,
    /// Peak memory [bytes].
    pub memory_bytes: f64,
    /// Work on the reference machine [s].
    pub work_seconds: f64,
    /// Where the work goes: `(stage, seconds)`, largest first.
    pub stages: Vec<(&'static str, f64)>,
}

/// The shape of a model, enough to count its work.
struct Shape {
    /// DOFs.
    n: f64,
    /// Expansion functions `M`.
    m: f64,
    /// Nodes per element.
    k: f64,
    elements: f64,
    /// Section quadrature points.
    points: f64,
    /// Non-zeros of `K` and of its Cholesky factor.
    nnz_k: f64,
    nnz_l: f64,
    /// `sum_c width_c^2` of the factor (its flops).
    factor_flops: f64,
}

impl Shape {
    fn of(req: &AnalysisRequest) -> Shape {
        let order = req.model.expansion.order as f64;
        let m = (order + 1.0) * (order + 2.0) / 2.0;
        let k = element_kind(req.model.elements.kind).nodes() as f64;
        let elements = req.model.elements.count as f64;
        let n = elements * (k - 1.0) * m * 3.0;
        // Each column of node j reaches back to the first node of the first element holding
        // j: `back` nodes before it, 1..k-1 for the nodes of an element after its first (k-1
        // at a shared node), 0..k-2 in the first element (its first node is clamped). The
        // envelope (the factor's fill) and the factorization's work follow from the widths.
        let block = 3.0 * m;
        let widths = |back: f64| -> (f64, f64) {
            // Columns t = 0..block of a node: widths back * block + t + 1.
            let w0 = back * block;
            (
                block * (w0 + 0.5 * (block + 1.0)),
                block * (w0 * w0 + w0 * (block + 1.0) + (block + 1.0) * (2.0 * block + 1.0) / 6.0),
            )
        };
        let (mut width_sum, mut width2_sum) = (0.0, 0.0);
        for s in 1..(k as usize) {
            let (a, b) = widths(s as f64);
            let (a0, b0) = widths(s as f64 - 1.0);
            // Every element but the first, then the first.
            width_sum += (elements - 1.0) * a + a0;
            width2_sum += (elements - 1.0) * b + b0;
        }
        let nnz_l = width_sum;
        Shape {
            n,
            m,
            k,
            elements,
            points: (2.0 * order + 8.0) * (order + 2.0),
            nnz_k: 2.0 * nnz_l - n,
            nnz_l,
            factor_flops: width2_sum,
        }
    }

    /// One solve with the factor: `L^-1` and `L^-T` [flops].
    fn solve_flops(&self) -> f64 {
        4.0 * self.nnz_l
    }
}

/// Work and memory accumulated stage by stage.
#[derive(Default)]
struct Tally {
    stages: Vec<(&'static str, f64)>,
    peak_bytes: f64,
}

/// The flops of one stage by kind.
#[derive(Default, Clone, Copy)]
struct Flops {
    factor: f64,
    solve: f64,
    dense: f64,
    scalar: f64,
}

impl Tally {
    fn add(&mut self, stage: &'static str, f: Flops) {
        let s = f.factor / RATE_FACTOR_FLOP_S
            + f.solve / RATE_SOLVE_FLOP_S
            + f.dense / RATE_DENSE_FLOP_S
            + f.scalar / RATE_SCALAR_FLOP_S;
        self.stages.push((stage, s));
    }

    fn memory(&mut self, bytes: f64) {
        self.peak_bytes = self.peak_bytes.max(bytes);
    }
}

/// The cost of running `req` (it should have passed the field checks of `validate`).
pub fn estimate(req: &AnalysisRequest) -> Cost {
    let sh = Shape::of(req);
    let n = sh.n;
    let wanted = (req.output.modes as f64).min(n);
    let per_anchor = (wanted + 4.0).min(n);
    let coriolis = req.model.coriolis;
    // Anchor modes, first-order K_2 vectors, second-order ones for the lower half, G_1.
    let r = (per_anchor * (2.0 + 0.5 + if coriolis { 1.0 } else { 0.0 })).min(n);
    let points = req.spin.rates().len() as f64;
    let nev = (wanted + (wanted / 2.0).max(4.0)).min(n);
    let qep = QEP_FLOPS_PER_CUBE * (2.0 * r).powi(3);
    let solve = sh.solve_flops();
    let matrices = BASE_MEMORY_BYTES + MATRIX_COPIES * F64 * sh.nnz_k;
    let mut t = Tally::default();
    t.memory(matrices);

    t.add(
        "section integrals and assembly",
        Flops {
            dense: 216.0 * sh.m * sh.m * sh.points,
            scalar: sh.elements * (3.0 * sh.k * sh.m).powi(2) * 8.0,
            ..Flops::default()
        },
    );
    if req.model.prestress == super::request::PrestressModel::Consistent {
        t.add(
            "prestress",
            Flops {
                factor: sh.factor_flops,
                solve,
                scalar: sh.elements * (sh.k + 1.0) * sh.points * sh.m * sh.m * 3.0,
                ..Flops::default()
            },
        );
    }
    // Anchor modes: one factorization and the Krylov-Schur cycles (about two restarts of a
    // 4 nev subspace), the Krylov vectors with the factor of K_e, orthonormalization,
    // projections and the residual QR, and the three probe points. Kept as calibrated after
    // the space became 3 nev and the factor at rest was shared (docs/performance.md):
    // the stage is about 25 % cheaper than this counts, on the safe side of the limits; the
    // block Lanczos (linalg/lanczos.rs) made the anchor modes cheaper again (same side).
    t.add(
        "reduced basis",
        Flops {
            factor: 2.0 * sh.factor_flops,
            solve: (8.0 * nev + per_anchor * 2.5) * solve + 2.0 * r * sh.nnz_l + 8.0 * r * sh.nnz_k,
            dense: 2.0 * n * (4.0 * nev).powi(2) + 2.0 * n * (4.0 * r).powi(2) + 3.0 * qep,
            scalar: 4.0 * r * r * n,
        },
    );
    t.memory(matrices + BASIS_COPIES * F64 * r * n);
    // The dense path: `"eigen_solver": "dense"`, and `auto` up to the dense limit.
    let dense = match req.model.eigen_solver {
        super::request::EigenSolverChoice::Dense => true,
        super::request::EigenSolverChoice::Sparse => false,
        super::request::EigenSolverChoice::Auto => {
            n <= crate::solver::linalg::pencil::DEFAULT_DENSE_LIMIT as f64
        }
    };
    if dense {
        t.add(
            "dense eigen-solve",
            Flops {
                dense: DENSE_EIGEN_FLOPS_PER_CUBE * n.powi(3),
                ..Flops::default()
            },
        );
        t.memory(matrices + DENSE_EIGEN_COPIES * F64 * n * n);
    }
    let sizes = Sizes {
        n,
        wanted,
        r,
        points,
        qep,
        solve,
        matrices,
    };
    after_basis(&mut t, req, &sh, &sizes);
    if req.output.error_estimate {
        error_estimate(&mut t, req, &sizes);
    }
    if req.satellite.is_some() {
        satellite::satellite(&mut t, req, matrices);
    }
    let mut stages = t.stages;
    stages.sort_by(|a, b| b.1.total_cmp(&a.1));
    Cost {
        dofs: n as usize,
        basis_vectors: r as usize,
        memory_bytes: t.peak_bytes,
        work_seconds: stages.iter().map(|s| s.1).sum(),
        stages,
    }
}

/// The sizes the stages after the basis count with.
#[derive(Clone, Copy)]
struct Sizes {
    /// DOFs.
    n: f64,
    /// Modes kept per point.
    wanted: f64,
    /// Reduced-basis vectors.
    r: f64,
    /// Spin points.
    points: f64,
    /// Flops of one dense QEP.
    qep: f64,
    /// Flops of one pair of triangular solves.
    solve: f64,
    /// Bytes of the matrices alive throughout.
    matrices: f64,
}

/// The classification, the sweep, the critical speeds and the mode shapes.
fn after_basis(t: &mut Tally, req: &AnalysisRequest, sh: &Shape, z: &Sizes) {
    sweep_stages(t, sh, z);
    after_sweep(t, req, sh, z);
}

/// The classification, the sweep itself, the branch tracking and the spin sensitivity, and
/// the memory of the points' vectors.
fn sweep_stages(t: &mut Tally, sh: &Shape, z: &Sizes) {
    let Sizes {
        n,
        wanted,
        r,
        points,
        qep,
        matrices,
        ..
    } = *z;
    let stations = sh.elements * (sh.k + 2.0);
    // The forms per basis, then eight Hermitian forms `y^H Q y` per mode and point (16 s for
    // 60 modes at 948 points and 224 vectors, which the first version of this model, counting
    // the forms only, put at 1.9 s; `examples/cost_calibration`). With them the whirl's three
    // forms (five `r x m` by `m x r` products per station, then `4 r^2` per form, mode and
    // point) and the participation's modal mass (`4 r^2`).
    t.add(
        "classification",
        Flops {
            scalar: stations * (r * 3.0 * sh.m * sh.m + r * r * 3.0 * sh.m),
            dense: stations * 10.0 * sh.m * r * r + points * wanted * (32.0 + 16.0) * r * r,
            ..Flops::default()
        },
    );
    t.memory(matrices + F64 * (r * n + r * stations * 3.0 * sh.m));
    t.add(
        "sweep",
        Flops {
            dense: points * qep,
            ..Flops::default()
        },
    );
    // The branch tracking: each point's reported and spare modes (`tracked`) times `M` in
    // reduced coordinates (4 r^2 flops each, complex times real), and the MAC table with the
    // previous point (8 r flops per entry) and its assignment (`(2 tracked)^3`).
    let tracked = tracked_modes(z);
    t.add(
        "tracking",
        Flops {
            dense: points
                * (tracked * 4.0 * r * r + tracked * tracked * 8.0 * r + (2.0 * tracked).powi(3)),
            ..Flops::default()
        },
    );
    // The sensitivity to the spin-dependent stiffness (post/sensitivity.rs): `V^T K_part V`
    // once (a sparse product with the basis and its projection), then six `r x r` forms per
    // mode and point.
    t.add(
        "spin-stiffness sensitivity",
        Flops {
            dense: 2.0 * sh.nnz_k * r + 2.0 * n * r * r + points * wanted * 12.0 * r * r,
            ..Flops::default()
        },
    );
    // Every point keeps its modes' reduced vectors (complex, `r` each) until the report: 430 MB
    // at 2001 points x 60 modes x 224 vectors, which the first version of this model missed
    // (479 MB measured against 205 MB estimated, `examples/cost_calibration`); the spare
    // modes' vectors too.
    let sweep_vectors = sweep_vector_bytes(z);
    t.memory(matrices + F64 * r * n + sweep_vectors);
}

/// The critical speeds, the flutter refinement, the static response and the mode shapes.
fn after_sweep(t: &mut Tally, req: &AnalysisRequest, sh: &Shape, z: &Sizes) {
    let Sizes {
        n,
        wanted,
        r,
        points,
        qep,
        solve,
        matrices,
        ..
    } = *z;
    let tracked = tracked_modes(z);
    let sweep_vectors = sweep_vector_bytes(z);
    // One factorization at the top of the sweep, a Newton step or two when a divergence is
    // found, and the engine-order crossings (measured: a few per engine order over the
    // paper's study) refined with about eight reduced solves each (a third of a sweep point).
    let orders = req.output.engine_orders.len() as f64;
    t.add(
        "critical speeds",
        Flops {
            factor: 3.0 * sh.factor_flops,
            solve: 2.0 * 8.0 * 8.0 * solve,
            dense: 0.05 * wanted * orders * 8.0 * qep / 3.0,
            ..Flops::default()
        },
    );
    // The flutter refinement: at most its budget of reduced solves, each matched by MAC
    // against one or two followed modes (`campbell::flutter::solve_budget`).
    let budget = crate::solver::campbell::flutter::solve_budget(points as usize) as f64;
    t.add(
        "flutter refinement",
        Flops {
            dense: budget * (qep + tracked * 4.0 * r * r),
            ..Flops::default()
        },
    );
    // The static response at the top rate: `K_e + Omega^2 K_2` factored, and both it and the
    // reduced basis' factor of `K_e` solved once (the inertia count at the top is in the
    // critical speeds' factorizations).
    t.add(
        "static response",
        Flops {
            factor: sh.factor_flops,
            solve: 2.0 * solve,
            ..Flops::default()
        },
    );
    if let Some(shapes) = &req.output.mode_shapes {
        let spins = shapes.spins_rad_s.len().max(1) as f64;
        let mesh = (shapes.stations_along_boom * shapes.points_across_section) as f64;
        t.add(
            "mode shapes",
            Flops {
                dense: spins * wanted * r * n * 4.0,
                scalar: spins * (mesh * sh.m * sh.m * 30.0 + wanted * mesh * sh.k * sh.m * 12.0),
                ..Flops::default()
            },
        );
        t.memory(matrices + sweep_vectors + F64 * (mesh * sh.m + spins * wanted * mesh * 12.0));
    }
}

/// Modes tracked per point: the reported ones and the spares.
fn tracked_modes(z: &Sizes) -> f64 {
    (z.wanted + super::stages::SPARE_TRACKING_MODES as f64).min(z.r)
}

/// Bytes of the points' reduced vectors (complex), kept until the report.
fn sweep_vector_bytes(z: &Sizes) -> f64 {
    2.0 * F64 * z.points * tracked_modes(z) * z.r
}

/// The error estimate (`analysis::accuracy`): each coarser model (Taylor order N - 1, half
/// the elements) is three Galerkin products `P^T (A P)` (`P` has at most `k` entries per row
/// for the mesh, one for the order; six times that at the tip masters), then at each of the
/// two check spin rates one factorization and one solve per mode, and the projections; the
/// run's modes there are lifted from the reduced basis (`n r wanted` each).
fn error_estimate(t: &mut Tally, req: &AnalysisRequest, z: &Sizes) {
    let wanted = z.wanted;
    let mut coarser = Vec::new();
    if req.model.expansion.order >= 2 {
        let mut lower = req.clone();
        lower.model.expansion.order -= 1;
        coarser.push((Shape::of(&lower), 1.0));
    }
    if req.model.elements.count >= 2 {
        let mut merged = req.clone();
        merged.model.elements.count = req.model.elements.count.div_ceil(2);
        let k = element_kind(req.model.elements.kind).nodes() as f64;
        coarser.push((Shape::of(&merged), k));
    }
    let sh = Shape::of(req);
    let checks = 2.0;
    let r = sh.n.min(4.0 * (wanted + 4.0));
    let mut f = Flops {
        dense: checks * 2.0 * sh.n * r * wanted,
        solve: checks * 2.0 * sh.nnz_k * wanted,
        ..Flops::default()
    };
    // One coarser model at a time is alive beside the run's matrices and the points' vectors:
    // its `K_e`, `M`, `K_2` and `P^T`, `K(Omega)` and a shifted copy, its factor, and the
    // right-hand sides and solutions; the run's `M Phi` at both check rates (measured on the
    // paper's model at 2001 points: 263 MB peak with the estimate, 236 MB without).
    let mut coarse_bytes: f64 = 0.0;
    for (c, per_row) in coarser {
        coarse_bytes =
            coarse_bytes.max(F64 * (5.0 * c.nnz_k + c.nnz_l + per_row * sh.n + 3.0 * c.n * wanted));
        f.factor += checks * c.factor_flops;
        f.solve += checks * (wanted * c.solve_flops() + 4.0 * c.nnz_k * wanted);
        f.dense += checks * 4.0 * c.n * wanted * wanted;
        f.scalar += 3.0 * 2.0 * per_row * per_row * sh.nnz_k;
    }
    t.add("error estimate", f);
    t.memory(z.matrices + sweep_vector_bytes(z) + coarse_bytes + checks * F64 * sh.n * wanted);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::paper_preset;
    use crate::solver::{BeamModel, ModelSpec};

    #[test]
    fn the_envelope_count_is_the_factors_fill() {
        // The envelope of the banded pattern is exactly the supernodal factor's storage
        // for the natural order: check the count against the model's assembled K.
        let req = paper_preset();
        let sh = Shape::of(&req);
        let model = BeamModel::build(&ModelSpec::paper_boom(6, 20, crate::solver::Grading::Root))
            .expect("model");
        assert_eq!(sh.n as usize, model.dof_count());
        let nnz_k = model.stiffness.compute_nnz() as f64;
        assert!(
            (sh.nnz_k - nnz_k).abs() < 1e-9 * nnz_k,
            "{} vs {nnz_k}",
            sh.nnz_k
        );
    }

    #[test]
    fn more_spin_points_and_modes_cost_more() {
        let mut req = paper_preset();
        let base = estimate(&req);
        req.spin.steps = Some(2001);
        let more_points = estimate(&req);
        req.output.modes = 60;
        let more_modes = estimate(&req);
        assert!(more_points.work_seconds > 5.0 * base.work_seconds);
        assert!(more_modes.work_seconds > more_points.work_seconds);
        assert!(more_modes.memory_bytes > base.memory_bytes);
        assert_eq!(base.dofs, 5040);
    }

    /// The dense eigen-solver is counted: a 2970-DOF model (measured 4.1 to 4.7 s with it,
    /// 0.03 s with `sparse`) is estimated above 4 s with it and below 1 s without.
    #[test]
    fn the_dense_eigen_solver_is_counted() {
        let json = r#"{"boom":{"length_m":12.55696108905332,"section":{"kind":"closed_tube","radius_m":0.0005088898764674621,"thickness_m":0.00007298122709993235,"rotation_rad":0.33640351300171734}},"material":{"youngs_modulus_pa":6083969104519.914,"poisson_ratio":-0.2159432278003497,"density_kg_m3":67.50973018952675},"hub":{"base_radius_ratio":722.7845472869906,"spin_axis":[-25.536068401168325,0.0,14.157620917410002]},"spin":{"from_rad_s":0.26217770138266006,"to_rad_s":1.3368888026024164,"steps":5},"model":{"expansion":{"family":"taylor","order":1},"elements":{"count":110,"kind":"B4","grading":"auto"},"poisson_locking_fix":true,"eigen_solver":"dense","coriolis":true,"prestress":"analytic","tip_load_introduction":"free_section_traction"},"output":{"modes":1,"engine_orders":[42,6,61,42,76,70,21,100,26,5,7,57,78,44],"error_estimate":false}}"#;
        let mut req = crate::analysis::parse_request(json).expect("parses");
        let dense = estimate(&req);
        assert_eq!(dense.dofs, 2970);
        assert!(dense.work_seconds > 4.0, "{dense:?}");
        assert!(dense.memory_bytes > 5e8, "{dense:?}");
        // Refused at a work limit of 1 s, naming the solver choice first.
        let limits = crate::analysis::Limits {
            max_job_work_s: 1.0,
            ..crate::analysis::Limits::default()
        };
        let errors = crate::analysis::validate(&req, &limits).expect_err("over 1 s");
        assert_eq!(errors[0].pointer, "/model/eigen_solver", "{errors:?}");
        assert!(
            errors[0].message.contains("dense eigen-solve"),
            "{errors:?}"
        );
        req.model.eigen_solver = crate::analysis::request::EigenSolverChoice::Sparse;
        let sparse = estimate(&req);
        assert!(sparse.work_seconds < 1.0, "{sparse:?}");
    }

    #[test]
    fn the_error_estimate_is_counted_and_can_be_turned_off() {
        let mut req = paper_preset();
        let on = estimate(&req);
        assert!(on
            .stages
            .iter()
            .any(|s| s.0 == "error estimate" && s.1 > 0.0));
        req.output.error_estimate = false;
        let off = estimate(&req);
        assert!(off.work_seconds < on.work_seconds);
        assert!(!off.stages.iter().any(|s| s.0 == "error estimate"));
    }
}

//! One boom prescribed against four and sixteen booms free, 201 spin points
//! (docs/satellite.md sections 9 and 12).
//!
//! The CubeSat's boom (examples/satellite_cubesat.rs: paper tape boom, TE 6, 20 root-graded
//! B4, steel, consistent prestress, 30 g 20 mm tip sensor) on the CubeSat's hub (4 kg,
//! 10 x 10 x 34 cm), spin about the hub's long axis `z`, spin 0..20 rad/s:
//!
//! * A: one boom from the `+x` face, `SpinModel::Prescribed` (the hub's rotation imposed: the
//!   clamped model of today's analysis);
//! * B: four equal booms from the four long faces (90 degrees apart in the plane normal to the
//!   spin axis), `SpinModel::Free`, with the energy-sink verdict at every point (modal damping
//!   0.5 %, `stability`), as a real analysis would compute it: once as the dense coupled
//!   problem, once by cyclic families (the symmetric path, docs/satellite.md section 12);
//! * C: sixteen equal booms at 22.5 degrees, the same, by cyclic families only (the dense
//!   problem takes minutes; `dense16` runs it too).
//!
//! Same component basis in both (Reduced, anchor 0 rad/s, 8 + 6 clamped modes, Coriolis
//! Krylov vectors). Everything single-threaded (`faer::Par::Seq`). Build (per component) and
//! sweep are timed separately; a markdown table and the ratios B/A are printed. With `ref`,
//! also the one-boom prescribed case through today's ordinary analysis
//! (`boomcuf::analysis::run`, 201 points, no error estimate) as a reference.
//!
//! The symmetric and dense answers of B are compared (every root to 1e-8, the damped
//! nutation at every point).
//!
//! `cargo run --release --example bench_satellite [-- ref] [dense16] [profile]` (`profile`:
//! the cyclic cases without the dense one, for a profiler)

use boomcuf::analysis::request::TipLoadInput;
use boomcuf::solver::satellite::{
    build_satellite, damping_matrix, identify, stability, BoomKind, BoomMount, ComponentBasis,
    Damping, MassProperties, SpinModel,
};
use boomcuf::solver::{BeamModel, EigenOptions, Grading, ModelSpec, Prestress, TipBody};
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::PI;
use std::time::Instant;

const POINTS: usize = 201;
const TOP_SPIN_RAD_S: f64 = 20.0;
/// Boom modes per boom wanted at each point (as in the CubeSat example).
const BOOM_MODES: usize = 8;
const TIP_MASS_KG: f64 = 0.03;
const TIP_EDGE_M: f64 = 0.02;
const HUB_MASS_KG: f64 = 4.0;
const HUB_SIDE_M: f64 = 0.10;
const HUB_LENGTH_M: f64 = 0.34;
const MODAL_DAMPING_RATIO: f64 = 0.005;

struct Case {
    name: &'static str,
    booms: usize,
    /// Every point's roots and damped nutation (to compare the two paths).
    roots: Vec<Vec<faer::c64>>,
    damped_roots: Vec<Option<faer::c64>>,
    component_s: Vec<f64>,
    build_s: f64,
    sweep_s: f64,
    coordinates: usize,
    /// Spin points at which the undamped problem is unstable.
    undamped_unstable: usize,
    /// Spin points with a damped nutation root and how many of them decay.
    damped: usize,
    damped_decaying: usize,
    /// The lowest boom frequency and the damped nutation's real part at the top spin rate.
    top_lowest_hz: f64,
    top_damped_re: Option<f64>,
}

/// Boom `b` of `n`, from the hub's side at `(cos, sin, 0)` of `360 b / n` degrees (the long
/// faces for four): boom x along the spin axis, y radial, z tangential (as
/// tests/validation_satellite.rs).
fn mount(b: usize, n: usize) -> BoomMount {
    let phi = 2.0 * PI * b as f64 / n as f64;
    let radial = Vector3::new(phi.cos(), phi.sin(), 0.0);
    let axis = Vector3::z();
    BoomMount {
        root_m: radial * (HUB_SIDE_M / 2.0),
        frame: Matrix3::from_columns(&[axis, radial, axis.cross(&radial)]),
    }
}

fn run_case(
    name: &'static str,
    model: &BeamModel,
    tip: TipBody,
    booms: usize,
    spin_model: SpinModel,
    symmetric: bool,
) -> Case {
    let i_long = HUB_MASS_KG * (2.0 * HUB_SIDE_M * HUB_SIDE_M) / 12.0;
    let i_trans = HUB_MASS_KG * (HUB_SIDE_M * HUB_SIDE_M + HUB_LENGTH_M * HUB_LENGTH_M) / 12.0;
    let hub = MassProperties::from_inertia(
        HUB_MASS_KG,
        Vector3::zeros(),
        Matrix3::from_diagonal(&Vector3::new(i_trans, i_trans, i_long)),
    );
    let axis = Vector3::z();
    let mounts: Vec<(usize, BoomMount)> = (0..booms).map(|b| (0, mount(b, booms))).collect();
    let kinds = [BoomKind {
        model,
        tip: Some(tip),
        prestress: Prestress::Consistent,
    }];
    let basis = ComponentBasis::Reduced {
        anchors_rad_s: vec![0.0],
        modes: BOOM_MODES + 6,
        coriolis: true,
        opts: EigenOptions::default(),
    };
    let t0 = Instant::now();
    let mut sat = build_satellite(
        &hub,
        &kinds,
        &mounts,
        &axis,
        spin_model,
        &basis,
        faer::Par::Seq,
    )
    .expect("satellite");
    if !symmetric {
        sat.system.cyclic = None;
    }
    // The damping matrix is spin-independent: part of the build.
    let damping = damping_matrix(
        &sat.system,
        &sat.components,
        Damping::ModalRatio(MODAL_DAMPING_RATIO),
    );
    let build_s = t0.elapsed().as_secs_f64();
    let layout = &sat.system.layout;
    println!(
        "{name}: principal inertias {:.5} {:.5} {:.5} kg m^2 (spin axis last), rigid nutation ratio {:?}; problems per point {:?}",
        layout.inertias_kg_m2[0],
        layout.inertias_kg_m2[1],
        layout.inertias_kg_m2[2],
        layout.rigid_nutation_ratio(),
        sat.system
            .cyclic
            .as_ref()
            .map_or_else(|| vec![sat.system.dim()], |c| c.problem_sizes())
    );
    let rigid_roots = if spin_model == SpinModel::Free { 2 } else { 0 };
    let wanted = booms * BOOM_MODES + rigid_roots;
    let spins: Vec<f64> = (0..POINTS)
        .map(|i| TOP_SPIN_RAD_S * i as f64 / (POINTS - 1) as f64)
        .collect();
    let (mut undamped_unstable, mut damped, mut damped_decaying) = (0, 0, 0);
    let (mut top_lowest_hz, mut top_damped_re) = (f64::NAN, None);
    let (mut roots, mut damped_roots) = (Vec::new(), Vec::new());
    let t1 = Instant::now();
    for &spin in &spins {
        let modes = sat.system.modes_lowest(spin, wanted).expect("modes");
        let rigid = identify(&modes, &sat.system);
        let verdict = stability(&sat.system, &modes, &rigid, Some(&damping)).expect("stability");
        undamped_unstable += usize::from(verdict.undamped_unstable);
        if let Some(l) = verdict.damped_nutation {
            damped += 1;
            damped_decaying += usize::from(l.re < 0.0);
        }
        top_lowest_hz = modes
            .modes
            .iter()
            .enumerate()
            .filter(|(i, _)| !rigid.contains(*i))
            .map(|(_, m)| m.frequency_hz())
            .fold(f64::INFINITY, f64::min);
        top_damped_re = verdict.damped_nutation.map(|l| l.re);
        roots.push(modes.modes.iter().map(|m| m.lambda).collect());
        damped_roots.push(verdict.damped_nutation);
    }
    let sweep_s = t1.elapsed().as_secs_f64();
    Case {
        name,
        booms,
        roots,
        damped_roots,
        component_s: sat.component_seconds.clone(),
        build_s,
        sweep_s,
        coordinates: sat.system.dim(),
        undamped_unstable,
        damped,
        damped_decaying,
        top_lowest_hz,
        top_damped_re,
    }
}

/// The one-boom prescribed case through today's ordinary analysis: the paper preset with the
/// CubeSat's tip sensor, root 5 cm from the axis, 201 points, 8 modes, no error estimate.
fn reference() -> (f64, serde_json::Value) {
    let mut req = boomcuf::analysis::paper_preset();
    req.tip_load = Some(TipLoadInput {
        mass_kg: Some(TIP_MASS_KG),
        mass_ratio: None,
        ..TipLoadInput::default()
    });
    req.hub.base_radius_m = Some(HUB_SIDE_M / 2.0);
    req.spin.steps = Some(POINTS);
    req.output.modes = BOOM_MODES;
    req.output.error_estimate = false;
    boomcuf::analysis::validate(&req, &boomcuf::analysis::Limits::unlimited())
        .expect("valid request");
    let t0 = Instant::now();
    let result = boomcuf::analysis::run(&req).expect("analysis");
    let total = t0.elapsed().as_secs_f64();
    let timings = serde_json::to_value(&result.model.timings_s).expect("timings");
    (total, timings)
}

fn main() {
    // As the `boomcuf` binary does: freed memory kept for the next solve (src/heap.rs).
    boomcuf::heap::keep_freed_memory();
    let with_reference = std::env::args().nth(1).as_deref() == Some("ref");
    // faer's high-level decompositions (`eigen`, `llt`, `self_adjoint_eigen` in the dense QEP
    // and the energy-sink solve) take the global parallelism, Rayon on all cores by default:
    // a first profile of this benchmark showed Rayon's latch waits. Single-threaded means it.
    faer::set_global_parallelism(faer::Par::Seq);
    let model = BeamModel::build(&ModelSpec::paper_boom(6, 20, Grading::Root)).expect("model");
    let tip = TipBody::cuboid(TIP_MASS_KG, [TIP_EDGE_M; 3], [0.0; 3]);
    let dense16 = std::env::args().any(|a| a == "dense16");
    let a = run_case(
        "A: 1 boom, prescribed",
        &model,
        tip,
        1,
        SpinModel::Prescribed,
        false,
    );
    // `profile`: the cyclic cases alone (the dense one shrunk to one clamped boom).
    let profile = std::env::args().any(|a| a == "profile");
    let b_dense = run_case(
        "B: 4 booms, free, dense",
        &model,
        tip,
        if profile { 1 } else { 4 },
        if profile {
            SpinModel::Prescribed
        } else {
            SpinModel::Free
        },
        false,
    );
    let b_sym = run_case(
        "B: 4 booms, free, cyclic",
        &model,
        tip,
        4,
        SpinModel::Free,
        true,
    );
    let c_sym = run_case(
        "C: 16 booms, free, cyclic",
        &model,
        tip,
        16,
        SpinModel::Free,
        true,
    );
    let mut cases = vec![&a, &b_dense, &b_sym, &c_sym];
    let c_dense;
    if dense16 {
        c_dense = run_case(
            "C: 16 booms, free, dense",
            &model,
            tip,
            16,
            SpinModel::Free,
            false,
        );
        cases.push(&c_dense);
    }
    println!();
    println!("| case | build s (per component) | sweep s | total s | per point ms | coupled coordinates | total / A |");
    println!("|---|---|---|---|---|---|---|");
    let a_total = a.build_s + a.sweep_s;
    for c in &cases {
        let per: Vec<String> = c.component_s.iter().map(|s| format!("{s:.2}")).collect();
        println!(
            "| {} | {:.2} ({}) | {:.2} | {:.2} | {:.1} | {} | {:.2} |",
            c.name,
            c.build_s,
            per.join(", "),
            c.sweep_s,
            c.build_s + c.sweep_s,
            1e3 * c.sweep_s / POINTS as f64,
            c.coordinates,
            (c.build_s + c.sweep_s) / a_total
        );
    }
    println!();
    println!(
        "B dense / B cyclic: total {:.2}, sweep {:.2}",
        (b_dense.build_s + b_dense.sweep_s) / (b_sym.build_s + b_sym.sweep_s),
        b_dense.sweep_s / b_sym.sweep_s
    );
    // The two paths' answers.
    let (mut worst_root, mut worst_damped) = (0.0f64, 0.0f64);
    for (p, (x, y)) in b_dense.roots.iter().zip(&b_sym.roots).enumerate() {
        if profile {
            break;
        }
        assert_eq!(x.len(), y.len(), "point {p}: root counts");
        for (u, v) in x.iter().zip(y) {
            worst_root = worst_root.max((u - v).norm() / u.norm().max(f64::MIN_POSITIVE));
        }
        if let (Some(u), Some(v)) = (b_dense.damped_roots[p], b_sym.damped_roots[p]) {
            worst_damped = worst_damped.max((u - v).norm() / u.norm());
        }
    }
    println!(
        "B cyclic vs dense, {} booms: largest root difference {worst_root:.1e} of |lambda|, damped nutation {worst_damped:.1e}",
        b_sym.booms
    );
    for c in &cases {
        println!(
            "{}: {} points undamped-unstable, {} damped nutation roots ({} decaying); at {TOP_SPIN_RAD_S} rad/s lowest boom mode {:.3} Hz, damped Re(nutation) {:?} 1/s",
            c.name, c.undamped_unstable, c.damped, c.damped_decaying, c.top_lowest_hz, c.top_damped_re
        );
    }
    if with_reference {
        let (total, timings) = reference();
        println!();
        println!("reference, boomcuf::analysis::run (1 boom, 201 points, no error estimate): {total:.2} s; stages {timings}");
    }
}

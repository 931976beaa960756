//! The satellite's hybrid-coordinate modal model (docs/satellite.md section 13) against the
//! assembled satellite it is made from: with every clamped mode of each component retained
//! the hybrid equations are the assembled satellite in another basis, so they must give its
//! coupled roots and its nutation (1e-6 relative); the effective masses summed over the modes
//! approach the booms' mass; the first effective mass of a slender cantilever on a rigid hub
//! is Euler-Bernoulli's 0.6131 (1e-3). Numbers printed with `-- --nocapture`.
#![allow(clippy::needless_range_loop)]

mod common;
use boomcuf::analysis::modal::solver_modal_model;
use boomcuf::analysis::{cubesat_preset, parse_request, run, validate, Limits, RunSettings};
use boomcuf::solver::satellite::{
    build_satellite, identify, lowest_with_rigid_roots, modal_model, BoomKind, BoomMount,
    ComponentBasis, MassProperties, SatelliteModes, SpinModel,
};
use boomcuf::solver::{BeamModel, Grading, Prestress, Section, SectionShape, TipBody};
use common::*;
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::PI;

fn rectangle_model(elements: usize) -> BeamModel {
    let section = Section {
        shape: SectionShape::Rectangle {
            width_m: 0.010,
            height_m: 0.006,
        },
        rotation_rad: 0.0,
    };
    BeamModel::build(&spec(
        section,
        aluminium(),
        1.0,
        1,
        elements,
        Grading::Uniform,
    ))
    .expect("model")
}

/// Boom `b` of `n` at `2 pi b / n` about `e_z`: boom x along the spin axis, y radial.
fn mount(b: usize, n: usize, radius: f64) -> BoomMount {
    let phi = 2.0 * PI * b as f64 / n as f64;
    let radial = Vector3::new(phi.cos(), phi.sin(), 0.0);
    let axis = Vector3::z();
    BoomMount {
        root_m: radial * radius,
        frame: Matrix3::from_columns(&[axis, radial, axis.cross(&radial)]),
    }
}

/// The `count` lowest roots by `|lambda|` with `Im >= 0`.
fn lowest(modes: &SatelliteModes, count: usize) -> Vec<f64> {
    let mut l: Vec<f64> = modes.modes.iter().map(|m| m.lambda.norm()).collect();
    l.sort_by(f64::total_cmp);
    l.truncate(count);
    l
}

/// Full-order components (every DOF of a small clamped boom), two booms with 50 g tips on a
/// major-axis hub, and three unequal booms: every mode retained, the hybrid model's roots are
/// the assembled satellite's at 0, 6 and 12 rad/s with the hub free and prescribed.
#[test]
fn every_mode_retained_the_hybrid_model_is_the_assembled_satellite() {
    let model = rectangle_model(4);
    let tip = TipBody::cuboid(0.05, [0.02, 0.02, 0.02], [0.0; 3]);
    let hub = MassProperties::from_inertia(
        2.0,
        Vector3::zeros(),
        Matrix3::from_diagonal(&Vector3::new(0.05, 0.04, 0.3)),
    );
    let kinds = [BoomKind {
        model: &model,
        tip: Some(tip),
        prestress: Prestress::Consistent,
    }];
    let mut worst = 0.0f64;
    for booms in [2, 3] {
        let mounts: Vec<(usize, BoomMount)> =
            (0..booms).map(|b| (0, mount(b, booms, 0.1))).collect();
        for spin in [SpinModel::Free, SpinModel::Prescribed] {
            let sat = build_satellite(
                &hub,
                &kinds,
                &mounts,
                &Vector3::z(),
                spin,
                &ComponentBasis::FullOrder,
                faer::Par::Seq,
            )
            .expect("satellite");
            for omega in [0.0, 6.0, 12.0] {
                let modal = modal_model(&sat.system.layout, &sat.components, &mounts, omega, None)
                    .expect("modal model");
                let hybrid = modal.satellite_system(spin);
                assert_eq!(hybrid.dim(), sat.system.dim());
                let want = sat.system.modes_at(omega).expect("assembled roots");
                let got = hybrid.modes_at(omega).expect("hybrid roots");
                let (a, b) = (lowest(&want, 12), lowest(&got, 12));
                assert_eq!(a.len(), b.len());
                for (x, y) in a.iter().zip(&b) {
                    let e = (x - y).abs() / x.max(1e-300);
                    worst = worst.max(e);
                    assert!(e < 1e-6, "{booms} booms {spin:?} {omega} rad/s: {x} vs {y}");
                }
                let (ra, rb) = (identify(&want, &sat.system), identify(&got, &hybrid));
                if let (Some(i), Some(j)) = (ra.nutation, rb.nutation) {
                    let (x, y) = (want.modes[i].lambda.im, got.modes[j].lambda.im);
                    println!("{booms} booms, {omega} rad/s: nutation {x:.10} vs {y:.10} rad/s");
                    assert!((x - y).abs() < 1e-6 * x.abs(), "nutation {x} vs {y}");
                } else {
                    assert_eq!(ra.nutation.is_some(), rb.nutation.is_some());
                }
            }
            // The effective masses of every clamped mode: at most the boom's and tip's mass
            // in each translation (the root node's own share is clamped), and nearly all of it.
            let modal = modal_model(&sat.system.layout, &sat.components, &mounts, 0.0, None)
                .expect("modal model");
            for b in &modal.booms {
                let sums: Vec<f64> = (0..3)
                    .map(|j| (0..b.len()).map(|k| b.effective_mass(k)[j]).sum::<f64>() / b.mass_kg)
                    .collect();
                println!(
                    "{booms} booms: all {} modes hold {sums:.6?} of the boom's mass",
                    b.len()
                );
                for s in sums {
                    assert!(s <= 1.0 + 1e-9 && s > 0.9, "{s}");
                }
            }
        }
    }
    println!("largest relative difference of the 12 lowest roots: {worst:.2e}");
}

/// The cubesat preset at 10 rad/s: the modal model built as the service builds the coupled
/// modes at one spin rate, every mode of each boom's component basis retained, solved as the
/// service solves the satellite, gives the service's own coupled boom modes and nutation
/// (`analysis::run` on the same request, one spin point) to 1e-6; with fewer modes the
/// effective masses approach the booms' mass.
#[test]
fn the_cubesats_hybrid_model_gives_the_services_coupled_modes_and_nutation() {
    let mut req = cubesat_preset();
    req.spin = boomcuf::analysis::request::SpinInput {
        from_rad_s: None,
        to_rad_s: None,
        steps: None,
        values_rad_s: Some(vec![10.0]),
    };
    req.output.error_estimate = false;
    validate(&req, &Limits::default()).expect("valid");
    let result = run(&req).expect("the cubesat runs");
    let point = &result.satellite.as_ref().expect("satellite").spin_points[0];
    let wanted = req.output.modes;
    let (modal, json) =
        solver_modal_model(&req, 10.0, None, &RunSettings::default()).expect("modal model");
    let hybrid = modal.satellite_system(SpinModel::Free);
    let (modes, rigid) = lowest_with_rigid_roots(&hybrid, 10.0, wanted).expect("hybrid roots");
    let boom: Vec<f64> = modes
        .modes
        .iter()
        .enumerate()
        .filter(|(i, m)| !rigid.contains(*i) && m.lambda.im >= 0.0)
        .map(|(_, m)| m.frequency_hz())
        .take(wanted)
        .collect();
    assert_eq!(boom.len(), point.modes.len());
    let mut worst = 0.0f64;
    for (got, want) in boom.iter().zip(&point.modes) {
        let e = (got - want.frequency_hz).abs() / want.frequency_hz;
        worst = worst.max(e);
        println!(
            "coupled mode {}: {got:.9} Hz, service {:.9} Hz",
            want.index, want.frequency_hz
        );
        assert!(e < 1e-6, "{got} vs {}", want.frequency_hz);
    }
    let nutation = rigid
        .nutation
        .map(|i| modes.modes[i].frequency_hz())
        .expect("nutation");
    let service = point
        .nutation
        .as_ref()
        .expect("service nutation")
        .frequency_hz;
    println!("nutation {nutation:.9} Hz, service {service:.9} Hz; worst mode {worst:.2e}");
    assert!((nutation - service).abs() < 1e-6 * service);

    // Effective masses per boom against its mass, with the N lowest modes retained.
    let r = modal.booms[0].len();
    let mut previous = [0.0; 6];
    for n in [1, 2, 4, 8, 16, r] {
        let b = &modal.booms[0];
        let n = n.min(r);
        let sums: [f64; 6] =
            std::array::from_fn(|j| (0..n).map(|k| b.effective_mass(k)[j]).sum::<f64>());
        let fraction: Vec<f64> = sums[..3].iter().map(|s| s / b.mass_kg).collect();
        println!(
            "boom 0, {n} modes: translation x, y, z hold {fraction:.4?} of {:.5} kg",
            b.mass_kg
        );
        for j in 0..6 {
            assert!(sums[j] >= previous[j] - 1e-12, "sums grow with the modes");
        }
        for f in &fraction {
            assert!(*f <= 1.0 + 1e-9, "at most the boom's mass: {f}");
        }
        previous = sums;
    }
    // The JSON form says the same.
    assert_eq!(json.booms.len(), 2);
    assert_eq!(json.booms[0].modes.len(), r);
    let m0 = &json.booms[0].modes[0];
    assert!((m0.frequency_hz - modal.booms[0].frequency_hz(0)).abs() < 1e-12);
    assert!((m0.modal_mass_kg - 1.0).abs() < 1e-15);
}

/// One slender cantilever (1 m, 10 x 20 mm, TE 2 on 20 B4, the setup of
/// `tests/validation_participation.rs`) on a heavy rigid hub at rest: the first clamped mode's
/// effective mass of the hub's translation is Euler-Bernoulli's `(int phi)^2 / (L int phi^2)`
/// = 0.6131 of the boom's mass (1e-3).
#[test]
fn a_cantilever_on_a_rigid_hub_has_euler_bernoullis_first_effective_mass() {
    let req = parse_request(
        r#"{"boom":{"length_m":1.0,"section":{"kind":"rectangle","width_m":0.01,"height_m":0.02}},
            "model":{"expansion":{"order":2},"elements":{"count":20}},
            "spin":{"values_rad_s":[0]},"output":{"modes":8,"error_estimate":false},
            "satellite":{"hub":{"mass_kg":1000.0,"centre_of_mass_m":[0,0,0],
                "inertia_kg_m2":[[100,0,0],[0,100,0],[0,0,100]]},
              "spin_axis":[0,0,1],
              "booms":[{"root_m":[0.05,0,0],"direction":[1,0,0]}]}}"#,
    )
    .expect("the request parses");
    validate(&req, &Limits::default()).expect("valid");
    let (modal, _) =
        solver_modal_model(&req, 0.0, None, &RunSettings::default()).expect("modal model");
    let b = &modal.booms[0];
    let first = b.effective_mass(0);
    let fraction = first[..3].iter().fold(0.0f64, |a, v| a.max(*v)) / b.mass_kg;
    println!(
        "first mode {:.4} Hz: effective mass fraction {fraction:.5} (Euler-Bernoulli 0.61308)",
        b.frequency_hz(0)
    );
    assert!((fraction - 0.61308).abs() < 1e-3, "{fraction}");
}

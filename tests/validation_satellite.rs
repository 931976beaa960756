//! The satellite with a free hub (docs/satellite.md, validation table): the rigid limit
//! (Euler's equations linearized about steady spin), the infinite hub (the prescribed-spin
//! model), zero spin against the Euler-Bernoulli frequency equations of a cantilever on a free
//! rigid body, four equal booms, the component-mode model against the full-order coupled
//! model, angular-momentum, energy and energy-sink checks. Tolerances are stated at each
//! assertion; every model is TE 1 with the Poisson fix on a slender solid rectangle unless
//! said otherwise.
#![allow(clippy::needless_range_loop)]

mod common;
use boomcuf::solver::satellite::{
    boom_root_reactions, build_satellite, damping_matrix, first_order_real_part, general_roots,
    identify, inertial_frequency, stability, symmetry_family, whirl, BoomKind, BoomMount,
    ComponentBasis, Damping, MassProperties, Satellite, SpinModel, Whirl,
};
use boomcuf::solver::TipBody;
use boomcuf::solver::{
    BeamModel, EigenOptions, Grading, Isotropic, Prestress, Section, SectionShape,
};
use common::*;
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::PI;

const WIDTH_M: f64 = 0.010;
const HEIGHT_M: f64 = 0.006;
const LENGTH_M: f64 = 1.0;

fn rectangle_model(material: Isotropic, elements: usize) -> BeamModel {
    let section = Section {
        shape: SectionShape::Rectangle {
            width_m: WIDTH_M,
            height_m: HEIGHT_M,
        },
        rotation_rad: 0.0,
    };
    BeamModel::build(&spec(
        section,
        material,
        LENGTH_M,
        1,
        elements,
        Grading::Uniform,
    ))
    .expect("model")
}

/// Boom `b` of `n` at angle `2 pi b / n` about the spin axis `e_z`, root at `radius`: boom x
/// along the spin axis (out of plane), y radial, z tangential (in plane).
fn mount(b: usize, n: usize, radius: f64) -> BoomMount {
    let phi = 2.0 * PI * b as f64 / n as f64;
    let radial = Vector3::new(phi.cos(), phi.sin(), 0.0);
    let axis = Vector3::z();
    BoomMount {
        root_m: radial * radius,
        frame: Matrix3::from_columns(&[axis, radial, axis.cross(&radial)]),
    }
}

fn hub(mass: f64, inertia: [f64; 3]) -> MassProperties {
    MassProperties::from_inertia(
        mass,
        Vector3::zeros(),
        Matrix3::from_diagonal(&inertia.into()),
    )
}

fn reduced_basis(modes: usize) -> ComponentBasis {
    ComponentBasis::Reduced {
        anchors_rad_s: vec![0.0],
        modes,
        coriolis: true,
        opts: EigenOptions::default(),
    }
}

#[allow(clippy::too_many_arguments)]
fn satellite(
    model: &BeamModel,
    tip: Option<TipBody>,
    prestress: Prestress,
    hub: &MassProperties,
    booms: usize,
    radius: f64,
    spin: SpinModel,
    basis: &ComponentBasis,
) -> Satellite {
    let kinds = [BoomKind {
        model,
        tip,
        prestress,
    }];
    let mounts: Vec<(usize, BoomMount)> =
        (0..booms).map(|b| (0, mount(b, booms, radius))).collect();
    build_satellite(
        hub,
        &kinds,
        &mounts,
        &Vector3::z(),
        spin,
        basis,
        faer::Par::Seq,
    )
    .expect("satellite")
}

fn stiff(material: Isotropic, factor: f64) -> Isotropic {
    Isotropic {
        youngs_modulus_pa: material.youngs_modulus_pa * factor,
        ..material
    }
}

/// Rigid booms (E x 1e6): the nutation root in the spinning frame is
/// `Omega sqrt((I3 - I1)(I3 - I2) / (I1 I2))` of the whole satellite's principal inertias (to
/// 1e-6: the booms' flexibility moves it by `(Omega / w_boom)^2 ~ 1e-9`), the tilt root is at
/// `Omega` (1e-9), both for a major- and a minor-axis spin; about the intermediate axis a real
/// root appears (divergence of the rigid body).
#[test]
fn rigid_booms_reproduce_eulers_equations() {
    let model = rectangle_model(stiff(aluminium(), 1e6), 4);
    let spin = 3.0;
    // (hub inertias, expected kind of spin axis)
    for (inertia, major_or_minor) in [
        ([0.02, 0.03, 0.09], "major"),
        ([0.40, 0.30, 0.01], "minor"),
        ([0.30, 0.01, 0.05], "intermediate"),
    ] {
        let sat = satellite(
            &model,
            None,
            Prestress::Consistent,
            &hub(4.0, inertia),
            2,
            0.05,
            SpinModel::Free,
            &ComponentBasis::FullOrder,
        );
        let sys = &sat.system;
        let [i1, i2, i3] = sys.layout.inertias_kg_m2;
        let modes = sys.modes_at(spin).expect("modes");
        let p = (i3 - i1) * (i3 - i2) / (i1 * i2);
        if major_or_minor == "intermediate" {
            assert!(p < 0.0, "{i1} {i2} {i3}");
            let real = modes
                .modes
                .iter()
                .filter(|m| m.lambda.re > modes.tolerance)
                .count();
            assert_eq!(real, 1, "one divergent pair");
            let divergent = modes
                .modes
                .iter()
                .find(|m| m.lambda.re > modes.tolerance)
                .unwrap();
            let expected = spin * (-p).sqrt();
            assert!(
                rel(divergent.lambda.re, expected) < 1e-6,
                "{} vs {expected}",
                divergent.lambda
            );
            continue;
        }
        let rigid = identify(&modes, sys);
        let nut = &modes.modes[rigid.nutation.unwrap()];
        let tilt = &modes.modes[rigid.tilt.unwrap()];
        let expected = spin * p.sqrt();
        println!(
            "{major_or_minor}: I = {i1:.5} {i2:.5} {i3:.5}, nutation {} vs {expected}, tilt {}",
            nut.lambda, tilt.lambda
        );
        assert!(
            rel(nut.lambda.im, expected) < 1e-6,
            "{major_or_minor}: {} vs {expected}",
            nut.lambda
        );
        assert!(rel(tilt.lambda.im, spin) < 1e-9, "{}", tilt.lambda);
        assert!(
            modes.modes.iter().all(|m| m.lambda.re <= modes.tolerance),
            "stable when undamped: {:?} (tolerance {:e})",
            modes
                .modes
                .iter()
                .filter(|m| m.lambda.re > modes.tolerance)
                .map(|m| m.lambda)
                .collect::<Vec<_>>(),
            modes.tolerance
        );
        // The tilt of the angular momentum is fixed in inertial space: backward whirl at Omega.
        assert_eq!(whirl(&tilt.vector, tilt.lambda), Whirl::Backward);
        let inertial = inertial_frequency(tilt.lambda.im, spin, Whirl::Backward).unwrap();
        assert!(inertial < 1e-9 * spin);
    }
}

/// The spin angle is cyclic: its column of `K(Omega)` (before Routh's elimination) vanishes to
/// round-off (1e-12 of the largest rotation stiffness), for flexible booms with tip bodies
/// on every prestress model: the rotated-prestress coupling cancels the softening exactly.
#[test]
fn the_spin_angle_has_no_stiffness() {
    let model = rectangle_model(aluminium(), 6);
    let tip = TipBody::cuboid(0.05, [0.02, 0.02, 0.02], [0.0; 3]);
    for prestress in [
        Prestress::Consistent,
        Prestress::ConsistentRigidSection,
        Prestress::Analytic,
    ] {
        let sat = satellite(
            &model,
            Some(tip),
            prestress,
            &hub(4.0, [0.04, 0.04, 0.01]),
            3,
            0.05,
            SpinModel::Free,
            &ComponentBasis::FullOrder,
        );
        let sys = &sat.system;
        let scale = (0..2).map(|i| sys.k2[(i, i)].abs()).fold(0.0, f64::max);
        let col = (0..sys.dim())
            .map(|i| sys.k2[(i, 2)].abs())
            .fold(0.0, f64::max);
        assert!(col < 1e-12 * scale, "{prestress:?}: {col} vs {scale}");
    }
}

/// The frequencies of the spinning frame's boom roots (rigid-body roots left out), ascending
/// [rad/s].
fn boom_roots(sat: &Satellite, spin: f64) -> Vec<f64> {
    let modes = sat.system.modes_at(spin).expect("modes");
    let rigid = identify(&modes, &sat.system);
    modes
        .modes
        .iter()
        .enumerate()
        .filter(|(i, _)| !rigid.contains(*i))
        .map(|(_, m)| m.lambda.im)
        .collect()
}

/// Hub mass and inertia to infinity (1e9 kg, 1e9 kg m^2): every boom frequency of the free
/// satellite equals the prescribed-spin (clamped) one at the same spin rate, to 1e-6 (the
/// coupling scales with the boom-to-hub inertia ratio, about 1e-10 here), with a tip body,
/// consistent prestress and Coriolis, on the sweep's reduced basis.
#[test]
fn an_infinite_hub_reproduces_the_prescribed_spin() {
    let model = rectangle_model(aluminium(), 8);
    let tip = TipBody::cuboid(0.05, [0.02, 0.02, 0.02], [0.0; 3]);
    let basis = reduced_basis(12);
    let big = hub(1e9, [1e9, 1e9, 1.2e9]);
    let free = satellite(
        &model,
        Some(tip),
        Prestress::Consistent,
        &big,
        2,
        0.1,
        SpinModel::Free,
        &basis,
    );
    let clamped = satellite(
        &model,
        Some(tip),
        Prestress::Consistent,
        &big,
        2,
        0.1,
        SpinModel::Prescribed,
        &basis,
    );
    for spin in [0.0, 5.0, 15.0] {
        let f = boom_roots(&free, spin);
        let c = boom_roots(&clamped, spin);
        assert_eq!(f.len(), c.len(), "spin {spin}");
        for k in 0..16 {
            assert!(
                rel(f[k], c[k]) < 1e-6,
                "spin {spin} mode {k}: {} vs {}",
                f[k],
                c[k]
            );
        }
    }
}

/// Roots `beta L` of the Euler-Bernoulli cantilever whose root is fixed to a free rigid body
/// (docs/satellite.md section 7.2), by the determinant of the five conditions on
/// `W = c1 cosh + c2 sinh + c3 cos + c4 sin (beta y)` and the body coordinate `q`:
/// in plane (`q` = rotation `theta` about the axis, root at radius `R`):
/// `W(0) = R theta, W'(0) = theta, W''(L) = W'''(L) = 0,
///  J w^2 theta + N EI (W''(0) - R W'''(0)) = 0`;
/// out of plane (`q` = translation `a` along the axis):
/// `W(0) = a, W'(0) = 0, W''(L) = W'''(L) = 0, m w^2 a - N EI W'''(0) = 0`.
fn frequency_equation_roots(
    in_plane: bool,
    body: f64,
    n: f64,
    radius: f64,
    ei: f64,
    mpl: f64,
    count: usize,
) -> Vec<f64> {
    let l = LENGTH_M;
    let det = |bl: f64| -> f64 {
        let b = bl / l;
        let w2 = ei * b.powi(4) / mpl;
        let (ch, sh, c, s) = ((b * l).cosh(), (b * l).sinh(), (b * l).cos(), (b * l).sin());
        // Rows: W(0), W'(0), W''(L), W'''(L), body equation; columns c1..c4, q. Scaled by
        // cosh to keep the determinant finite.
        let (q0, q1) = if in_plane {
            (-radius, -1.0)
        } else {
            (-1.0, 0.0)
        };
        let body_row = if in_plane {
            // J w^2 theta + N EI (b^2 (c1 - c3) - R b^3 (c2 - c4)).
            [
                n * ei * b * b,
                -n * ei * radius * b.powi(3),
                -n * ei * b * b,
                n * ei * radius * b.powi(3),
                body * w2,
            ]
        } else {
            // m w^2 a - N EI b^3 (c2 - c4).
            [0.0, -n * ei * b.powi(3), 0.0, n * ei * b.powi(3), body * w2]
        };
        let m = nalgebra::Matrix5::from_rows(&[
            nalgebra::RowVector5::new(1.0, 0.0, 1.0, 0.0, q0),
            nalgebra::RowVector5::new(0.0, b, 0.0, b, q1),
            nalgebra::RowVector5::new(ch, sh, -c, -s, 0.0) / ch,
            nalgebra::RowVector5::new(sh, ch, s, -c, 0.0) / ch,
            nalgebra::RowVector5::from_row_slice(&body_row) / (ei * b.powi(3)),
        ]);
        m.determinant()
    };
    let mut roots = Vec::new();
    let mut x = 0.05;
    let step = 0.01;
    let mut fx = det(x);
    while roots.len() < count && x < 40.0 {
        let x2 = x + step;
        let f2 = det(x2);
        if fx.signum() != f2.signum() {
            let (mut a, mut bb, mut fa) = (x, x2, fx);
            for _ in 0..100 {
                let mid = 0.5 * (a + bb);
                let fm = det(mid);
                if fm.signum() == fa.signum() {
                    a = mid;
                    fa = fm;
                } else {
                    bb = mid;
                }
            }
            roots.push(0.5 * (a + bb));
        }
        x = x2;
        fx = f2;
    }
    roots
        .iter()
        .map(|bl| (ei * (bl / l).powi(4) / mpl).sqrt())
        .collect()
}

/// Zero spin, free hub, N = 2 and 4 equal booms: the collective modes (symmetry family 0) are
/// the roots of the frequency equations of a cantilever on a free rigid body, in plane with
/// the hub's rotation, out of plane with its translation, over hub-to-boom inertia ratios
/// from 0.1 to 100 (0.2 %, the TE 1 beam against Euler-Bernoulli as in
/// tests/validation_rotating.rs).
#[test]
fn zero_spin_collective_modes_match_the_free_body_frequency_equations() {
    let mat = aluminium();
    let model = rectangle_model(mat, 20);
    let mpl = mat.density_kg_m3 * WIDTH_M * HEIGHT_M;
    let boom_mass = mpl * LENGTH_M;
    let radius = 0.1;
    // In plane: bending along the boom z (tangential), I = w h^3 / 12; out of plane along x.
    let ei_in = mat.youngs_modulus_pa * WIDTH_M * HEIGHT_M.powi(3) / 12.0;
    let ei_out = mat.youngs_modulus_pa * HEIGHT_M * WIDTH_M.powi(3) / 12.0;
    for n in [2usize, 4] {
        // Boom inertia about the axis and boom mass, for the ratios.
        let boom_inertia = mpl * ((radius + LENGTH_M).powi(3) - radius.powi(3)) / 3.0;
        for ratio in [0.1, 1.0, 10.0, 100.0] {
            let j = ratio * n as f64 * boom_inertia;
            let m = ratio * n as f64 * boom_mass;
            // A hub with those: spin-axis inertia j, the other two such that e_z is principal.
            let h = hub(m, [0.6 * j, 0.7 * j, j]);
            let sat = satellite(
                &model,
                None,
                Prestress::Consistent,
                &h,
                n,
                radius,
                SpinModel::Free,
                &reduced_basis(16),
            );
            let modes = sat.system.modes_at(0.0).expect("modes");
            let mut collective: Vec<f64> = modes
                .modes
                .iter()
                .filter(|md| symmetry_family(&sat.system, &sat.components, &md.vector) == Some(0))
                .map(|md| md.lambda.im)
                .collect();
            collective.sort_by(f64::total_cmp);
            let mut expected = frequency_equation_roots(true, j, n as f64, radius, ei_in, mpl, 3);
            expected.extend(frequency_equation_roots(
                false, m, n as f64, radius, ei_out, mpl, 3,
            ));
            expected.sort_by(f64::total_cmp);
            println!(
                "N={n} ratio={ratio}: collective {:?}\n  expected {:?}",
                &collective[..6],
                &expected[..6]
            );
            for k in 0..4 {
                assert!(
                    rel(collective[k], expected[k]) < 2e-3,
                    "N={n} ratio={ratio} mode {k}: {} vs {}",
                    collective[k],
                    expected[k]
                );
            }
        }
    }
}

/// Four equal booms: the modes of symmetry family 2 (neighbouring booms in opposition) put no
/// force or moment on the hub, so they are the clamped boom's modes at the same spin rate
/// (1e-7 relative), with tip bodies, Coriolis and consistent prestress.
#[test]
fn four_booms_modes_without_hub_participation_are_the_clamped_ones() {
    let model = rectangle_model(aluminium(), 8);
    let tip = TipBody::cuboid(0.05, [0.02, 0.02, 0.02], [0.0; 3]);
    let basis = reduced_basis(12);
    let h = hub(4.0, [0.04, 0.04, 0.05]);
    let free = satellite(
        &model,
        Some(tip),
        Prestress::Consistent,
        &h,
        4,
        0.1,
        SpinModel::Free,
        &basis,
    );
    let clamped = satellite(
        &model,
        Some(tip),
        Prestress::Consistent,
        &h,
        4,
        0.1,
        SpinModel::Prescribed,
        &basis,
    );
    for spin in [0.0, 8.0] {
        let modes = free.system.modes_at(spin).expect("modes");
        let family2: Vec<f64> = modes
            .modes
            .iter()
            .filter(|m| symmetry_family(&free.system, &free.components, &m.vector) == Some(2))
            .map(|m| m.lambda.im)
            .collect();
        let c = boom_roots(&clamped, spin);
        assert!(family2.len() >= 8, "{}", family2.len());
        for w in family2.iter().take(8) {
            let nearest = c.iter().map(|x| rel(*x, *w)).fold(f64::INFINITY, f64::min);
            assert!(
                nearest < 1e-7,
                "spin {spin}: {w} has no clamped twin ({nearest})"
            );
        }
        // The eight lowest of the family (the ones compared above; at 51,553 rad/s a pair of
        // nearly coincident stiff modes mixes families at 1e-6).
        let lowest: Vec<_> = modes
            .modes
            .iter()
            .filter(|m| symmetry_family(&free.system, &free.components, &m.vector) == Some(2))
            .take(8)
            .collect();
        for m in lowest {
            {
                let share = m.tilt_share + m.spin_angle_share;
                assert!(
                    share < 1e-10,
                    "spin {spin}: {} has hub share {share}",
                    m.lambda
                );
            }
        }
    }
}

/// The component-mode model (reduced basis per distinct boom, with the static responses to
/// the root couplings) against the full-order coupled model: the 12 lowest roots of a free
/// satellite with three equal booms and tip bodies at three spin rates to 1e-6 relative.
#[test]
fn component_modes_match_the_full_order_coupled_model() {
    let model = rectangle_model(aluminium(), 6);
    let tip = TipBody::cuboid(0.05, [0.02, 0.02, 0.02], [0.0; 3]);
    let h = hub(2.0, [0.03, 0.03, 0.05]);
    let full = satellite(
        &model,
        Some(tip),
        Prestress::Consistent,
        &h,
        3,
        0.1,
        SpinModel::Free,
        &ComponentBasis::FullOrder,
    );
    let cms = satellite(
        &model,
        Some(tip),
        Prestress::Consistent,
        &h,
        3,
        0.1,
        SpinModel::Free,
        &reduced_basis(12),
    );
    for spin in [0.0, 6.0, 12.0] {
        let a = full.system.modes_at(spin).expect("full");
        let b = cms.system.modes_at(spin).expect("cms");
        for k in 0..12 {
            let (x, y) = (a.modes[k].lambda.im, b.modes[k].lambda.im);
            assert!(
                rel(x, y) < 1e-6,
                "spin {spin} root {k}: full {x} vs component modes {y}"
            );
        }
    }
}

/// Flexible booms, consistent prestress, no tip body (the case in which the discrete
/// prestress is in exact equilibrium with the load the coupling rotates): the inertially
/// fixed tilt is a root at `i Omega` to 1e-8, a check of the angular momentum's conservation
/// in the linearized model (its perturbation normal to the spin axis is fixed in inertial
/// space).
#[test]
fn the_tilt_of_the_angular_momentum_is_at_the_spin_rate_with_flexible_booms() {
    let model = rectangle_model(aluminium(), 8);
    let h = hub(4.0, [0.02, 0.03, 0.05]);
    let sat = satellite(
        &model,
        None,
        Prestress::Consistent,
        &h,
        2,
        0.05,
        SpinModel::Free,
        &ComponentBasis::FullOrder,
    );
    for spin in [2.0, 10.0, 20.0] {
        let modes = sat.system.modes_at(spin).expect("modes");
        let nearest = modes
            .modes
            .iter()
            .map(|m| (m.lambda.im - spin).abs() + m.lambda.re.abs())
            .fold(f64::INFINITY, f64::min);
        assert!(
            nearest < 1e-8 * spin,
            "spin {spin}: nearest root off by {nearest}"
        );
    }
}

/// The energy-sink verdict: with structural damping in the booms (modal ratio 1 %), the
/// nutation of a minor-axis spinner grows and that of a major-axis spinner decays, both
/// stable when undamped; the first-order energy-sink estimate of `Re(lambda)` has the sign
/// and, for this light damping, the size of the damped solve's (within 20 %).
#[test]
fn energy_sink_flags_the_minor_axis_spinner() {
    let model = rectangle_model(aluminium(), 8);
    let tip = TipBody::cuboid(0.05, [0.02, 0.02, 0.02], [0.0; 3]);
    for (inertia, unstable) in [([0.02, 0.03, 0.30], false), ([0.40, 0.35, 0.01], true)] {
        let h = hub(4.0, inertia);
        let sat = satellite(
            &model,
            Some(tip),
            Prestress::Consistent,
            &h,
            2,
            0.05,
            SpinModel::Free,
            &reduced_basis(12),
        );
        let d = damping_matrix(&sat.system, &sat.components, Damping::ModalRatio(0.01));
        let spin = 6.0;
        let modes = sat.system.modes_lowest(spin, 20).expect("modes");
        let rigid = identify(&modes, &sat.system);
        let s = stability(&sat.system, &modes, &rigid, Some(&d)).expect("stability");
        let damped = s.damped_nutation.unwrap();
        let estimate = s.energy_sink_real_part.unwrap();
        println!(
            "{inertia:?}: undamped unstable {}, damped nutation {damped}, estimate {estimate}",
            s.undamped_unstable
        );
        assert!(!s.undamped_unstable);
        assert_eq!(damped.re > 0.0, unstable, "{damped}");
        assert_eq!(estimate > 0.0, unstable, "{estimate}");
        assert!(
            rel(estimate, damped.re) < 0.2,
            "{estimate} vs {}",
            damped.re
        );
    }
}

/// The damping ratios of the coupled boom modes to first order in the damping
/// (`first_order_real_part`) against the damped roots themselves (every root of the damped
/// Routh-reduced problem by the dense general solve, the one nearest each undamped root): two
/// and three booms with 50 g tips on a major- and a minor-axis hub, 1 % modal and Rayleigh
/// damping, 0, 4 and 12 rad/s, the twelve lowest boom modes. The first-order ratio must be the
/// damped root's `-Re / |lambda|` to 2 % of it (the error is second order in the damping);
/// measured (printed): at most 3.2e-3 of it. And the hub's share is undamped: 9 of the modes
/// under 1 % modal damping have a ratio below 0.99 %.
#[test]
fn the_first_order_damping_ratios_are_the_damped_roots() {
    let model = rectangle_model(aluminium(), 8);
    let tip = TipBody::cuboid(0.05, [0.02, 0.02, 0.02], [0.0; 3]);
    let mut worst: f64 = 0.0;
    let mut below = 0;
    for (booms, inertia) in [(2, [0.02, 0.03, 0.30]), (3, [0.40, 0.35, 0.01])] {
        let h = hub(4.0, inertia);
        let sat = satellite(
            &model,
            Some(tip),
            Prestress::Consistent,
            &h,
            booms,
            0.05,
            SpinModel::Free,
            &reduced_basis(16),
        );
        for damping in [
            Damping::ModalRatio(0.01),
            Damping::Rayleigh {
                alpha: 0.05,
                beta: 2e-5,
            },
        ] {
            let d = damping_matrix(&sat.system, &sat.components, damping);
            for spin in [0.0, 4.0, 12.0] {
                let modes = sat.system.modes_lowest(spin, 16).expect("modes");
                let rigid = identify(&modes, &sat.system);
                let routh = sat.system.reduced_at(spin, Some(&d)).expect("routh");
                let roots = general_roots(&routh.k, &routh.g, &routh.m).expect("damped roots");
                let mut checked = 0;
                for (i, m) in modes.modes.iter().enumerate() {
                    if rigid.contains(i) || m.lambda.im <= 0.0 || checked == 12 {
                        continue;
                    }
                    checked += 1;
                    let re = first_order_real_part(&sat.system, &d, spin, m.lambda, &m.vector)
                        .expect("estimate");
                    let exact = roots
                        .iter()
                        .min_by(|a, b| (**a - m.lambda).norm().total_cmp(&(**b - m.lambda).norm()))
                        .expect("a root");
                    let zeta = -re / m.lambda.norm();
                    let zeta_exact = -exact.re / exact.norm();
                    let err = (zeta - zeta_exact).abs() / zeta_exact.abs();
                    worst = worst.max(err);
                    if matches!(damping, Damping::ModalRatio(_)) && zeta < 0.0099 {
                        below += 1;
                    }
                    assert!(
                        err < 0.02,
                        "{booms} booms, {damping:?}, {spin} rad/s, {} rad/s: zeta {zeta:.6e} vs \
                         the damped root's {zeta_exact:.6e}",
                        m.lambda.im
                    );
                }
                assert_eq!(checked, 12);
            }
        }
    }
    println!(
        "largest relative difference of the first-order damping ratio from the damped root's: \
         {worst:.2e}; modes below 0.99 % under 1 % modal damping: {below}"
    );
    assert!(below > 0, "the hub's undamped share lowers some ratios");
}

// ---------------------------------------------------------------------------------------
// Energy and angular momentum of the linearized coupled model. Equations of motion on the
// free satellite's coordinates `q = [theta_1, theta_2, theta_3, eta_1 .. eta_N]` (hub tilts
// about the principal axes e_1, e_2, spin angle about n, then the booms' component
// coordinates; the centre of mass held): `M q'' + Omega G_1 q' + (K_e + Omega^2 K_2) q = 0`,
// `G_1` skew (assembly.rs; `reduced_at` builds the QEP `lambda^2 M + lambda G + K`).

type C = faer::c64;

fn times(a: &faer::Mat<f64>, y: &[C]) -> Vec<C> {
    (0..a.nrows())
        .map(|i| (0..a.ncols()).map(|j| y[j] * a[(i, j)]).sum())
        .collect()
}

/// `x^H y`.
fn dot_h(x: &[C], y: &[C]) -> C {
    x.iter().zip(y).map(|(a, b)| a.conj() * *b).sum()
}

fn norm(y: &[C]) -> f64 {
    y.iter().map(|v| v.norm_sqr()).sum::<f64>().sqrt()
}

/// `K(Omega) = K_e + Omega^2 K_2` and `G(Omega) = Omega G_1` on all coordinates.
fn full_matrices(sat: &Satellite, spin: f64) -> (faer::Mat<f64>, faer::Mat<f64>) {
    let s = &sat.system;
    let n = s.dim();
    (
        faer::Mat::from_fn(n, n, |i, j| s.ke[(i, j)] + spin * spin * s.k2[(i, j)]),
        faer::Mat::from_fn(n, n, |i, j| spin * s.g1[(i, j)]),
    )
}

/// The energy `E = 1/2 q'^T M q' + 1/2 q^T K q` of the real motion
/// `q(t) = Re(sum_k c_k y_k e^{lambda_k t})` (all coordinates, spin angle restored).
fn energy_at(
    sat: &Satellite,
    k: &faer::Mat<f64>,
    parts: &[(C, &[C])],
    coefficients: &[C],
    t: f64,
) -> f64 {
    let n = sat.system.dim();
    let (mut q, mut dq) = (vec![0.0; n], vec![0.0; n]);
    for ((lambda, y), c) in parts.iter().zip(coefficients) {
        let phase = *c * (*lambda * t).exp();
        for i in 0..n {
            q[i] += (phase * y[i]).re;
            dq[i] += (phase * *lambda * y[i]).re;
        }
    }
    let quad = |a: &faer::Mat<f64>, x: &[f64]| -> f64 {
        (0..n)
            .map(|i| x[i] * (0..n).map(|j| a[(i, j)] * x[j]).sum::<f64>())
            .sum()
    };
    0.5 * quad(&sat.system.m, &dq) + 0.5 * quad(k, &q)
}

/// The undamped gyroscopic model conserves `E = 1/2 q'^T M q' + 1/2 q^T K q`
/// (`dE/dt = -q'^T G q' = 0`, `G` skew: the Coriolis force does no work). Checked on a
/// major-axis spinner (2 flexible booms with 50 g tip bodies, component basis) at 3, 10 and
/// 20 rad/s, on the coupled model's own eigen-solution:
///
/// * `G_1` skew on all coordinates (1e-14 of its largest entry), so `y^H G y` is imaginary
///   (`|Re| <= 1e-12 |y^H G y|`);
/// * each of the 8 lowest pairs, spin angle restored, solves the full (unreduced) equations
///   `(lambda^2 M + lambda G + K) y = 0` to 1e-9 of the size of the three terms: Routh's
///   reduction and the restoring of `theta_3` are the full system's;
/// * the quadratic form of that residual on the Routh-reduced matrices,
///   `w^2 y^H M' y = y^H K' y + w (i y^H G' y)` (`lambda = i w`), to 1e-10 of `w^2 y^H M' y`;
/// * a free response mixing the tilt, the nutation and the collective in-plane boom mode,
///   `q(t) = Re(sum c_k y_k e^{lambda_k t})`, exact for the undamped model, keeps `E(t)` at
///   six times over 10 s to 1e-10 relative; the modes' cross terms must vanish for that (the
///   eigenvectors' orthogonality relations), and a root 1e-6 off is seen. (This energy on all
///   coordinates equals the Routh-reduced one whatever the sign of the restored spin angle's
///   gyroscopic part: `T = 1/2 q_r'^T M_rr q_r' - ((M_3r q_r')^2 - (G_3r q_r)^2) / (2 M_33)`;
///   the spin angle is checked by `p_3` in the next test.)
#[test]
fn free_responses_of_the_linearized_model_conserve_energy() {
    let model = rectangle_model(aluminium(), 8);
    let tip = TipBody::cuboid(0.05, [0.02, 0.02, 0.02], [0.0; 3]);
    let sat = satellite(
        &model,
        Some(tip),
        Prestress::Consistent,
        &hub(4.0, [0.02, 0.03, 0.30]),
        2,
        0.05,
        SpinModel::Free,
        &reduced_basis(12),
    );
    let sys = &sat.system;
    let n = sys.dim();
    let gmax = (0..n)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .map(|(i, j)| sys.g1[(i, j)].abs())
        .fold(0.0, f64::max);
    let skew = (0..n)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .map(|(i, j)| (sys.g1[(i, j)] + sys.g1[(j, i)]).abs())
        .fold(0.0, f64::max);
    assert!(skew <= 1e-14 * gmax, "G_1 not skew: {skew} of {gmax}");
    let (mut worst_residual, mut worst_form, mut worst_energy) = (0.0f64, 0.0f64, 0.0f64);
    for spin in [3.0, 10.0, 20.0] {
        let (k, g) = full_matrices(&sat, spin);
        let modes = sys.modes_lowest(spin, 12).expect("modes");
        let routh = sys.reduced_at(spin, None).expect("routh");
        let cyclic = sys.cyclic(spin);
        let kept: Vec<usize> = (0..n).filter(|i| !cyclic.contains(i)).collect();
        for mode in modes.modes.iter().take(8) {
            let (l, y) = (mode.lambda, &mode.vector);
            assert!(l.re.abs() <= modes.tolerance, "undamped, stable: {l}");
            let (my, gy, ky) = (times(&sys.m, y), times(&g, y), times(&k, y));
            let r: Vec<C> = (0..n).map(|i| l * l * my[i] + l * gy[i] + ky[i]).collect();
            let scale = l.norm_sqr() * norm(&my) + l.norm() * norm(&gy) + norm(&ky);
            let residual = norm(&r) / scale;
            let yr: Vec<C> = kept.iter().map(|&i| y[i]).collect();
            let w = l.im;
            let mass = w * w * dot_h(&yr, &times(&routh.m, &yr)).re;
            let stiffness = dot_h(&yr, &times(&routh.k, &yr)).re;
            let gyro = dot_h(&yr, &times(&routh.g, &yr));
            assert!(
                gyro.re.abs() <= 1e-12 * gyro.norm().max(f64::MIN_POSITIVE),
                "y^H G y not imaginary: {gyro}"
            );
            // w (i y^H G y) = -w Im(y^H G y).
            let form = (mass - stiffness + w * gyro.im).abs() / mass;
            worst_residual = worst_residual.max(residual);
            worst_form = worst_form.max(form);
            assert!(
                residual < 1e-9,
                "spin {spin}, {l}: full residual {residual:e}"
            );
            assert!(form < 1e-10, "spin {spin}, {l}: quadratic form {form:e}");
        }
        // Free response: tilt, nutation, collective boom mode, each scaled to unit energy.
        let rigid = identify(&modes, sys);
        // The collective in-plane mode turns the hub about the spin axis: the lowest boom
        // mode with a spin-angle share (the antisymmetric ones have none, 1e-31 measured).
        let boom = (0..modes.modes.len())
            .find(|&i| !rigid.contains(i) && modes.modes[i].spin_angle_share > 1e-3)
            .unwrap();
        let picked = [rigid.tilt.unwrap(), rigid.nutation.unwrap(), boom];
        let parts: Vec<(C, &[C])> = picked
            .iter()
            .map(|&i| (modes.modes[i].lambda, modes.modes[i].vector.as_slice()))
            .collect();
        let coefficients: Vec<C> = parts
            .iter()
            .zip([C::new(1.0, 0.0), C::new(0.6, 0.3), C::new(-0.2, 0.5)])
            .map(|((l, y), c)| {
                let e = l.norm_sqr() * dot_h(y, &times(&sys.m, y)).re;
                c / e.sqrt()
            })
            .collect();
        let e0 = energy_at(&sat, &k, &parts, &coefficients, 0.0);
        let drift = [0.37, 1.3, 2.9, 4.1, 6.6, 9.7]
            .iter()
            .map(|&t| (energy_at(&sat, &k, &parts, &coefficients, t) - e0).abs() / e0)
            .fold(0.0, f64::max);
        worst_energy = worst_energy.max(drift);
        println!(
            "spin {spin}: E(0) = {e0:.6}, largest |E(t) - E(0)| / E(0) = {drift:.2e} (tilt {}, nutation {}, boom {})",
            parts[0].0, parts[1].0, parts[2].0
        );
        assert!(drift < 1e-10, "spin {spin}: energy drift {drift:e}");
        // The check sees a wrong eigenvalue: the collective mode's frequency 1e-6 high leaves
        // the oscillating part of its energy, `(lambda^2 y^T M y + y^T K y) e^{2 lambda t}`.
        let mut off = parts.clone();
        off[2].0 *= 1.0 + 1e-6;
        let o0 = energy_at(&sat, &k, &off, &coefficients, 0.0);
        let off_drift = [0.37, 1.3, 2.9, 4.1, 6.6, 9.7]
            .iter()
            .map(|&t| (energy_at(&sat, &k, &off, &coefficients, t) - o0).abs() / o0)
            .fold(0.0, f64::max);
        println!("  with the collective mode's lambda 1e-6 high: drift {off_drift:.2e}");
        assert!(
            off_drift > 1e-8,
            "the energy check does not see a wrong root"
        );
    }
    println!(
        "largest full residual {worst_residual:.2e}, quadratic form {worst_form:.2e}, energy drift {worst_energy:.2e}"
    );
}

/// Angular momentum of the linearized model. About the spin axis: the spin angle `theta_3`
/// has no stiffness, so its row reads `d/dt (M_3. q' + Omega G_1,3. q) = 0`; that momentum
/// (the change of the satellite's angular momentum about `n`: `M_3. q'` is
/// `n . int rho X x u'`, `Omega G_1,3. q` is `2 Omega int rho X . P u`) is the constant Routh's
/// elimination holds at zero. Every restored eigenvector must give
/// `p_3 = (lambda M_3. + Omega G_1,3.) y = 0` over all coordinates: checked to 1e-9 of
/// `|lambda| sqrt(M_33 y^H M y)` (the bound of the mass term) for the 20 lowest pairs of 2- and
/// 4-boom satellites with 50 g tip bodies at 2, 10 and 20 rad/s. Without the restored spin
/// angle the modes that turn the hub are off by more than 1e-3 (measured 3.9e-2 and 1.4). The
/// Coriolis part of `p_3` is small (flipping its sign moves `p_3` by 4e-5 of the bound, printed):
/// it sees only the booms' displacement along themselves. Normal to the axis: the
/// angular momentum is fixed in inertial space, so its tilt is a root at `i Omega` in the
/// spinning frame, whirling backward (inertial frequency 0): checked to 1e-9 relative with the
/// tip load through the rigid end section (`ConsistentRigidSection`, the prestress coupling
/// neglecting nothing, docs/satellite.md 3.2) and through the free-section traction
/// (`Consistent`, whose neglected symmetric part of the tip traction does not move it for this
/// centred cube: measured 3e-15).
#[test]
fn the_angular_momentum_is_conserved_about_and_normal_to_the_spin_axis() {
    let model = rectangle_model(aluminium(), 8);
    let tip = TipBody::cuboid(0.05, [0.02, 0.02, 0.02], [0.0; 3]);
    for (booms, inertia) in [(2, [0.02, 0.03, 0.30]), (4, [0.04, 0.04, 0.05])] {
        for prestress in [Prestress::ConsistentRigidSection, Prestress::Consistent] {
            let sat = satellite(
                &model,
                Some(tip),
                prestress,
                &hub(4.0, inertia),
                booms,
                0.05,
                SpinModel::Free,
                &reduced_basis(12),
            );
            let sys = &sat.system;
            let n = sys.dim();
            let (mut worst_p3, mut wrong_sign, mut worst_tilt) = (0.0f64, 0.0f64, 0.0f64);
            let mut missing = f64::INFINITY;
            for spin in [2.0, 10.0, 20.0] {
                let modes = sys.modes_lowest(spin, 20).expect("modes");
                for mode in &modes.modes {
                    let (l, y) = (mode.lambda, &mode.vector);
                    let mass: C = (0..n).map(|j| y[j] * sys.m[(2, j)]).sum();
                    let gyro: C = (0..n).map(|j| y[j] * (spin * sys.g1[(2, j)])).sum();
                    // Cauchy-Schwarz bound of the mass term, `|M_3. y| <= sqrt(M_33 y^H M y)`
                    // (M definite): the mode's angular momentum about the axis without the
                    // cancellation between hub and booms (1e-16 absolute when the mode does
                    // not turn the hub).
                    let kinetic = dot_h(y, &times(&sys.m, y)).re;
                    let scale = l.norm() * (sys.m[(2, 2)] * kinetic).sqrt();
                    let p3 = (l * mass + gyro).norm() / scale;
                    worst_p3 = worst_p3.max(p3);
                    assert!(
                        p3 < 1e-9,
                        "{booms} booms {prestress:?} spin {spin}, {l}: p_3 {p3:e}"
                    );
                    if mode.spin_angle_share > 1e-3 {
                        // The same with the spin angle left out (not restored) and with the
                        // opposite sign of the Coriolis part.
                        missing =
                            missing.min((l * (mass - y[2] * sys.m[(2, 2)]) + gyro).norm() / scale);
                        wrong_sign = wrong_sign.max((l * mass - gyro).norm() / scale);
                    }
                }
                let rigid = identify(&modes, sys);
                let tilt = &modes.modes[rigid.tilt.unwrap()];
                let off = (tilt.lambda - C::new(0.0, spin)).norm() / spin;
                worst_tilt = worst_tilt.max(off);
                assert_eq!(whirl(&tilt.vector, tilt.lambda), Whirl::Backward);
                assert!(
                    off < 1e-9,
                    "{booms} booms {prestress:?} spin {spin}: tilt {} off by {off:e}",
                    tilt.lambda
                );
            }
            println!(
                "{booms} booms, {prestress:?}: largest |p_3| {worst_p3:.2e}, without theta_3 (smallest) {missing:.2e}, with the Coriolis part's sign flipped (largest) {wrong_sign:.2e}, tilt |lambda - i Omega| / Omega {worst_tilt:.2e}"
            );
            assert!(missing > 1e-3, "the p_3 check does not see the spin angle");
        }
    }
}

/// The dense coupled problem of a satellite built with the symmetric path taken out.
fn dense_twin(sat: &mut Satellite) -> boomcuf::solver::satellite::CyclicSymmetry {
    sat.system
        .cyclic
        .take()
        .expect("a symmetric pattern of equal booms is detected as cyclic")
}

/// `max |(lambda^2 M + lambda Omega G_1 + K(Omega)) y| / ((|lambda|^2 |M| + |lambda| |G| + |K|)
/// |y|)` over `modes` on all coordinates (the spin angle restored).
fn full_residual(
    sat: &Satellite,
    spin: f64,
    modes: &[boomcuf::solver::satellite::SatelliteMode],
) -> f64 {
    let sys = &sat.system;
    let n = sys.dim();
    let k = faer::Mat::<f64>::from_fn(n, n, |i, j| sys.ke[(i, j)] + spin * spin * sys.k2[(i, j)]);
    let g = faer::Mat::<f64>::from_fn(n, n, |i, j| spin * sys.g1[(i, j)]);
    let (nk, ng, nm) = (k.norm_l2(), g.norm_l2(), sys.m.norm_l2());
    let mut worst = 0.0f64;
    for m in modes {
        let (l, y) = (m.lambda, &m.vector);
        let mut r2 = 0.0;
        for i in 0..n {
            let mut acc = faer::c64::new(0.0, 0.0);
            for j in 0..n {
                acc += y[j] * (l * l * sys.m[(i, j)] + l * g[(i, j)] + k[(i, j)]);
            }
            r2 += acc.norm_sqr();
        }
        let ny = y.iter().map(|v| v.norm_sqr()).sum::<f64>().sqrt();
        worst = worst.max(r2.sqrt() / ((l.norm_sqr() * nm + l.norm() * ng + nk) * ny));
    }
    worst
}

/// Equal booms in a symmetric pattern are solved by cyclic families (the hub's families
/// `k = 0` and `k = 1`, the clamped boom's problem once for every other family) and give the
/// dense coupled model's roots to 1e-8 (frequencies relative; real parts relative to
/// `|lambda|`), the same rigid roots, undamped verdict, damped nutation and energy-sink
/// estimate (1e-8), each mode's family as `symmetry_family` detects it on its vector, and
/// vectors that solve the full unreduced equations (1e-9): 2, 3, 4, 6 and 8 booms, with and
/// without tip bodies, modal or Rayleigh damping, at rest and spinning, the hub free (a
/// major- and a minor-axis spin) and prescribed. A pattern out of order stays dense.
#[test]
fn the_cyclic_families_reproduce_the_dense_coupled_model() {
    let model = rectangle_model(aluminium(), 4);
    let tip = TipBody::cuboid(0.05, [0.02, 0.02, 0.02], [0.0; 3]);
    let basis = reduced_basis(6);
    let mut worst = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    // (booms, tip body, hub inertias, spin model, damping)
    type Case = (usize, Option<TipBody>, [f64; 3], SpinModel, Damping);
    let cases: Vec<Case> = vec![
        (
            2,
            None,
            [0.04, 0.05, 0.09],
            SpinModel::Free,
            Damping::ModalRatio(0.01),
        ),
        (
            2,
            Some(tip),
            [0.40, 0.30, 0.01],
            SpinModel::Free,
            Damping::ModalRatio(0.01),
        ),
        (
            3,
            Some(tip),
            [0.04, 0.05, 0.09],
            SpinModel::Free,
            Damping::ModalRatio(0.01),
        ),
        (
            3,
            None,
            [0.40, 0.30, 0.01],
            SpinModel::Free,
            Damping::Rayleigh {
                alpha: 0.05,
                beta: 1e-5,
            },
        ),
        (
            4,
            Some(tip),
            [0.04, 0.05, 0.09],
            SpinModel::Free,
            Damping::ModalRatio(0.01),
        ),
        (
            4,
            None,
            [0.04, 0.05, 0.09],
            SpinModel::Prescribed,
            Damping::ModalRatio(0.01),
        ),
        (
            6,
            None,
            [0.04, 0.05, 0.09],
            SpinModel::Free,
            Damping::ModalRatio(0.005),
        ),
        (
            6,
            Some(tip),
            [0.40, 0.30, 0.01],
            SpinModel::Free,
            Damping::ModalRatio(0.01),
        ),
        (
            8,
            Some(tip),
            [0.04, 0.05, 0.09],
            SpinModel::Free,
            Damping::ModalRatio(0.01),
        ),
        (
            8,
            Some(tip),
            [0.04, 0.05, 0.09],
            SpinModel::Prescribed,
            Damping::ModalRatio(0.01),
        ),
    ];
    for (booms, tip, inertia, spin_model, damping) in cases {
        let mut sat = satellite(
            &model,
            tip,
            Prestress::Consistent,
            &hub(4.0, inertia),
            booms,
            0.05,
            spin_model,
            &basis,
        );
        let mut cyclic = Some(dense_twin(&mut sat));
        let d = damping_matrix(&sat.system, &sat.components, damping);
        let wanted = booms * 4 + 2;
        for spin in [0.0, 4.0, 12.0] {
            let dense = sat.system.modes_lowest(spin, wanted).expect("dense modes");
            let dense_rigid = identify(&dense, &sat.system);
            let dense_verdict =
                stability(&sat.system, &dense, &dense_rigid, Some(&d)).expect("dense verdict");
            sat.system.cyclic = cyclic.take();
            let sym = sat.system.modes_lowest(spin, wanted).expect("cyclic modes");
            let sym_rigid = identify(&sym, &sat.system);
            let sym_verdict =
                stability(&sat.system, &sym, &sym_rigid, Some(&d)).expect("cyclic verdict");
            let case = format!(
                "{booms} booms, tip {}, {inertia:?}, {spin_model:?}, {spin} rad/s",
                tip.is_some()
            );
            assert_eq!(dense.modes.len(), sym.modes.len(), "{case}");
            for (a, b) in dense.modes.iter().zip(&sym.modes) {
                let scale = a.lambda.norm().max(f64::MIN_POSITIVE);
                let df = (a.lambda.im - b.lambda.im).abs() / a.lambda.im.abs().max(1e-300);
                let dr = (a.lambda.re - b.lambda.re).abs() / scale;
                worst.0 = worst.0.max(df);
                worst.1 = worst.1.max(dr);
                assert!(
                    df < 1e-8 && dr < 1e-8,
                    "{case}: {} vs {}",
                    a.lambda,
                    b.lambda
                );
                assert_eq!(a.verdict, b.verdict, "{case}: {}", a.lambda);
            }
            // Each mode's family is the one today's detection reads off its vector.
            for m in &sym.modes {
                let detected = symmetry_family(&sat.system, &sat.components, &m.vector);
                assert_eq!(m.family, detected, "{case}: {}", m.lambda);
            }
            // Where a root is simple, the dense mode's detected family is the cyclic one's
            // (not for the tilt: a rigid motion of the whole satellite, its booms' relative
            // motion is round-off and so is its detected family).
            for (i, a) in dense.modes.iter().enumerate() {
                if dense_rigid.tilt == Some(i) {
                    continue;
                }
                let near = |m: &boomcuf::solver::satellite::SatelliteMode| {
                    (m.lambda - a.lambda).norm() <= 1e-6 * a.lambda.norm()
                };
                if dense.modes.iter().filter(|m| near(m)).count() == 1 {
                    let fam = symmetry_family(&sat.system, &sat.components, &a.vector);
                    assert_eq!(fam, sym.modes[i].family, "{case}: {}", a.lambda);
                    let ds = (a.rigid_share - sym.modes[i].rigid_share).abs()
                        + (a.tilt_share - sym.modes[i].tilt_share).abs()
                        + (a.spin_angle_share - sym.modes[i].spin_angle_share).abs();
                    assert!(ds < 1e-8, "{case}: {} shares differ by {ds}", a.lambda);
                }
            }
            // The rigid roots: the same roots, the same hybrid flag.
            let root = |m: &boomcuf::solver::satellite::SatelliteModes, i: Option<usize>| {
                i.map(|i| m.modes[i].lambda)
            };
            for (x, y) in [
                (root(&dense, dense_rigid.tilt), root(&sym, sym_rigid.tilt)),
                (
                    root(&dense, dense_rigid.nutation),
                    root(&sym, sym_rigid.nutation),
                ),
            ] {
                match (x, y) {
                    (Some(x), Some(y)) => {
                        assert!((x - y).norm() <= 1e-8 * x.norm(), "{case}: {x} vs {y}")
                    }
                    (None, None) => {}
                    _ => panic!("{case}: rigid roots {x:?} vs {y:?}"),
                }
            }
            assert_eq!(dense_rigid.hybrid, sym_rigid.hybrid, "{case}");
            assert_eq!(
                dense_verdict.undamped_unstable, sym_verdict.undamped_unstable,
                "{case}"
            );
            match (dense_verdict.damped_nutation, sym_verdict.damped_nutation) {
                (Some(x), Some(y)) => {
                    let e = (x - y).norm() / x.norm();
                    worst.2 = worst.2.max(e);
                    assert!(e <= 1e-8, "{case}: damped {x} vs {y}");
                }
                (None, None) => {}
                (x, y) => panic!("{case}: damped nutation {x:?} vs {y:?}"),
            }
            match (
                dense_verdict.energy_sink_real_part,
                sym_verdict.energy_sink_real_part,
            ) {
                (Some(x), Some(y)) => assert!(
                    (x - y).abs() <= 1e-8 * x.abs().max(1e-12),
                    "{case}: estimate {x} vs {y}"
                ),
                (None, None) => {}
                (x, y) => panic!("{case}: estimate {x:?} vs {y:?}"),
            }
            let res = full_residual(&sat, spin, &sym.modes);
            worst.3 = worst.3.max(res);
            assert!(res < 1e-9, "{case}: residual {res}");
            cyclic = sat.system.cyclic.take();
        }
    }
    println!(
        "worst: frequency {:.1e}, real part / |lambda| {:.1e}, damped nutation {:.1e}, residual {:.1e}",
        worst.0, worst.1, worst.2, worst.3
    );
    // Out of pattern order (0, 180, 90, 270 degrees): the dense path.
    let kinds = [BoomKind {
        model: &model,
        tip: None,
        prestress: Prestress::Consistent,
    }];
    let mounts: Vec<(usize, BoomMount)> = [0, 2, 1, 3]
        .iter()
        .map(|&b| (0, mount(b, 4, 0.05)))
        .collect();
    let sat = build_satellite(
        &hub(4.0, [0.04, 0.05, 0.09]),
        &kinds,
        &mounts,
        &Vector3::z(),
        SpinModel::Free,
        &basis,
        faer::Par::Seq,
    )
    .expect("satellite");
    assert!(sat.system.cyclic.is_none());
}

/// Each boom's root reaction in a coupled mode (`boom_root_reactions`, docs/satellite.md
/// section 5): the hub's own six equations balance the booms' reactions on every root (to
/// 1e-10 of the largest boom's; measured 2.9e-14), three booms with tip bodies on a light hub
/// at rest and spinning, rigid roots included; and one boom on a hub of 1e9 kg and 1e9 kg m^2
/// carries the prescribed-spin (clamped) model's reaction, mode by mode, to 1e-8 of its
/// largest component (measured 9.9e-11: the hub's part scales with the boom-to-hub inertia
/// ratio).
#[test]
fn boom_root_reactions_balance_the_hub_and_tend_to_the_clamped_ones() {
    let model = rectangle_model(aluminium(), 6);
    let tip = TipBody::cuboid(0.05, [0.02, 0.02, 0.02], [0.0; 3]);
    let light = hub(4.0, [0.04, 0.035, 0.01]);
    let sat = satellite(
        &model,
        Some(tip),
        Prestress::Consistent,
        &light,
        3,
        0.05,
        SpinModel::Free,
        &ComponentBasis::FullOrder,
    );
    let mounts: Vec<BoomMount> = (0..3).map(|b| mount(b, 3, 0.05)).collect();
    let mut worst: f64 = 0.0;
    let mut checked = 0;
    for spin in [0.0, 4.0, 12.0] {
        let modes = sat.system.modes_at(spin).expect("modes");
        for m in modes.modes.iter().take(20) {
            let loads = boom_root_reactions(
                &sat.system,
                &sat.components,
                &mounts,
                &light,
                spin,
                m.lambda,
                &m.vector,
            )
            .expect("reactions");
            let residual = loads.balance_residual;
            assert_eq!(loads.reactions.len(), 3);
            assert!(
                residual < 1e-10,
                "spin {spin} lambda {}: {residual:e}",
                m.lambda
            );
            worst = worst.max(residual);
            checked += 1;
        }
    }
    println!("hub balance: {checked} roots, largest residual {worst:e}");

    let big = hub(1e9, [1e9, 1e9, 1.2e9]);
    let basis = reduced_basis(12);
    let one = |spin_model| {
        satellite(
            &model,
            Some(tip),
            Prestress::Consistent,
            &big,
            1,
            0.1,
            spin_model,
            &basis,
        )
    };
    let (free, clamped) = (one(SpinModel::Free), one(SpinModel::Prescribed));
    let one_mount = [mount(0, 1, 0.1)];
    let boom_modes = |sat: &Satellite, spin: f64| {
        let modes = sat.system.modes_at(spin).expect("modes");
        let rigid = identify(&modes, &sat.system);
        let mut out: Vec<(f64, [f64; 6])> = modes
            .modes
            .iter()
            .enumerate()
            .filter(|(i, _)| !rigid.contains(*i))
            .map(|(_, m)| {
                let loads = boom_root_reactions(
                    &sat.system,
                    &sat.components,
                    &one_mount,
                    &big,
                    spin,
                    m.lambda,
                    &m.vector,
                )
                .expect("reactions");
                let w = &loads.reactions[0];
                let f = w.force_n_per_m;
                let t = w.moment_n_m_per_m;
                (m.lambda.im, [f[0], f[1], f[2], t[0], t[1], t[2]])
            })
            .collect();
        out.truncate(8);
        out
    };
    let mut largest: f64 = 0.0;
    for spin in [0.0, 5.0, 15.0] {
        let (f, c) = (boom_modes(&free, spin), boom_modes(&clamped, spin));
        for (k, ((wf, a), (wc, b))) in f.iter().zip(&c).enumerate() {
            assert!(rel(*wf, *wc) < 1e-6, "spin {spin} mode {k}: {wf} vs {wc}");
            let scale = b.iter().fold(0.0_f64, |s, v| s.max(v.abs()));
            let diff = a
                .iter()
                .zip(b)
                .fold(0.0_f64, |s, (x, y)| s.max((x - y).abs()));
            assert!(diff < 1e-8 * scale, "spin {spin} mode {k}: {a:?} vs {b:?}");
            largest = largest.max(diff / scale);
        }
    }
    println!("heavy hub against clamped: largest difference {largest:e} of the reaction");
}

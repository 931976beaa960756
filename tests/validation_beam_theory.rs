//! Non-rotating CUF models against beam theory and published CUF values.
#![allow(clippy::needless_range_loop)]

mod common;
use boomcuf::solver::Grading;
use boomcuf::solver::{Section, SectionShape};
use common::*;
use std::f64::consts::PI;

/// St Venant torsion constant of a solid rectangle `a x b` (a >= b), series solution.
fn rectangle_torsion_constant(a: f64, b: f64) -> f64 {
    let mut s = 0.0;
    for k in 0..50 {
        let n = (2 * k + 1) as f64;
        s += (n * PI * a / (2.0 * b)).tanh() / n.powi(5);
    }
    a * b.powi(3) / 3.0 * (1.0 - 192.0 / PI.powi(5) * (b / a) * s)
}

#[test]
fn slender_rectangle_matches_euler_bernoulli_axial_and_torsion() {
    // 20 mm (x) by 10 mm (z), 1 m long: slenderness 100 in the weak direction.
    let (b, h, l) = (0.02, 0.01, 1.0);
    let mat = aluminium();
    let section = Section {
        shape: SectionShape::Rectangle {
            width_m: b,
            height_m: h,
        },
        rotation_rad: 0.0,
    };
    let s = solve(&spec(section, mat, l, 6, 20, Grading::Root), 40, None);
    let rho_a = mat.density_kg_m3 * b * h;
    let ix = b * h.powi(3) / 12.0; // bending in z
    let iz = h * b.powi(3) / 12.0; // bending in x
    let e = mat.youngs_modulus_pa;
    let bz = s.of_class("bending-z");
    let bx = s.of_class("bending-x");
    for n in 0..3 {
        // Tolerance 0.5 %: shear and rotary inertia make TE slightly lower at n = 3.
        let fz = euler_bernoulli_hz(n, e * ix, rho_a, l);
        let fx = euler_bernoulli_hz(n, e * iz, rho_a, l);
        assert!(
            rel(bz[n], fz) < 5e-3,
            "bending-z {}: {} vs EB {}",
            n + 1,
            bz[n],
            fz
        );
        assert!(
            rel(bx[n], fx) < 5e-3,
            "bending-x {}: {} vs EB {}",
            n + 1,
            bx[n],
            fx
        );
    }
    // Axial: f = c / 4L with c = sqrt(E / rho); torsion: f = sqrt(G J / (rho Ip)) / 4L. 1 %.
    let f_axial = (e / mat.density_kg_m3).sqrt() / (4.0 * l);
    let j = rectangle_torsion_constant(b, h);
    let ip = ix + iz;
    let f_torsion = (mat.shear_modulus_pa() * j / (mat.density_kg_m3 * ip)).sqrt() / (4.0 * l);
    let axial = s.of_class("axial");
    let torsion = s.of_class("torsion");
    assert!(
        rel(axial[0], f_axial) < 1e-2,
        "axial {} vs {}",
        axial[0],
        f_axial
    );
    assert!(
        rel(torsion[0], f_torsion) < 1e-2,
        "torsion {} vs {}",
        torsion[0],
        f_torsion
    );
}

#[test]
fn thin_walled_closed_tube_bending_matches_euler_bernoulli() {
    let (r, t, l) = (0.05, 2e-3, 5.0);
    let mat = steel();
    let section = Section {
        shape: SectionShape::ClosedTube {
            radius_m: r,
            thickness_m: t,
        },
        rotation_rad: 0.0,
    };
    let s = solve(&spec(section, mat, l, 3, 16, Grading::Root), 12, None);
    let (ri, ro) = (r - t / 2.0, r + t / 2.0);
    let area = PI * (ro * ro - ri * ri);
    let i = PI / 4.0 * (ro.powi(4) - ri.powi(4));
    let rho_a = mat.density_kg_m3 * area;
    for name in ["bending-x", "bending-z"] {
        let f = s.of_class(name);
        for n in 0..2 {
            let eb = euler_bernoulli_hz(n, mat.youngs_modulus_pa * i, rho_a, l);
            // Tolerance 1 %.
            assert!(
                rel(f[n], eb) < 1e-2,
                "{name} {}: {} vs EB {}",
                n + 1,
                f[n],
                eb
            );
        }
    }
}

/// MUL2 verification case (benchmarks.md section d): L = 1 m, 0.1 x 0.1 m, aluminium,
/// 5 uniform B4. Published f1: TE1 without the Poisson fix 94.61, TE2 82.43, TE4 82.32 Hz.
#[test]
fn square_cantilever_reproduces_published_cuf_values() {
    let section = Section {
        shape: SectionShape::Rectangle {
            width_m: 0.1,
            height_m: 0.1,
        },
        rotation_rad: 0.0,
    };
    for (order, fix, published) in [(1, false, 94.61), (2, true, 82.43), (4, true, 82.32)] {
        let mut sp = spec(
            section.clone(),
            aluminium(),
            1.0,
            order,
            5,
            Grading::Uniform,
        );
        sp.poisson_locking_fix = fix;
        let s = solve(&sp, 2, None);
        // Published values are rounded to 0.01 Hz; we allow 0.03 %.
        assert!(
            rel(s.freqs_hz[0], published) < 3e-4,
            "TE{order}: {} vs published {published}",
            s.freqs_hz[0]
        );
        // The degenerate bending pair of the square section.
        assert!(rel(s.freqs_hz[1], s.freqs_hz[0]) < 1e-9);
    }
    // The TE2 second pair: 496.4 Hz.
    let s = solve(
        &spec(section, aluminium(), 1.0, 2, 5, Grading::Uniform),
        4,
        None,
    );
    assert!(rel(s.freqs_hz[2], 496.4) < 3e-4, "{}", s.freqs_hz[2]);
}

#[test]
fn poisson_fix_reproduces_euler_bernoulli_at_order_one() {
    // Slender square, TE1 with the fix: Euler-Bernoulli (plus a tiny shear effect).
    let a = 0.01;
    let section = Section {
        shape: SectionShape::Rectangle {
            width_m: a,
            height_m: a,
        },
        rotation_rad: 0.0,
    };
    let mat = aluminium();
    let s = solve(&spec(section, mat, 1.0, 1, 20, Grading::Uniform), 2, None);
    let eb = euler_bernoulli_hz(
        0,
        mat.youngs_modulus_pa * a.powi(4) / 12.0,
        mat.density_kg_m3 * a * a,
        1.0,
    );
    assert!(rel(s.freqs_hz[0], eb) < 1e-4, "{} vs {}", s.freqs_hz[0], eb);
}

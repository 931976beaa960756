//! Modal effective masses (docs/theory.md section 7.10) against beam theory: a slender solid
//! cantilever (1 m, 10 x 20 mm, TE 2 on 20 B4 elements) at rest.
//!
//! References, derived here: an Euler-Bernoulli cantilever's mode `n` has the effective mass
//! fraction `(int phi)^2 / (L int phi^2)` with `phi = cosh bx - cos bx - s (sinh bx - sin bx)`,
//! `cos bL cosh bL = -1`, `s = (cosh bL + cos bL) / (sinh bL + sin bL)`: 0.61308, 0.18830,
//! 0.06473 (midpoint quadrature below); a fixed-free bar's axial mode `n` has `8 / ((2n - 1)
//! pi)^2` (0.81057, 0.09006), and so has a uniform shaft's torsion mode for the rotation about
//! its axis.

use boomcuf::analysis::result::AnalysisResult;
use boomcuf::analysis::{parse_request, run};
use std::f64::consts::PI;

fn cantilever() -> AnalysisResult {
    let request = parse_request(
        r#"{"boom":{"length_m":1.0,"section":{"kind":"rectangle","width_m":0.01,"height_m":0.02}},
            "model":{"expansion":{"order":2},"elements":{"count":20}},
            "spin":{"values_rad_s":[0]},"output":{"modes":30,"error_estimate":false}}"#,
    )
    .expect("the request parses");
    run(&request).expect("the cantilever solves")
}

/// `b_n L` of `cos b cosh b = -1` by bisection.
fn eb_root(n: usize) -> f64 {
    let f = |b: f64| b.cos() * b.cosh() + 1.0;
    let centre = (n as f64 - 0.5) * PI;
    let (mut lo, mut hi) = if n == 1 {
        (1.0, 2.5)
    } else {
        (centre - 0.5, centre + 0.5)
    };
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(lo) * f(mid) <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The Euler-Bernoulli cantilever's effective mass fraction of mode `n`.
fn eb_fraction(n: usize) -> f64 {
    let b = eb_root(n);
    let s = (b.cosh() + b.cos()) / (b.sinh() + b.sin());
    let steps = 200_000;
    let (mut first, mut second) = (0.0, 0.0);
    for i in 0..steps {
        let x = (i as f64 + 0.5) / steps as f64;
        let phi = (b * x).cosh() - (b * x).cos() - s * ((b * x).sinh() - (b * x).sin());
        first += phi / steps as f64;
        second += phi * phi / steps as f64;
    }
    first * first / second
}

#[test]
fn a_slender_cantilevers_effective_masses_are_beam_theorys() {
    let r = cantilever();
    let modes = &r.spin_points[0].modes;
    let fraction = |class: &str, ordinal: usize, axis: usize| -> f64 {
        let m = modes
            .iter()
            .find(|m| m.class.dominant == class && m.class.ordinal == ordinal)
            .unwrap_or_else(|| panic!("no {class} {ordinal}"));
        let p = m.participation.as_ref().expect("participation");
        if class == "torsion" {
            p.effective_inertia_fraction[axis]
        } else {
            p.effective_mass_fraction[axis]
        }
    };
    // Bending along x (the thin direction, the lowest): 1e-3 for the first mode (measured
    // 3.3e-4: shear and the section's own inertia), 2e-4 for the next two.
    for (n, tol) in [(1, 1e-3), (2, 2e-4), (3, 2e-4)] {
        let (got, want) = (fraction("bending-x", n, 0), eb_fraction(n));
        println!("bending-x {n}: {got:.5} against Euler-Bernoulli {want:.5}");
        assert!((got - want).abs() < tol, "bending-x {n}: {got} vs {want}");
        // The same along z for the stiffer direction's modes.
        let z = fraction("bending-z", n, 2);
        assert!((z - want).abs() < tol, "bending-z {n}: {z} vs {want}");
    }
    // Axial modes (translation along the boom, y) and torsion (rotation about y): the bar's
    // 8 / ((2n - 1) pi)^2 within 3e-3 (measured 5e-4 axial; torsion 2e-3 below, the
    // rectangle's warping).
    for n in [1, 2] {
        let want = 8.0 / ((2 * n - 1) as f64 * PI).powi(2);
        let axial = fraction("axial", n, 1);
        let torsion = fraction("torsion", n, 1);
        println!("axial {n}: {axial:.5}, torsion {n}: {torsion:.5}, bar {want:.5}");
        assert!((axial - want).abs() < 3e-3, "axial {n}: {axial} vs {want}");
        assert!(
            (torsion - want).abs() < 3e-3,
            "torsion {n}: {torsion} vs {want}"
        );
    }
    // At rest the modes are mass-orthogonal: the fractions over all reported modes never
    // exceed the whole, and 30 modes hold most of it in every direction.
    for axis in 0..3 {
        let sum: f64 = modes
            .iter()
            .filter_map(|m| m.participation.as_ref())
            .map(|p| p.effective_mass_fraction[axis])
            .sum();
        println!("translation {axis}: 30 modes hold {sum:.4}");
        assert!(sum <= 1.0 + 1e-9 && sum > 0.89, "axis {axis}: {sum}");
    }
    // A mode moves the root's mass only along its own direction.
    let first = modes[0].participation.as_ref().expect("participation");
    assert!(first.effective_mass_fraction[1] < 1e-9 && first.effective_mass_fraction[2] < 1e-9);
}

/// The root reaction of a mode (docs/theory.md section 7.11) against Euler-Bernoulli beam
/// theory, from the stiffness side: at rest the clamp carries the bending moment `EI W''(0)`
/// and the shear force `EI W'''(0)` of the mode scaled to a mass-weighted RMS displacement of
/// 1 m, `W = phi / rms(phi)`, so `|M| = 2 EI b^2 / rms` and `|V| = 2 s EI b^3 / rms` (`b =
/// b_n / L`, `phi'' (0) = 2 b^2`, `phi'''(0) = -2 s b^3`). The service computes them from the
/// mode's inertia and the root couplings (`-w^2 R^T M phi` at rest): an independent check of
/// both. Bending along x of the cantilever above, modes 1 to 3, with the model's own bending
/// stiffness (`EI (f / f_EB)^2`): 1e-3, 3e-3 and 5e-3 for modes 1, 2, 3 (measured: the shear
/// force within 3e-4 in all three, the moment 5e-5, 1.7e-3 and 3.3e-3: shear deformation and
/// the section's rotary inertia, which Euler-Bernoulli leaves out, grow as `(b_n r)^2` with
/// the radius of gyration `r`).
#[test]
fn a_slender_cantilevers_root_reactions_are_beam_theorys() {
    let request = parse_request(
        r#"{"boom":{"length_m":1.0,"section":{"kind":"rectangle","width_m":0.01,"height_m":0.02}},
            "model":{"expansion":{"order":2},"elements":{"count":20}},
            "spin":{"values_rad_s":[0]},"output":{"modes":30,"error_estimate":false}}"#,
    )
    .expect("the request parses");
    let r = run(&request).expect("the cantilever solves");
    let ei = request.material.youngs_modulus_pa * r.model.section.second_moment_z_m4;
    let modes = &r.spin_points[0].modes;
    for (n, tol) in [(1, 1e-3), (2, 3e-3), (3, 5e-3)] {
        let m = modes
            .iter()
            .find(|m| m.class.dominant == "bending-x" && m.class.ordinal == n)
            .unwrap_or_else(|| panic!("no bending-x {n}"));
        let reaction = m.root_reaction.as_ref().expect("root reaction");
        let b = eb_root(n);
        let s = (b.cosh() + b.cos()) / (b.sinh() + b.sin());
        let steps = 200_000;
        let mean_square: f64 = (0..steps)
            .map(|i| {
                let x = (i as f64 + 0.5) / steps as f64;
                let phi = (b * x).cosh() - (b * x).cos() - s * ((b * x).sinh() - (b * x).sin());
                phi * phi / steps as f64
            })
            .sum();
        let rms = mean_square.sqrt();
        // The model's bending stiffness as its own frequency says: the solid section is
        // stiffer than Euler-Bernoulli's `EI` (the section cannot contract freely), by
        // `(f / f_EB)^2 - 1` = 2.0e-3 in mode 1 and 1.2e-3 in mode 2 (printed), and the
        // inertia-side reaction goes with `w^2`.
        let rho_a = request.material.density_kg_m3 * r.model.section.area_m2;
        let eb_hz = b * b * (ei / rho_a).sqrt() / (2.0 * PI);
        let stiffening = (m.frequency_hz / eb_hz).powi(2);
        let ei = ei * stiffening;
        let (moment, shear) = (2.0 * ei * b * b / rms, 2.0 * s * ei * b.powi(3) / rms);
        let (got_m, got_v) = (reaction.moment_n_m_per_m[2], reaction.force_n_per_m[0]);
        println!("bending-x {n}: (f / f_EB)^2 - 1 = {:.3e}", stiffening - 1.0);
        println!(
            "bending-x {n}: root moment {got_m:.5e} N m/m against {moment:.5e}, shear \
             {got_v:.5e} N/m against {shear:.5e}"
        );
        assert!((got_m - moment).abs() < tol * moment, "{got_m} vs {moment}");
        assert!((got_v - shear).abs() < tol * shear, "{got_v} vs {shear}");
        // The other components of a planar bending mode are round-off.
        assert!(reaction.force_n_per_m[2] < 1e-6 * shear);
        assert!(reaction.moment_n_m_per_m[0] < 1e-6 * moment);
    }
}

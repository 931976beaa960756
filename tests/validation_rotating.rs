//! Rotating slender cantilever (TE 1 with the Poisson fix, solid square) against the rotating
//! Euler-Bernoulli reference tables (docs/theory.md section 11): flapwise (out of the rotation
//! plane) from Wright et al. (1982) as tabulated in Bir (2009), AIAA 2009-1035, Table 3a, and
//! the delta = 1 / chordwise tables verified by Hermite FE and Frobenius series, the rotating
//! cantilever with a tip mass (Bir 2010, NREL/CP-500-47953, Table 5, after Wright 1982) and the
//! non-rotating tip-mass frequency equation (Hindawi MPE 2017, 1568019, Table 1; rotary-inertia
//! rows verified by closed form, FE and series).
#![allow(clippy::needless_range_loop)]
//! Tolerance 0.2 %. Analytic prestress, no Coriolis; the tip mass is a rigid body on
//! a rigid end section (docs/theory.md section 5) with its centre on the tip section.

mod common;
use boomcuf::analysis::inspect::classify_system_modes;
use boomcuf::solver::BeamModel;
use boomcuf::solver::EigenOptions;
use boomcuf::solver::Grading;
use boomcuf::solver::TipBody;
use boomcuf::solver::{Hub, Prestress, SpinSetup, SpinningSystem};
use boomcuf::solver::{ModeClass, MotionClass};
use boomcuf::solver::{Section, SectionShape};
use common::*;

const FLAP_DELTA0: [[f64; 4]; 13] = [
    [0.0, 3.5160, 22.0345, 61.6972],
    [1.0, 3.6816, 22.1810, 61.8418],
    [2.0, 4.1373, 22.6149, 62.2732],
    [3.0, 4.7973, 23.3203, 62.9850],
    [4.0, 5.5850, 24.2733, 63.9668],
    [5.0, 6.4495, 25.4461, 65.2050],
    [6.0, 7.3604, 26.8091, 66.6839],
    [7.0, 8.2996, 28.3341, 68.3860],
    [8.0, 9.2568, 29.9954, 70.2930],
    [9.0, 10.2257, 31.7705, 72.3867],
    [10.0, 11.2023, 33.6404, 74.6493],
    [11.0, 12.1843, 35.5890, 77.0639],
    [12.0, 13.1702, 37.6031, 79.6145],
];

const FLAP_DELTA1: [[f64; 4]; 7] = [
    [0.0, 3.5160, 22.0345, 61.6972],
    [2.0, 4.8337, 23.3660, 63.0676],
    [4.0, 7.4750, 26.9573, 66.9868],
    [6.0, 10.4439, 32.0272, 72.9863],
    [8.0, 13.5074, 37.9538, 80.5295],
    [10.0, 16.6064, 44.3682, 89.1563],
    [12.0, 19.7215, 51.0701, 98.5268],
];

const CHORD_DELTA0: [[f64; 4]; 7] = [
    [0.0, 3.5160, 22.0345, 61.6972],
    [2.0, 3.6218, 22.5263, 62.2411],
    [4.0, 3.8977, 23.9415, 63.8416],
    [6.0, 4.2632, 26.1290, 66.4134],
    [8.0, 4.6571, 28.9089, 69.8362],
    [10.0, 5.0490, 32.1197, 73.9765],
    [12.0, 5.4271, 35.6370, 78.7049],
];

const CHORD_DELTA1: [[f64; 4]; 4] = [
    [0.0, 3.5160, 22.0345, 61.6972],
    [4.0, 6.3148, 26.6588, 66.8672],
    [8.0, 10.8835, 37.1011, 80.1312],
    [12.0, 15.6505, 49.6403, 97.7933],
];

const TIP_MU1_FLAP: [[f64; 3]; 13] = [
    [0.0, 1.5573, 16.2501],
    [1.0, 1.9017, 16.7570],
    [2.0, 2.6696, 18.1910],
    [3.0, 3.5823, 20.3504],
    [4.0, 4.5429, 23.0229],
    [5.0, 5.5219, 26.0415],
    [6.0, 6.5091, 29.2917],
    [7.0, 7.5005, 32.6984],
    [8.0, 8.4945, 36.2133],
    [9.0, 9.4899, 39.8047],
    [10.0, 10.4864, 43.4517],
    [11.0, 11.4836, 47.1399],
    [12.0, 12.4814, 50.8594],
];

const TIP_MU1_CHORD: [[f64; 3]; 7] = [
    [0.0, 1.5573, 16.2501],
    [2.0, 1.7683, 18.0807],
    [4.0, 2.1536, 22.6727],
    [6.0, 2.5235, 28.6706],
    [8.0, 2.8559, 35.3186],
    [10.0, 3.1568, 42.2854],
    [12.0, 3.4329, 49.4235],
];

/// `[mu, j, beta_1 L, beta_2 L, beta_3 L]` of the non-rotating tip-mass frequency equation.
const TIP_STATIC: [[f64; 5]; 6] = [
    [1.0, 0.0, 1.24792, 4.03114, 7.13413],
    [1.0, 0.1, 1.19567, 2.50506, 4.97510],
    [1.0, 1.0, 0.93161, 1.84135, 4.90087],
    [5.0, 0.0, 0.87002, 3.94998, 7.08254],
    [5.0, 0.1, 0.86086, 2.46731, 4.86253],
    [5.0, 1.0, 0.78964, 1.54464, 4.77806],
];

/// A tip body of mass `mu m L` at the tip section with rotary inertia `j m L^3` about both
/// bending axes (a point mass when `j = 0`).
fn tip_body(mu: f64, j: f64, mass_per_length: f64, length: f64) -> TipBody {
    let s = j * mass_per_length * length.powi(3);
    TipBody {
        mass_kg: mu * mass_per_length * length,
        centre_m: [0.0; 3].into(),
        // J_xx = S_yy + S_zz = s, J_zz = S_xx + S_yy = s.
        second_moment_about_centre: [[s, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, s]].into(),
    }
}

/// Non-dimensional frequencies `omega_bar` of `class` for the slender square cantilever at
/// non-dimensional spin `lambda`, hub radius ratio `delta`, optional tip body `(mu, j)`.
fn nondimensional(
    lambdas: &[f64],
    delta: f64,
    tip: Option<(f64, f64)>,
    class: &str,
) -> Vec<Vec<f64>> {
    let a = 0.005;
    let length = 1.0;
    let mat = aluminium();
    let section = Section {
        shape: SectionShape::Rectangle {
            width_m: a,
            height_m: a,
        },
        rotation_rad: 0.0,
    };
    let model =
        BeamModel::build(&spec(section, mat, length, 1, 20, Grading::Uniform)).expect("model");
    let m = mat.density_kg_m3 * a * a;
    let setup = SpinSetup {
        hub: Hub {
            base_radius_m: delta * length,
            ..Hub::default()
        },
        tip: tip.map(|(mu, j)| tip_body(mu, j, m, length)),
        prestress: Prestress::Analytic,
    };
    let rot = SpinningSystem::assemble(&model, &setup, faer::Par::Seq).expect("system");
    let ei = mat.youngs_modulus_pa * a.powi(4) / 12.0;
    let scale = (m * length.powi(4) / ei).sqrt(); // omega_bar = omega * scale
    lambdas
        .iter()
        .map(|lambda| {
            let modes = rot
                .undamped_modes(
                    lambda / scale,
                    &EigenOptions {
                        modes: 8,
                        ..Default::default()
                    },
                )
                .expect("modes");
            let classes = classify_system_modes(&rot, &modes.vectors);
            modes
                .omega2
                .iter()
                .zip(&classes)
                .filter(|(_, c)| is_bending(c, class))
                .map(|(w2, _)| w2.sqrt() * scale)
                .collect()
        })
        .collect()
}

/// A bending mode of the direction `class` (`bending-x` or `bending-z`). With a tip body of
/// large rotary inertia the body's rocking (section rotation) can hold more of the kinetic
/// energy than the boom's bending (the tip body's energy is in the classification): such a mode counts by the larger of its two bending shares.
fn is_bending(c: &ModeClass, class: &str) -> bool {
    let (x, z) = (
        c.shares[MotionClass::BendingX],
        c.shares[MotionClass::BendingZ],
    );
    match c.dominant_name() {
        "section-rotation" => (class == "bending-x" && x > z) || (class == "bending-z" && z > x),
        name => name == class,
    }
}

fn check_tip(table: &[[f64; 3]], class: &str) {
    let lambdas: Vec<f64> = table.iter().map(|r| r[0]).collect();
    let bars = nondimensional(&lambdas, 0.0, Some((1.0, 0.0)), class);
    for (row, bar) in table.iter().zip(&bars) {
        for k in 0..2 {
            assert!(
                rel(bar[k], row[k + 1]) < 2e-3,
                "tip mu=1 {class} lambda={}: mode {} {} vs {}",
                row[0],
                k + 1,
                bar[k],
                row[k + 1]
            );
        }
    }
}

#[test]
fn rotating_cantilever_with_tip_mass_matches_bir_2010() {
    check_tip(&TIP_MU1_FLAP, "bending-x");
    check_tip(&TIP_MU1_CHORD, "bending-z");
}

#[test]
fn non_rotating_tip_mass_and_rotary_inertia_match_the_frequency_equation() {
    for row in TIP_STATIC {
        let bars = nondimensional(&[0.0], 0.0, Some((row[0], row[1])), "bending-x");
        for k in 0..3 {
            let beta = bars[0][k].sqrt();
            assert!(
                rel(beta * beta, row[k + 2] * row[k + 2]) < 2e-3,
                "mu={} j={}: mode {} beta L {} vs {}",
                row[0],
                row[1],
                k + 1,
                beta,
                row[k + 2]
            );
        }
    }
}

fn check(table: &[[f64; 4]], delta: f64, class: &str) {
    let lambdas: Vec<f64> = table.iter().map(|r| r[0]).collect();
    let bars = nondimensional(&lambdas, delta, None, class);
    for (row, bar) in table.iter().zip(&bars) {
        for k in 0..3 {
            assert!(
                rel(bar[k], row[k + 1]) < 2e-3,
                "{class} delta={delta} lambda={}: mode {} {} vs {}",
                row[0],
                k + 1,
                bar[k],
                row[k + 1]
            );
        }
    }
}

#[test]
fn flapwise_hub_radius_zero_matches_wright_1982() {
    check(&FLAP_DELTA0, 0.0, "bending-x");
}

#[test]
fn flapwise_hub_radius_one_matches_the_verified_table() {
    check(&FLAP_DELTA1, 1.0, "bending-x");
}

#[test]
fn chordwise_with_spin_softening_matches_the_verified_tables() {
    check(&CHORD_DELTA0, 0.0, "bending-z");
    check(&CHORD_DELTA1, 1.0, "bending-z");
}

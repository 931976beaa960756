//! Rotating slender cantilever (TE 1 with the Poisson fix, solid square) against the rotating
#![allow(clippy::needless_range_loop)]
//! Euler-Bernoulli tables of `shared/docs/benchmarks.md`: flapwise (out of the rotation plane)
//! from Wright et al. (1982) as tabulated in Bir (2009), AIAA 2009-1035, Table 3a, and the
//! delta = 1 / chordwise tables verified there by Hermite FE and Frobenius series.
//! Tolerance 0.2 % (issue 3). Analytic prestress, no Coriolis, no tip mass.

mod common;
use boomcuf::analysis::run::classify_modes;
use boomcuf::solver::eigen::EigenOptions;
use boomcuf::solver::element::Grading;
use boomcuf::solver::model::BeamModel;
use boomcuf::solver::rotation::{assemble, Hub};
use boomcuf::solver::section::{Section, SectionShape};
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

fn check(table: &[[f64; 4]], delta: f64, class: &str) {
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
    let hub = Hub {
        base_radius_m: delta * length,
        ..Hub::default()
    };
    let rot = assemble(&model, &hub);
    let ei = mat.youngs_modulus_pa * a.powi(4) / 12.0;
    let m = mat.density_kg_m3 * a * a;
    let scale = (m * length.powi(4) / ei).sqrt(); // omega_bar = omega * scale
    for row in table {
        let spin = row[0] / scale;
        let modes = rot
            .undamped_modes(
                spin,
                &EigenOptions {
                    modes: 8,
                    ..Default::default()
                },
            )
            .expect("modes");
        let classes = classify_modes(&model, &modes.vectors);
        let bars: Vec<f64> = modes
            .omega2
            .iter()
            .zip(&classes)
            .filter(|(_, c)| c.dominant_name() == class)
            .map(|(w2, _)| w2.sqrt() * scale)
            .collect();
        for k in 0..3 {
            assert!(
                rel(bars[k], row[k + 1]) < 2e-3,
                "{class} delta={delta} lambda={}: mode {} {} vs {}",
                row[0],
                k + 1,
                bars[k],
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

//! The ready-made requests (`boomcuf preset`, `GET /v1/presets`): the paper's boom and a
//! CubeSat carrying two of them.

use super::request::{
    AnalysisRequest, BoomInput, BoomPatternInput, DampingInput, HubBodyInput, HubInput,
    MaterialInput, ModelInput, OutputInput, SatelliteInput, SpinInput, SpinModelInput,
    TipLoadInput,
};

/// The paper's analysis: its boom, steel, TE 6 on 20 root-graded B4 elements, 10 modes, no tip
/// load, hub radius 0, spin 0-20 rad/s in 1 rad/s steps.
pub fn paper_preset() -> AnalysisRequest {
    AnalysisRequest {
        boom: BoomInput::default(),
        material: MaterialInput::default(),
        tip_load: None,
        hub: HubInput::default(),
        spin: SpinInput {
            from_rad_s: Some(0.0),
            to_rad_s: Some(20.0),
            steps: Some(21),
            values_rad_s: None,
        },
        model: ModelInput::default(),
        output: OutputInput::default(),
        satellite: None,
    }
}

/// The CubeSat of docs/satellite.md section 8: a 3U hub (4 kg, 10 x 10 x 34 cm, long axis
/// `z`) with two of the paper's 1.2 m tape booms along `+-x` from its side faces, each with a
/// 30 g, 20 mm tip sensor, spinning about `y` (normal to the booms and to the hub's long axis:
/// a major-axis spin), the hub free; 0.5 % modal damping for the energy-sink verdict; spin
/// 0-20 rad/s in 1 rad/s steps, 8 modes.
pub fn cubesat_preset() -> AnalysisRequest {
    let (mass_kg, side_m, long_m) = (4.0, 0.10, 0.34);
    let transverse = mass_kg * (side_m * side_m + long_m * long_m) / 12.0;
    let axial = mass_kg * (2.0 * side_m * side_m) / 12.0;
    let mut r = paper_preset();
    r.tip_load = Some(TipLoadInput {
        mass_kg: Some(0.03),
        mass_ratio: None,
        ..TipLoadInput::default()
    });
    r.output.modes = 8;
    r.satellite = Some(SatelliteInput {
        spin: SpinModelInput::Free,
        hub: HubBodyInput {
            mass_kg,
            centre_of_mass_m: [0.0; 3],
            inertia_kg_m2: [
                [transverse, 0.0, 0.0],
                [0.0, transverse, 0.0],
                [0.0, 0.0, axial],
            ],
        },
        spin_axis: [0.0, 1.0, 0.0],
        booms: None,
        boom_pattern: Some(BoomPatternInput {
            count: 2,
            radius_m: side_m / 2.0,
            first_direction: Some([1.0, 0.0, 0.0]),
        }),
        damping: Some(DampingInput {
            modal_ratio: Some(0.005),
            rayleigh_mass_per_s: None,
            rayleigh_stiffness_s: None,
        }),
    });
    r
}

/// The presets: name, description and request (the command line's `boomcuf preset` and the
/// service's `/v1/presets` offer the same).
pub fn presets() -> Vec<(&'static str, &'static str, AnalysisRequest)> {
    vec![
        (
            "paper",
            "The seed paper's tape-spring boom: 1.2 m steel open arc (R 13.3 mm, 1.85 rad, \
             t 0.1 mm), TE 6 on 20 root-graded B4 elements, 10 modes, spin 0-20 rad/s in 21 \
             points",
            paper_preset(),
        ),
        (
            "cubesat",
            "A 3U CubeSat (4 kg, 10 x 10 x 34 cm) with two of the paper's 1.2 m tape booms and \
             30 g tip sensors, spinning about the axis normal to the booms and the hub's long \
             axis, hub free, 0.5 % modal damping; 8 modes, spin 0-20 rad/s in 21 points",
            cubesat_preset(),
        ),
    ]
}

/// The preset called `name`.
pub fn preset(name: &str) -> Option<AnalysisRequest> {
    presets()
        .into_iter()
        .find(|(n, _, _)| *n == name)
        .map(|(_, _, r)| r)
}

//! What the validator accepts runs: the inputs a hostile tester found valid by the validator
//! but failing as jobs are refused with their field, and random requests drawn over the whole
//! allowed ranges either are refused with a field or run to the end.

use boomcuf::analysis::request::{SectionInput, SpinInput, TipLoadInput, TipSizeInput};
use boomcuf::analysis::{paper_preset, parse_request, run, validate, AnalysisRequest, Limits};

fn refused_at(json: &str) -> Vec<String> {
    let req = parse_request(json).expect("parses");
    match validate(&req, &Limits::default()) {
        Ok(()) => Vec::new(),
        Err(errors) => errors.into_iter().map(|e| e.pointer).collect(),
    }
}

#[test]
fn the_testers_valid_but_failing_inputs_are_refused_with_their_field() {
    let cases = [
        (
            r#"{"material":{"poisson_ratio":0.4999999999}}"#,
            "/material/poisson_ratio",
        ),
        (r#"{"boom":{"length_m":5e-324}}"#, "/boom/length_m"),
        (r#"{"boom":{"length_m":1e-300}}"#, "/boom/length_m"),
        (r#"{"boom":{"length_m":999.9}}"#, "/model/elements/count"),
        (
            r#"{"boom":{"section":{"kind":"open_arc","radius_m":0.0133,"angle_rad":1.85,"thickness_m":1e-30}}}"#,
            "/boom/section/thickness_m",
        ),
        (
            r#"{"boom":{"section":{"kind":"open_arc","radius_m":0.0133,"angle_rad":1e-12,"thickness_m":1e-4}}}"#,
            "/boom/section/angle_rad",
        ),
        // A wall so thin that order 6 cannot be trusted: the basis is checked at validation.
        (
            r#"{"boom":{"section":{"kind":"open_arc","radius_m":0.0133,"angle_rad":1.85,"thickness_m":2e-7}}}"#,
            "/model/expansion/order",
        ),
        // The largest request the old limits took: over the memory and work limits.
        (
            r#"{"model":{"expansion":{"order":10},"elements":{"count":101}},"output":{"modes":60},"spin":{"from_rad_s":0,"to_rad_s":20,"steps":2001}}"#,
            "/model/expansion/order",
        ),
    ];
    for (json, pointer) in cases {
        let at = refused_at(json);
        assert!(
            at.iter().any(|p| p == pointer),
            "{json}: expected a problem at {pointer}, got {at:?}"
        );
    }
}

/// A small deterministic generator (xorshift64*).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Log-uniform in `[lo, hi]`.
    fn log(&mut self, lo: f64, hi: f64) -> f64 {
        (lo.ln() + self.next() * (hi.ln() - lo.ln())).exp()
    }

    fn pick(&mut self, n: usize) -> usize {
        ((self.next() * n as f64) as usize).min(n - 1)
    }
}

fn random_request(rng: &mut Rng) -> AnalysisRequest {
    let mut r = paper_preset();
    r.boom.length_m = rng.log(1e-3, 1e3);
    let radius = rng.log(1e-4, 10.0);
    r.boom.section = match rng.pick(3) {
        0 => SectionInput::OpenArc {
            radius_m: radius,
            angle_rad: rng.log(1e-3, 0.999 * std::f64::consts::TAU),
            thickness_m: radius * rng.log(1e-5, 0.9),
            rotation_rad: rng.next() * 3.0,
        },
        1 => SectionInput::ClosedTube {
            radius_m: radius,
            thickness_m: radius * rng.log(1e-5, 0.9),
            rotation_rad: 0.0,
        },
        _ => SectionInput::Rectangle {
            width_m: rng.log(1e-5, 10.0),
            height_m: rng.log(1e-5, 10.0),
            rotation_rad: rng.next(),
        },
    };
    r.material.youngs_modulus_pa = rng.log(1e5, 1e13);
    r.material.poisson_ratio = -0.999 + rng.next() * 1.4989;
    r.material.density_kg_m3 = rng.log(1.0, 1e5);
    r.model.expansion.order = 1 + rng.pick(4);
    r.model.elements.count = 1 + rng.pick(8);
    r.model.coriolis = rng.next() < 0.7;
    r.output.modes = 1 + rng.pick(6);
    r.spin = SpinInput {
        from_rad_s: Some(0.0),
        to_rad_s: Some(rng.log(1e-3, 1e4)),
        steps: Some(2 + rng.pick(5)),
        values_rad_s: None,
    };
    if rng.next() < 0.5 {
        r.tip_load = Some(TipLoadInput {
            mass_kg: None,
            mass_ratio: Some(rng.log(1e-3, 1e4)),
            size: TipSizeInput {
                along_y_m: rng.log(1e-4, 100.0),
                along_x_m: rng.log(1e-4, 100.0),
                along_z_m: rng.log(1e-4, 100.0),
            },
            offset_m: [0.0; 3],
        });
    }
    if rng.next() < 0.5 {
        r.hub.base_radius_ratio = Some(rng.log(1e-3, 1e3));
    }
    r
}

#[test]
fn random_requests_over_the_allowed_ranges_are_refused_or_run() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let (mut accepted, mut failures) = (0, Vec::new());
    for case in 0..1500 {
        let req = random_request(&mut rng);
        if validate(&req, &Limits::default()).is_err() {
            continue;
        }
        accepted += 1;
        if let Err(e) = run(&req) {
            failures.push(format!(
                "case {case}: {e}\n{}",
                serde_json::to_string(&req).unwrap_or_default()
            ));
        }
    }
    eprintln!(
        "{accepted} of 1500 random requests passed validation; {} of them failed to run",
        failures.len()
    );
    assert!(
        accepted >= 30,
        "only {accepted} of 1500 random requests were valid"
    );
    assert!(
        failures.is_empty(),
        "{} accepted requests failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// A random satellite on a small boom: hub mass and principal moments over wide ranges (some
/// violating the triangle inequality), a tilted inertia now and then, 1 to 6 booms at a
/// random radius, a random spin axis among the satellite's axes (or a tilted one), free or
/// prescribed, damped or not.
fn random_satellite(rng: &mut Rng) -> AnalysisRequest {
    use boomcuf::analysis::request::{
        BoomPatternInput, DampingInput, HubBodyInput, SatelliteInput, SpinModelInput,
    };
    let mut r = paper_preset();
    r.boom.length_m = rng.log(0.05, 5.0);
    r.boom.section = SectionInput::Rectangle {
        width_m: 0.01,
        height_m: 0.005,
        rotation_rad: 0.0,
    };
    r.model.expansion.order = 1;
    r.model.elements.count = 2 + rng.pick(3);
    r.output.modes = 1 + rng.pick(3);
    r.output.error_estimate = false;
    r.spin = SpinInput {
        from_rad_s: Some(0.0),
        to_rad_s: Some(rng.log(1e-2, 50.0)),
        steps: Some(2 + rng.pick(2)),
        values_rad_s: None,
    };
    if rng.next() < 0.5 {
        r.tip_load = Some(TipLoadInput {
            mass_kg: Some(rng.log(1e-3, 10.0)),
            mass_ratio: None,
            ..TipLoadInput::default()
        });
    }
    // A box's moments (edges 1 cm to 1 m), or now and then three unrelated ones (most of
    // which no body has).
    let mass_kg = rng.log(1e-3, 1e6);
    let moments = if rng.next() < 0.9 {
        let e = [rng.log(0.01, 1.0), rng.log(0.01, 1.0), rng.log(0.01, 1.0)];
        let box_moment = |a: f64, b: f64| mass_kg * (a * a + b * b) / 12.0;
        [
            box_moment(e[1], e[2]),
            box_moment(e[0], e[2]),
            box_moment(e[0], e[1]),
        ]
    } else {
        [
            rng.log(1e-4, 10.0),
            rng.log(1e-4, 10.0),
            rng.log(1e-4, 10.0),
        ]
    };
    let tilt = if rng.next() < 0.2 {
        rng.next() * 0.1
    } else {
        0.0
    };
    let mut inertia = [[0.0; 3]; 3];
    for (i, row) in inertia.iter_mut().enumerate() {
        row[i] = moments[i];
    }
    inertia[0][1] = tilt * moments[0];
    inertia[1][0] = tilt * moments[0];
    let axes = [
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.6, 0.8],
    ];
    r.satellite = Some(SatelliteInput {
        spin: if rng.next() < 0.7 {
            SpinModelInput::Free
        } else {
            SpinModelInput::Prescribed
        },
        hub: HubBodyInput {
            mass_kg,
            centre_of_mass_m: [0.0; 3],
            inertia_kg_m2: inertia,
        },
        spin_axis: axes[rng.pick(4)],
        booms: None,
        boom_pattern: Some(BoomPatternInput {
            count: 1 + rng.pick(6),
            radius_m: rng.log(1e-3, 10.0),
            first_direction: None,
        }),
        damping: (rng.next() < 0.5).then(|| DampingInput {
            modal_ratio: Some(rng.log(1e-4, 0.5)),
            rayleigh_mass_per_s: None,
            rayleigh_stiffness_s: None,
        }),
    });
    r
}

/// Random satellites are refused naming a field or run to the end (with the satellite
/// section): nothing the validator accepts fails or hangs in the satellite stage. Its first
/// run found a hang: a 50 t hub spun about its minor axis on four 4.6 mm booms sent faer's
/// multishift QR into an endless loop (`solver/linalg/general.rs` says what is used instead).
#[test]
fn random_satellites_are_refused_or_run() {
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let (mut accepted, mut failures) = (0, Vec::new());
    let cases = 300;
    for case in 0..cases {
        let req = random_satellite(&mut rng);
        if validate(&req, &Limits::default()).is_err() {
            continue;
        }
        accepted += 1;
        match run(&req) {
            Ok(result) if result.satellite.is_some() => {}
            Ok(_) => failures.push(format!("case {case}: no satellite section")),
            Err(e) => failures.push(format!(
                "case {case}: {e}\n{}",
                serde_json::to_string(&req).unwrap_or_default()
            )),
        }
    }
    eprintln!(
        "{accepted} of {cases} random satellites passed validation; {} of them failed to run",
        failures.len()
    );
    assert!(
        accepted >= 30,
        "only {accepted} of {cases} random satellites were valid"
    );
    assert!(
        failures.is_empty(),
        "{} accepted satellites failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

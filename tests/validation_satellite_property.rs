//! The satellite's verdict cannot contradict the rigid-body rule (docs/satellite.md section
//! 5): 320 random free satellites through `analysis::run` (1-8 booms, hub inertias from 1e-3
//! to 1e3 times the booms', box, isotropic and flat hubs, damped and undamped, Young's modulus
//! at the top of its range so that the booms are nearly rigid at the spin rates drawn). For
//! each: the reported nutation against Euler's formula on the reported principal inertias,
//! and the verdict against the rigid-body rule (major axis with damping: stable; minor axis
//! with damping: unstable; intermediate: unstable undamped; without damping: stable for a
//! major or minor axis). A verdict that differs must say which root and why. The counts are
//! printed (`-- --nocapture`).

use boomcuf::analysis::{run, validate, AnalysisRequest, Limits};
use serde_json::json;
use std::f64::consts::PI;

/// Random satellites drawn.
const SATELLITES: usize = 320;

/// Nutation against Euler's formula: 1e-3 relative where the inertias are well apart. Where
/// two principal inertias nearly tie (the nutation ratio below 0.05: isotropic hubs and single
/// booms on light hubs) the nutation frequency is `Omega` times a small difference of
/// inertias, which the booms' quasi-static deformation moves by a part of the booms' inertia
/// of order `(Omega / w_1)^2`; there the bound is 1e-3 of the spin rate (measured: see the
/// printed worst cases).
const NUTATION_TOLERANCE: f64 = 1e-3;

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
    fn log_range(&mut self, lo: f64, hi: f64) -> f64 {
        (lo.ln() + (hi.ln() - lo.ln()) * self.next()).exp()
    }
    fn pick(&mut self, n: usize) -> usize {
        ((self.next() * n as f64) as usize).min(n - 1)
    }
}

/// One random satellite: the request, and the spin rate it is judged at.
fn satellite(rng: &mut Rng) -> (AnalysisRequest, f64) {
    let booms = 1 + rng.pick(8);
    let length_m = rng.range(0.4, 1.5);
    let (width_m, height_m) = (rng.range(0.006, 0.02), rng.range(0.004, 0.012));
    let density = 2700.0;
    let youngs = 1e13;
    let radius_m = rng.range(0.02, 0.3);
    let boom_mass = density * width_m * height_m * length_m;
    let tip_mass = if rng.next() < 0.5 {
        rng.range(0.0, 0.5) * boom_mass
    } else {
        0.0
    };
    // The booms' inertia about the spin axis (rigid, about the hub's centre).
    let about_axis = |m: f64, r0: f64, l: f64| m * (r0 * r0 + r0 * l + l * l / 3.0);
    let boom_inertia = booms as f64
        * (about_axis(boom_mass, radius_m, length_m) + tip_mass * (radius_m + length_m).powi(2));
    let ratio = rng.log_range(1e-3, 1e3);
    let j = ratio * boom_inertia;
    // The hub's principal moments about x, y (the spin axis), z.
    let shape = rng.pick(3);
    let inertia = match shape {
        // A box of random proportions.
        0 => {
            let (a, b, c) = (
                rng.range(0.2, 1.0),
                rng.range(0.2, 1.0),
                rng.range(0.2, 1.0),
            );
            let (ix, iy, iz) = (b * b + c * c, a * a + c * c, a * a + b * b);
            let s = j / iy;
            [ix * s, iy * s, iz * s]
        }
        // Isotropic.
        1 => [j, j, j],
        // A flat disc, its symmetry axis either the spin axis or across it.
        _ => {
            if rng.next() < 0.5 {
                [j / 2.0, j, j / 2.0]
            } else {
                [j, j / 2.0, j / 2.0]
            }
        }
    };
    let hub_mass = rng.log_range(0.5, 50.0) * booms as f64 * (boom_mass + tip_mass);
    // The booms' first clamped bending frequency (Euler-Bernoulli, the softer plane) bounds
    // the spin rate: the booms are nearly rigid at Omega <= w_1 / 100 (their deformation
    // under spin moves their inertia by a part in (Omega / w_1)^2 <= 1e-4).
    let ei = youngs * width_m * height_m.powi(3) / 12.0;
    let mu = density * width_m * height_m;
    let w1 =
        3.516 * (ei / (mu * length_m.powi(4))).sqrt() / (1.0 + 4.0 * tip_mass / boom_mass).sqrt();
    let spin = rng.range(0.2, 1.0) * (w1 / 100.0).min(20.0);
    let first = rng.range(0.0, 2.0 * PI);
    let arrangement = if booms == 1 {
        json!({"booms": [{"root_m": [radius_m, 0.0, 0.0], "direction": [1.0, 0.0, 0.0]}]})
    } else {
        json!({"boom_pattern": {"count": booms, "radius_m": radius_m,
                                "first_direction": [first.cos(), 0.0, first.sin()]}})
    };
    let damping = (rng.next() < 0.5).then(|| json!({"modal_ratio": rng.range(0.002, 0.02)}));
    let mut sat = json!({
        "spin": "free",
        "hub": {"mass_kg": hub_mass, "centre_of_mass_m": [0.0, 0.0, 0.0],
                "inertia_kg_m2": [[inertia[0], 0.0, 0.0], [0.0, inertia[1], 0.0],
                                  [0.0, 0.0, inertia[2]]]},
        "spin_axis": [0.0, 1.0, 0.0],
    });
    if let (Some(obj), Some(extra)) = (sat.as_object_mut(), arrangement.as_object()) {
        for (k, v) in extra {
            obj.insert(k.clone(), v.clone());
        }
        if let Some(d) = damping {
            obj.insert("damping".into(), d);
        }
    }
    let mut req = json!({
        "boom": {"length_m": length_m,
                 "section": {"kind": "rectangle", "width_m": width_m, "height_m": height_m}},
        "material": {"youngs_modulus_pa": youngs, "poisson_ratio": 0.3, "density_kg_m3": density},
        "model": {"expansion": {"order": 1}, "elements": {"count": 4, "kind": "B4"}},
        "spin": {"values_rad_s": [spin]},
        "output": {"modes": 4, "error_estimate": false},
        "satellite": sat,
    });
    if tip_mass > 0.0 {
        req["tip_load"] = json!({"mass_kg": tip_mass});
    }
    let req: AnalysisRequest = serde_json::from_value(req).expect("a request");
    (req, spin)
}

#[test]
fn random_stiff_satellites_follow_the_rigid_body_rule() {
    let mut rng = Rng(20261224);
    let mut counts = std::collections::BTreeMap::<String, usize>::new();
    let (mut worst_rel, mut worst_abs) = ((0.0f64, String::new()), (0.0f64, String::new()));
    let mut refused = 0;
    let mut differing = 0;
    for case in 0..SATELLITES {
        let (req, spin) = satellite(&mut rng);
        if let Err(e) = validate(&req, &Limits::default()) {
            // A drawn layout may fail a physical limit (e.g. a boom's centrifugal strain);
            // the draw is counted, not judged.
            refused += 1;
            println!("case {case}: refused: {e:?}");
            continue;
        }
        let result = run(&req).unwrap_or_else(|e| panic!("case {case}: {e}"));
        let s = result.satellite.expect("satellite section");
        let p = &s.spin_points[0];
        let damped = req.satellite.as_ref().is_some_and(|x| x.damping.is_some());
        let axis = s.spin_axis_is;
        *counts
            .entry(format!(
                "{axis}, {}",
                if damped { "damped" } else { "undamped" }
            ))
            .or_default() += 1;
        let nut = p
            .nutation
            .as_ref()
            .unwrap_or_else(|| panic!("case {case}: no nutation ({axis})"));
        assert_eq!(p.modes.len(), 4, "case {case}: every asked mode reported");
        let [i1, i2, i3] = s.principal_inertias_kg_m2;
        let p_rigid = (i3 - i1) * (i3 - i2) / (i1 * i2);
        // Euler's formula: `Omega sqrt(p)` (a frequency), or `Omega sqrt(-p)` (a real root).
        let expected = spin * p_rigid.abs().sqrt();
        let got = if p_rigid >= 0.0 {
            nut.frequency_hz * 2.0 * PI
        } else {
            nut.real_part_rad_s
        };
        let near_tie = p_rigid.abs().sqrt() < 0.05;
        let bound = NUTATION_TOLERANCE * if near_tie { spin } else { expected };
        let err = (got - expected).abs();
        let label = format!(
            "case {case}: {axis}, {} booms, ratio {:.3e}, nutation {got:.6e} vs Euler {expected:.6e} rad/s at {spin:.3} rad/s",
            s.booms,
            p_rigid.abs().sqrt()
        );
        if near_tie {
            if err / spin > worst_abs.0 {
                worst_abs = (err / spin, label.clone());
            }
        } else if err / expected > worst_rel.0 {
            worst_rel = (err / expected, label.clone());
        }
        assert!(err <= bound, "{label}: error {err:.3e} over {bound:.3e}");
        // The rigid-body rule.
        let rule_unstable = match axis.as_str() {
            "intermediate" => true,
            "minor" => damped,
            _ => false,
        };
        let unstable = s.stability.verdict == "unstable";
        if unstable != rule_unstable {
            differing += 1;
            // Only where two inertias nearly tie, and then the explanation names the root.
            assert!(
                near_tie,
                "{label}: verdict {:?} against the rigid-body rule",
                s.stability
            );
            assert!(
                s.stability.explanation.contains("rigid-body rule"),
                "{label}: a differing verdict without its reason: {:?}",
                s.stability
            );
        }
        if axis == "intermediate" {
            assert_eq!(s.stability.rule, "undamped", "{label}");
            assert_eq!(
                s.stability.decided_by.as_deref(),
                Some("nutation"),
                "{label}"
            );
        } else if damped && unstable == rule_unstable {
            assert_eq!(s.stability.rule, "energy_sink", "{label}");
        }
    }
    println!("satellites drawn: {SATELLITES}, refused by validation: {refused}");
    for (k, v) in &counts {
        println!("  {k}: {v}");
    }
    println!("verdicts differing from the rigid-body rule (near ties only): {differing}");
    println!(
        "worst nutation error, inertias apart: {:.3e} ({})",
        worst_rel.0, worst_rel.1
    );
    println!(
        "worst nutation error / Omega, near ties: {:.3e} ({})",
        worst_abs.0, worst_abs.1
    );
    assert!(
        SATELLITES - refused >= 300,
        "at least 300 satellites judged ({} refused)",
        refused
    );
}

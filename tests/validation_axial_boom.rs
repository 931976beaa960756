//! An axial boom: the spin axis along the boom, its root on the axis (a magnetometer boom
//! along a spinner's axis), against the spinning Euler-Bernoulli shaft of docs/theory.md
//! section 4.8.
//!
//! In the rotating frame each cantilever mode `n` of a shaft with bending frequencies `w1`,
//! `w2` (the two principal planes, the same mode shape) is
//! `(lambda^2 + w1^2 - Omega^2)(lambda^2 + w2^2 - Omega^2) + 4 Omega^2 lambda^2 = 0`:
//! stable with `Omega` outside `[w1, w2]`, one real pair (divergence) inside, and for
//! `w1 = w2 = w0` the frequencies `|w0 -+ Omega|`. Checked here: the frequencies and growth
//! rates of a slender rectangle (TE 1 with the Poisson fix) at eleven spin rates against that
//! equation, the instability range's onset and end against `w1`, `w2`, the same boom
//! described in other frames (its section turned by 90 degrees, the spin reversed, the
//! section's edges swapped), the equal-stiffness tube seen from the inertial frame (every
//! mode at the non-spinning frequency), and the paper's tape spun about its own axis (its
//! unstable range from the weak bending frequency to the bending-torsion one).
//!
//! `cargo test --release --test validation_axial_boom -- --nocapture` prints the deviations
//! (docs/validation.md, "Axial boom").

use boomcuf::analysis::result::{ModeResult, Stability};
use boomcuf::analysis::{parse_request, run, validate, AnalysisResult, Limits};
use std::f64::consts::PI;

/// Cantilever root `beta_1 L`.
const BETA1_L: f64 = 1.875_104_068_7;
/// Steel, the request's default material.
const E: f64 = 200e9;
const RHO: f64 = 7850.0;

fn solve(json: &str) -> AnalysisResult {
    let req = parse_request(json).expect("parses");
    validate(&req, &Limits::default()).expect("valid");
    run(&req).expect("runs")
}

/// A steel rectangle `width_m` along x by `height_m` along z, 1 m long, TE 1 on 20 B4,
/// spun about `axis` at `rates`.
fn rectangle(
    width_m: f64,
    height_m: f64,
    rotation_rad: f64,
    axis: [f64; 3],
    prestress: &str,
    rates: &[f64],
) -> String {
    format!(
        r#"{{"boom":{{"length_m":1.0,"section":{{"kind":"rectangle","width_m":{width_m},"height_m":{height_m},"rotation_rad":{rotation_rad}}}}},
            "model":{{"expansion":{{"order":1}},"elements":{{"count":20}},"prestress":"{prestress}"}},
            "hub":{{"spin_axis":{axis:?}}},
            "spin":{{"values_rad_s":{rates:?}}},
            "output":{{"modes":4,"error_estimate":false}}}}"#
    )
}

/// Euler-Bernoulli first cantilever frequency [rad/s] of a 1 m steel rectangle bending with
/// the second moment `b h^3 / 12` (`h` the edge along the motion).
fn euler_bernoulli_rad_s(b: f64, h: f64) -> f64 {
    let (area, inertia) = (b * h, b * h.powi(3) / 12.0);
    BETA1_L * BETA1_L * (E * inertia / (RHO * area)).sqrt()
}

/// `kappa = int phi'^2 / int phi^2` of the first Euler-Bernoulli cantilever mode on a unit
/// length (midpoint rule, 20000 intervals: 1e-9): the rotary inertia's share of a mode's
/// kinetic energy is `eps = (I / A) kappa / L^2` (docs/theory.md section 4.8).
fn kappa_1() -> f64 {
    let b = BETA1_L;
    let sigma = (b.cosh() + b.cos()) / (b.sinh() + b.sin());
    let n = 20_000;
    let (mut phi2, mut slope2) = (0.0, 0.0);
    for i in 0..n {
        let y = (i as f64 + 0.5) / n as f64;
        let (c, s) = (
            (b * y).cosh() - (b * y).cos(),
            (b * y).sinh() - (b * y).sin(),
        );
        let d = b * ((b * y).sinh() + (b * y).sin() - sigma * ((b * y).cosh() - (b * y).cos()));
        phi2 += (c - sigma * s).powi(2);
        slope2 += d * d;
    }
    slope2 / phi2
}

/// The roots in `s = lambda^2` of the shaft equation with rotary inertia,
/// `(mu1 s + k1)(mu2 s + k2) + 4 W^2 s = 0`, `mu_i = 1 + eps_i`,
/// `k_i = mu_i w_i^2 - (1 - tilt eps_i) W^2` (`w_i` the frequencies at rest, `eps_i` the
/// rotary inertia's share in plane `i`, which neither softening nor Coriolis sees, `tilt` 1
/// where the section-plane stress stiffens the sections' tilt by `+W^2 rho I`, the consistent
/// prestress, 0 without it, the analytic one): the stable pairs' frequencies [rad/s]
/// (ascending) and the divergent pairs' growth rates. `eps = 0`: the Euler-Bernoulli shaft.
fn shaft(w: [f64; 2], eps: [f64; 2], tilt: f64, spin: f64) -> (Vec<f64>, Vec<f64>) {
    let o = spin * spin;
    let (m1, m2) = (1.0 + eps[0], 1.0 + eps[1]);
    let k1 = m1 * w[0] * w[0] - (1.0 - tilt * eps[0]) * o;
    let k2 = m2 * w[1] * w[1] - (1.0 - tilt * eps[1]) * o;
    let (a, b, c) = (m1 * m2, m1 * k2 + m2 * k1 + 4.0 * o, k1 * k2);
    let disc = b * b - 4.0 * a * c;
    assert!(disc >= 0.0, "the shaft flutters at {spin}: {disc}");
    let (mut freqs, mut growth) = (Vec::new(), Vec::new());
    for s in [
        (-b - disc.sqrt()) / (2.0 * a),
        (-b + disc.sqrt()) / (2.0 * a),
    ] {
        if s <= 0.0 {
            freqs.push((-s).sqrt());
        } else {
            growth.push(s.sqrt());
        }
    }
    freqs.sort_by(f64::total_cmp);
    (freqs, growth)
}

/// The two lowest modes of a spin point: stable frequencies [rad/s] ascending, divergent
/// growth rates.
fn first_pair(modes: &[ModeResult]) -> (Vec<f64>, Vec<f64>) {
    let (mut freqs, mut growth) = (Vec::new(), Vec::new());
    for m in modes.iter().take(2) {
        match m.stability {
            Stability::Stable => freqs.push(2.0 * PI * m.frequency_hz),
            Stability::Divergent => growth.push(m.real_part_rad_s),
            Stability::Flutter => panic!("no flutter on the first pair: {m:?}"),
        }
    }
    freqs.sort_by(f64::total_cmp);
    (freqs, growth)
}

/// The largest deviation of a run's first pair from the shaft equation, over every spin
/// point, relative to `w2`.
fn deviation_from_shaft(r: &AnalysisResult, w: [f64; 2], eps: [f64; 2], tilt: f64) -> f64 {
    let mut worst = 0.0f64;
    for p in &r.spin_points {
        let (freqs, growth) = first_pair(&p.modes);
        let (want_f, want_g) = shaft(w, eps, tilt, p.spin_rad_s);
        assert_eq!(
            (freqs.len(), growth.len()),
            (want_f.len(), want_g.len()),
            "at {} rad/s: {freqs:?} {growth:?} against {want_f:?} {want_g:?}",
            p.spin_rad_s
        );
        for (got, want) in freqs.iter().zip(&want_f).chain(growth.iter().zip(&want_g)) {
            worst = worst.max((got - want).abs() / w[1]);
        }
    }
    worst
}

const RATES: [f64; 11] = [
    0.0, 20.0, 40.0, 48.0, 56.0, 70.0, 90.0, 98.0, 110.0, 130.0, 150.0,
];

/// A 20 x 10 mm steel rectangle, 1 m long, spun about its own axis: `w1` (bending along z,
/// the 10 mm edge) 51.2 rad/s, `w2` (along x) 102.5 rad/s. Its rotating-frame frequencies
/// and growth rates follow the shaft equation at every rate, below, inside and above the
/// band; the band is one divergent range whose onset and end are `w1` and `w2`. Consistent
/// and analytic prestress alike (bending feels no section-plane stress).
#[test]
fn a_spinning_asymmetric_rectangle_follows_the_shaft_equation_and_diverges_between_its_bending_frequencies(
) {
    let (w1, w2) = (
        euler_bernoulli_rad_s(0.02, 0.01),
        euler_bernoulli_rad_s(0.01, 0.02),
    );
    // Rotary inertia: `(I / A) kappa / L^2` with `I / A = h^2 / 12` of the edge along the
    // motion.
    let eps = [
        0.01f64.powi(2) / 12.0 * kappa_1(),
        0.02f64.powi(2) / 12.0 * kappa_1(),
    ];
    for prestress in ["consistent", "analytic"] {
        let r = solve(&rectangle(
            0.02,
            0.01,
            0.0,
            [0.0, 1.0, 0.0],
            prestress,
            &RATES,
        ));
        // The model's own non-spinning pair: the shaft equation fed these leaves only the
        // spin terms to check (Euler-Bernoulli's mode shapes are the same in both planes).
        let at_rest = first_pair(&r.spin_points[0].modes).0;
        let (m1, m2) = (at_rest[0], at_rest[1]);
        let tilt = if prestress == "consistent" { 1.0 } else { 0.0 };
        let eb = deviation_from_shaft(&r, [w1, w2], [0.0; 2], 0.0);
        let bare = deviation_from_shaft(&r, [m1, m2], [0.0; 2], 0.0);
        let own = deviation_from_shaft(&r, [m1, m2], eps, tilt);
        println!(
            "{prestress}: at rest {m1:.6} / {m2:.6} rad/s against Euler-Bernoulli {w1:.6} / \
             {w2:.6} ({:+.3e}, {:+.3e}); largest deviation from the shaft equation over {} \
             rates, relative to w2: {eb:.3e} (Euler-Bernoulli w1, w2), {bare:.3e} (the \
             model's, no rotary inertia), {own:.3e} (the model's, rotary inertia {:.3e}, \
             {:.3e})",
            m1 / w1 - 1.0,
            m2 / w2 - 1.0,
            RATES.len(),
            eps[0],
            eps[1]
        );
        // Tolerances: 1e-3 against Euler-Bernoulli (shear and rotary inertia of the TE 1
        // beam, L / h = 50..100, move the frequencies by about 1e-4); 1e-5 against the
        // equation fed the model's own w1, w2 and the rotary inertia's shares, which are
        // of the order of 1e-4 (the model's mode shapes are not exactly Euler-Bernoulli's).
        assert!(eb < 1e-3, "{prestress}: {eb:e}");
        assert!(own < 1e-5, "{prestress}: {own:e}");

        let cs = &r.critical_speeds;
        let speeds: Vec<f64> = cs.divergence.iter().map(|d| d.spin_rad_s).collect();
        assert_eq!(speeds.len(), 2, "{speeds:?}");
        let ranges: Vec<_> = cs
            .instability_ranges
            .iter()
            .filter(|x| x.kind == Stability::Divergent)
            .collect();
        assert_eq!(ranges.len(), 1, "{:?}", cs.instability_ranges);
        let range = ranges[0];
        let (onset, end) = (
            range.onset_rad_s.expect("onset"),
            range.end_rad_s.expect("end"),
        );
        // K(Omega) is singular where `mu_i w_i^2 = (1 - tilt eps_i) Omega^2`: the rotary
        // inertia's motion along the boom is not softened, and the consistent prestress
        // stiffens the tilt.
        let edge = |w: f64, e: f64| w * ((1.0 + e) / (1.0 - tilt * e)).sqrt();
        let (r1, r2) = (edge(m1, eps[0]), edge(m2, eps[1]));
        println!(
            "{prestress}: divergent range {onset:.6}..{end:.6} rad/s (sweep points {}..{}), \
             Euler-Bernoulli {w1:.6}..{w2:.6} ({:+.3e}, {:+.3e}), the model at rest with its \
             rotary inertia {r1:.6}..{r2:.6} ({:+.3e}, {:+.3e})",
            range.from_rad_s,
            range.to_rad_s,
            onset / w1 - 1.0,
            end / w2 - 1.0,
            onset / r1 - 1.0,
            end / r2 - 1.0
        );
        assert_eq!((onset, end), (speeds[0], speeds[1]));
        assert_eq!((range.from_rad_s, range.to_rad_s), (56.0, 98.0));
        // The onset and end against Euler-Bernoulli (1e-3, as the frequencies) and against
        // `w_i sqrt((1 + eps_i) / (1 - tilt eps_i))` of the model's own frequencies (1e-5).
        assert!((onset / w1 - 1.0).abs() < 1e-3 && (end / w2 - 1.0).abs() < 1e-3);
        assert!((onset / r1 - 1.0).abs() < 1e-5 && (end / r2 - 1.0).abs() < 1e-5);
        // The analytic prestress of an axial boom says what it lacks.
        let warned = r
            .notes
            .iter()
            .any(|n| n.contains("the spin axis is along the boom, where the analytic prestress"));
        assert_eq!(warned, prestress == "analytic", "{:?}", r.notes);
        // No axial tension: the static response has no force at the root.
        let s = r.static_response.as_ref().expect("static response");
        let force = s
            .root_reaction_force_n
            .iter()
            .map(|f| f * f)
            .sum::<f64>()
            .sqrt();
        let scale = RHO * 2e-4 * 1.0 * 150.0f64.powi(2) * 0.01;
        assert!(force < 1e-9 * scale, "{:?}", s.root_reaction_force_n);
    }
}

/// The same physical problem in other frames gives the same frequencies: the section turned
/// by 90 degrees about the spin axis (a rotation about the axis is a symmetry of the spinning
/// boom), the spin reversed (the mirror image), and the turned section given with its edges
/// swapped instead. Divergence speeds and ranges too.
#[test]
fn the_same_axial_boom_in_other_frames_has_the_same_frequencies() {
    let base = solve(&rectangle(
        0.02,
        0.01,
        0.0,
        [0.0, 1.0, 0.0],
        "consistent",
        &RATES,
    ));
    for (what, json) in [
        (
            "turned by 90 degrees",
            rectangle(0.02, 0.01, PI / 2.0, [0.0, 1.0, 0.0], "consistent", &RATES),
        ),
        (
            "spin reversed",
            rectangle(0.02, 0.01, 0.0, [0.0, -1.0, 0.0], "consistent", &RATES),
        ),
        (
            "edges swapped",
            rectangle(0.01, 0.02, 0.0, [0.0, 2.0, 0.0], "consistent", &RATES),
        ),
    ] {
        let other = solve(&json);
        let (mut worst, mut at) = (0.0f64, (0.0, 0));
        for (p, q) in base.spin_points.iter().zip(&other.spin_points) {
            for (a, b) in p.modes.iter().zip(&q.modes) {
                assert_eq!(a.stability, b.stability, "{what} at {}", p.spin_rad_s);
                // Relative to the root's modulus `|lambda|` [rad/s].
                let scale = (2.0 * PI * a.frequency_hz)
                    .hypot(a.real_part_rad_s)
                    .max(1.0);
                let d = (2.0 * PI * (a.frequency_hz - b.frequency_hz))
                    .hypot(a.real_part_rad_s - b.real_part_rad_s)
                    / scale;
                if d > worst {
                    (worst, at) = (d, (p.spin_rad_s, a.index));
                }
            }
        }
        println!(
            "{what}: roots differ by {worst:.3e} of |lambda| at most (mode {} at {} rad/s)",
            at.1, at.0
        );
        let speeds = |r: &AnalysisResult| -> Vec<f64> {
            r.critical_speeds
                .divergence
                .iter()
                .map(|d| d.spin_rad_s)
                .collect()
        };
        let (s0, s1) = (speeds(&base), speeds(&other));
        assert_eq!(s0.len(), s1.len(), "{what}");
        let speed_gap = s0
            .iter()
            .zip(&s1)
            .map(|(a, b)| (a - b).abs() / a)
            .fold(0.0f64, f64::max);
        println!("{what}: divergence speeds differ by {speed_gap:.3e} at most");
        worst = worst.max(speed_gap);
        // Tolerance 1e-6: each description builds its own reduced basis (other DOFs, other
        // Lanczos start), and above the first divergence speed, where K(Omega) is
        // indefinite and the reduced QEP goes to the general eigen-solver, a root's error is
        // of the order of its energy residual (up to 3e-8 here), not of its square; the
        // divergence speeds' Newton stops at 1e-8 of Omega^2.
        assert!(worst < 1e-6, "{what}: {worst:e}");
    }
}

/// Equal bending stiffnesses (a thin closed tube): the rotating-frame frequencies are
/// `|w0 -+ Omega|` for an Euler-Bernoulli shaft, a forward and a backward whirl, and seen from
/// the inertial frame both are the non-spinning `w0`. With rotary inertia (a Rayleigh shaft:
/// `mu = 1 + eps` on the mass, `-(1 - eps) Omega^2` on the stiffness, the consistent
/// prestress's stiffening of the sections' tilt) the rotating-frame roots are
/// `(sqrt(mu^2 w0^2 + eps^2 Omega^2) -+ Omega) / mu`, seen from the inertial frame at
/// `w0 +- eps Omega / mu`: the forward whirl stiffened, the backward one softened, by the
/// polar inertia's gyroscopic moment (docs/theory.md section 4.8).
#[test]
fn a_round_tube_whirls_at_its_non_spinning_frequency_seen_from_the_inertial_frame() {
    let (radius, wall) = (0.01f64, 0.001f64);
    let json = format!(
        r#"{{"boom":{{"length_m":1.0,"section":{{"kind":"closed_tube","radius_m":{radius},"thickness_m":{wall}}}}},
        "model":{{"expansion":{{"order":3}},"elements":{{"count":16}}}},
        "hub":{{"spin_axis":[0,1,0]}},
        "spin":{{"values_rad_s":[0.0,10.0,30.0,60.0,90.0,120.0]}},
        "output":{{"modes":2,"error_estimate":false}}}}"#
    );
    let r = solve(&json);
    let w0 = 2.0 * PI * r.spin_points[0].modes[0].frequency_hz;
    // `I / A = (r_i^2 + r_o^2) / 4` of the annulus.
    let (ri, ro) = (radius - wall / 2.0, radius + wall / 2.0);
    let eps = (ri * ri + ro * ro) / 4.0 * kappa_1();
    let mu = 1.0 + eps;
    let (mut rotating, mut inertial, mut bare) = (0.0f64, 0.0f64, 0.0f64);
    for p in r.spin_points.iter().skip(1) {
        let spin = p.spin_rad_s;
        let root = (mu * mu * w0 * w0 + eps * eps * spin * spin).sqrt();
        let mut want = [(root - spin).abs() / mu, (root + spin) / mu];
        want.sort_by(f64::total_cmp);
        for (m, w) in p.modes.iter().zip(want) {
            assert_eq!(m.stability, Stability::Stable);
            let f = 2.0 * PI * m.frequency_hz;
            rotating = rotating.max((f - w).abs() / w0);
            let whirl = m.whirl.as_ref().expect("whirl");
            let seen = 2.0 * PI * whirl.inertial_frequency_hz.expect("a circular whirl");
            assert!(
                whirl.forward_share.max(whirl.backward_share) > 0.999,
                "{spin}: {whirl:?}"
            );
            let sense = if whirl.forward_share > 0.5 { 1.0 } else { -1.0 };
            inertial = inertial.max((seen - (w0 + sense * eps * spin / mu)).abs() / w0);
            bare = bare.max((seen - w0).abs() / w0);
        }
    }
    println!(
        "round tube, w0 = {w0:.6} rad/s, eps = {eps:.4e}: rotating frame against the Rayleigh \
         shaft {rotating:.3e}, inertial frequency against w0 +- eps Omega / mu {inertial:.3e}, \
         against w0 {bare:.3e} (of w0)"
    );
    // Tolerance 1e-6 of w0: the tube's CUF mode shape is not exactly Euler-Bernoulli's
    // (shear, the section's distortion), which `eps` assumes; the gyroscopic shift itself,
    // `eps Omega` = 2.8e-2 rad/s at 120 rad/s, is 2.2e-4 of w0.
    assert!(
        rotating < 1e-6 && inertial < 1e-6,
        "{rotating:e} {inertial:e}"
    );
    assert!(bare > 1e-4, "the gyroscopic shift is resolved: {bare:e}");
}

/// The paper's tape spun about its own axis: unstable from its weak bending frequency
/// (3.13 Hz, bending along z) to the speed where the bending-torsion pair's stiffness, the
/// twist about the centroid unsoftened (the section-plane stress cancels its softening),
/// vanishes: between torsion 1 (5.54 Hz) and bending-x 1 (14.07 Hz) at rest. Reported as one
/// divergent range with its onset and end at the pencil's divergence speeds.
#[test]
fn the_papers_tape_spun_about_its_axis_is_unstable_from_its_weak_bending_frequency() {
    let json = r#"{"hub":{"spin_axis":[0,1,0]},
        "spin":{"from_rad_s":0,"to_rad_s":64,"steps":17},
        "output":{"modes":4,"error_estimate":false}}"#;
    let r = solve(json);
    let rest = &r.spin_points[0].modes;
    let class_at_rest = |name: &str| -> f64 {
        rest.iter()
            .find(|m| m.class.label.starts_with(name))
            .map(|m| 2.0 * PI * m.frequency_hz)
            .unwrap_or_else(|| panic!("no {name} at rest"))
    };
    let (bz, t1, bx) = (
        class_at_rest("bending-z 1"),
        class_at_rest("torsion 1"),
        class_at_rest("bending-x 1"),
    );
    let cs = &r.critical_speeds;
    let ranges: Vec<_> = cs
        .instability_ranges
        .iter()
        .filter(|x| x.kind == Stability::Divergent)
        .collect();
    assert_eq!(ranges.len(), 1, "{:?}", cs.instability_ranges);
    let (onset, end) = (
        ranges[0].onset_rad_s.expect("onset"),
        ranges[0].end_rad_s.expect("end"),
    );
    println!(
        "tape: divergent range {onset:.4}..{end:.4} rad/s; at rest bending-z 1 {bz:.4}, \
         torsion 1 {t1:.4}, bending-x 1 {bx:.4} rad/s (onset {:+.3e} from bending-z 1)",
        onset / bz - 1.0
    );
    // The onset is the weak bending frequency (1e-4: the rotary inertia's motion along the
    // boom is not softened); the end lies between torsion 1 and bending-x 1.
    assert!((onset / bz - 1.0).abs() < 1e-4);
    assert!(t1 < end && end < bx, "{t1} < {end} < {bx}");
    let speeds: Vec<f64> = cs.divergence.iter().map(|d| d.spin_rad_s).collect();
    assert_eq!(speeds, vec![onset, end]);
}

/// A satellite spinning about z with two radial booms (20 x 10 mm, 0.5 m, along +-x from
/// 0.3 m) and the axial rectangle of the first test along +z from the hub's top on the axis:
/// the mixed set is accepted; with the spin prescribed, and with a free hub of 1e9 kg and
/// 1e9..1.2e9 kg m^2 (an infinite hub), the coupled roots contain the clamped axial boom's first
/// pair at every rate (frequencies and the divergent growth rate), and the coupled model's
/// instability range of the axial boom's band has the clamped onset and end (to its
/// bisection's bracket).
#[test]
fn a_satellite_with_radial_booms_and_an_axial_one_on_an_infinite_hub_is_the_clamped_axial_boom() {
    let rates = [0.0, 40.0, 60.0, 90.0, 110.0];
    let clamped = solve(&rectangle(
        0.02,
        0.01,
        0.0,
        [0.0, 1.0, 0.0],
        "consistent",
        &rates,
    ));
    // The free hub not isotropic (`I_3 = 1.2 I_1`, as docs/satellite.md section 7's infinite
    // hub): on an isotropic one the nutation sits at zero frequency, where the axial boom's
    // divergent root also passes, and the coupled branches of the two were measured to swap
    // inside the band (two divergent ranges, 51.21..89.94 and 60.06..102.46 rad/s).
    for (spin, mass, inertia) in [
        ("prescribed", 100.0, [10.0; 2]),
        ("free", 1e9, [1e9, 1.2e9]),
    ] {
        let [i1, i3] = inertia;
        let json = format!(
            r#"{{"boom":{{"length_m":0.5,"section":{{"kind":"rectangle","width_m":0.02,"height_m":0.01}}}},
            "model":{{"expansion":{{"order":1}},"elements":{{"count":20}}}},
            "spin":{{"values_rad_s":{rates:?}}},
            "output":{{"modes":8,"error_estimate":false}},
            "satellite":{{"spin":"{spin}","spin_axis":[0,0,1],
              "hub":{{"mass_kg":{mass},"centre_of_mass_m":[0,0,0],
                      "inertia_kg_m2":[[{i1},0,0],[0,{i1},0],[0,0,{i3}]]}},
              "booms":[{{"root_m":[0.3,0,0],"direction":[1,0,0]}},
                       {{"root_m":[-0.3,0,0],"direction":[-1,0,0]}},
                       {{"root_m":[0,0,0.2],"direction":[0,0,1],
                         "boom":{{"length_m":1.0,"section":{{"kind":"rectangle","width_m":0.02,"height_m":0.01}}}}}}]}}}}"#
        );
        let r = solve(&json);
        let sat = r.satellite.as_ref().expect("satellite result");
        let mut worst = 0.0f64;
        for (c, s) in clamped.spin_points.iter().zip(&sat.spin_points) {
            assert_eq!(c.spin_rad_s, s.spin_rad_s);
            for m in c.modes.iter().take(2) {
                let (w, re) = (2.0 * PI * m.frequency_hz, m.real_part_rad_s);
                let scale = w.hypot(re).max(1.0);
                let nearest = s
                    .modes
                    .iter()
                    .map(|x| {
                        (2.0 * PI * x.frequency_hz - w).hypot(x.real_part_rad_s.abs() - re.abs())
                    })
                    .fold(f64::INFINITY, f64::min);
                worst = worst.max(nearest / scale);
            }
        }
        let band = sat
            .instability_ranges
            .iter()
            .find(|x| x.kind == Stability::Divergent)
            .expect("the axial boom's band");
        let clamped_band = &clamped.critical_speeds.instability_ranges[0];
        let (onset, end) = (
            band.onset_rad_s.expect("onset"),
            band.end_rad_s.expect("end"),
        );
        let (c_onset, c_end) = (
            clamped_band.onset_rad_s.expect("onset"),
            clamped_band.end_rad_s.expect("end"),
        );
        println!(
            "satellite ({spin} spin, hub {mass:e} kg): the clamped axial boom's roots within \
             {worst:.3e} of |lambda|; coupled band {onset:.6}..{end:.6} rad/s against clamped \
             {c_onset:.6}..{c_end:.6}"
        );
        // Tolerances: 1e-6 of |lambda| for the roots (an infinite hub is the clamped root,
        // docs/satellite.md section 7; the component basis is the clamped one's); the coupled
        // edges are bisected on the coupled model's verdict to 1/256 of the 20 rad/s step
        // around them (`BISECTION_STEPS`), the midpoint of the last bracket reported.
        let bracket = 20.0 / 256.0;
        assert!(worst < 1e-6, "{spin}: {worst:e}");
        assert!(
            (onset - c_onset).abs() <= bracket && (end - c_end).abs() <= bracket,
            "{spin}: {onset}..{end} against {c_onset}..{c_end}"
        );
    }
}

/// A tip body on an axial boom: its twist turns it about the spin axis, so the note gives it
/// no centrifugal torsional stiffness (zero to round-off), and a body on the axis leaves the
/// straight boom an equilibrium (no transverse tip deflection beyond round-off).
#[test]
fn a_tip_body_on_an_axial_boom_has_no_centrifugal_torsional_stiffness() {
    let json = r#"{"boom":{"length_m":1.0,"section":{"kind":"rectangle","width_m":0.02,"height_m":0.01}},
        "model":{"expansion":{"order":1},"elements":{"count":20}},
        "tip_load":{"mass_kg":0.5,"size":{"along_y_m":0.02,"along_x_m":0.04,"along_z_m":0.01}},
        "hub":{"spin_axis":[0,1,0]},
        "spin":{"values_rad_s":[0.0,20.0,30.0]},
        "output":{"modes":4,"error_estimate":false}}"#;
    let r = solve(json);
    let note = r
        .notes
        .iter()
        .find(|n| n.starts_with("Tip load:"))
        .expect("the tip-load note");
    assert!(
        note.contains("no centrifugal torsional stiffness of its own"),
        "{note}"
    );
    let s = r.static_response.as_ref().expect("static response");
    assert!(s.tip_deflection_transverse_m < 1e-12, "{s:?}");
}

//! Valid requests across every field's allowed range (no panic on any request that
//! passes validation): a deterministic generator draws each field of the request inside the
//! range `validate/ranges.rs` states (the ends themselves now and then), every enum value and
//! flag, the smallest models (1 or 2 elements, order 1, B2/B3/B4) with the sparse and the dense
//! eigen-solver and up to as many modes as the model has DOFs, extreme materials and geometry,
//! tip bodies, hub radii, spin axes, spin lists and ranges, mode-shape meshes and, now and
//! then, a small satellite. Each request is validated and, when valid, run through the library
//! (as `boomcuf analyze` does) inside `catch_unwind`. It must end in a result or in a refusal
//! that names its field (a JSON pointer into the request and a message); a panic, a run error
//! after validation or a result with a non-finite frequency fails the test, naming the request.
//!
//! The cost is bounded: the draws favour small models and the work limit is lowered to
//! [`MAX_WORK_S`] (a refusal at the cost limit is the service's documented 422, counted like
//! the others); about 30 s in release on a shared 2-core machine. The counts (run, succeeded,
//! refused by which field) are printed: `cargo test --release --test validation_request_ranges
//! -- --nocapture`.

use boomcuf::analysis::request::{
    BoomPatternInput, DampingInput, EigenSolverChoice, ElementKindInput, GradingInput,
    HubBodyInput, ModeShapeOutput, PrestressModel, SatelliteInput, SectionInput, SpinInput,
    SpinModelInput, TipLoadInput, TipLoadIntroduction, TipSizeInput,
};
use boomcuf::analysis::validate::dof_count;
use boomcuf::analysis::validate::ranges::{self, FieldRange};
use boomcuf::analysis::{
    paper_preset, run, run_with, validate, AnalysisRequest, Control, Limits, RunError, RunSettings,
};
use boomcuf::solver::Cancel;
use std::collections::BTreeMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::{Duration, Instant};

/// Requests drawn (fixed: the test is reproducible; `BOOMCUF_RANGES_CASES` to explore more).
const CASES: usize = 600;
/// The seed of the generator (`BOOMCUF_RANGES_SEED` to explore others).
const SEED: u64 = 0x2027_0027_2026_1224;
/// The work limit of the validation here [s on the reference machine]: the service's
/// `--max-job-work-s`, lowered so that the test stays within its time.
const MAX_WORK_S: f64 = 1.0;
/// A run still going after this long is stopped (the solver polls its cancellation between
/// steps, as a job over `--job-time-limit-s` is) and counted as a failure: with at most
/// [`MAX_WORK_S`] of estimated work, it is a cost-model miss or a hang [s].
const CASE_TIME_LIMIT_S: f64 = 30.0;
/// How long after its cancellation a run may take to stop before it counts as hung [s].
const HANG_GRACE_S: f64 = 30.0;

/// A 64-bit linear congruential generator (Knuth's MMIX constants), the top 53 bits as the
/// fraction.
struct Lcg(u64);

impl Lcg {
    fn next_u64(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        self.0
    }

    /// Uniform in `[0, 1)`.
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }

    /// `0..n`.
    fn pick(&mut self, n: usize) -> usize {
        ((self.unit() * n as f64) as usize).min(n - 1)
    }

    /// `lo..=hi`.
    fn int(&mut self, lo: usize, hi: usize) -> usize {
        lo + self.pick(hi - lo + 1)
    }

    /// Log-uniform in `[lo, hi]` (both positive).
    fn log(&mut self, lo: f64, hi: f64) -> f64 {
        (lo.ln() + self.unit() * (hi.ln() - lo.ln())).exp()
    }

    /// A value of `range`: one of its allowed ends now and then, otherwise log-uniform
    /// (for a positive lower end) or uniform over it; always inside it.
    fn within(&mut self, range: &FieldRange) -> f64 {
        let ends: Vec<f64> = [(!range.lo_open, range.lo), (!range.hi_open, range.hi)]
            .into_iter()
            .filter(|(allowed, _)| *allowed)
            .map(|(_, v)| v)
            .collect();
        if !ends.is_empty() && self.chance(0.15) {
            return ends[self.pick(ends.len())];
        }
        let v = if range.lo > 0.0 {
            self.log(range.lo, range.hi)
        } else {
            range.lo + self.unit() * (range.hi - range.lo)
        };
        if range.contains(v) {
            v
        } else {
            // An open end reached by rounding: the middle is always inside.
            0.5 * (range.lo + range.hi)
        }
    }

    /// `x` times a factor log-uniform in `[1/spread, spread]`, kept inside `range`.
    fn near(&mut self, x: f64, spread: f64, range: &FieldRange) -> f64 {
        let v = x * self.log(1.0 / spread, spread);
        if range.contains(v) {
            v
        } else {
            self.within(range)
        }
    }

    fn one_of<T: Copy>(&mut self, items: &[T]) -> T {
        items[self.pick(items.len())]
    }
}

/// A section scaled to the boom: its size is the length over a slenderness (so the physical
/// checks are reached too), each field kept in its own range.
fn section(g: &mut Lcg, length_m: f64) -> SectionInput {
    // Slenderness over both sides of the allowed 2..1e5 now and then; mostly up to 300
    // (slender booms on thin walls need many elements: the element length is bounded).
    let slenderness = if g.chance(0.2) {
        g.log(1.0, 3e5)
    } else {
        g.log(1.5, 300.0)
    };
    let size = length_m / slenderness;
    let rotation_rad = if g.chance(0.5) {
        0.0
    } else {
        g.within(&ranges::SECTION_ROTATION)
    };
    let radius = |g: &mut Lcg| g.near(size, 1.5, &ranges::WALL_RADIUS);
    // Thickness to radius over the allowed 1e-5..0.9, mostly above 1e-3 (thinner walls need
    // many elements: the element length is bounded by the wall).
    let thickness = |g: &mut Lcg, r: f64| {
        let ratio = if g.chance(0.2) {
            g.log(1e-5, 0.9)
        } else {
            g.log(1e-3, 0.5)
        };
        g.near(r * ratio, 1.1, &ranges::WALL_THICKNESS)
    };
    match g.pick(3) {
        0 => {
            let radius_m = radius(g);
            SectionInput::OpenArc {
                radius_m,
                angle_rad: g.within(&ranges::ARC_ANGLE),
                thickness_m: thickness(g, radius_m),
                rotation_rad,
            }
        }
        1 => {
            let radius_m = radius(g);
            SectionInput::ClosedTube {
                radius_m,
                thickness_m: thickness(g, radius_m),
                rotation_rad,
            }
        }
        _ => {
            let width_m = g.near(size, 1.5, &ranges::RECTANGLE_SIDE);
            SectionInput::Rectangle {
                width_m,
                height_m: g.near(width_m, 50.0, &ranges::RECTANGLE_SIDE),
                rotation_rad,
            }
        }
    }
}

/// The spin rates: a range of 1 to 6 points or a strictly increasing list, the top rate from
/// slow to the allowed maximum.
fn spin(g: &mut Lcg) -> SpinInput {
    // The allowed maximum now and then, the whole range sometimes, mostly rates a boom
    // survives (the centrifugal strain is bounded).
    let top = match g.pick(10) {
        0 => ranges::SPIN.hi,
        1 | 2 => g.log(1e-3, ranges::SPIN.hi),
        _ => g.log(1e-2, 100.0),
    };
    if g.chance(0.3) {
        let n = g.int(1, 5);
        let mut values: Vec<f64> = (0..n).map(|_| g.unit() * top).collect();
        values.sort_by(f64::total_cmp);
        values.dedup();
        return SpinInput {
            values_rad_s: Some(values),
            ..SpinInput::default()
        };
    }
    let steps = g.int(1, 6);
    let from = if g.chance(0.5) { 0.0 } else { g.unit() * top };
    SpinInput {
        from_rad_s: Some(from),
        to_rad_s: Some(if steps > 1 && top <= from {
            from + 1.0
        } else {
            top
        }),
        steps: Some(steps),
        values_rad_s: None,
    }
}

/// A tip body: its mass in kg over the whole range now and then (mostly refused against the
/// boom's mass), mostly as a ratio; its edges up to the boom's length.
fn tip_load(g: &mut Lcg, length_m: f64) -> TipLoadInput {
    let (mass_kg, mass_ratio) = if g.chance(0.2) {
        (Some(g.within(&ranges::TIP_MASS)), None)
    } else {
        (None, Some(g.log(1e-4, ranges::TIP_MASS_RATIO.hi)))
    };
    let longest = length_m.clamp(ranges::TIP_EDGE.lo, ranges::TIP_EDGE.hi);
    let edge = |g: &mut Lcg| {
        if g.chance(0.9) {
            g.log(ranges::TIP_EDGE.lo, longest)
        } else {
            g.within(&ranges::TIP_EDGE)
        }
    };
    let offset = |g: &mut Lcg| {
        if g.chance(0.6) {
            0.0
        } else {
            g.within(&ranges::TIP_OFFSET) * g.log(1e-4, 1.0)
        }
    };
    TipLoadInput {
        mass_kg,
        mass_ratio,
        size: TipSizeInput {
            along_y_m: edge(g),
            along_x_m: edge(g),
            along_z_m: edge(g),
        },
        offset_m: [offset(g), offset(g), offset(g)],
    }
}

/// A spin axis normal to the boom (y), of any length the range allows, with now and then an
/// axial component just inside the allowed 1e-9 of its length.
fn spin_axis(g: &mut Lcg) -> [f64; 3] {
    let scale = g.log(1e-5, ranges::AXIS_COMPONENT.hi);
    let angle = g.unit() * std::f64::consts::TAU;
    let (x, z) = (scale * angle.cos(), scale * angle.sin());
    let y = if g.chance(0.2) {
        0.9 * ranges::MAX_AXIAL_AXIS_COMPONENT * (x * x + z * z).sqrt()
    } else {
        0.0
    };
    match g.pick(4) {
        0 => [1.0, 0.0, 0.0],
        1 => [0.0, 0.0, -1.0],
        _ => [x, y, z],
    }
}

/// A small satellite: a box-like hub (or one at the ends of the mass range), 1 to 4 equal
/// booms of the request's, free or prescribed, damped or not.
fn satellite(g: &mut Lcg) -> SatelliteInput {
    let mass_kg = if g.chance(0.1) {
        ranges::HUB_MASS.hi
    } else {
        g.log(1e-3, 1e6)
    };
    let e = [g.log(0.01, 2.0), g.log(0.01, 2.0), g.log(0.01, 2.0)];
    let moment = |a: f64, b: f64| mass_kg * (a * a + b * b) / 12.0;
    let moments = [moment(e[1], e[2]), moment(e[0], e[2]), moment(e[0], e[1])];
    let mut inertia = [[0.0; 3]; 3];
    for (i, row) in inertia.iter_mut().enumerate() {
        row[i] = moments[i];
    }
    let damping = match g.pick(3) {
        0 => None,
        1 => Some(DampingInput {
            modal_ratio: Some(g.within(&ranges::MODAL_DAMPING)),
            rayleigh_mass_per_s: None,
            rayleigh_stiffness_s: None,
        }),
        _ => Some(DampingInput {
            modal_ratio: None,
            rayleigh_mass_per_s: Some(g.log(1e-6, ranges::RAYLEIGH_MASS.hi)),
            rayleigh_stiffness_s: Some(g.log(1e-9, ranges::RAYLEIGH_STIFFNESS.hi)),
        }),
    };
    SatelliteInput {
        spin: if g.chance(0.7) {
            SpinModelInput::Free
        } else {
            SpinModelInput::Prescribed
        },
        hub: HubBodyInput {
            mass_kg,
            centre_of_mass_m: [0.0; 3],
            inertia_kg_m2: inertia,
        },
        spin_axis: g.one_of(&[[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]),
        booms: None,
        boom_pattern: Some(BoomPatternInput {
            count: g.int(1, 4),
            radius_m: g.log(1e-3, 2.0),
            first_direction: None,
        }),
        damping,
    }
}

fn random_request(g: &mut Lcg) -> AnalysisRequest {
    let mut r = paper_preset();
    r.boom.length_m = if g.chance(0.1) {
        g.one_of(&[ranges::BOOM_LENGTH.lo, ranges::BOOM_LENGTH.hi])
    } else {
        g.log(0.05, 20.0)
    };
    r.boom.section = section(g, r.boom.length_m);
    r.material.youngs_modulus_pa = g.within(&ranges::YOUNGS_MODULUS);
    r.material.poisson_ratio = g.within(&ranges::POISSON_RATIO);
    r.material.density_kg_m3 = g.within(&ranges::DENSITY);

    let m = &mut r.model;
    m.elements.kind = g.one_of(&[
        ElementKindInput::B2,
        ElementKindInput::B3,
        ElementKindInput::B4,
    ]);
    // Mostly the smallest models; now and then the highest order or a long mesh of order 1.
    (m.expansion.order, m.elements.count) = match g.pick(10) {
        0 => (ranges::MAX_ORDER, g.int(1, 2)),
        1 => (1, g.int(20, 120)),
        2..=5 => (1, g.int(1, 2)),
        _ => (g.int(1, 5), g.int(1, 6)),
    };
    m.elements.grading = g.one_of(&[
        GradingInput::Auto,
        GradingInput::Root,
        GradingInput::Uniform,
        GradingInput::Ends,
    ]);
    m.poisson_locking_fix = g.chance(0.7);
    m.eigen_solver = g.one_of(&[
        EigenSolverChoice::Auto,
        EigenSolverChoice::Sparse,
        EigenSolverChoice::Dense,
    ]);
    m.coriolis = g.chance(0.7);
    m.prestress = g.one_of(&[PrestressModel::Analytic, PrestressModel::Consistent]);
    m.tip_load_introduction = g.one_of(&[
        TipLoadIntroduction::FreeSectionTraction,
        TipLoadIntroduction::RigidSection,
    ]);

    // Modes from one to the model's own DOF count (the limit for the smallest models) or the
    // service's maximum.
    let n = dof_count(&r).unwrap_or(1);
    let cap = n.min(Limits::default().max_modes);
    r.output.modes = match g.pick(4) {
        0 => cap,
        1 => cap.saturating_sub(g.int(0, 2)).max(1),
        _ => g.int(1, cap.min(8)),
    };
    r.output.engine_orders = (0..g.int(0, ranges::MAX_ENGINE_ORDERS))
        .map(|_| g.int(1, ranges::MAX_ENGINE_ORDER as usize) as u32)
        .collect();
    r.output.error_estimate = g.chance(0.5);
    if g.chance(0.15) {
        r.output.mode_shapes = Some(ModeShapeOutput {
            spins_rad_s: (0..g.int(0, 2)).map(|_| g.within(&ranges::SPIN)).collect(),
            stations_along_boom: g.int(2, 12),
            points_across_section: g.int(2, 8),
        });
    }

    r.spin = spin(g);
    if g.chance(0.4) {
        r.tip_load = Some(tip_load(g, r.boom.length_m));
    }
    match g.pick(3) {
        0 => r.hub.base_radius_m = Some(g.within(&ranges::BASE_RADIUS) * g.log(1e-6, 1.0)),
        1 => r.hub.base_radius_ratio = Some(g.within(&ranges::BASE_RADIUS_RATIO)),
        _ => {}
    }
    r.hub.spin_axis = spin_axis(g);
    if g.chance(0.08) {
        // Satellites only on the smallest booms (the coupled sweep is dense).
        r.model.expansion.order = 1;
        r.model.elements.count = g.int(1, 3);
        r.output.modes = g.int(1, 4);
        r.hub = Default::default();
        r.satellite = Some(satellite(g));
    }
    r
}

/// What became of one request.
enum Outcome {
    /// Refused by validation: the pointers named and their messages.
    Refused(Vec<(String, String)>),
    Succeeded,
    /// A panic, a run error after validation, or a result that breaks its contract.
    Failed(String),
}

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(a panic without a message)".to_string())
}

/// What a run ended with: its result or error, or the payload of its panic.
type Ran = std::thread::Result<Result<boomcuf::analysis::AnalysisResult, RunError>>;

/// Runs `req` on a thread of its own, cancelled after [`CASE_TIME_LIMIT_S`]; `None` when it
/// has not ended [`HANG_GRACE_S`] later (the cancellation is polled between the solver's
/// steps, so a loop inside a step that never ends is not stopped: the thread is left
/// running and the test goes on).
fn run_bounded(req: &AnalysisRequest) -> Option<Ran> {
    let (tx, rx) = std::sync::mpsc::channel();
    let req = req.clone();
    std::thread::spawn(move || {
        let start = Instant::now();
        let settings = RunSettings {
            cancel: Cancel::when(move || start.elapsed().as_secs_f64() > CASE_TIME_LIMIT_S),
            ..RunSettings::default()
        };
        let ran = catch_unwind(AssertUnwindSafe(|| {
            run_with(&req, &settings, &mut |_| Control::Continue)
        }));
        let _ = tx.send(ran);
    });
    rx.recv_timeout(Duration::from_secs_f64(CASE_TIME_LIMIT_S + HANG_GRACE_S))
        .ok()
}

fn outcome(req: &AnalysisRequest, limits: &Limits) -> Outcome {
    let checked = match catch_unwind(AssertUnwindSafe(|| validate(req, limits))) {
        Ok(c) => c,
        Err(p) => return Outcome::Failed(format!("validation panicked: {}", panic_text(&*p))),
    };
    if let Err(errors) = checked {
        let unnamed: Vec<String> = errors
            .iter()
            .filter(|e| !e.pointer.starts_with('/') || e.message.trim().is_empty())
            .map(|e| e.to_string())
            .collect();
        if errors.is_empty() || !unnamed.is_empty() {
            return Outcome::Failed(format!("a refusal without a field: {unnamed:?}"));
        }
        return Outcome::Refused(errors.into_iter().map(|e| (e.pointer, e.message)).collect());
    }
    let ran = match run_bounded(req) {
        Some(ran) => ran,
        None => {
            return Outcome::Failed(format!(
                "valid, still running {HANG_GRACE_S} s after its cancellation at \
                 {CASE_TIME_LIMIT_S} s: a loop that does not poll it (the thread is left)"
            ))
        }
    };
    let result = match ran {
        Ok(Ok(result)) => result,
        Ok(Err(RunError::Cancelled { points_done, .. })) => {
            return Outcome::Failed(format!(
                "valid, estimated at most {MAX_WORK_S} s of work, still running after \
                 {CASE_TIME_LIMIT_S} s (stopped after {points_done} spin points)"
            ))
        }
        Ok(Err(e)) => return Outcome::Failed(format!("valid, then failed to run: {e}")),
        Err(p) => return Outcome::Failed(format!("panicked: {}", panic_text(&*p))),
    };
    let rates = req.spin.rates().len();
    if result.spin_points.len() != rates {
        return Outcome::Failed(format!(
            "{} spin points in the result, {rates} asked",
            result.spin_points.len()
        ));
    }
    let bad = result
        .spin_points
        .iter()
        .flat_map(|p| &p.modes)
        .find(|m| !m.frequency_hz.is_finite() || !m.real_part_rad_s.is_finite());
    if let Some(m) = bad {
        return Outcome::Failed(format!("a non-finite mode: {m:?}"));
    }
    if req.satellite.is_some() && result.satellite.is_none() {
        return Outcome::Failed("a satellite request without a satellite result".to_string());
    }
    Outcome::Succeeded
}

/// The field a pointer names, its array indices dropped (`/spin/values_rad_s/3` counts as
/// `/spin/values_rad_s`).
fn field(pointer: &str) -> String {
    pointer
        .split('/')
        .filter(|s| !s.is_empty() && s.parse::<usize>().is_err())
        .fold(String::new(), |acc, s| acc + "/" + s)
}

#[test]
fn valid_requests_across_every_range_succeed_or_are_refused_naming_the_field() {
    let cases = std::env::var("BOOMCUF_RANGES_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(CASES);
    let seed = std::env::var("BOOMCUF_RANGES_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(SEED);
    let limits = Limits {
        max_job_work_s: MAX_WORK_S,
        ..Limits::default()
    };
    let mut g = Lcg(seed);
    let (mut succeeded, mut refused) = (0usize, 0usize);
    // Per field: how many requests it refused, and the first message (an example).
    let mut by_field: BTreeMap<String, (usize, String)> = BTreeMap::new();
    let mut failures = Vec::new();
    // What the successful runs covered: the smallest models per element kind and solver.
    let mut covered: BTreeMap<String, usize> = BTreeMap::new();
    let (t0, mut slowest) = (Instant::now(), (Duration::ZERO, 0usize, String::new()));
    // Each request before it runs, to find one that hangs.
    let trace = std::env::var_os("BOOMCUF_RANGES_TRACE").is_some();
    for case in 0..cases {
        let req = random_request(&mut g);
        if trace {
            eprintln!(
                "case {case}: {}",
                serde_json::to_string(&req).unwrap_or_default()
            );
        }
        let t = Instant::now();
        let o = outcome(&req, &limits);
        if t.elapsed() > slowest.0 {
            let json = serde_json::to_string(&req).unwrap_or_default();
            slowest = (t.elapsed(), case, json);
        }
        match o {
            Outcome::Succeeded => {
                succeeded += 1;
                let m = &req.model;
                let key = format!(
                    "{:?} order {}{} {:?}{}",
                    m.elements.kind,
                    m.expansion.order,
                    if m.elements.count <= 2 {
                        " <=2 elements"
                    } else {
                        ""
                    },
                    m.eigen_solver,
                    if req.satellite.is_some() {
                        " satellite"
                    } else {
                        ""
                    }
                );
                *covered.entry(key).or_default() += 1;
            }
            Outcome::Refused(errors) => {
                refused += 1;
                let mut fields: Vec<(String, String)> =
                    errors.into_iter().map(|(p, m)| (field(&p), m)).collect();
                fields.dedup_by(|a, b| a.0 == b.0);
                for (f, message) in fields {
                    let entry = by_field.entry(f).or_insert((0, message));
                    entry.0 += 1;
                }
            }
            Outcome::Failed(why) => failures.push(format!(
                "case {case}: {why}\n  {}",
                serde_json::to_string(&req).unwrap_or_default()
            )),
        }
    }
    let elapsed = t0.elapsed();
    println!(
        "{cases} requests (seed {seed:#x}) in {:.1} s: {succeeded} succeeded, {refused} refused \
         naming a field, {} failed; slowest case {} took {:.2} s",
        elapsed.as_secs_f64(),
        failures.len(),
        slowest.1,
        slowest.0.as_secs_f64()
    );
    println!("the slowest: {}", slowest.2);
    println!("refusals by field (a request may name several):");
    for (f, (n, example)) in &by_field {
        let example: String = example.chars().take(150).collect();
        println!("  {n:5}  {f}  (e.g. {example})");
    }
    println!("successful runs by element kind, order, size and eigen-solver:");
    for (k, n) in &covered {
        println!("  {n:5}  {k}");
    }
    assert!(
        failures.is_empty(),
        "{} of {cases} requests neither succeeded nor were refused naming a field:\n{}",
        failures.len(),
        failures.join("\n")
    );
    // The draws must reach the solver often and its smallest models with both solvers, or
    // the test proves nothing about them.
    assert!(
        succeeded * 4 >= cases,
        "only {succeeded} of {cases} requests ran: the generator draws too few valid ones"
    );
    for solver in ["Sparse", "Dense"] {
        assert!(
            covered
                .keys()
                .any(|k| k.contains("order 1 <=2 elements") && k.contains(solver)),
            "no smallest model ran with the {solver} solver: {covered:?}"
        );
    }
    assert!(
        covered.keys().any(|k| k.contains("satellite")),
        "no satellite ran: {covered:?}"
    );
}

/// A failure the property test first drew (case
/// 559 of its first run): valid, and the run failed with "converged only 53 of 54 modes" with
/// the `sparse` solver (`auto` ran). Every mode of a small model is now solved by the dense
/// path whatever the choice (`pencil::lowest_modes`): it runs.
#[test]
fn every_mode_of_a_small_model_with_the_sparse_solver_runs() {
    let json = r#"{"boom":{"length_m":2.9877293431888736,"section":{"kind":"open_arc","radius_m":5.012261064794783,"angle_rad":0.00766938972975273,"thickness_m":0.0015596767930744111}},
        "material":{"youngs_modulus_pa":980558266095.9797,"poisson_ratio":-0.999,"density_kg_m3":911.2713717575832},
        "hub":{"base_radius_m":2.3210616892307083,"spin_axis":[0.05576649716962577,0.0,-0.02745292872263366]},
        "spin":{"values_rad_s":[0.48725276156874436]},
        "model":{"expansion":{"order":1},"elements":{"count":3,"kind":"B3","grading":"uniform"},"eigen_solver":"sparse","tip_load_introduction":"rigid_section"},
        "output":{"modes":54,"engine_orders":[4,11,22,5,64]}}"#;
    let req = boomcuf::analysis::parse_request(json).expect("parses");
    validate(&req, &Limits::default()).expect("valid");
    assert_eq!(dof_count(&req), Some(54));
    let auto = {
        let mut r = req.clone();
        r.model.eigen_solver = EigenSolverChoice::Auto;
        r
    };
    assert!(
        run(&auto).is_ok(),
        "the same request with the auto solver runs"
    );
    if let Err(e) = run(&req) {
        panic!("{e}");
    }
}

/// Found by this test with `BOOMCUF_RANGES_CASES=2500`, case 1361 (docs/reliability.md
/// section 25): a valid request of at most 1 s of estimated work on which the run took
/// minutes: the tip body's pull about its 0.23 m offset strains the 0.12 mm wall by 0.37 at
/// 1 rad/s (10.7 at its top rate); 45 divergence speeds lay between 0.080 and 1.01 rad/s,
/// and on the clustered modes the divergence refinement asks for, block Lanczos failed from
/// the third speed on and each solve fell back to the dense operator (1.4 s at its 1509 DOFs;
/// before that, faer's Krylov-Schur looped for ever). Validation now counts the bending by the tip body's offset in the centrifugal
/// strain and refuses the request naming `/spin`; run anyway (the library does not
/// validate), a cancel after 3 s still stops it.
#[test]
fn a_tip_body_bending_the_wall_beyond_the_linear_model_is_refused_and_stops_when_cancelled() {
    let json = r#"{"boom":{"length_m":0.19980754348088411,"section":{"kind":"open_arc","radius_m":0.00011947207958744995,"angle_rad":3.399601480729791,"thickness_m":0.000027913196236403485}},
        "material":{"youngs_modulus_pa":8839351.287951512,"poisson_ratio":0.37931565616857654,"density_kg_m3":1.2080724508702125},
        "tip_load":{"mass_ratio":5.081142848558196,"size":{"along_y_m":0.07367364110724438,"along_x_m":0.03725279856308049,"along_z_m":0.000717242812196234},"offset_m":[-0.00040944513289342075,0.0,-0.2310817260727971]},
        "hub":{"base_radius_ratio":678.8545949733509,"spin_axis":[0.0,0.0,-1.0]},
        "spin":{"values_rad_s":[0.9807829895386612,2.429043396666458,5.354868476026951]},
        "model":{"expansion":{"order":1},"elements":{"count":56,"kind":"B4"},"eigen_solver":"sparse"},
        "output":{"modes":3,"engine_orders":[71,61,84,41,11,57,70,33,87,19,81,69,98,11,46,53,71],"error_estimate":false}}"#;
    let req = boomcuf::analysis::parse_request(json).expect("parses");
    let limits = Limits {
        max_job_work_s: MAX_WORK_S,
        ..Limits::default()
    };
    let errors = validate(&req, &limits).expect_err("refused: the strain");
    assert!(
        errors.iter().any(|e| e.pointer == "/spin"
            && e.message.contains("offset")
            && e.message.contains("centrifugal strain")),
        "{errors:?}"
    );
    let (tx, rx) = std::sync::mpsc::channel();
    let t0 = Instant::now();
    std::thread::spawn(move || {
        let started = Instant::now();
        let settings = boomcuf::analysis::RunSettings {
            cancel: Cancel::when(move || started.elapsed() > Duration::from_secs(3)),
            ..boomcuf::analysis::RunSettings::default()
        };
        let out = boomcuf::analysis::run_with(&req, &settings, &mut |_| {
            boomcuf::analysis::Control::Continue
        });
        let _ = tx.send(out.map(|_| ()).map_err(|e| e.to_string()));
    });
    match rx.recv_timeout(Duration::from_secs(30)) {
        Ok(Ok(())) => println!("finished in {:.1} s", t0.elapsed().as_secs_f64()),
        Ok(Err(e)) => {
            println!("stopped after {:.1} s: {e}", t0.elapsed().as_secs_f64());
            assert!(e.contains("cancelled"), "{e}");
        }
        Err(_) => panic!("still running 30 s after its cancel at 3 s"),
    }
}

/// The request of [`a_tip_body_bending_the_wall_beyond_the_linear_model_is_refused_and_stops_when_cancelled`]
/// on 78 elements instead of 56 (2106 DOFs, 2103 in the system with the tip body; above
/// `pencil::DENSE_FALLBACK_DOFS`), run without validation: where block Lanczos does not
/// converge in the divergence refinement, the fallback there was faer's Krylov-Schur, which
/// looped in its re-orthogonalization and polled no cancel (measured with the code before, on
/// this request: in `operator/self_adjoint_eigen/mod.rs:53` under
/// `divergence::newton_divergence` at 1.5 s, at 4 s and still after 60 s, `gdb -p PID -batch -ex
/// bt`).
/// Now it is the thick-restarted block Lanczos, bounded and polling the cancel: the run ends
/// by itself (measured: after 3.0 to 3.8 s, "the eigen-solver did not converge the 21 lowest modes
/// in 60 restarts (5896 operator applications)"), long before its cancel at 30 s.
#[test]
fn above_the_dense_fallback_a_clustered_divergence_refinement_ends() {
    let json = r#"{"boom":{"length_m":0.19980754348088411,"section":{"kind":"open_arc","radius_m":0.00011947207958744995,"angle_rad":3.399601480729791,"thickness_m":0.000027913196236403485}},
        "material":{"youngs_modulus_pa":8839351.287951512,"poisson_ratio":0.37931565616857654,"density_kg_m3":1.2080724508702125},
        "tip_load":{"mass_ratio":5.081142848558196,"size":{"along_y_m":0.07367364110724438,"along_x_m":0.03725279856308049,"along_z_m":0.000717242812196234},"offset_m":[-0.00040944513289342075,0.0,-0.2310817260727971]},
        "hub":{"base_radius_ratio":678.8545949733509,"spin_axis":[0.0,0.0,-1.0]},
        "spin":{"values_rad_s":[0.9807829895386612,2.429043396666458,5.354868476026951]},
        "model":{"expansion":{"order":1},"elements":{"count":78,"kind":"B4"},"eigen_solver":"sparse"},
        "output":{"modes":3,"engine_orders":[71,61,84,41,11,57,70,33,87,19,81,69,98,11,46,53,71],"error_estimate":false}}"#;
    let req = boomcuf::analysis::parse_request(json).expect("parses");
    assert!(
        dof_count(&req).is_some_and(|n| n > 2048),
        "{:?}",
        dof_count(&req)
    );
    let (tx, rx) = std::sync::mpsc::channel();
    let t0 = Instant::now();
    std::thread::spawn(move || {
        let started = Instant::now();
        let settings = RunSettings {
            cancel: Cancel::when(move || started.elapsed() > Duration::from_secs(30)),
            ..RunSettings::default()
        };
        let out = run_with(&req, &settings, &mut |_| Control::Continue);
        let _ = tx.send(out.map(|_| ()).map_err(|e| e.to_string()));
    });
    match rx.recv_timeout(Duration::from_secs(60)) {
        Ok(Ok(())) => println!("finished in {:.1} s", t0.elapsed().as_secs_f64()),
        Ok(Err(e)) => {
            println!("ended after {:.1} s: {e}", t0.elapsed().as_secs_f64());
            assert!(e.contains("restarts") || e.contains("cancelled"), "{e}");
        }
        Err(_) => panic!("still running 60 s after it started (its cancel at 30 s)"),
    }
}

/// Found by this test (docs/reliability.md section 25, "fewer modes than asked"): with a tip
/// body the end section is rigid, so the system solved has the model's DOFs less the end
/// section's `3 m` plus the body's 6 (27 -> 24 for TE 1 on one B4 element). Validation now
/// counts those: 27 modes are refused naming `/output/modes` and the reason, 24 run and give
/// 24 modes at every spin rate.
#[test]
fn a_tip_body_is_counted_in_the_modes_a_model_has() {
    let at = |modes: usize| {
        format!(
            r#"{{"boom":{{"length_m":1.0,"section":{{"kind":"rectangle","width_m":0.01,"height_m":0.005}}}},"tip_load":{{"mass_ratio":1.0}},"model":{{"expansion":{{"order":1}},"elements":{{"count":1,"kind":"B4"}}}},"spin":{{"values_rad_s":[0.0,5.0]}},"output":{{"modes":{modes},"error_estimate":false}}}}"#
        )
    };
    let too_many = boomcuf::analysis::parse_request(&at(27)).expect("parses");
    assert_eq!(dof_count(&too_many), Some(27));
    let errors = validate(&too_many, &Limits::default()).expect_err("refused");
    let e = errors
        .iter()
        .find(|e| e.pointer == "/output/modes")
        .unwrap_or_else(|| panic!("{errors:?}"));
    assert!(e.message.contains("only 24 DOFs"), "{}", e.message);
    let all = boomcuf::analysis::parse_request(&at(24)).expect("parses");
    validate(&all, &Limits::default()).expect("valid");
    let r = run(&all).expect("runs");
    for p in &r.spin_points {
        assert_eq!(p.modes.len(), 24, "at {} rad/s", p.spin_rad_s);
    }
}

//! The near-cancellation study (docs/validation.md, "Near-cancellation study"): heavy tip boxes
//! wide along the spin axis, whose negative centrifugal torsional stiffness
//! `Omega^2 m (h^2 - w^2) / 12` nearly cancels the tension's (Wagner) stiffening of torsion.
//! The first torsion frequency over 0-40 rad/s from
//! (a) the consistent prestress with the tip pull as tractions on a free tip section,
//! (b) the consistent prestress through the rigid end section with the rigid-link term,
//! both on three meshes, and
//! (c) an independent reduced model written here: a Vlasov thin-walled beam (torsion about the
//!     shear centre coupled with bending along the spin axis through the shear-centre offset;
//!     `GJ`, `E Gamma` warping, the Wagner term `T(y) r_s^2`, the tip body's inertia and
//!     centrifugal terms, the tension from the tip pull), Hermite cubic elements.
//! Coriolis is off everywhere (the torsion mode's Coriolis coupling is to axial motion and
//! small; the reduced model has none).
//!
//! `cargo run --release --example near_cancellation`

use boomcuf::analysis::request::{GradingInput, TipLoadInput, TipLoadIntroduction, TipSizeInput};
use boomcuf::analysis::result::StiffnessPart;
use boomcuf::analysis::{paper_preset, run, validate, AnalysisRequest, Limits};

#[path = "../tests/support/vlasov.rs"]
mod vlasov;
use vlasov::{arc, vlasov, L, RHO};

const SPINS: [f64; 5] = [0.0, 10.0, 20.0, 30.0, 40.0];
const MASS_RATIO: f64 = 5.0;
/// Edges along y (boom) and z (rotation plane) [m]; the edge along x (spin axis) varies.
const ALONG_Y_M: f64 = 0.02;
const ALONG_Z_M: f64 = 0.01;
const ALONG_X_M: [f64; 3] = [0.02, 0.025, 0.03];

/// The first torsion frequency [Hz] at each spin, and the sensitivity the result reports.
struct Curve {
    f_hz: Vec<Option<f64>>,
    /// The lowest divergence speed up to 40 rad/s [rad/s].
    divergence_rad_s: Option<f64>,
    sensitivity: Vec<Option<(f64, StiffnessPart)>>,
}

fn request(
    along_x_m: f64,
    intro: TipLoadIntroduction,
    elements: usize,
    grading: GradingInput,
) -> AnalysisRequest {
    let mut req = paper_preset();
    req.tip_load = Some(TipLoadInput {
        mass_ratio: Some(MASS_RATIO),
        size: TipSizeInput {
            along_y_m: ALONG_Y_M,
            along_x_m,
            along_z_m: ALONG_Z_M,
        },
        ..TipLoadInput::default()
    });
    req.model.coriolis = false;
    req.model.tip_load_introduction = intro;
    req.model.elements.count = elements;
    req.model.elements.grading = grading;
    req.spin.from_rad_s = None;
    req.spin.to_rad_s = None;
    req.spin.steps = None;
    req.spin.values_rad_s = Some(SPINS.to_vec());
    req.output.modes = 6;
    req
}

fn cuf(req: &AnalysisRequest) -> Curve {
    validate(req, &Limits::default()).expect("valid request");
    let res = run(req).expect("run");
    let mut curve = Curve {
        f_hz: Vec::new(),
        divergence_rad_s: res.critical_speeds.divergence.first().map(|d| d.spin_rad_s),
        sensitivity: Vec::new(),
    };
    for p in &res.spin_points {
        // The first torsion mode; a divergent one has no frequency.
        let t = p
            .modes
            .iter()
            .find(|m| m.class.dominant == "torsion")
            .filter(|m| m.real_part_rad_s.abs() < 1e-9);
        curve.f_hz.push(t.map(|m| m.frequency_hz));
        curve.sensitivity.push(t.and_then(|m| {
            m.spin_stiffness_sensitivity
                .as_ref()
                .map(|s| (s.largest_part_sensitivity, s.largest_part))
        }));
    }
    curve
}

fn fmt(v: Option<f64>) -> String {
    v.map_or("diverged".to_string(), |f| format!("{f:.4}"))
}

fn main() {
    // As the `boomcuf` binary does: freed memory kept for the next solve (src/heap.rs).
    boomcuf::heap::keep_freed_memory();
    let s = arc();
    println!(
        "Arc: A = {:.4e} m^2, shear centre {:.3} mm beyond the centroid, r_s^2 = {:.3} mm^2, \
         Gamma = {:.4e} m^6, J = {:.4e} m^4",
        s.area,
        1e3 * s.z_s,
        1e6 * s.ip_s / s.area,
        s.gamma,
        s.j
    );
    let meshes = [
        (20, GradingInput::Root, "20 root-graded"),
        (40, GradingInput::Uniform, "40 uniform"),
        (80, GradingInput::Uniform, "80 uniform"),
    ];
    for lx in ALONG_X_M {
        let m_t = MASS_RATIO * RHO * s.area * L;
        println!(
            "\n### Box {:.0} x {:.0} x {:.0} mm (x along the spin axis, y, z), mass ratio {MASS_RATIO}: \
             m (h^2 - w^2) / 12 = {:.3e} kg m^2\n",
            1e3 * lx,
            1e3 * ALONG_Y_M,
            1e3 * ALONG_Z_M,
            m_t * (ALONG_Z_M * ALONG_Z_M - lx * lx) / 12.0
        );
        let header: Vec<String> = SPINS.iter().map(|w| format!("{w} rad/s")).collect();
        println!(
            "| model | mesh | {} | divergence [rad/s] | d ln f / d ln s_part at 40 rad/s |",
            header.join(" | ")
        );
        println!("|---|---|{}---|---|", "---|".repeat(SPINS.len()));
        for (intro, name) in [
            (
                TipLoadIntroduction::FreeSectionTraction,
                "(a) free-section traction",
            ),
            (
                TipLoadIntroduction::RigidSection,
                "(b) rigid section + link",
            ),
        ] {
            for (count, grading, mesh) in meshes {
                let c = cuf(&request(lx, intro, count, grading));
                let f: Vec<String> = c.f_hz.iter().map(|f| fmt(*f)).collect();
                let sens = c
                    .sensitivity
                    .last()
                    .cloned()
                    .flatten()
                    .map_or("-".to_string(), |(v, p)| format!("{v:+.2} ({p})"));
                let div = c
                    .divergence_rad_s
                    .map_or("-".to_string(), |d| format!("{d:.4}"));
                println!("| {name} | {mesh} | {} | {div} | {sens} |", f.join(" | "));
            }
        }
        for elements in [40, 160] {
            let (f, sens) = vlasov([ALONG_Y_M, lx, ALONG_Z_M], MASS_RATIO, &SPINS, elements);
            let f: Vec<String> = f.iter().map(|f| fmt(*f)).collect();
            let s40 = sens
                .last()
                .cloned()
                .flatten()
                .map_or("-".to_string(), |(tip, boom)| {
                    format!("{boom:+.2} (boom: tension, Wagner), {tip:+.2} (tip_body)")
                });
            let div =
                vlasov::divergence_speed([ALONG_Y_M, lx, ALONG_Z_M], MASS_RATIO, elements, 40.0)
                    .map_or("-".to_string(), |d| format!("{d:.4}"));
            println!(
                "| (c) Vlasov | {elements} Hermite | {} | {div} | {s40} |",
                f.join(" | ")
            );
        }
    }
}

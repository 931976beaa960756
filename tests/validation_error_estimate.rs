//! The error estimate against converged models (docs/validation.md, "Error
//! estimate against converged models"): on the paper's boom without and with its tip body
//! (omega = 1, the 20 mm cube), at 0, 10 and 20 rad/s, every reported frequency of the default
//! model (TE 6, 20 B4) must lie within its `error_estimate` of the converged model's
//! (TE 10 on 80 B4, graded at both ends with the tip body, at the root without; the
//! convergence tables of docs/validation.md show it within 0.01 % of TE 10 on 40).
//!
//! `cargo test --release --test validation_error_estimate -- --nocapture` prints the table
//! recorded in docs/validation.md.

use boomcuf::analysis::request::{GradingInput, SpinInput};
use boomcuf::analysis::{run, AnalysisRequest, AnalysisResult};
use boomcuf::studies::paper::request;

/// The spin rates compared [rad/s]: both check rates of the estimate and one between them.
const SPINS: [f64; 3] = [0.0, 10.0, 20.0];
/// Modes compared at each rate.
const MODES: usize = 5;
/// The estimate must not be vacuous: no estimate above this (measured largest: see the
/// table in docs/validation.md).
const LARGEST_USEFUL_ESTIMATE: f64 = 0.01;

fn at_spins(mut r: AnalysisRequest) -> AnalysisRequest {
    r.spin = SpinInput {
        from_rad_s: None,
        to_rad_s: None,
        steps: None,
        values_rad_s: Some(SPINS.to_vec()),
    };
    r.output.modes = MODES;
    r
}

fn converged(r: &AnalysisRequest, tip: bool) -> AnalysisResult {
    let mut c = r.clone();
    c.model.expansion.order = 10;
    c.model.elements.count = 80;
    c.model.elements.grading = if tip {
        GradingInput::Ends
    } else {
        GradingInput::Root
    };
    c.output.error_estimate = false;
    run(&c).expect("converged run")
}

#[test]
fn the_estimate_bounds_the_error_against_converged_models() {
    let mut failures = Vec::new();
    println!("| tip body | spin [rad/s] | mode | default [Hz] | converged [Hz] | error | estimate (order + mesh) | estimate / error |");
    println!("|---|---|---|---|---|---|---|---|");
    for omega in [0.0, 1.0] {
        let req = at_spins(request(omega, 0.0, 2));
        let default = run(&req).expect("default run");
        let reference = converged(&req, omega > 0.0);
        let facts = default
            .model
            .error_estimate
            .as_ref()
            .expect("estimate facts");
        assert_eq!(facts.check_spins_rad_s, vec![0.0, 20.0]);
        assert_eq!(facts.lower_order, Some(5));
        assert_eq!(facts.coarser_elements, Some(10));
        assert!(default.notes.iter().any(|n| n.starts_with("Error estimate")
            && n.contains(&format!("mode {}", facts.largest_mode_index))));
        for (p, q) in default.spin_points.iter().zip(&reference.spin_points) {
            assert_eq!(p.spin_rad_s, q.spin_rad_s);
            for (m, c) in p.modes.iter().zip(&q.modes) {
                let e = m.error_estimate.as_ref().expect("an estimate per mode");
                let error = (m.frequency_hz - c.frequency_hz) / c.frequency_hz;
                println!(
                    "| {} | {} | {} {} | {:.5} | {:.5} | {:+.4} % | {:.4} % ({:.4} + {:.4}) | {:.1} |",
                    if omega > 0.0 { "omega = 1" } else { "none" },
                    p.spin_rad_s,
                    m.index,
                    m.class.label,
                    m.frequency_hz,
                    c.frequency_hz,
                    100.0 * error,
                    100.0 * e.relative,
                    100.0 * e.order_relative.unwrap_or(0.0),
                    100.0 * e.mesh_relative.unwrap_or(0.0),
                    e.relative / error.abs()
                );
                // The bound: |f - f_converged| <= estimate, in Hz.
                if (m.frequency_hz - c.frequency_hz).abs() > e.hz {
                    failures.push(format!(
                        "omega {omega}, {} rad/s, mode {}: error {:.3e} Hz above the estimate {:.3e} Hz",
                        p.spin_rad_s,
                        m.index,
                        m.frequency_hz - c.frequency_hz,
                        e.hz
                    ));
                }
                if e.relative > LARGEST_USEFUL_ESTIMATE {
                    failures.push(format!(
                        "omega {omega}, {} rad/s, mode {}: estimate {:.3e} is vacuous",
                        p.spin_rad_s, m.index, e.relative
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

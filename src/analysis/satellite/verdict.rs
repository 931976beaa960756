//! The satellite's verdict over the sweep: the rigid-body rule, the undamped and the
//! energy-sink rules, and the explanation where they disagree (docs/satellite.md section 5).

use super::*;

/// What the rigid-body rule alone says (Euler's equations with the energy-sink argument).
pub(super) fn rigid_body_rule(axis: &str, damped: bool, free: bool) -> &'static str {
    match (free, axis, damped) {
        (false, _, _) => "stable (the hub's rotation is imposed)",
        (true, "intermediate", _) => "unstable (intermediate axis: the rigid spin diverges)",
        (true, "minor", true) => "unstable (minor axis with dissipation: the nutation grows)",
        (true, "minor", false) => {
            "stable without dissipation (minor axis: any dissipation makes the nutation grow)"
        }
        (true, _, true) => "stable (major axis with dissipation: the nutation decays)",
        (true, _, false) => "stable (major axis)",
    }
}

/// The verdict over the sweep and the rule that decided it. The undamped rule first (any
/// growing root, named); then, with damping, the sign of the damped nutation's real part.
/// Where the verdict is not the rigid-body rule's, the explanation says which root made the
/// difference.
pub(super) fn verdict_over(
    points: &[SatellitePoint],
    sat: &SatelliteInput,
    axis: &str,
) -> SatelliteStability {
    let free = sat.spin == SpinModelInput::Free;
    let damped = sat.damping.is_some();
    let rule_says = rigid_body_rule(axis, damped, free);
    let rigid_unstable = rule_says.starts_with("unstable");
    let undamped = points.iter().find(|p| !p.undamped_stable);
    // The damped nutation at the spin rate that decides: the first unstable, else the fastest
    // spinning point that has one.
    let growing = points
        .iter()
        .find(|p| p.damped_nutation_real_part_per_s.is_some_and(|re| re > 0.0));
    let decisive = growing.or_else(|| {
        points
            .iter()
            .rev()
            .find(|p| p.damped_nutation_real_part_per_s.is_some())
    });
    let nutation_re = decisive.and_then(|p| p.damped_nutation_real_part_per_s);
    // zeta = -sigma / |lambda|, delta = -2 pi sigma / omega_d = -sigma / f_d.
    let nutation_hz = decisive.and_then(|p| p.damped_nutation_frequency_hz);
    let (damping_ratio, log_decrement) = match (nutation_re, nutation_hz) {
        (Some(re), Some(f)) if f > 0.0 => {
            let modulus = re.hypot(2.0 * std::f64::consts::PI * f);
            (Some(-re / modulus), Some(-re / f))
        }
        _ => (None, None),
    };
    let base = SatelliteStability {
        verdict: SatelliteVerdict::Stable,
        rule: StabilityRule::Undamped,
        first_unstable_spin_rad_s: None,
        decided_by: None,
        rigid_body_rule: rule_says.to_string(),
        nutation_real_part_per_s: nutation_re,
        nutation_time_constant_s: nutation_re.filter(|re| *re != 0.0).map(|re| 1.0 / re.abs()),
        nutation_damping_ratio: damping_ratio,
        nutation_log_decrement: log_decrement,
        at_spin_rad_s: decisive.map(|p| p.spin_rad_s),
        explanation: String::new(),
    };
    if let Some(p) = undamped {
        let root = p
            .growing_roots
            .first()
            .cloned()
            .unwrap_or_else(|| "a coupled mode".to_string());
        let boom_mode = root.starts_with("coupled mode") || root.starts_with("a coupled");
        let flexible = if boom_mode {
            format!(
                "; it is a boom mode, not a rigid root: the flexible booms make the satellite \
                 unstable where the rigid-body rule says {rule_says}"
            )
        } else if !rigid_unstable {
            format!(
                "; the rigid-body rule says {rule_says}: two principal inertias nearly tie, \
                 and the booms' deformation under spin tips the balance"
            )
        } else {
            String::new()
        };
        return SatelliteStability {
            verdict: SatelliteVerdict::Unstable,
            rule: StabilityRule::Undamped,
            first_unstable_spin_rad_s: Some(p.spin_rad_s),
            decided_by: Some(root.clone()),
            explanation: format!(
                "the {root} of the undamped gyroscopic problem grows from {} rad/s (the spin axis \
                 is the {axis} axis of the whole satellite{}){flexible}",
                p.spin_rad_s,
                if axis == "intermediate" {
                    ": a rigid spin about it diverges"
                } else {
                    ""
                }
            ),
            ..base
        };
    }
    if !damped {
        let warning = if axis == "minor" && free {
            "; the spin axis is the minor axis: with any energy dissipation in the booms the \
             nutation grows (the energy-sink rule; give `satellite.damping` for its verdict)"
        } else {
            "; give `satellite.damping` for the energy-sink verdict of the nutation"
        };
        return SatelliteStability {
            explanation: format!(
                "no root of the undamped gyroscopic problem grows over the sweep{warning}"
            ),
            ..base
        };
    }
    let differs = |unstable: bool| {
        if unstable != rigid_unstable {
            format!(
                "; the rigid-body rule says {rule_says}: the flexible booms change the damped \
                 nutation's sign here"
            )
        } else {
            String::new()
        }
    };
    match growing {
        Some(p) => {
            let re = p.damped_nutation_real_part_per_s.unwrap_or(0.0);
            SatelliteStability {
                verdict: SatelliteVerdict::Unstable,
                rule: StabilityRule::EnergySink,
                first_unstable_spin_rad_s: Some(p.spin_rad_s),
                decided_by: Some("nutation".into()),
                explanation: format!(
                    "with the booms' damping the nutation grows (Re(lambda) = {re:.3e} 1/s at {} \
                     rad/s, time constant {:.3e} s): the spin axis is the {axis} axis and the \
                     booms dissipate energy at constant angular momentum{}",
                    p.spin_rad_s,
                    1.0 / re.abs().max(f64::MIN_POSITIVE),
                    differs(true)
                ),
                ..base
            }
        }
        None => {
            let judged = points
                .iter()
                .any(|p| p.damped_nutation_real_part_per_s.is_some());
            SatelliteStability {
                rule: if judged {
                    StabilityRule::EnergySink
                } else {
                    StabilityRule::Undamped
                },
                explanation: if judged {
                    format!(
                        "no root of the undamped problem grows, and with the booms' damping the \
                         nutation decays at every spinning point (the spin axis is the {axis} \
                         axis){}",
                        differs(false)
                    )
                } else {
                    format!(
                        "no root of the undamped problem grows; the damped nutation was not \
                         found at any spinning point (the spin axis is the {axis} axis)"
                    )
                },
                ..base
            }
        }
    }
}

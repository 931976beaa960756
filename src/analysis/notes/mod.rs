//! The result's notes: what the user should know about how the numbers were obtained, each
//! built from the values of this run.

use super::plan::Plan;
use super::result::{CriticalSpeeds, ErrorEstimateFacts, SpinPoint, Stability};
use super::stages::{Basis, Critical, Sweep, RESIDUAL_TOLERANCE};
use crate::solver::{
    BeamModel, CentrifugalStatics, ElementKind, Prestress, SpinningSystem, TipBody,
    STABILITY_TOLERANCE,
};
use nalgebra::Vector3;
use std::fmt;

/// One note.
enum Note {
    PoissonCorrection,
    /// The reduced basis' largest residual over the sweep, above the tolerance after every
    /// enrichment: `(residual, spin rate [rad/s])`.
    ResidualAboveTolerance(f64, f64),
    /// An open arc below the order that resolves its torsion.
    OpenSectionTorsion {
        order: usize,
        min_order: usize,
    },
    LinearElements,
    Solver {
        coriolis: bool,
        basis_vectors: usize,
    },
    Prestress(Prestress),
    /// The analytic prestress on an axial boom: no tension, and no section-plane stress.
    AxialAnalyticPrestress,
    TipLoad {
        mass_kg: f64,
        /// The body's extent along the spin axis `w` and across it in the rotation plane `h`
        /// (normal to the spin axis and the boom) [m].
        along_axis_m: f64,
        across_axis_m: f64,
        /// `m (h^2 - w^2) / 12` [kg m^2]: the torsional stiffness per `Omega^2`.
        torsional_per_omega2: f64,
        /// The spin axis along the boom: the body's twist is a turn about the spin axis.
        axial: bool,
    },
    MultipleRoot {
        spin_rad_s: f64,
        below: usize,
        above: usize,
    },
    DivergenceNotOnSweep {
        spin_rad_s: f64,
        next_rad_s: f64,
    },
    /// The static state under the centrifugal load: the linearization is doubtful.
    Linearization(Linearization),
}

/// Why the linear static solve about the undeformed boom is doubtful at the top spin rate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Linearization {
    /// `K(Omega)` is not positive definite: no stable state near the undeformed boom.
    Unstable { spin_rad_s: f64 },
    /// The spin-dependent stiffness changes the transverse tip deflection by `change` (a
    /// fraction) of the linear `transverse_m`.
    Stiffening {
        spin_rad_s: f64,
        transverse_m: f64,
        stiffened_m: f64,
        change: f64,
    },
}

impl fmt::Display for Linearization {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Linearization::Unstable { spin_rad_s } => write!(
                f,
                "Warning: at {spin_rad_s} rad/s K(Omega) is not positive definite, so the \
             undeformed boom is no stable static state: the static deflection and the \
             consistent prestress, both linear about it, describe an unstable equilibrium \
             (static_response.linearization_doubtful)."
            ),
            Linearization::Stiffening {
                spin_rad_s,
                transverse_m,
                stiffened_m,
                change,
            } => write!(
                f,
                "Warning: the linearization about the undeformed boom is doubtful at \
             {spin_rad_s} rad/s: the transverse tip deflection of the static solve is \
             {transverse_m:.3e} m (not below {:.0} % of the section's largest dimension), \
             and including the spin-dependent stiffness Omega^2 K_2 changes it by \
             {:.1} % (to {stiffened_m:.3e} m), more than {:.0} % \
             (static_response.linearization_doubtful; docs/theory.md section 4). The \
             prestress, and the frequencies' spin dependence, are then uncertain.",
                100.0 * DEFLECTION_FLOOR_OF_SECTION,
                100.0 * change,
                100.0 * MAX_LINEARIZATION_CHANGE
            ),
        }
    }
}

/// The transverse tip deflection counts once it reaches this fraction of the section's
/// largest dimension (from the centroid): below it the deflection is too small to change the
/// prestress at the section's scale (and round-off in a symmetric case is far below it).
pub const DEFLECTION_FLOOR_OF_SECTION: f64 = 1e-2;
/// Largest relative change of the transverse tip deflection when `Omega^2 K_2` is included
/// before the linearization is called doubtful: that change is the first correction for the
/// deformed shape (the tension straightening an eccentrically loaded boom, the load following
/// it); beyond 10 % the prestress' bending part, and the frequencies' spin dependence through
/// it, are uncertain by more than the model's 1 % accuracy is worth.
pub const MAX_LINEARIZATION_CHANGE: f64 = 0.1;

/// The rule of [`Linearization`]: `None` when the linear static solve is trustworthy.
pub(crate) fn linearization(model: &BeamModel, s: &CentrifugalStatics) -> Option<Linearization> {
    let spin_rad_s = s.spin_rad_s;
    if spin_rad_s <= 0.0 {
        return None;
    }
    let Some(stiff) = s.stiffened_tip_displacement_m else {
        return Some(Linearization::Unstable { spin_rad_s });
    };
    let lin = CentrifugalStatics::transverse_m(&s.tip_displacement_m);
    let floor = DEFLECTION_FLOOR_OF_SECTION * model.properties.max_distance_m;
    let diff = (stiff - s.tip_displacement_m).xz().norm();
    let change = diff / lin.max(f64::MIN_POSITIVE);
    (lin >= floor && change > MAX_LINEARIZATION_CHANGE).then_some(Linearization::Stiffening {
        spin_rad_s,
        transverse_m: lin,
        stiffened_m: CentrifugalStatics::transverse_m(&stiff),
        change,
    })
}

impl fmt::Display for Note {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Note::ResidualAboveTolerance(r, spin) => write!(
                f,
                "The reduced basis' largest residual is {r:.1e} at {spin} rad/s, above the \
                 tolerance {RESIDUAL_TOLERANCE:.0e} after every enrichment: the frequencies \
                 near that spin rate may be off by the order of its square, {:.0e} relative \
                 (`model.rotation.max_residual_spin_rad_s`).",
                r * r
            ),
            Note::PoissonCorrection => write!(
                f,
                "Taylor order <= 1: Poisson-locking correction applied (sigma_yy = E eps_yy, \
                 decoupled from the section strains; docs/theory.md section 2)."
            ),
            Note::OpenSectionTorsion { order, min_order } => write!(
                f,
                "Warning: Taylor order {order} does not resolve open-section torsion \
                 (model.expansion.torsion_resolved = false; order {min_order} or higher does). \
                 On the paper's arc the first torsion frequency is {} against order 10 \
                 (docs/validation.md), so torsion frequencies, torsional divergence speeds and \
                 crossings of torsion branches here are not to be trusted; bending is \
                 unaffected.",
                match order {
                    4 => "10.7 % high",
                    _ => "3.8 times or more too high (no torsion mode below 21 Hz instead of 5.54 Hz)",
                }
            ),
            Note::LinearElements => write!(
                f,
                "B2 (linear) elements lock in bending on a slender boom: the weak-axis bending \
                 frequency converges slowly with the element count (measured in \
                 docs/validation.md). Use B3 or B4."
            ),
            Note::Solver {
                coriolis,
                basis_vectors,
            } => solver_note(f, *coriolis, *basis_vectors),
            Note::Prestress(p) => write!(
                f,
                "Prestress: {}.",
                match p {
                    Prestress::Analytic =>
                        "analytic axial tension T(y) including the tip load's pull",
                    Prestress::Consistent =>
                        "consistent (static CUF solve of the centrifugal load, full-stress \
                         geometric stiffness)",
                    Prestress::ConsistentRigidSection =>
                        "consistent (static CUF solve of the centrifugal load, full-stress \
                         geometric stiffness; the tip body's load through the rigid end \
                         section, with the rigid-link term of its reactions)",
                }
            ),
            Note::AxialAnalyticPrestress => write!(
                f,
                "Warning: the spin axis is along the boom, where the analytic prestress is zero \
                 (no point is pulled along the boom) and has no stress in the sections' planes: \
                 the twist keeps its spin softening -Omega^2 rho I_p, which that stress cancels \
                 (a turn about the spin axis changes no distance from it), so torsion softens \
                 and diverges near its own frequency, spuriously. Bending is right; for torsion \
                 use the consistent prestress (docs/theory.md section 4.8)."
            ),
            Note::TipLoad {
                mass_kg,
                along_axis_m,
                across_axis_m,
                torsional_per_omega2,
                axial,
            } => tip_load_note(
                f,
                *mass_kg,
                (*along_axis_m, *across_axis_m),
                *torsional_per_omega2,
                *axial,
            ),
            Note::MultipleRoot {
                spin_rad_s,
                below,
                above,
            } => write!(
                f,
                "Divergence at {spin_rad_s:.6} rad/s: the inertia count changes from {below} to \
                 {above} across it (a multiple or nearly multiple root)."
            ),
            Note::Linearization(l) => write!(f, "{l}"),
            Note::DivergenceNotOnSweep {
                spin_rad_s,
                next_rad_s,
            } => write!(
                f,
                "Divergence at {spin_rad_s:.6} rad/s (pencil) has no divergent range starting \
                 at the next sweep point ({next_rad_s} rad/s): with Coriolis the gyroscopic \
                 coupling can keep a statically unstable mode oscillatory (gyroscopic \
                 stabilization), or two divergences lie between sweep points."
            ),
        }
    }
}

/// The text of [`Note::Solver`].
fn solver_note(f: &mut fmt::Formatter<'_>, coriolis: bool, basis_vectors: usize) -> fmt::Result {
    write!(
        f,
        "Frequencies are in the rotating frame. {} Each spin point is a dense QEP on a \
         reduced basis of {basis_vectors} vectors; stability is judged against \
         |Re(lambda)| <= {STABILITY_TOLERANCE:.0e} of the largest |lambda| of the \
         reduced problem (a structure-preserving Hermitian solve while K is positive \
         definite, so no spurious real parts). Residuals are relative full-order \
         residuals of the Ritz pairs in the energy (K_e^-1) norm, checked at the ends \
         and the middle of the sweep before it runs and at every point during it (the \
         basis is enriched above {RESIDUAL_TOLERANCE:.0e}); the frequency error is of the order of their square \
         (docs/performance.md).",
        if coriolis {
            "Coriolis included (gyroscopic eigenproblem)."
        } else {
            "Coriolis off: undamped symmetric eigenproblem."
        }
    )
}

/// The text of [`Note::TipLoad`]; `(along_axis_m, across_axis_m)` its extents.
fn tip_load_note(
    f: &mut fmt::Formatter<'_>,
    mass_kg: f64,
    (along_axis_m, across_axis_m): (f64, f64),
    torsional_per_omega2: f64,
    axial: bool,
) -> fmt::Result {
    if axial {
        write!(
            f,
            "Tip load: rigid cuboid of {mass_kg:.4e} kg on a rigid end section; the spin \
             axis is along the boom, so the body's twist about the boom axis turns it about \
             the spin axis, which changes no distance from the axis: it has no centrifugal \
             torsional stiffness of its own ({torsional_per_omega2:.3e} Omega^2 N m, \
             round-off)."
        )
    } else {
        write!(
            f,
            "Tip load: rigid cuboid of {mass_kg:.4e} kg on a rigid end section; its own \
             centrifugal torsional stiffness is Omega^2 m (h^2 - w^2) / 12 = \
             {torsional_per_omega2:.3e} Omega^2 N m, with w = {along_axis_m:.4e} m its \
             extent along the spin axis and h = {across_axis_m:.4e} m across it in the \
             rotation plane (negative when the body is wider along the spin axis: it \
             softens torsion)."
        )
    }
}

/// Every note of a run, in a fixed order.
pub(crate) fn notes(
    plan: &Plan<'_>,
    sys: &SpinningSystem<'_>,
    basis: &Basis,
    critical: &Critical,
    speeds: &CriticalSpeeds,
    linearization: &Option<Linearization>,
) -> Vec<String> {
    let model = sys.model;
    let mut notes = Vec::new();
    if model.poisson_correction {
        notes.push(Note::PoissonCorrection);
    }
    let min_order = super::plan::torsion_min_order(model);
    if model.spec.order < min_order {
        notes.push(Note::OpenSectionTorsion {
            order: model.spec.order,
            min_order,
        });
    }
    if model.spec.element_kind == ElementKind::B2 {
        notes.push(Note::LinearElements);
    }
    notes.push(Note::Solver {
        coriolis: plan.coriolis,
        basis_vectors: basis.rb.len(),
    });
    if basis.worst_residual.0 > RESIDUAL_TOLERANCE {
        notes.push(Note::ResidualAboveTolerance(
            basis.worst_residual.0,
            basis.worst_residual.1,
        ));
    }
    notes.push(Note::Prestress(sys.setup.prestress));
    if sys.setup.prestress == Prestress::Analytic && sys.setup.hub.unit_axis().y.abs() > 0.5 {
        notes.push(Note::AxialAnalyticPrestress);
    }
    if let Some(b) = sys.setup.tip {
        let t = tip_torsion(&b, &sys.setup.hub.unit_axis());
        notes.push(Note::TipLoad {
            mass_kg: b.mass_kg,
            along_axis_m: t.along_axis_m,
            across_axis_m: t.across_axis_m,
            torsional_per_omega2: t.per_omega2,
            axial: t.axial,
        });
    }
    for (d, _) in &critical.divergences {
        if d.negative_above != d.negative_below + 1 {
            notes.push(Note::MultipleRoot {
                spin_rad_s: d.spin_rad_s,
                below: d.negative_below,
                above: d.negative_above,
            });
        }
    }
    notes.extend(divergence_cross_check(critical, speeds, &plan.rates));
    if let Some(l) = linearization {
        notes.push(Note::Linearization(*l));
    }
    notes.into_iter().map(|n| n.to_string()).collect()
}

/// The error estimate's sentence: the largest estimate, its mode and spin rate, and what
/// it rests on (docs/theory.md section 6.7).
pub(crate) fn error_estimate(e: &ErrorEstimateFacts) -> String {
    let mut from = Vec::new();
    if let Some(order) = e.lower_order {
        from.push(format!("Taylor order {order}"));
    }
    if let Some(elements) = e.coarser_elements {
        from.push(format!("{elements} elements (neighbours merged)"));
    }
    let spins = e
        .check_spins_rad_s
        .iter()
        .map(|s| format!("{s}"))
        .collect::<Vec<_>>()
        .join(" and ");
    if e.largest_mode_index == 0 {
        return format!(
            "Error estimate: no reported mode has one (divergent modes only, or no coarser \
             model: {}).",
            if from.is_empty() {
                "order 1 on one element".to_string()
            } else {
                from.join(", ")
            }
        );
    }
    format!(
        "Error estimate (discretization only, not the modelling): the largest is {:.3} % \
         ({:.2e} Hz) on mode {} ({}) at {} rad/s, from the coarser models {} solved at {} \
         rad/s; each frequency's error_estimate says how stiff it is expected to be. It \
         bounded the difference from converged models (N = 10, 80 elements) on the paper's \
         configurations (docs/validation.md).",
        100.0 * e.largest_relative,
        e.largest_hz,
        e.largest_mode_index,
        e.largest_label,
        e.largest_spin_rad_s,
        from.join(" and "),
        spins
    )
}

/// The tip body's own centrifugal torsional stiffness about the boom axis, per `Omega^2`.
#[derive(Debug)]
struct TipTorsion {
    along_axis_m: f64,
    across_axis_m: f64,
    per_omega2: f64,
    axial: bool,
}

/// `m (h^2 - w^2) / 12` of a cuboid about its centre, with `w^2 / 12 = n^T S n / m` along the
/// unit spin axis `n` and `h^2 / 12 = t^T S t / m` along `t = e_y x n` (the rotation plane's
/// direction normal to the boom): for `n = e_x` these are the edges along x and z. The
/// validator keeps `n` normal to the boom or along it; along it (`t = 0`, an axial boom) the
/// twist is a turn about the spin axis and the figure is the body's own net stiffness about
/// `e_y`, stiffening plus softening, zero up to round-off (docs/theory.md section 4.8).
fn tip_torsion(body: &TipBody, axis: &Vector3<f64>) -> TipTorsion {
    let s = &body.second_moment_about_centre;
    let t = Vector3::y().cross(axis);
    let extent = |s: f64| (12.0 * s.max(0.0) / body.mass_kg).sqrt();
    let s_nn = (axis.transpose() * s * axis)[0];
    if t.norm() < 0.5 {
        // The tip radius drops out: `P r_tip = 0` on the axis.
        let net = body.rotational_stiffening_per_omega2(axis, 0.0)[(4, 4)]
            + body.softening_per_omega2(axis)[(4, 4)];
        return TipTorsion {
            along_axis_m: extent(s_nn),
            across_axis_m: 0.0,
            per_omega2: net,
            axial: true,
        };
    }
    let t = t / t.norm();
    let s_tt = (t.transpose() * s * t)[0];
    TipTorsion {
        along_axis_m: extent(s_nn),
        across_axis_m: extent(s_tt),
        per_omega2: s_tt - s_nn,
        axial: false,
    }
}

/// Each divergence speed from the pencil must show on the sweep: a divergent range starting at
/// the first sweep point above it, or one ending at it (`end_rad_s`: the gyroscopic coupling
/// holds the second negative direction oscillatory, the spinning asymmetric shaft of
/// docs/theory.md section 4.8). A disagreement is reported, not hidden.
fn divergence_cross_check(
    critical: &Critical,
    speeds: &CriticalSpeeds,
    rates: &[f64],
) -> Vec<Note> {
    let mut notes = Vec::new();
    for (d, _) in &critical.divergences {
        let Some(&next) = rates.iter().find(|&&r| r > d.spin_rad_s) else {
            continue;
        };
        let seen = speeds.instability_ranges.iter().any(|r| {
            r.kind == Stability::Divergent
                && (r.from_rad_s == next || r.end_rad_s == Some(d.spin_rad_s))
        });
        if !seen && d.negative_above > d.negative_below {
            notes.push(Note::DivergenceNotOnSweep {
                spin_rad_s: d.spin_rad_s,
                next_rad_s: next,
            });
        }
    }
    notes
}

/// The branch tracking's and the flutter refinement's notes (docs/validation.md, "Branch
/// tracking"), after [`notes`].
pub(crate) fn tracking_notes(sweep: &Sweep, critical: &Critical) -> Vec<String> {
    use crate::solver::campbell::flutter::{solve_budget, FLUTTER_EDGE_TOLERANCE, NARROW_BAND_GAP};
    use crate::solver::campbell::tracking::{BranchEnd, MAC_FLOOR};
    let mut out = Vec::new();
    let t = &sweep.tracking;
    let breaks = t
        .starts
        .iter()
        .filter(|e| **e == BranchEnd::MacFloor)
        .count()
        + t.ends.iter().filter(|e| **e == BranchEnd::MacFloor).count();
    if breaks > 0 {
        out.push(format!(
            "Branch tracking: {breaks} branch start(s) or end(s) inside the sweep where no mode \
             of the neighbouring spin point matches with MAC >= {MAC_FLOOR} (branches[].starts \
             / ends = mac_floor): the modes change too much between the points to be followed \
             there; a finer spin step resolves them."
        ));
    }
    if critical.rejected_crossings > 0 {
        out.push(format!(
            "{} sign change(s) of a frequency-order curve with an engine-order line were not \
             reported as crossings: they lie where a branch ends or starts (a join forced \
             through would have made a crossing of two unrelated modes), or the mode was lost \
             inside the bracket (MAC below {MAC_FLOOR}); critical_speeds.rejected_crossings.",
            critical.rejected_crossings
        ));
    }
    let f = &critical.flutter;
    let flutter_ranges = critical
        .unstable
        .iter()
        .filter(|r| r.verdict == crate::solver::qep::dense::Verdict::Flutter)
        .count();
    if flutter_ranges > 0 || f.probed > 0 {
        let budget = if f.exhausted {
            format!(
                ", the budget of {} ran out: some edges are only the sweep points around them",
                solve_budget(sweep.points.len())
            )
        } else {
            String::new()
        };
        out.push(format!(
            "Flutter: both partners of a pair +-s + i w are labelled flutter \
             (spin_points[].modes[].flutter_partner_branch). {flutter_ranges} flutter \
             range(s); their onset and end are bisected between sweep points on the reduced \
             QEP's verdict to {FLUTTER_EDGE_TOLERANCE:.0e} of the rate (onset_rad_s, \
             end_rad_s). Above the lowest divergence speed (below it K is positive definite \
             and no flutter is possible), {} interval(s) where two branches come within {:.0} % \
             of each other were probed for bands narrower than the step, {} found; {} reduced \
             solves{budget}.",
            f.probed,
            100.0 * NARROW_BAND_GAP,
            f.narrow_bands,
            f.solves,
        ));
    }
    out
}

/// `|d ln f / d ln s_part|` from which the result warns that a mode hinges on nearly
/// cancelling parts of the spin-dependent stiffness: a 1 % error in one part then moves the
/// frequency by 1 % or more, the accuracy the model holds otherwise (docs/validation.md).
/// Without cancellation the figure stays near or below 1/2 (a mode dominated by one
/// centrifugal part has `f ~ Omega`); the near-cancellation boxes of docs/validation.md reach
/// several units.
pub(crate) const SPIN_SENSITIVITY_WARNING: f64 = 1.0;

/// The warning on the most sensitive mode of the sweep, if any mode is at or above
/// [`SPIN_SENSITIVITY_WARNING`].
pub(crate) fn spin_sensitivity(points: &[SpinPoint]) -> Option<String> {
    let mut worst: Option<(f64, usize, &str, &super::result::SpinSensitivityResult)> = None;
    let mut count = 0;
    for p in points {
        for m in &p.modes {
            let Some(s) = &m.spin_stiffness_sensitivity else {
                continue;
            };
            if s.largest_part_sensitivity.abs() >= SPIN_SENSITIVITY_WARNING {
                count += 1;
                if worst.is_none_or(|w| {
                    s.largest_part_sensitivity.abs() > w.3.largest_part_sensitivity.abs()
                }) {
                    worst = Some((p.spin_rad_s, m.index, &m.class.label, s));
                }
            }
        }
    }
    worst.map(|(spin, index, label, s)| {
        format!(
            "Sensitive frequencies: {count} reported mode(s) hinge on nearly cancelling parts of \
             the spin-dependent stiffness (|d ln f / d ln s_part| >= {SPIN_SENSITIVITY_WARNING}). \
             The largest: mode {index} at {spin} rad/s ({label}), whose {} stiffness is {:.2} \
             times its net stiffness, so that a 1 % change of that part moves its frequency by \
             {:.2} %. Small modelling differences in that part (how the tip load is introduced, \
             the prestress model) move the answer by as much; see `spin_stiffness_sensitivity` \
             per mode and docs/validation.md, \"Near-cancellation study\".",
            s.largest_part.as_str().replace('_', " "),
            s.largest_part_over_net_stiffness,
            s.largest_part_sensitivity
        )
    })
}

/// What the satellite section is and is not (docs/satellite.md).
pub(crate) fn satellite(s: &super::result::SatelliteResult) -> Vec<String> {
    let mut out = vec![format!(
        "satellite: {} boom(s), spin {}; `satellite` holds the coupled modes of hub and booms \
         ({} coordinates, {} distinct boom model(s)); everything else in this result (branches, \
         critical speeds, error estimate, mode shapes) is the first boom clamped to the hub at \
         its mount, the prescribed-spin model, for comparison (docs/satellite.md)",
        s.booms, s.spin, s.coordinates, s.distinct_booms
    )];
    out.push(format!(
        "satellite stability: {} by the {} rule: {}",
        s.stability.verdict, s.stability.rule, s.stability.explanation
    ));
    out.extend(s.notes.iter().map(|n| format!("satellite: {n}")));
    out
}

#[cfg(test)]
mod tests;

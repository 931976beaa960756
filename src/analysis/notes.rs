//! The result's notes: what the user should know about how the numbers were obtained, each
//! built from the values of this run.

use super::plan::Plan;
use super::result::{CriticalSpeeds, Stability};
use super::run::{Basis, Critical, RESIDUAL_TOLERANCE};
use crate::solver::{ElementKind, Prestress, SpinningSystem, STABILITY_TOLERANCE};
use std::fmt;

/// One note.
enum Note {
    PoissonCorrection,
    LinearElements,
    Solver {
        coriolis: bool,
        basis_vectors: usize,
    },
    Prestress(Prestress),
    TipLoad {
        mass_kg: f64,
        /// `m (h_F^2 - w_F^2) / 12` [kg m^2]: the torsional stiffness per `Omega^2`.
        torsional_per_omega2: f64,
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
}

impl fmt::Display for Note {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Note::PoissonCorrection => write!(
                f,
                "Taylor order <= 1: Poisson-locking correction applied (sigma_yy = E eps_yy, \
                 decoupled from the section strains; docs/theory.md section 2)."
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
            } => write!(
                f,
                "Frequencies are in the rotating frame. {} Each spin point is a dense QEP on a \
                 reduced basis of {basis_vectors} vectors; stability is judged against \
                 |Re(lambda)| <= {STABILITY_TOLERANCE:.0e} of the largest |lambda| of the \
                 reduced problem (a structure-preserving Hermitian solve while K is positive \
                 definite, so no spurious real parts). Residuals are relative full-order \
                 residuals of the Ritz pairs in the energy (K_e^-1) norm, checked at the ends \
                 and the middle of the sweep before it runs (the basis is enriched above \
                 {RESIDUAL_TOLERANCE:.0e}); the frequency error is of the order of their square \
                 (docs/performance.md).",
                if *coriolis {
                    "Coriolis included (gyroscopic eigenproblem)."
                } else {
                    "Coriolis off: undamped symmetric eigenproblem."
                }
            ),
            Note::Prestress(p) => write!(
                f,
                "Prestress: {}.",
                match p {
                    Prestress::Analytic =>
                        "analytic axial tension T(y) including the tip load's pull",
                    Prestress::Consistent =>
                        "consistent (static CUF solve of the centrifugal load, full-stress \
                         geometric stiffness)",
                }
            ),
            Note::TipLoad {
                mass_kg,
                torsional_per_omega2,
            } => write!(
                f,
                "Tip load: rigid cuboid of {mass_kg:.4e} kg on a rigid end section; its own \
                 centrifugal torsional stiffness is Omega^2 m (h_F^2 - w_F^2) / 12 = \
                 {torsional_per_omega2:.3e} Omega^2 N m."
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

/// Every note of a run, in a fixed order.
pub(crate) fn notes(
    plan: &Plan<'_>,
    sys: &SpinningSystem<'_>,
    basis: &Basis,
    critical: &Critical,
    speeds: &CriticalSpeeds,
) -> Vec<String> {
    let model = sys.model;
    let mut notes = Vec::new();
    if model.poisson_correction {
        notes.push(Note::PoissonCorrection);
    }
    if model.spec.element_kind == ElementKind::B2 {
        notes.push(Note::LinearElements);
    }
    notes.push(Note::Solver {
        coriolis: plan.coriolis,
        basis_vectors: basis.rb.len(),
    });
    notes.push(Note::Prestress(sys.setup.prestress));
    if let Some(b) = sys.setup.tip {
        let e = plan.tip_edges();
        notes.push(Note::TipLoad {
            mass_kg: b.mass_kg,
            torsional_per_omega2: b.mass_kg * (e[2] * e[2] - e[1] * e[1]) / 12.0,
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
    notes.into_iter().map(|n| n.to_string()).collect()
}

/// Each divergence speed from the pencil must show on the sweep: a divergent range starting at
/// the first sweep point above it. A disagreement is reported, not hidden.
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
        let seen = speeds
            .instability_ranges
            .iter()
            .any(|r| r.kind == Stability::Divergent && r.from_rad_s == next);
        if !seen && d.negative_above > d.negative_below {
            notes.push(Note::DivergenceNotOnSweep {
                spin_rad_s: d.spin_rad_s,
                next_rad_s: next,
            });
        }
    }
    notes
}

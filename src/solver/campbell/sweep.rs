//! Campbell sweeps on a reduced basis (docs/theory.md sections 6-7): every spin point is a
//! small dense QEP on the [`ReducedBasis`]; results come out sorted by frequency ("order k"
//! curves, what the paper plots).

use crate::solver::linalg::pencil::EigenError;
use crate::solver::qep::dense::{verdict, QepMode, Verdict};
use crate::solver::qep::reduced::ReducedBasis;

/// The modes kept at one spin point.
#[derive(Clone, Debug)]
pub struct SweepPoint {
    /// The spin rate [rad/s].
    pub spin_rad_s: f64,
    /// The kept pairs, by ascending frequency.
    pub modes: Vec<QepMode>,
    /// Stability verdict of each pair.
    pub verdicts: Vec<Verdict>,
    /// Relative full-order residual of each pair (energy norm).
    pub residuals: Vec<f64>,
}

/// Solves one spin point on the reduced basis and keeps the `wanted` lowest pairs.
pub fn sweep_point(
    rb: &ReducedBasis,
    spin_rad_s: f64,
    coriolis: bool,
    wanted: usize,
) -> Result<SweepPoint, EigenError> {
    crate::solver::cancel::checkpoint()?;
    let (mut modes, tol) = rb.solve(spin_rad_s, coriolis)?;
    modes.truncate(wanted);
    let verdicts = modes.iter().map(|m| verdict(m.lambda, tol)).collect();
    let residuals = modes
        .iter()
        .map(|m| rb.residual(spin_rad_s, coriolis, m))
        .collect();
    Ok(SweepPoint {
        spin_rad_s,
        modes,
        verdicts,
        residuals,
    })
}

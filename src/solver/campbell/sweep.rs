//! Campbell sweeps on a reduced basis (docs/theory.md sections 6-7): every spin point is a
//! small dense QEP on the [`ReducedBasis`]; results come out sorted by frequency ("order k"
//! curves, what the paper plots). The pairs just above the reported window are kept as spare
//! modes for the branch tracking ([`super::tracking`]), and the partners of a flutter
//! quadruple are paired ([`flutter_partners`]).

use crate::solver::linalg::pencil::EigenError;
use crate::solver::qep::dense::{verdict, QepMode, Verdict};
use crate::solver::qep::reduced::ReducedBasis;

/// Two pairs `lambda_i = s + i w` and `lambda_j` are the partners of one flutter quadruple
/// `+-s +- i w` when `|lambda_j + conj(lambda_i)|` is below this fraction of `|lambda_i|`.
/// The indefinite path's general eigen-solve does not keep the Hamiltonian symmetry exactly:
/// its error is of order `eps` times the conditioning, up to `sqrt(eps)` = 1e-8 next to a
/// coalescence (a Jordan block), so 1e-6 leaves two decades of margin there while distinct
/// modes of a reduced problem are much further apart (the pairs of
/// `tests/validation_tracking.rs`'s flutter case are paired at every flutter point).
pub const FLUTTER_PARTNER_TOLERANCE: f64 = 1e-6;

/// The modes kept at one spin point.
#[derive(Clone, Debug)]
pub struct SweepPoint {
    /// The spin rate [rad/s].
    pub spin_rad_s: f64,
    /// The kept pairs, by ascending frequency.
    pub modes: Vec<QepMode>,
    /// Stability verdict of each pair (both partners of a flutter quadruple are
    /// [`Verdict::Flutter`]).
    pub verdicts: Vec<Verdict>,
    /// Relative full-order residual of each pair (energy norm).
    pub residuals: Vec<f64>,
    /// The pairs just above the kept ones (same order), for the branch tracking only: a branch
    /// leaving the window is matched against them instead of an unrelated mode entering it.
    pub spare: Vec<QepMode>,
    /// The flutter partner of each kept pair: an index into `modes` followed by `spare`.
    pub partners: Vec<Option<usize>>,
}

/// Solves one spin point on the reduced basis and keeps the `wanted` lowest pairs.
pub fn sweep_point(
    rb: &ReducedBasis,
    spin_rad_s: f64,
    coriolis: bool,
    wanted: usize,
) -> Result<SweepPoint, EigenError> {
    sweep_point_with_spare(rb, spin_rad_s, coriolis, wanted, 0)
}

/// Solves one spin point on the reduced basis, keeps the `wanted` lowest pairs and the next
/// `spare` ones (no residuals: they are tracking candidates, not answers).
pub fn sweep_point_with_spare(
    rb: &ReducedBasis,
    spin_rad_s: f64,
    coriolis: bool,
    wanted: usize,
    spare: usize,
) -> Result<SweepPoint, EigenError> {
    crate::solver::cancel::checkpoint()?;
    let (mut modes, tol) = rb.solve_lowest(spin_rad_s, coriolis, wanted + spare)?;
    modes.truncate(wanted + spare);
    let (mut verdicts, mut partners) = flutter_partners(&modes, tol);
    let spare = modes.split_off(wanted.min(modes.len()));
    verdicts.truncate(modes.len());
    partners.truncate(modes.len());
    let residuals = rb.residuals(spin_rad_s, coriolis, &modes);
    Ok(SweepPoint {
        spin_rad_s,
        modes,
        verdicts,
        residuals,
        spare,
        partners,
    })
}

/// The verdict of every pair with the tolerance `tol` [rad/s] on `Re(lambda)`, the partners of
/// each flutter quadruple paired: a conservative gyroscopic system's eigenvalues are symmetric
/// about both axes, so a growing pair `s + i w` comes with the decaying `-s + i w`; both are
/// the same coalescence of two modes and both are [`Verdict::Flutter`] (the plain verdict calls
/// the decaying one stable). Returns the verdicts and each pair's partner (index).
pub fn flutter_partners(modes: &[QepMode], tol: f64) -> (Vec<Verdict>, Vec<Option<usize>>) {
    let mut verdicts: Vec<Verdict> = modes.iter().map(|m| verdict(m.lambda, tol)).collect();
    let mut partners: Vec<Option<usize>> = vec![None; modes.len()];
    for i in 0..modes.len() {
        if verdicts[i] != Verdict::Flutter || partners[i].is_some() {
            continue;
        }
        let li = modes[i].lambda;
        let mirror = faer::c64::new(-li.re, li.im);
        let candidate = (0..modes.len())
            .filter(|&j| partners[j].is_none() && modes[j].lambda.re < -tol)
            .map(|j| (j, (modes[j].lambda - mirror).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((j, d)) = candidate {
            if d <= FLUTTER_PARTNER_TOLERANCE * li.norm() {
                partners[i] = Some(j);
                partners[j] = Some(i);
                verdicts[j] = Verdict::Flutter;
            }
        }
    }
    (verdicts, partners)
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::c64;

    fn mode(re: f64, im: f64) -> QepMode {
        QepMode {
            lambda: c64::new(re, im),
            vector: vec![c64::new(1.0, 0.0)],
        }
    }

    #[test]
    fn both_partners_of_a_flutter_quadruple_are_flutter_and_paired() {
        let tol = 1e-9;
        let modes = vec![
            mode(0.0, 1.0),
            mode(-0.2, 3.0 + 1e-12),
            mode(0.2, 3.0),
            mode(-0.1, 5.0),
        ];
        let (v, p) = flutter_partners(&modes, tol);
        assert_eq!(
            v,
            vec![
                Verdict::Stable,
                Verdict::Flutter,
                Verdict::Flutter,
                Verdict::Stable
            ]
        );
        assert_eq!(p, vec![None, Some(2), Some(1), None]);
    }
}

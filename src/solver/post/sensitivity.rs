//! How much a mode's frequency hinges on the spin-dependent stiffness (docs/theory.md
//! section 7.8).
//!
//! `K(Omega) = K_e + Omega^2 K_2` with `K_2` the sum of three parts: the boom's prestress
//! geometric stiffness (the tension's Wagner stiffening of torsion among it), the boom's spin
//! softening and the tip body's centrifugal terms. Scale one part by `s`; for a stable pair
//! `lambda = i w` of `(lambda^2 M + lambda Omega G_1 + K) x = 0`, `x^H (.) x` gives
//! `-w^2 m + w Omega g + k = 0` (`m = x^H M x`, `g = i x^H G_1 x` real, `k = x^H K x`), and
//! since the gyroscopic problem's left eigenvector is the right one conjugated, the first
//! variation is exact to first order:
//!
//! `d ln w / d ln s = Omega^2 x^H K_part x / (w (2 w m - Omega g))`
//!
//! (without Coriolis `1/2 Omega^2 k_part / k`). When large parts of opposite sign nearly
//! cancel (a heavy tip box wide along the spin axis: its negative centrifugal torsional
//! stiffness against the tension's stiffening), a small relative error in one part moves the
//! frequency by many times as much: that is the figure reported per mode.

use crate::solver::linalg::sparse::{dense_transpose_times, symmetric_times};
use crate::solver::qep::dense::QepMode;
use crate::solver::qep::reduced::ReducedBasis;
use crate::solver::spinning::system::{SpinStiffnessPart, SpinningSystem};
use faer::{c64, Mat, Par};

/// The sensitivity of one mode's frequency to the spin-dependent stiffness.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpinSensitivity {
    /// `d ln f / d ln s` with `s` scaling all of `K_2`.
    pub total: f64,
    /// The part with the largest `|d ln f / d ln s_part|`.
    pub largest_part: SpinStiffnessPart,
    /// Its `d ln f / d ln s_part`: a 1 % error in that part moves the frequency by this many
    /// per cent.
    pub largest_part_sensitivity: f64,
    /// That part's stiffness over the mode's net stiffness, `Omega^2 x^H K_part x / x^H
    /// K(Omega) x`.
    pub largest_part_over_net: f64,
    /// `d ln f / d ln s_part` of every part, in [`SpinStiffnessPart::ALL`] order.
    pub parts: [f64; 3],
}

/// The parts of `K_2` projected on a reduced basis (`r x r`; the softening is the rest).
pub struct ReducedSpinParts {
    prestress: Mat<f64>,
    tip_body: Mat<f64>,
}

impl ReducedSpinParts {
    /// `V^T K_part V` of the system's parts (one sparse product with the basis).
    pub fn for_basis(sys: &SpinningSystem<'_>, rb: &ReducedBasis, par: Par) -> Self {
        let parts = &sys.k2_parts;
        let v = rb.v.as_ref();
        let prestress =
            dense_transpose_times(v, symmetric_times(&parts.prestress, v, par).as_ref(), par);
        let r = rb.len();
        let n = v.nrows();
        // Master block: the body's terms and the rigid link, on the system's last 6 DOFs.
        let masters = |b: &nalgebra::Matrix6<f64>| {
            Mat::from_fn(r, r, |i, j| {
                let mut s = 0.0;
                for a in 0..6 {
                    for c in 0..6 {
                        s += v[(n - 6 + a, i)] * b[(a, c)] * v[(n - 6 + c, j)];
                    }
                }
                s
            })
        };
        let (prestress, tip_body) = match (&sys.tip, &parts.tip_body) {
            (Some(_), Some(body)) => (&prestress + masters(&parts.rigid_link), masters(body)),
            _ => (prestress, Mat::zeros(r, r)),
        };
        ReducedSpinParts {
            prestress,
            tip_body,
        }
    }

    /// The sensitivity of a stable reduced pair at `spin_rad_s`; `None` for a divergent or
    /// fluttering pair (no frequency to move) or at rest. One mode at a time, by the forms
    /// directly: the reference the sweep's [`ReducedSpinParts::sensitivities`] is checked
    /// against.
    pub fn sensitivity(
        &self,
        rb: &ReducedBasis,
        spin_rad_s: f64,
        coriolis: bool,
        mode: &QepMode,
        stable: bool,
    ) -> Option<SpinSensitivity> {
        let w = mode.omega();
        if !stable || w <= 0.0 || spin_rad_s == 0.0 {
            return None;
        }
        let y = &mode.vector;
        let form = |a: &Mat<f64>| hermitian_form(a, y);
        let g = if coriolis {
            // i y^H G y for a real skew G: -2 re^T G im.
            -2.0 * bilinear_parts(&rb.g1, y)
        } else {
            0.0
        };
        let forms = Forms {
            m: form(&rb.m),
            g,
            ke: form(&rb.ke),
            k2: form(&rb.k2),
            prestress: form(&self.prestress),
            tip_body: form(&self.tip_body),
        };
        forms.sensitivity(w, spin_rad_s)
    }

    /// [`ReducedSpinParts::sensitivity`] of every mode of a point (`stable[k]` for
    /// `modes[k]`): each reduced matrix applied to all the modes' real and imaginary parts at
    /// once (one dense product per matrix instead of six `r x r` forms per mode, 2.4 % of the
    /// paper study's CPU, `perf`). The same values up to the order of the sums.
    pub fn sensitivities(
        &self,
        rb: &ReducedBasis,
        spin_rad_s: f64,
        coriolis: bool,
        modes: &[QepMode],
        stable: &[bool],
    ) -> Vec<Option<SpinSensitivity>> {
        let k = modes.len();
        let r = rb.m.nrows();
        if k == 0 || modes.iter().any(|m| m.vector.len() != r) {
            return modes.iter().map(|_| None).collect();
        }
        // Real parts in columns 0..k, imaginary parts in k..2k.
        let y = Mat::<f64>::from_fn(r, 2 * k, |i, c| {
            if c < k {
                modes[c].vector[i].re
            } else {
                modes[c - k].vector[i].im
            }
        });
        let apply = |a: &Mat<f64>| -> Mat<f64> {
            let mut ay = Mat::<f64>::zeros(r, 2 * k);
            faer::linalg::matmul::matmul(
                ay.as_mut(),
                faer::Accum::Replace,
                a.as_ref(),
                y.as_ref(),
                1.0,
                Par::Seq,
            );
            ay
        };
        let hermitian = |ay: &Mat<f64>| -> Vec<f64> {
            (0..k)
                .map(|c| {
                    (0..r)
                        .map(|i| y[(i, c)] * ay[(i, c)] + y[(i, k + c)] * ay[(i, k + c)])
                        .sum()
                })
                .collect()
        };
        let m = hermitian(&apply(&rb.m));
        let g: Vec<f64> = if coriolis {
            // i y^H G y for a real skew G: -2 re^T G im.
            let ag = apply(&rb.g1);
            (0..k)
                .map(|c| -2.0 * (0..r).map(|i| y[(i, c)] * ag[(i, k + c)]).sum::<f64>())
                .collect()
        } else {
            vec![0.0; k]
        };
        let ke = hermitian(&apply(&rb.ke));
        let k2 = hermitian(&apply(&rb.k2));
        let prestress = hermitian(&apply(&self.prestress));
        let tip_body = hermitian(&apply(&self.tip_body));
        modes
            .iter()
            .zip(stable)
            .enumerate()
            .map(|(c, (mode, &stable))| {
                let w = mode.omega();
                if !stable || w <= 0.0 || spin_rad_s == 0.0 {
                    return None;
                }
                Forms {
                    m: m[c],
                    g: g[c],
                    ke: ke[c],
                    k2: k2[c],
                    prestress: prestress[c],
                    tip_body: tip_body[c],
                }
                .sensitivity(w, spin_rad_s)
            })
            .collect()
    }
}

/// The reduced forms of one mode: `y^H A y` for `M`, `K_e`, `K_2` and the prestress and tip
/// body parts of `K_2`, and `i y^H G y`.
struct Forms {
    m: f64,
    g: f64,
    ke: f64,
    k2: f64,
    prestress: f64,
    tip_body: f64,
}

impl Forms {
    /// The sensitivity of the mode of frequency `w` [rad/s] at `spin_rad_s`; `None` where
    /// its denominator is not positive.
    fn sensitivity(&self, w: f64, spin_rad_s: f64) -> Option<SpinSensitivity> {
        let denom = w * (2.0 * w * self.m - spin_rad_s * self.g);
        let w2 = spin_rad_s * spin_rad_s;
        let k2 = self.k2;
        let net = self.ke + w2 * k2;
        if denom <= 0.0 || !denom.is_finite() {
            return None;
        }
        let (prestress, tip_body) = (self.prestress, self.tip_body);
        let stiffness = [prestress, k2 - prestress - tip_body, tip_body];
        let parts = stiffness.map(|k| w2 * k / denom);
        let (i, largest) = parts
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
            .map_or((0, 0.0), |(i, s)| (i, *s));
        Some(SpinSensitivity {
            total: w2 * k2 / denom,
            largest_part: SpinStiffnessPart::ALL[i],
            largest_part_sensitivity: largest,
            largest_part_over_net: w2 * stiffness[i] / net,
            parts,
        })
    }
}

/// `y^H A y` for a real symmetric `A`, i.e. `re^T A re + im^T A im` (which is what is formed,
/// whatever `A`'s symmetry), by columns: `x^T A x = sum_j x_j (A^T x)_j`, column `j` of `A`
/// contiguous. (By rows, strided, this was 2 % of the paper study's CPU, `perf`.)
fn hermitian_form(a: &Mat<f64>, y: &[c64]) -> f64 {
    let mut s = 0.0;
    for (j, yj) in y.iter().enumerate() {
        let (mut re, mut im) = (0.0, 0.0);
        for (aij, yi) in a.col(j).iter().zip(y) {
            re += aij * yi.re;
            im += aij * yi.im;
        }
        s += yj.re * re + yj.im * im;
    }
    s
}

/// `re^T A im` of a complex vector, by columns: `sum_j im_j (A^T re)_j`.
fn bilinear_parts(a: &Mat<f64>, y: &[c64]) -> f64 {
    let mut s = 0.0;
    for (j, yj) in y.iter().enumerate() {
        let acc: f64 = a.col(j).iter().zip(y).map(|(aij, yi)| aij * yi.re).sum();
        s += yj.im * acc;
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::discretization::element::Grading;
    use crate::solver::discretization::model::{BeamModel, ModelSpec};
    use crate::solver::linalg::pencil::EigenOptions;
    use crate::solver::spinning::rigid_body::TipBody;
    use crate::solver::spinning::system::{Hub, Prestress, SpinSetup};

    /// The batched sensitivities are the per-mode ones up to the order of the sums, with and
    /// without Coriolis, with a tip body (all three stiffness parts non-zero), and `None`
    /// where a mode is not stable or the boom is at rest.
    #[test]
    fn the_batched_sensitivities_are_the_per_mode_ones() {
        let model = BeamModel::build(&ModelSpec::paper_boom(4, 4, Grading::Root)).expect("model");
        let setup = SpinSetup {
            hub: Hub::default(),
            tip: Some(TipBody::cuboid(0.05, [0.02, 0.04, 0.01], [0.0; 3])),
            prestress: Prestress::Consistent,
        };
        let sys = SpinningSystem::assemble(&model, &setup, Par::Seq).expect("system");
        let opts = EigenOptions::default().with_modes(6);
        let rb = ReducedBasis::build(&sys, &[0.0, 12.0], 8, true, &opts).expect("basis");
        let parts = ReducedSpinParts::for_basis(&sys, &rb, Par::Seq);
        let mut compared = 0;
        for (spin, coriolis) in [(0.0, true), (6.0, true), (6.0, false), (12.0, true)] {
            let (modes, _) = rb.solve(spin, coriolis).expect("modes");
            let modes = &modes[..6.min(modes.len())];
            // Every other mode taken as not stable: those must come out `None`.
            let stable: Vec<bool> = (0..modes.len()).map(|k| k % 3 != 2).collect();
            let batch = parts.sensitivities(&rb, spin, coriolis, modes, &stable);
            assert_eq!(batch.len(), modes.len());
            for ((mode, &st), got) in modes.iter().zip(&stable).zip(&batch) {
                let want = parts.sensitivity(&rb, spin, coriolis, mode, st);
                match (want, got) {
                    (None, None) => assert!(!st || spin == 0.0),
                    (Some(a), Some(b)) => {
                        compared += 1;
                        assert_eq!(a.largest_part, b.largest_part);
                        let close = |x: f64, y: f64| (x - y).abs() <= 1e-10 * x.abs().max(1e-30);
                        assert!(close(a.total, b.total), "{} vs {}", a.total, b.total);
                        for (x, y) in a.parts.iter().zip(&b.parts) {
                            assert!(close(*x, *y), "{x} vs {y}");
                        }
                        assert!(close(a.largest_part_over_net, b.largest_part_over_net));
                    }
                    (a, b) => panic!("{spin} rad/s: {a:?} vs {b:?}"),
                }
            }
        }
        assert!(compared >= 8, "{compared}");
    }
}

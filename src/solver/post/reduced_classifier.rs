//! The classifier in the coordinates of a reduced basis `V` (docs/theory.md section 7): every
//! energy of [`super::classify::classify`] is a quadratic form of the section fields, hence
//! `y^H Q_k y` for a mode `V y`, with `Q_k = sum_stations w (.)` precomputed once per basis.
//! A complex mode's real and imaginary parts add up exactly as in `classify` (per-station
//! clamping of round-off aside).

use super::classify::{
    sample_stations, sign_changes, station_energies, BodyFields, ClassEnergies, ModeClass,
    RigidAmplitudes, RigidFields, Stations,
};
use crate::solver::cancel::checkpoint;
use crate::solver::linalg::pencil::EigenError;
use crate::solver::qep::dense::QepMode;
use crate::solver::qep::reduced::ReducedBasis;
use crate::solver::spinning::system::SpinningSystem;
use faer::linalg::matmul::matmul;
use faer::{c64, Accum, Mat, MatRef, Par};

/// Precomputed quadratic forms of the class energies in reduced coordinates.
pub struct ReducedClassifier {
    r: usize,
    /// Seven class forms, each `r x r` row-major.
    forms: Vec<Vec<f64>>,
    /// The total energy's form.
    total: Vec<f64>,
    /// Rigid amplitudes per station, `[station][field * r + j]`, for the node count.
    amps: Vec<Vec<f64>>,
}

impl ReducedClassifier {
    /// `basis_stations[j]`: the stations of basis vector `j` (all with the same weights).
    ///
    /// Every form is a sum over stations of the basis' pairwise energies, linear in three
    /// kinds of term ([`station_energies`]): the products of rigid amplitudes `a_f a_f^T`, and
    /// the in-plane and out-of-plane energies `U^T (Mass (x) I_3) U` restricted to the
    /// components. Each is summed over the stations as dense products (the mass, the
    /// amplitudes and the plane energies of all `r` vectors of a station at once, the
    /// amplitudes' products over all stations at the end) and combined once: the pairwise
    /// loop over stations and pairs (`r^2` calls of [`station_energies`] and of the plane
    /// energies per station) was 4 % of the paper study's CPU (`perf`). The same energies up
    /// to the order of the sums.
    pub fn new(rigid: &RigidFields, basis_stations: &[Stations]) -> Result<Self, EigenError> {
        let r = basis_stations.len();
        let n_st = basis_stations.first().map_or(0, |s| s.weights.len());
        let m = rigid.m;
        // The rigid fields by component: `fields[c][(tau, f)]`.
        let fields: Vec<Mat<f64>> = (0..3)
            .map(|c| Mat::<f64>::from_fn(m, 6, |tau, f| rigid.fields[f][tau * 3 + c]))
            .collect();
        let mut inplane = Mat::<f64>::zeros(r, r);
        let mut outplane = Mat::<f64>::zeros(r, r);
        let mut amps = vec![vec![0.0; 6 * r]; n_st];
        // A station's fields by component, `u[(tau, c r + j)]` (x, y, z blocks of the `r`
        // vectors), and their product with the section mass, in the same layout.
        let mut u = Mat::<f64>::zeros(m, 3 * r);
        let mut mu = Mat::<f64>::zeros(m, 3 * r);
        let mut station_amps = Mat::<f64>::zeros(6, r);
        for s in 0..n_st {
            checkpoint()?;
            let w = basis_stations[0].weights[s];
            for (j, b) in basis_stations.iter().enumerate() {
                let c = &b.coefficients[s];
                for tau in 0..m {
                    for comp in 0..3 {
                        u[(tau, comp * r + j)] = c[tau * 3 + comp];
                    }
                }
            }
            matmul(
                mu.as_mut(),
                Accum::Replace,
                rigid.section_mass.as_ref(),
                u.as_ref(),
                1.0,
                Par::Seq,
            );
            let (u, mu) = (u.as_ref(), mu.as_ref());
            let part = |c: usize| (u.subcols(c * r, r), mu.subcols(c * r, r));
            // In plane: x and z; out of plane: y.
            for c in 0..3 {
                let (uc, muc) = part(c);
                let energy = if c == 1 { &mut outplane } else { &mut inplane };
                matmul(
                    energy.as_mut(),
                    Accum::Add,
                    uc.transpose(),
                    muc,
                    w,
                    Par::Seq,
                );
            }
            for (c, field) in fields.iter().enumerate() {
                let accum = if c == 0 { Accum::Replace } else { Accum::Add };
                let (_, muc) = part(c);
                matmul(
                    station_amps.as_mut(),
                    accum,
                    field.transpose(),
                    muc,
                    1.0,
                    Par::Seq,
                );
            }
            for f in 0..6 {
                for j in 0..r {
                    amps[s][f * r + j] = station_amps[(f, j)];
                }
            }
        }
        let squares = amplitude_squares(&amps, &basis_stations[0].weights, r);
        let (forms, total) = class_forms(r, &squares, &inplane, &outplane);
        Ok(ReducedClassifier {
            r,
            forms,
            total,
            amps,
        })
    }

    /// Class of the mode `V y` (complex coefficients as `(re, im)` pairs), one form at a
    /// time: the reference [`ReducedClassifier::classify_modes`] is checked against, and the
    /// classifier of single vectors ([`ReducedClassifier::classify_vector`]).
    fn classify(&self, y: &[(f64, f64)]) -> ModeClass {
        let r = self.r;
        let form = |q: &[f64]| -> f64 {
            let mut s = 0.0;
            for i in 0..r {
                let (ar, ai) = y[i];
                let (mut br, mut bi) = (0.0, 0.0);
                for j in 0..r {
                    br += q[i * r + j] * y[j].0;
                    bi += q[i * r + j] * y[j].1;
                }
                s += ar * br + ai * bi;
            }
            s
        };
        let energy = ClassEnergies(std::array::from_fn(|k| form(&self.forms[k])));
        self.with_energies(y, &energy, form(&self.total))
    }

    /// The class of `V y` from its class energies and total.
    fn with_energies(&self, y: &[(f64, f64)], energy: &ClassEnergies, total: f64) -> ModeClass {
        let r = self.r;
        ModeClass::from_energies(energy, total, |field| {
            let f = field as usize;
            let signal: Vec<f64> = self
                .amps
                .iter()
                .map(|a| (0..r).map(|j| a[f * r + j] * y[j].0).sum())
                .collect();
            sign_changes(&signal)
        })
    }
}

/// `sum_s w_s a_f a_f^T` for each of the six rigid fields `f`, from the amplitudes' rows
/// over all stations (`amps[s][f r + j]`, the station weights `weights`).
fn amplitude_squares(amps: &[Vec<f64>], weights: &[f64], r: usize) -> Vec<Mat<f64>> {
    let n_st = amps.len();
    // sum_s w_s a_f a_f^T for each field, from the amplitudes' rows over all stations.
    (0..6)
        .map(|f| {
            let rows = Mat::<f64>::from_fn(n_st, r, |s, j| amps[s][f * r + j]);
            let weighted = Mat::<f64>::from_fn(n_st, r, |s, j| weights[s] * rows[(s, j)]);
            let mut q = Mat::<f64>::zeros(r, r);
            matmul(
                q.as_mut(),
                Accum::Replace,
                rows.transpose(),
                weighted.as_ref(),
                1.0,
                Par::Seq,
            );
            q
        })
        .collect()
}

/// The seven class forms and the total, entry by entry from the pairwise energies
/// ([`station_energies`] of the summed terms).
fn class_forms(
    r: usize,
    squares: &[Mat<f64>],
    inplane: &Mat<f64>,
    outplane: &Mat<f64>,
) -> (Vec<Vec<f64>>, Vec<f64>) {
    let mut forms = vec![vec![0.0; r * r]; 7];
    let mut total = vec![0.0; r * r];
    for i in 0..r {
        for j in 0..r {
            let sq: RigidAmplitudes = std::array::from_fn(|f| squares[f][(i, j)]);
            let (ClassEnergies(e), t) = station_energies(&sq, inplane[(i, j)], outplane[(i, j)]);
            let idx = i * r + j;
            for (form, e) in forms.iter_mut().zip(e) {
                form[idx] = e;
            }
            total[idx] = t;
        }
    }
    (forms, total)
}

impl ReducedClassifier {
    /// The classifier of the modes `V y` of a reduced basis of `sys`.
    pub fn for_basis(
        sys: &SpinningSystem<'_>,
        rb: &ReducedBasis,
        rigid: &RigidFields,
    ) -> Result<Self, EigenError> {
        Self::for_basis_stations(sys, rb, rigid, &basis_stations(sys, rb)?)
    }

    /// [`ReducedClassifier::for_basis`] on the basis' stations sampled already
    /// ([`basis_stations`], which [`super::whirl::ReducedWhirl`] reads too).
    pub fn for_basis_stations(
        sys: &SpinningSystem<'_>,
        rb: &ReducedBasis,
        rigid: &RigidFields,
        stations: &[Stations],
    ) -> Result<Self, EigenError> {
        let mut classifier = ReducedClassifier::new(rigid, stations)?;
        if let Some(body) = BodyFields::of(sys) {
            let masters: Vec<_> = (0..rb.len())
                .filter_map(|j| sys.tip_masters(&rb.basis_vector(j)))
                .collect();
            classifier.add_body(&body, &masters);
        }
        Ok(classifier)
    }

    /// Adds the tip body's class energies of the basis vectors' masters `masters[j]`.
    fn add_body(&mut self, body: &BodyFields, masters: &[nalgebra::Vector6<f64>]) {
        let r = self.r.min(masters.len());
        let amps: Vec<RigidAmplitudes> = masters.iter().map(|m| body.amplitudes(m)).collect();
        for i in 0..r {
            for j in 0..r {
                let sq: RigidAmplitudes = std::array::from_fn(|f| amps[i][f] * amps[j][f]);
                let ClassEnergies(e) = BodyFields::class_energies(&sq);
                let idx = i * self.r + j;
                for (form, e) in self.forms.iter_mut().zip(e) {
                    form[idx] += e;
                }
                self.total[idx] += body.energy(&masters[i], &masters[j]);
            }
        }
    }

    /// Class of the motion `V y` for complex coordinates `y` (turned in phase first, as
    /// [`ReducedClassifier::classify_modes`] does): a coupled satellite mode's part on one boom.
    pub fn classify_vector(&self, y: &[c64]) -> Option<ModeClass> {
        (y.len() == self.r).then(|| self.classify(&phase_normalized(y)))
    }

    /// Class of a reduced QEP mode (turned in phase first, so that the real part carries the
    /// mode's shape, which the node count reads); the sweep classifies a point's modes
    /// together ([`ReducedClassifier::classify_modes`]), this one checks it.
    #[cfg(test)]
    pub fn classify_mode(&self, mode: &QepMode) -> ModeClass {
        self.classify(&phase_normalized(&mode.vector))
    }

    /// [`ReducedClassifier::classify_mode`] of every mode of a point: each form applied to
    /// all the modes' coefficients at once (one dense product per form instead of a
    /// matrix-vector loop per mode and form, which was 8 % of the paper study's CPU). The
    /// same energies up to the order of the sums (round-off).
    pub fn classify_modes(&self, modes: &[QepMode]) -> Vec<ModeClass> {
        let (r, m) = (self.r, modes.len());
        let ys: Vec<Vec<(f64, f64)>> = modes
            .iter()
            .map(|mode| phase_normalized(&mode.vector))
            .collect();
        if m == 0 {
            return Vec::new();
        }
        // Real parts in columns 0..m, imaginary parts in m..2m.
        let y = Mat::<f64>::from_fn(
            r,
            2 * m,
            |i, c| {
                if c < m {
                    ys[c][i].0
                } else {
                    ys[c - m][i].1
                }
            },
        );
        let mut qy = Mat::<f64>::zeros(r, 2 * m);
        let mut forms = |q: &[f64]| -> Vec<f64> {
            matmul(
                qy.as_mut(),
                Accum::Replace,
                MatRef::from_row_major_slice(q, r, r),
                y.as_ref(),
                1.0,
                Par::Seq,
            );
            (0..m)
                .map(|k| {
                    (0..r)
                        .map(|i| y[(i, k)] * qy[(i, k)] + y[(i, m + k)] * qy[(i, m + k)])
                        .sum()
                })
                .collect()
        };
        let per_class: Vec<Vec<f64>> = self.forms.iter().map(|q| forms(q)).collect();
        let totals = forms(&self.total);
        ys.iter()
            .enumerate()
            .map(|(k, yk)| {
                let energy = ClassEnergies(std::array::from_fn(|c| per_class[c][k]));
                self.with_energies(yk, &energy, totals[k])
            })
            .collect()
    }
}

/// Every basis vector of `rb` sampled at the classifier's stations along the boom.
pub fn basis_stations(
    sys: &SpinningSystem<'_>,
    rb: &ReducedBasis,
) -> Result<Vec<Stations>, EigenError> {
    let model = sys.model;
    (0..rb.len())
        .map(|j| {
            checkpoint()?;
            let nodes = model.node_coefficients(&sys.expand(&rb.basis_vector(j)));
            Ok(sample_stations(model.mesh.kind, &model.mesh.ends, &nodes))
        })
        .collect()
}

/// The vectors `ys` (each of length `r`) as an `r x 2m` matrix: real parts in columns
/// `0..m`, imaginary parts in `m..2m`, for the batched forms of the whirl and the
/// participation (`y_r^T Q y_r + y_i^T Q y_i` per column pair).
pub(crate) fn real_imaginary_columns(r: usize, ys: &[&[c64]]) -> Mat<f64> {
    let m = ys.len();
    Mat::<f64>::from_fn(
        r,
        2 * m,
        |i, c| {
            if c < m {
                ys[c][i].re
            } else {
                ys[c - m][i].im
            }
        },
    )
}

/// `y` turned in phase so that its largest coefficient is real.
fn phase_normalized(y: &[c64]) -> Vec<(f64, f64)> {
    let big = y
        .iter()
        .copied()
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .unwrap_or(c64::new(1.0, 0.0));
    let rot = if big.norm() > 0.0 {
        big.conj() / big.norm()
    } else {
        c64::new(1.0, 0.0)
    };
    y.iter()
        .map(|v| {
            let w = *v * rot;
            (w.re, w.im)
        })
        .collect()
}

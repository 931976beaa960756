//! Routh's elimination of a gyroscopic system's cyclic coordinates (the spin angle, and at
//! rest the tilts) with their generalized momenta held at zero, and the restoring of them in
//! an eigenvector.

use super::SatelliteError;
use crate::solver::linalg::congruence::symmetric_part;
use faer::linalg::matmul::matmul;
use faer::linalg::solvers::Solve;
use faer::{c64, Accum, Mat, Par, Side};

/// A gyroscopic system with cyclic coordinates eliminated (Routh), and how to restore them.
pub struct Routh {
    /// Reduced stiffness `K_rr - G_rc M_cc^-1 G_cr`.
    pub k: Mat<f64>,
    /// Reduced gyroscopic (and damping) matrix `G_rr - M_rc M_cc^-1 G_cr - G_rc M_cc^-1 M_cr`.
    pub g: Mat<f64>,
    /// Reduced mass `M_rr - M_rc M_cc^-1 M_cr`.
    pub m: Mat<f64>,
    cyclic: Vec<usize>,
    kept: Vec<usize>,
    /// `M_cc^-1 M_cr`, `M_cc^-1 G_cr`.
    mcr: Mat<f64>,
    gcr: Mat<f64>,
}

impl Routh {
    /// Eliminates the coordinates `cyclic` (rows and columns of `K` zero there, `G_cc = 0`)
    /// with their generalized momenta held at zero. `M_cc` must be positive definite (it is the
    /// whole satellite's inertia about those axes); otherwise the elimination has no meaning
    /// and [`SatelliteError::CyclicInertia`] says so (before, the identity stood in for
    /// `M_cc^-1` without a word).
    pub fn new(
        k: &Mat<f64>,
        g: &Mat<f64>,
        m: &Mat<f64>,
        cyclic: &[usize],
    ) -> Result<Routh, SatelliteError> {
        let n = k.nrows();
        let kept: Vec<usize> = (0..n).filter(|i| !cyclic.contains(i)).collect();
        let sub = |a: &Mat<f64>, r: &[usize], c: &[usize]| {
            Mat::from_fn(r.len(), c.len(), |i, j| a[(r[i], c[j])])
        };
        let (krr, grr, mrr) = (
            sub(k, &kept, &kept),
            sub(g, &kept, &kept),
            sub(m, &kept, &kept),
        );
        if cyclic.is_empty() {
            return Ok(Routh {
                k: krr,
                g: grr,
                m: mrr,
                cyclic: vec![],
                kept,
                mcr: Mat::zeros(0, n),
                gcr: Mat::zeros(0, n),
            });
        }
        let mcc = sub(m, cyclic, cyclic);
        let llt = mcc
            .llt(Side::Lower)
            .map_err(|_| SatelliteError::CyclicInertia {
                coordinates: if cyclic.len() == 1 {
                    "spin axis"
                } else {
                    "three axes"
                },
                pivot: (0..cyclic.len())
                    .map(|i| mcc[(i, i)])
                    .fold(f64::INFINITY, f64::min),
            })?;
        let solve = |b: Mat<f64>| -> Mat<f64> { llt.solve(b.as_ref()) };
        let mcr = solve(sub(m, cyclic, &kept));
        let gcr = solve(sub(g, cyclic, &kept));
        let (mrc, grc) = (sub(m, &kept, cyclic), sub(g, &kept, cyclic));
        let prod = |a: &Mat<f64>, b: &Mat<f64>| {
            let mut out = Mat::<f64>::zeros(a.nrows(), b.ncols());
            matmul(
                out.as_mut(),
                Accum::Replace,
                a.as_ref(),
                b.as_ref(),
                1.0,
                Par::Seq,
            );
            out
        };
        let (a1, a2, a3) = (prod(&mrc, &mcr), prod(&mrc, &gcr), prod(&grc, &mcr));
        let a4 = prod(&grc, &gcr);
        let r = kept.len();
        Ok(Routh {
            k: symmetric_part(Mat::from_fn(r, r, |i, j| krr[(i, j)] - a4[(i, j)]).as_ref()),
            g: Mat::from_fn(r, r, |i, j| grr[(i, j)] - a2[(i, j)] - a3[(i, j)]),
            m: symmetric_part(Mat::from_fn(r, r, |i, j| mrr[(i, j)] - a1[(i, j)]).as_ref()),
            cyclic: cyclic.to_vec(),
            kept,
            mcr,
            gcr,
        })
    }

    /// The full vector of a reduced eigenvector: `q_c = -(M_cc^-1 M_cr + M_cc^-1 G_cr / lambda) q_r`
    /// (at `lambda = 0` the velocity relation alone).
    pub fn restore(&self, lambda: c64, y: &[c64]) -> Vec<c64> {
        let n = self.kept.len() + self.cyclic.len();
        let mut out = vec![c64::new(0.0, 0.0); n];
        for (i, &k) in self.kept.iter().enumerate() {
            out[k] = y[i];
        }
        let inv = if lambda.norm() > 0.0 {
            c64::new(1.0, 0.0) / lambda
        } else {
            c64::new(0.0, 0.0)
        };
        for (c, &ci) in self.cyclic.iter().enumerate() {
            let mut s = c64::new(0.0, 0.0);
            for (i, yi) in y.iter().enumerate() {
                s += *yi * (inv * self.gcr[(c, i)] + self.mcr[(c, i)]);
            }
            out[ci] = -s;
        }
        out
    }
}

//! The tip node condensed onto the rigid body's 6 master DOFs: `q_tip = T_r [a; v]`
//! (docs/theory.md section 5), so `A <- T^T A T` for `T = diag(I, T_r)`.

use super::rigid_body::rigid_section_map;
use crate::solver::discretization::model::BeamModel;
use crate::solver::linalg::sparse::Csc;
use faer::sparse::Triplet;
use faer::Mat;
use nalgebra::{Matrix6, Vector6};

/// Where the tip node's DOFs start and how they follow the master DOFs.
pub struct TipCondensation {
    /// First DOF of the tip node (the system's masters take its place).
    first: usize,
    /// `T_r`, `3M x 6`.
    t: Mat<f64>,
}

impl TipCondensation {
    /// The condensation of the model's last node (the tip).
    pub fn new(model: &BeamModel) -> TipCondensation {
        TipCondensation {
            first: model.dofs.free - 3 * model.basis.len,
            t: rigid_section_map(&model.basis),
        }
    }

    /// `T^T A T (+ body)`. With `dense_masters` every master-block entry is stored, so that
    /// the result can own the pattern other condensed matrices are combined onto.
    pub fn condense(&self, a: &Csc, body: Option<&Matrix6<f64>>, dense_masters: bool) -> Csc {
        let (first, t) = (self.first, &self.t);
        let n = first + 6;
        let (sym, vals) = a.parts();
        let mut triplets = Vec::with_capacity(vals.len());
        // Each original index maps to a list of (new index, weight).
        let expand = |i: usize| -> Vec<(usize, f64)> {
            if i < first {
                vec![(i, 1.0)]
            } else {
                (0..6)
                    .filter_map(|k| {
                        let w = t[(i - first, k)];
                        (w != 0.0).then_some((first + k, w))
                    })
                    .collect()
            }
        };
        for c in 0..sym.ncols() {
            let cols = expand(c);
            for p in sym.col_ptr()[c]..sym.col_ptr()[c + 1] {
                let r = sym.row_idx()[p];
                let v = vals[p];
                for (rr, wr) in expand(r) {
                    for &(cc, wc) in &cols {
                        triplets.push(Triplet::new(rr, cc, wr * v * wc));
                    }
                }
            }
        }
        if dense_masters || body.is_some() {
            for i in 0..6 {
                for j in 0..6 {
                    let v = body.map_or(0.0, |b| b[(i, j)]);
                    triplets.push(Triplet::new(first + i, first + j, v));
                }
            }
        }
        Csc::try_new_from_triplets(n, n, &triplets)
            .unwrap_or_else(|_| unreachable!("indices are in range by construction"))
    }

    /// A system vector on the model's free DOFs (the tip node's coefficients restored).
    pub fn expand(&self, v: &[f64]) -> Vec<f64> {
        let masters = self.masters(v);
        let mut out = v[..self.first].to_vec();
        out.extend(
            (0..self.t.nrows()).map(|r| (0..6).map(|k| self.t[(r, k)] * masters[k]).sum::<f64>()),
        );
        out
    }

    /// A load on the model's free DOFs as a system load, `T^T f` (the tip node's share onto
    /// the masters).
    pub fn restrict(&self, f: &[f64]) -> Vec<f64> {
        let mut out = f[..self.first].to_vec();
        out.extend((0..6).map(|k| {
            (0..self.t.nrows())
                .map(|r| self.t[(r, k)] * f[self.first + r])
                .sum::<f64>()
        }));
        out
    }

    /// The master DOFs `[a; v]` of a system vector.
    pub fn masters(&self, v: &[f64]) -> Vector6<f64> {
        Vector6::from_column_slice(&v[self.first..self.first + 6])
    }
}

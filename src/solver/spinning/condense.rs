//! The tip node condensed onto the rigid body's 6 master DOFs: `q_tip = T_r [a; v]`
//! (docs/theory.md section 5), so `A <- T^T A T` for `T = diag(I, T_r)`.

use super::rigid_body::rigid_section_map;
use crate::solver::discretization::model::BeamModel;
use crate::solver::linalg::sparse::{Accumulator, Csc};
use faer::sparse::SymbolicSparseColMat;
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
        // Directly in compressed columns: the columns before the tip keep their rows before
        // the tip as they are and gather the tip rows onto the six master rows; each master
        // column gathers the tip columns through `T_r`. Through triplets (one per product
        // term, then faer's sort) this was 8 % of the paper study's CPU (`perf`).
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::with_capacity(vals.len());
        let mut values = Vec::with_capacity(vals.len());
        col_ptr.push(0);
        for c in 0..first {
            let mut master = [0.0; 6];
            let mut touched = [false; 6];
            for p in sym.col_ptr()[c]..sym.col_ptr()[c + 1] {
                let (r, v) = (sym.row_idx()[p], vals[p]);
                if r < first {
                    row_idx.push(r);
                    values.push(v);
                    continue;
                }
                for k in 0..6 {
                    let w = t[(r - first, k)];
                    if w != 0.0 {
                        master[k] += w * v;
                        touched[k] = true;
                    }
                }
            }
            for k in 0..6 {
                if touched[k] {
                    row_idx.push(first + k);
                    values.push(master[k]);
                }
            }
            col_ptr.push(row_idx.len());
        }
        let mut acc = Accumulator::new(n);
        for kc in 0..6 {
            for c in first..sym.ncols() {
                let wc = t[(c - first, kc)];
                if wc == 0.0 {
                    continue;
                }
                for p in sym.col_ptr()[c]..sym.col_ptr()[c + 1] {
                    let (r, v) = (sym.row_idx()[p], vals[p]);
                    if r < first {
                        acc.add(r, v * wc);
                        continue;
                    }
                    for k in 0..6 {
                        let wr = t[(r - first, k)];
                        if wr != 0.0 {
                            acc.add(first + k, wr * v * wc);
                        }
                    }
                }
            }
            if dense_masters || body.is_some() {
                for k in 0..6 {
                    acc.add(first + k, body.map_or(0.0, |b| b[(k, kc)]));
                }
            }
            acc.drain_sorted(&mut row_idx, &mut values);
            col_ptr.push(row_idx.len());
        }
        let symbolic = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        Csc::new(symbolic, values)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::discretization::element::Grading;
    use crate::solver::discretization::model::ModelSpec;

    /// The direct compressed-column condensation is `T^T A T (+ body)` with
    /// `T = diag(I, T_r)`, computed densely; sorted rows, and with `dense_masters` the full
    /// master block stored.
    #[test]
    fn the_condensation_is_the_dense_congruence() {
        let model = BeamModel::build(&ModelSpec::paper_boom(2, 3, Grading::Uniform)).unwrap();
        let tip = TipCondensation::new(&model);
        let (n_free, first) = (model.dofs.free, tip.first);
        let mut t = Mat::<f64>::zeros(n_free, first + 6);
        for i in 0..first {
            t[(i, i)] = 1.0;
        }
        for r in 0..n_free - first {
            for k in 0..6 {
                t[(first + r, first + k)] = tip.t[(r, k)];
            }
        }
        let body = Matrix6::<f64>::from_fn(|i, j| 1.0 + (i * 6 + j) as f64);
        for (a, body, dense) in [
            (&model.stiffness, None, true),
            (&model.mass, Some(&body), false),
        ] {
            let c = tip.condense(a, body, dense);
            let mut expected = t.transpose() * a.to_dense() * &t;
            if let Some(b) = body {
                for i in 0..6 {
                    for j in 0..6 {
                        expected[(first + i, first + j)] += b[(i, j)];
                    }
                }
            }
            let got = c.to_dense();
            let scale = expected.norm_max();
            for i in 0..first + 6 {
                for j in 0..first + 6 {
                    let d = (got[(i, j)] - expected[(i, j)]).abs();
                    assert!(
                        d <= 1e-13 * scale,
                        "({i}, {j}): {} vs {}",
                        got[(i, j)],
                        expected[(i, j)]
                    );
                }
            }
            for col in 0..first + 6 {
                let rows: Vec<usize> = c.symbolic().row_idx_of_col(col).collect();
                assert!(
                    rows.windows(2).all(|w| w[0] < w[1]),
                    "column {col} unsorted"
                );
            }
            if dense {
                for col in first..first + 6 {
                    let masters = c.symbolic().row_idx_of_col(col).filter(|&r| r >= first);
                    assert_eq!(masters.count(), 6);
                }
            }
        }
    }
}

//! Any system's complex modes followed along a sweep (the coupled satellite's: hub and booms,
//! dense vectors and mass matrix): the modes of neighbouring spin rates matched by
//! their mass-weighted MAC (Hungarian assignment, no join below `campbell::tracking::MAC_FLOOR`),
//! as the clamped sweep's branches are (docs/validation.md, "Branch tracking"), so that a branch
//! is one physical mode through veerings and crossings rather than "the k-th frequency".

use super::tracking::{hungarian, MAC_FLOOR};
use crate::solver::linalg::congruence::complex_form;
use faer::{c64, Mat};

/// The mass-weighted MAC `|a^H M b|^2 / ((a^H M a)(b^H M b))` of two vectors of one system.
pub fn mac(m: &Mat<f64>, a: &[c64], b: &[c64]) -> f64 {
    let n = m.nrows();
    if a.len() != n || b.len() != n {
        return 0.0;
    }
    let mut cross = c64::new(0.0, 0.0);
    for i in 0..n {
        let mut mb = c64::new(0.0, 0.0);
        for (j, bj) in b.iter().enumerate() {
            mb += *bj * m[(i, j)];
        }
        cross += a[i].conj() * mb;
    }
    let (na, nb) = (
        complex_form(a, m.as_ref()).re,
        complex_form(b, m.as_ref()).re,
    );
    if na <= 0.0 || nb <= 0.0 {
        return 0.0;
    }
    cross.norm_sqr() / (na * nb)
}

/// For each mode of the current point, the mode of the previous point it continues (MAC at
/// least `MAC_FLOOR` in the best one-to-one assignment) and that MAC; `None`: a branch starts.
pub fn continuations(
    m: &Mat<f64>,
    previous: &[Vec<c64>],
    current: &[Vec<c64>],
) -> Vec<Option<(usize, f64)>> {
    let size = previous.len().max(current.len());
    if previous.is_empty() || current.is_empty() {
        return vec![None; current.len()];
    }
    let mut table = vec![vec![0.0f64; current.len()]; previous.len()];
    for (i, a) in previous.iter().enumerate() {
        for (j, b) in current.iter().enumerate() {
            table[i][j] = mac(m, a, b);
        }
    }
    let cost: Vec<Vec<f64>> = (0..size)
        .map(|i| {
            (0..size)
                .map(|j| {
                    if i < previous.len() && j < current.len() {
                        1.0 - table[i][j]
                    } else {
                        1.0
                    }
                })
                .collect()
        })
        .collect();
    let assignment = hungarian(&cost);
    let mut out = vec![None; current.len()];
    for (i, &j) in assignment.iter().enumerate() {
        if i < previous.len() && j < current.len() && table[i][j] >= MAC_FLOOR {
            out[j] = Some((i, table[i][j]));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Swapped modes are matched across, a new shape starts a branch, and the MAC is 1 for a
    /// vector and its complex multiple.
    #[test]
    fn modes_are_matched_by_shape_not_by_order() {
        let m = Mat::<f64>::from_fn(3, 3, |i, j| if i == j { 1.0 + i as f64 } else { 0.0 });
        let e = |k: usize, s: c64| -> Vec<c64> {
            (0..3)
                .map(|i| if i == k { s } else { c64::new(0.0, 0.0) })
                .collect()
        };
        let one = c64::new(1.0, 0.0);
        let prev = vec![e(0, one), e(1, one)];
        let cur = vec![
            e(1, c64::new(0.0, 2.0)),
            e(2, one),
            e(0, c64::new(-3.0, 1.0)),
        ];
        let c = continuations(&m, &prev, &cur);
        assert_eq!(c[0].map(|x| x.0), Some(1));
        assert_eq!(c[1], None);
        assert_eq!(c[2].map(|x| x.0), Some(0));
        assert!((c[0].map_or(0.0, |x| x.1) - 1.0).abs() < 1e-14);
    }
}

//! Dense congruences `L^-1 A L^-T` with a lower-triangular factor, and the symmetric and
//! skew parts that make round-off respect a matrix's structure.

use faer::linalg::triangular_solve::solve_lower_triangular_in_place;
use faer::{Mat, MatRef, Par};

/// `L^-1 A L^-T` for a dense lower-triangular `L` (two triangular solves; no inverse formed).
pub fn congruence(l: MatRef<'_, f64>, a: MatRef<'_, f64>, par: Par) -> Mat<f64> {
    let mut c = a.to_owned();
    solve_lower_triangular_in_place(l, c.as_mut(), par);
    let mut ct = c.transpose().to_owned();
    solve_lower_triangular_in_place(l, ct.as_mut(), par);
    ct.transpose().to_owned()
}

/// `(A + A^T) / 2`.
pub fn symmetric_part(a: MatRef<'_, f64>) -> Mat<f64> {
    Mat::from_fn(a.nrows(), a.ncols(), |i, j| 0.5 * (a[(i, j)] + a[(j, i)]))
}

/// `(A - A^T) / 2`.
pub fn skew_part(a: MatRef<'_, f64>) -> Mat<f64> {
    Mat::from_fn(a.nrows(), a.ncols(), |i, j| 0.5 * (a[(i, j)] - a[(j, i)]))
}

/// `L^-T x` for a dense lower-triangular `L` and a complex vector (its real and imaginary
/// parts solved as two columns).
pub fn lower_transpose_solve_complex(l: MatRef<'_, f64>, x: &mut [faer::c64]) {
    let n = x.len();
    let mut parts = Mat::from_fn(n, 2, |i, j| if j == 0 { x[i].re } else { x[i].im });
    faer::linalg::triangular_solve::solve_upper_triangular_in_place(
        l.transpose(),
        parts.as_mut(),
        Par::Seq,
    );
    for (i, v) in x.iter_mut().enumerate() {
        *v = faer::c64::new(parts[(i, 0)], parts[(i, 1)]);
    }
}

/// `y^H A y` for a complex vector and a real square matrix of its length (a Hermitian form
/// when `A` is symmetric: its real part is the energy of `A` in the motion `y`).
pub fn complex_form(y: &[faer::c64], a: MatRef<'_, f64>) -> faer::c64 {
    // By columns of `a` (contiguous): `sum_j y_j (sum_i conj(y_i) a_ij)`.
    let mut s = faer::c64::new(0.0, 0.0);
    for (j, yj) in y.iter().enumerate() {
        let col = a.col(j);
        let (mut re, mut im) = (0.0, 0.0);
        for (i, yi) in y.iter().enumerate() {
            re += yi.re * col[i];
            im -= yi.im * col[i];
        }
        s += faer::c64::new(re, im) * *yj;
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Side;

    #[test]
    fn congruence_by_the_cholesky_factor_of_a_gives_the_identity() {
        let a = Mat::from_fn(3, 3, |i, j| if i == j { 4.0 } else { 1.0 });
        let l = a.llt(Side::Lower).expect("SPD").L().to_owned();
        let c = congruence(l.as_ref(), a.as_ref(), Par::Seq);
        for i in 0..3 {
            for j in 0..3 {
                let e = if i == j { 1.0 } else { 0.0 };
                assert!((c[(i, j)] - e).abs() < 1e-14);
            }
        }
        let mut x = vec![faer::c64::new(1.0, 2.0); 3];
        lower_transpose_solve_complex(l.as_ref(), &mut x);
        // L^T x' = x: check by multiplying back.
        for i in 0..3 {
            let re: f64 = (i..3).map(|k| l[(k, i)] * x[k].re).sum();
            let im: f64 = (i..3).map(|k| l[(k, i)] * x[k].im).sum();
            assert!((re - 1.0).abs() < 1e-14 && (im - 2.0).abs() < 1e-14);
        }
        let s = skew_part(a.as_ref());
        assert!(s.norm_max() == 0.0);
    }
}

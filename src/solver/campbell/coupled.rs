//! Any system's complex modes followed along a sweep (the coupled satellite's: hub and booms,
//! dense vectors and mass matrix): the modes of neighbouring spin rates matched by
//! their mass-weighted MAC (Hungarian assignment, no join below `campbell::tracking::MAC_FLOOR`),
//! as the clamped sweep's branches are (docs/validation.md, "Branch tracking"), so that a branch
//! is one physical mode through veerings and crossings rather than "the k-th frequency".

use super::tracking::{hungarian, MAC_FLOOR};
use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

/// `M v` for a complex `v` (by columns of `M`, contiguous).
fn times(m: &Mat<f64>, v: &[c64]) -> Vec<c64> {
    let n = m.nrows();
    let mut out = vec![c64::new(0.0, 0.0); n];
    for (j, vj) in v.iter().enumerate() {
        let col = m.col(j);
        for (i, o) in out.iter_mut().enumerate() {
            *o += *vj * col[i];
        }
    }
    out
}

/// `a^H b`.
fn dot(a: &[c64], b: &[c64]) -> c64 {
    a.iter()
        .zip(b)
        .fold(c64::new(0.0, 0.0), |s, (x, y)| s + x.conj() * *y)
}

/// The mass-weighted MAC `|a^H M b|^2 / ((a^H M a)(b^H M b))` of two vectors of one system.
pub fn mac(m: &Mat<f64>, a: &[c64], b: &[c64]) -> f64 {
    let n = m.nrows();
    if a.len() != n || b.len() != n {
        return 0.0;
    }
    let (ma, mb) = (times(m, a), times(m, b));
    mac_of(a, &ma, b, &mb)
}

/// [`mac`] from the products `M a`, `M b`.
fn mac_of(a: &[c64], ma: &[c64], b: &[c64], mb: &[c64]) -> f64 {
    let (na, nb) = (dot(a, ma).re, dot(b, mb).re);
    if na <= 0.0 || nb <= 0.0 {
        return 0.0;
    }
    dot(a, mb).norm_sqr() / (na * nb)
}

/// Two modes of one point whose frequencies agree to this fraction are one degenerate pair
/// (equal booms: the two modes of a symmetry family `1 <= k < N/2` at rest agree to 1e-15):
/// any combination of them is a mode, so a mode of the neighbouring point continues the pair
/// by its projection on their span, not on one arbitrary basis vector of it.
pub const DEGENERATE_FRACTION: f64 = 1e-8;

/// The share of `b`'s mass-weighted norm in the span of `group` (the MAC with a subspace:
/// `c^H G^-1 c / (b^H M b)`, `G` the group's Gram matrix, `c_i = a_i^H M b`); 0 for a
/// singular group.
#[cfg(test)]
pub fn subspace_mac(m: &Mat<f64>, group: &[&[c64]], b: &[c64]) -> f64 {
    let n = m.nrows();
    if b.len() != n || group.iter().any(|a| a.len() != n) || group.is_empty() {
        return 0.0;
    }
    let products: Vec<Vec<c64>> = group.iter().map(|a| times(m, a)).collect();
    let with: Vec<(&[c64], &[c64])> = group
        .iter()
        .zip(&products)
        .map(|(a, ma)| (*a, ma.as_slice()))
        .collect();
    subspace_mac_of(&with, b, &times(m, b))
}

/// The MAC with a subspace from the products (`subspace_mac`): `group` as `(a_i, M a_i)`,
/// `mb = M b`.
fn subspace_mac_of(group: &[(&[c64], &[c64])], b: &[c64], mb: &[c64]) -> f64 {
    let k = group.len();
    let nb = dot(b, mb).re;
    if nb <= 0.0 || k == 0 {
        return 0.0;
    }
    let c: Vec<c64> = group.iter().map(|(a, _)| dot(a, mb)).collect();
    let gram = faer::Mat::<c64>::from_fn(k, k, |i, j| dot(group[i].0, group[j].1));
    let Ok(chol) = gram.as_ref().llt(faer::Side::Lower) else {
        return 0.0;
    };
    let rhs = faer::Mat::<c64>::from_fn(k, 1, |i, _| c[i]);
    let x = chol.solve(rhs.as_ref());
    let e: c64 = (0..k).fold(c64::new(0.0, 0.0), |s, i| s + c[i].conj() * x[(i, 0)]);
    (e.re / nb).clamp(0.0, 1.0)
}

/// The degenerate groups of a point's modes by frequency (indices, each group of two or more).
fn degenerate_groups(frequencies: &[f64]) -> Vec<Vec<usize>> {
    let mut order: Vec<usize> = (0..frequencies.len()).collect();
    order.sort_by(|&a, &b| frequencies[a].total_cmp(&frequencies[b]));
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for w in order.windows(2) {
        let (a, b) = (frequencies[w[0]], frequencies[w[1]]);
        if (b - a).abs() <= DEGENERATE_FRACTION * a.abs().max(b.abs()) {
            match groups.last_mut() {
                Some(g) if g.last() == Some(&w[0]) => g.push(w[1]),
                _ => groups.push(vec![w[0], w[1]]),
            }
        }
    }
    groups
}

/// For each mode of the current point, the mode of the previous point it continues (MAC at
/// least `MAC_FLOOR` in the best one-to-one assignment) and that MAC; `None`: a branch starts.
/// The frequencies [any unit] tell degenerate pairs: a mode matched against a degenerate
/// group of the other point scores its MAC with the group's span (`subspace_mac_of`).
pub fn continuations(
    m: &Mat<f64>,
    previous: &[Vec<c64>],
    previous_hz: &[f64],
    current: &[Vec<c64>],
    current_hz: &[f64],
) -> Vec<Option<(usize, f64)>> {
    let size = previous.len().max(current.len());
    if previous.is_empty() || current.is_empty() {
        return vec![None; current.len()];
    }
    let n = m.nrows();
    if previous.iter().chain(current).any(|v| v.len() != n) {
        return vec![None; current.len()];
    }
    // `M v` once per vector: every MAC below is then a few dot products (the products per
    // pair were most of a sixteen-boom sweep's tracking, docs/satellite.md section 12).
    let mp: Vec<Vec<c64>> = previous.iter().map(|v| times(m, v)).collect();
    let mc: Vec<Vec<c64>> = current.iter().map(|v| times(m, v)).collect();
    let mut table = vec![vec![0.0f64; current.len()]; previous.len()];
    for (i, a) in previous.iter().enumerate() {
        for (j, b) in current.iter().enumerate() {
            table[i][j] = mac_of(a, &mp[i], b, &mc[j]);
        }
    }
    if previous_hz.len() == previous.len() {
        for g in degenerate_groups(previous_hz) {
            let span: Vec<(&[c64], &[c64])> = g
                .iter()
                .map(|&i| (previous[i].as_slice(), mp[i].as_slice()))
                .collect();
            for (j, b) in current.iter().enumerate() {
                let s = subspace_mac_of(&span, b, &mc[j]);
                for &i in &g {
                    table[i][j] = table[i][j].max(s);
                }
            }
        }
    }
    if current_hz.len() == current.len() {
        for g in degenerate_groups(current_hz) {
            let span: Vec<(&[c64], &[c64])> = g
                .iter()
                .map(|&j| (current[j].as_slice(), mc[j].as_slice()))
                .collect();
            for (i, a) in previous.iter().enumerate() {
                let s = subspace_mac_of(&span, a, &mp[i]);
                for &j in &g {
                    table[i][j] = table[i][j].max(s);
                }
            }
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

/// Crossings of a sampled branch `f(Omega_p)` [Hz] with the engine-order line
/// `f = EO Omega / 2 pi`, from above to on or below it, located linearly between neighbouring
/// points where both values are present: `(p, spin_rad_s, frequency_hz)`, `p` the point before
/// the crossing. The coupled satellite's crossings (its branches are sampled, not refined).
pub fn linear_crossings(
    spins_rad_s: &[f64],
    frequencies_hz: &[Option<f64>],
    engine_order: u32,
) -> Vec<(usize, f64, f64)> {
    let line = |s: f64| engine_order as f64 * s / (2.0 * std::f64::consts::PI);
    let mut out = Vec::new();
    for p in 1..spins_rad_s.len().min(frequencies_hz.len()) {
        let (Some(fa), Some(fb)) = (frequencies_hz[p - 1], frequencies_hz[p]) else {
            continue;
        };
        let (sa, sb) = (spins_rad_s[p - 1], spins_rad_s[p]);
        let (da, db) = (fa - line(sa), fb - line(sb));
        if da > 0.0 && db <= 0.0 {
            let spin = sa + da / (da - db) * (sb - sa);
            out.push((p - 1, spin, line(spin)));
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
        let c = continuations(&m, &prev, &[1.0, 2.0], &cur, &[2.0, 3.0, 1.0]);
        assert_eq!(c[0].map(|x| x.0), Some(1));
        assert_eq!(c[1], None);
        assert_eq!(c[2].map(|x| x.0), Some(0));
        assert!((c[0].map_or(0.0, |x| x.1) - 1.0).abs() < 1e-14);
    }

    /// A degenerate pair at one point and its split at the next: each split mode is mostly a
    /// combination of the pair (MAC 0.5 / 1.01 with either basis vector, below the floor),
    /// and it continues the pair by its projection on the pair's span (1 / 1.01).
    #[test]
    fn a_split_degenerate_pair_continues_its_span() {
        let m = Mat::<f64>::from_fn(3, 3, |i, j| if i == j { 1.0 } else { 0.0 });
        let v = |x: [f64; 3]| -> Vec<c64> { x.iter().map(|&r| c64::new(r, 0.0)).collect() };
        let prev = vec![v([1.0, 0.0, 0.0]), v([0.0, 1.0, 0.0]), v([0.0, 0.0, 1.0])];
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let cur = vec![v([h, h, 0.1]), v([h, -h, 0.1]), v([0.0, 0.0, 1.0])];
        assert!((mac(&m, &prev[0], &cur[0]) - 0.5 / 1.01).abs() < 1e-12);
        // Without the frequencies: the pair's modes find no continuation.
        let plain = continuations(&m, &prev, &[], &cur, &[]);
        assert_eq!((plain[0], plain[1]), (None, None));
        let c = continuations(&m, &prev, &[1.0, 1.0, 2.0], &cur, &[0.9, 1.1, 2.0]);
        let from: Vec<Option<usize>> = c.iter().map(|x| x.map(|y| y.0)).collect();
        assert!(
            from[0].is_some() && from[1].is_some() && from[0] != from[1],
            "{from:?}"
        );
        assert_eq!(from[2], Some(2));
        assert!((subspace_mac(&m, &[&prev[0], &prev[1]], &cur[1]) - 1.0 / 1.01).abs() < 1e-12);
    }
}

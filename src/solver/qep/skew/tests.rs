use super::*;
use faer::Side;

fn random_skew(big_n: usize, seed: u64) -> Mat<f64> {
    let mut s = seed;
    let mut next = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    };
    let mut h = Mat::<f64>::zeros(big_n, big_n);
    for c in 0..big_n {
        for r in c + 1..big_n {
            let v = next() * 10f64.powf(3.0 * next());
            h[(r, c)] = v;
            h[(c, r)] = -v;
        }
    }
    h
}

/// Against the complex Hermitian eigen-decomposition of `i H`: the same frequencies, and
/// every vector an eigenvector of unit norm (residual at round-off of `|H|`), on random
/// skew matrices, on one with exactly double eigenvalues (two uncoupled equal blocks) and
/// on the state-space form `[[0, S], [-S, 0]]` of an undamped system (`G = 0`).
/// The block application of the reflections is the one-vector-at-a-time one bit for bit,
/// for several vectors at once and for a single one.
#[test]
fn the_block_reflections_are_the_vector_ones_bit_for_bit() {
    for (big_n, count) in [(2, 1), (9, 1), (40, 7), (98, 14)] {
        let (_, reflectors) = tridiagonalize(&random_skew(big_n, 11 + big_n as u64));
        let xs: Vec<Vec<c64>> = (0..count)
            .map(|c| {
                (0..big_n)
                    .map(|i| c64::new(((i * 7 + c) % 5) as f64 - 2.0, ((i + 3 * c) % 7) as f64))
                    .collect()
            })
            .collect();
        let mut one_by_one = xs.clone();
        one_by_one.iter_mut().for_each(|x| reflectors.apply(x));
        let mut block = xs;
        reflectors.apply_all(&mut block);
        assert_eq!(block, one_by_one, "order {big_n}, {count} vectors");
    }
}

#[test]
fn the_real_reduction_matches_the_hermitian_solve() {
    let mut cases = vec![random_skew(12, 1), random_skew(40, 7), random_skew(2, 3)];
    let block = random_skew(6, 11);
    cases.push(Mat::<f64>::from_fn(12, 12, |r, c| {
        if (r < 6) == (c < 6) {
            block[(r % 6, c % 6)]
        } else {
            0.0
        }
    }));
    // Two nearly equal uncoupled blocks: clusters of eigenvalues 1e-10 apart, whose
    // inverse-iteration vectors are orthogonalized against each other.
    let big = random_skew(30, 5);
    cases.push(Mat::<f64>::from_fn(60, 60, |r, c| {
        if (r < 30) == (c < 30) {
            big[(r % 30, c % 30)] * if r < 30 { 1.0 } else { 1.0 + 1e-10 }
        } else {
            0.0
        }
    }));
    let s = [3.0, 1.0, 1.0, 7.5];
    cases.push(Mat::<f64>::from_fn(8, 8, |r, c| match (r < 4, c < 4) {
        (true, false) if c - 4 == r => s[r],
        (false, true) if r - 4 == c => -s[c],
        _ => 0.0,
    }));
    for h in cases {
        let big_n = h.nrows();
        let n = big_n / 2;
        let ih = Mat::<c64>::from_fn(big_n, big_n, |r, c| c64::new(0.0, h[(r, c)]));
        let mut reference: Vec<f64> = ih
            .self_adjoint_eigenvalues(Side::Lower)
            .unwrap()
            .into_iter()
            .filter(|v| *v > 0.0)
            .collect();
        reference.sort_by(|a, b| b.total_cmp(a));
        let scale = h.norm_max() * big_n as f64;
        let (smallest, pairs) = largest_skew_pairs(&h, n).unwrap();
        assert_eq!(pairs.len(), n);
        if let Some(last) = reference.last().filter(|_| reference.len() == n) {
            assert!(
                (smallest - last).abs() <= 1e-13 * scale,
                "{smallest} vs {last}"
            );
        }
        for (k, (sigma, z)) in pairs.iter().enumerate() {
            if k < reference.len() {
                assert!(
                    (sigma - reference[k]).abs() <= 1e-13 * scale,
                    "{k}: {sigma} vs {}",
                    reference[k]
                );
            }
            let norm: f64 = z.iter().map(|v| v.norm_sqr()).sum::<f64>().sqrt();
            assert!((norm - 1.0).abs() < 1e-12);
            for r in 0..big_n {
                let hz: c64 = (0..big_n).map(|c| z[c] * h[(r, c)]).sum();
                let res = (hz - c64::new(0.0, *sigma) * z[r]).norm();
                assert!(res <= 1e-13 * scale, "residual {res} at row {r}");
            }
        }
        // Equal frequencies get independent vectors.
        for i in 0..n {
            for j in 0..i {
                let dot: c64 = pairs[i]
                    .1
                    .iter()
                    .zip(&pairs[j].1)
                    .map(|(a, b)| a.conj() * *b)
                    .sum();
                if (pairs[i].0 - pairs[j].0).abs() <= 1e-6 * scale {
                    assert!(dot.norm() < 1e-8, "pairs {i}, {j} not independent");
                }
            }
        }
    }
}

/// The smallest value to high relative accuracy where `B^T B` alone loses it below
/// `eps sigma_max^2`: `H` already skew tridiagonal with `B = [[1, 0], [1, 1e-9]]`, whose
/// singular values are `sqrt 2` and `1e-9 / sqrt 2` (to 1e-18 relative).
#[test]
fn the_smallest_value_keeps_its_relative_accuracy() {
    let t = [1.0, 1.0, 1e-9];
    let h = Mat::<f64>::from_fn(4, 4, |r, c| {
        if r == c + 1 {
            t[c]
        } else if c == r + 1 {
            -t[r]
        } else {
            0.0
        }
    });
    let (smallest, pairs) = largest_skew_pairs(&h, 1).unwrap();
    let expected = 1e-9 * std::f64::consts::FRAC_1_SQRT_2;
    assert!((smallest / expected - 1.0).abs() < 1e-13, "{smallest}");
    assert!((pairs[0].0 - std::f64::consts::SQRT_2).abs() < 1e-15);
}

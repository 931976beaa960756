use super::*;

/// A damped gyroscopic system of 12 coordinates: the root nearest a shift found by inverse
/// iteration is the general eigen-solve's nearest root to 1e-10 (relative), started from
/// a rough vector.
#[test]
fn inverse_iteration_finds_the_general_solves_nearest_root() {
    let n = 12;
    let mut seed = 7u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    };
    let b = Mat::<f64>::from_fn(n, n, |_, _| rnd());
    let m = Mat::<f64>::from_fn(n, n, |i, j| {
        (0..n).map(|k| b[(i, k)] * b[(j, k)]).sum::<f64>() * 0.1 + if i == j { 1.0 } else { 0.0 }
    });
    let k = Mat::<f64>::from_fn(
        n,
        n,
        |i, j| if i == j { (i + 1) as f64 * 10.0 } else { 0.0 },
    );
    let g = Mat::<f64>::from_fn(n, n, |i, j| b[(i, j)] - b[(j, i)]);
    let c = Mat::<f64>::from_fn(n, n, |i, j| g[(i, j)] + if i == j { 0.02 } else { 0.0 });
    let roots = general_roots(&k, &c, &m).expect("roots");
    let target = roots
        .iter()
        .copied()
        .filter(|r| r.im > 0.0)
        .nth(3)
        .expect("a root");
    let sigma = c64::new(0.0, target.im * 1.01);
    let nearest = roots
        .iter()
        .copied()
        .min_by(|a, b| (*a - sigma).norm().total_cmp(&(*b - sigma).norm()))
        .expect("nearest");
    let x0: Vec<c64> = (0..n)
        .map(|i| c64::new(1.0 + i as f64 * 0.1, 0.0))
        .collect();
    let (found, residual, _) = root_nearest(&k, &c, &m, sigma, &x0).expect("converged");
    assert!(residual <= INVERSE_TOLERANCE);
    assert!(
        (found - nearest).norm() <= 1e-10 * nearest.norm(),
        "{found:?} vs {nearest:?}"
    );
}

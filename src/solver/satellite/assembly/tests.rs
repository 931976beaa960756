use super::*;

/// Routh's elimination refuses an inertia block that is not positive definite (it used
/// the identity for `M_cc^-1` without a word) and names the cause.
#[test]
fn routh_refuses_a_cyclic_block_without_inertia() {
    let n = 3;
    let k = Mat::<f64>::from_fn(n, n, |i, j| if i == j && i > 0 { 2.0 } else { 0.0 });
    let g = Mat::<f64>::zeros(n, n);
    let mut m = Mat::<f64>::identity(n, n);
    assert!(Routh::new(&k, &g, &m, &[0]).is_ok());
    m[(0, 0)] = 0.0;
    match Routh::new(&k, &g, &m, &[0]) {
        Err(e @ SatelliteError::CyclicInertia { .. }) => {
            assert!(e.to_string().contains("spin axis"), "{e}")
        }
        Err(e) => panic!("wrong error {e}"),
        Ok(_) => panic!("accepted a zero inertia"),
    }
}

use super::*;
use faer::sparse::Triplet;

/// A fixed-free string of `n` elements: `K` tridiagonal, `M` lumped with a varying
/// density (so that no two modes are equal and the lowest are well separated).
fn string(n: usize) -> (Csc, Csc) {
    let mut k = Vec::new();
    let mut m = Vec::new();
    for i in 0..n {
        let last = i + 1 == n;
        k.push(Triplet::new(i, i, if last { 1.0 } else { 2.0 }));
        if !last {
            k.push(Triplet::new(i, i + 1, -1.0));
            k.push(Triplet::new(i + 1, i, -1.0));
        }
        m.push(Triplet::new(i, i, 1.0 + 0.5 * (i as f64 / n as f64)));
    }
    let k = Csc::try_new_from_triplets(n, n, &k).expect("K");
    let m = Csc::try_new_from_triplets(n, n, &m).expect("M");
    (k, m)
}

/// `K^T M^-1 K`-like bending: the string's `K` squared (lumped `M` aside), so that
/// `omega^2 ~ k^4` as for a beam.
fn beam(n: usize) -> (Csc, Csc) {
    let (k, m) = string(n);
    let kd = k.to_dense();
    let k2 = &kd * &kd;
    let mut t = Vec::new();
    for j in 0..n {
        for i in j.saturating_sub(2)..(j + 3).min(n) {
            t.push(Triplet::new(i, j, k2[(i, j)]));
        }
    }
    (Csc::try_new_from_triplets(n, n, &t).expect("K^2"), m)
}

fn agree(found: &[f64], reference: &[f64], tolerance: f64) {
    for (j, (a, b)) in found.iter().zip(reference).enumerate() {
        assert!((a / b - 1.0).abs() < tolerance, "mode {j}: {a} vs {b}");
    }
}

fn dense(k: &Csc, m: &Csc, wanted: usize) -> Vec<f64> {
    dense_inverted_pencil(k, m.into(), wanted, 0.0)
        .expect("dense")
        .0
        .omega2
}

/// On a beam-like spectrum the block Lanczos converges within its cap; on a string's
/// (`omega_k ~ k`: the inverted spectrum falls off slowly) it does not, and the modes
/// come from the fallback (the dense operator at 600 DOFs, the thick-restarted block
/// Lanczos when called). All agree with the dense reference.
#[test]
fn the_block_lanczos_converges_on_a_beam_and_falls_back_on_a_string() {
    let opts = EigenOptions {
        force: Some(EigenMethod::SparseShiftInvertLanczos),
        ..EigenOptions::default().with_modes(8)
    };
    // The beam's K is the string's squared: condition about 1e11 at 600 elements, so
    // the dense reference (a dense Cholesky of it) holds only to about 1e-6; the two
    // sparse iterations share the factor and agree closer.
    let (k, m) = beam(600);
    let chol = SparseCholesky::new(&k, Par::Seq).expect("positive definite");
    let pencil = InvertedPencil {
        chol: &chol,
        m: (&m).into(),
    };
    let (omega2, _, applications) = lanczos_first(&pencil, 8, &opts)
        .expect("no error")
        .expect("the block Lanczos converged");
    assert!(applications <= lanczos_cap(8), "{applications}");
    let (fallback, _, _) = dense_operator_pairs(pencil, 8, &opts).expect("converged");
    agree(&omega2, &fallback, 1e-9);
    agree(&omega2, &dense(&k, &m, 8), 1e-5);

    let (k, m) = string(600);
    let chol = SparseCholesky::new(&k, Par::Seq).expect("positive definite");
    let pencil = InvertedPencil {
        chol: &chol,
        m: (&m).into(),
    };
    let spent = lanczos_first(&pencil, 8, &opts)
        .expect("no error")
        .expect_err("the block Lanczos falls back");
    assert_eq!(spent, lanczos_cap(8));
    let reference = dense(&k, &m, 8);
    let (restarted, _, applications) =
        restarted_lanczos(&pencil, 8, &opts).expect("the restarted Lanczos converged");
    assert!(applications > lanczos_cap(8), "restarted: {applications}");
    agree(&restarted, &reference, 1e-9);
    let modes = lowest_modes(&k, &m, &opts).expect("converged");
    assert!(
        modes.operator_applications > spent,
        "both iterations counted"
    );
    agree(&modes.omega2, &reference, 1e-9);
    assert!(
        modes.residuals.iter().all(|r| *r < 1e-9),
        "{:?}",
        modes.residuals
    );
}

/// Above `DENSE_FALLBACK_DOFS` the fallback is the thick-restarted block Lanczos, bounded
/// and cancellable (faer's Krylov-Schur before it could loop for ever and polled no
/// cancel): on a string of 2100 DOFs, where block Lanczos does not converge in its cap,
/// `lowest_modes` converges through the restarts to the dense reference; a cancel
/// during the fallback returns `Interrupted`; a spectrum too clustered to converge (every
/// wanted pair within 1e-13 of the others and of the next) ends in `RestartsExhausted`
/// within its bounded work.
#[test]
fn above_the_dense_fallback_the_restarted_lanczos_converges_or_ends_bounded() {
    let n = DENSE_FALLBACK_DOFS + 52;
    let opts = EigenOptions {
        force: Some(EigenMethod::SparseShiftInvertLanczos),
        ..EigenOptions::default().with_modes(6)
    };
    let (k, m) = string(n);
    let modes = lowest_modes(&k, &m, &opts).expect("converged");
    assert!(
        modes.operator_applications > lanczos_cap(6),
        "the fallback ran: {}",
        modes.operator_applications
    );
    agree(&modes.omega2, &dense(&k, &m, 6), 1e-8);
    assert!(
        modes.residuals.iter().all(|r| *r < 1e-8),
        "{:?}",
        modes.residuals
    );
    let blocks = modes.operator_applications / lanczos::BLOCK;

    // Cancelled at the first poll past the first block Lanczos' (one per block and one
    // after it): inside the fallback, which stops.
    let polls = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
    let cancel = crate::solver::Cancel::when({
        let polls = polls.clone();
        let first = lanczos_cap(6) / lanczos::BLOCK + 1;
        move || polls.fetch_add(1, std::sync::atomic::Ordering::Relaxed) > first + 2
    });
    let stopped = crate::solver::cancel::scope(&cancel, || lowest_modes(&k, &m, &opts));
    assert!(
        matches!(stopped, Err(EigenError::Interrupted)),
        "{:?}",
        stopped.map(|m| m.operator_applications)
    );
    assert!(
        blocks > lanczos_cap(6) / lanczos::BLOCK + 4,
        "{blocks} blocks"
    );

    // A cluster: K the identity, M diagonal with its entries 1 + 1e-3 i / n: the wanted
    // theta 5e-7 apart relatively in a spectrum 1e-3 wide, which the restarts cannot
    // separate to 1e-10.
    let eye: Vec<_> = (0..n).map(|i| Triplet::new(i, i, 1.0)).collect();
    let k = Csc::try_new_from_triplets(n, n, &eye).expect("K");
    let cluster: Vec<_> = (0..n)
        .map(|i| Triplet::new(i, i, 1.0 + 1e-3 * (i as f64 / n as f64)))
        .collect();
    let m = Csc::try_new_from_triplets(n, n, &cluster).expect("M");
    match lowest_modes(&k, &m, &opts) {
        Err(EigenError::RestartsExhausted { applications, .. }) => assert!(
            applications <= (FALLBACK_RESTARTS + 2) * lanczos_cap(6),
            "{applications}"
        ),
        Ok(modes) => panic!("converged: {:?}", modes.omega2),
        Err(e) => panic!("{e}"),
    }
}

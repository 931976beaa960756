//! Branch tracking you can trust (docs/validation.md, "Branch tracking"; docs/theory.md
//! section 7.2): spare modes and a MAC floor, so that a branch leaving the reported window is
//! not joined to an unrelated one entering it; both partners of a flutter pair labelled as
//! such, and the flutter onset bisected between sweep points.

use boomcuf::analysis::inspect::{leaving_window_request, small_gyroscopic_sweep, tracking_check};
use boomcuf::analysis::result::BranchEnd;
use boomcuf::analysis::{run, RunSettings};
use faer::Mat;

/// The tracking's floor (`campbell::tracking::MAC_FLOOR`).
const MAC_FLOOR: f64 = 0.5;
/// The flutter edges' bisection tolerance (`campbell::flutter::FLUTTER_EDGE_TOLERANCE`).
const FLUTTER_EDGE_TOLERANCE: f64 = 1e-5;

/// (a) No join below the floor; branches end where they leave the window and others start
/// where they enter it. The joins a perfect assignment on the three reported modes would have
/// forced there (today's tracking before this change) have MACs below the floor: they join
/// unrelated modes.
#[test]
fn a_branch_leaving_the_window_is_not_joined_to_one_entering_it() {
    let req = leaving_window_request();
    let result = run(&req).expect("run");
    let mut left = 0;
    let mut entered = 0;
    for b in &result.branches {
        assert!(
            b.min_mac >= MAC_FLOOR,
            "branch {}: min MAC {}",
            b.id,
            b.min_mac
        );
        for (p, m) in b.join_mac.iter().enumerate() {
            if m.is_finite() {
                assert!(*m >= MAC_FLOOR, "branch {} point {p}: join MAC {m}", b.id);
                assert!(
                    b.mode_index[p] > 0,
                    "a join only where the branch is reported"
                );
            }
        }
        // Reported exactly between its first and last point, outside only as a gap.
        assert!(b.mode_index[b.first_point] > 0 && b.mode_index[b.last_point] > 0);
        assert!(b.frequency_hz[..b.first_point].iter().all(|f| f.is_nan()));
        assert_eq!(b.labels.len(), result.spin_points.len());
        left += usize::from(b.ends == BranchEnd::Window);
        entered += usize::from(b.starts == BranchEnd::Window);
    }
    assert!(left >= 1 && entered >= 1, "left {left}, entered {entered}");
    // The mode labels per point agree with the spin points' classes.
    for b in &result.branches {
        for (p, label) in b.labels.iter().enumerate() {
            if b.mode_index[p] > 0 {
                let m = &result.spin_points[p].modes[b.mode_index[p] - 1];
                assert_eq!(m.branch, b.id);
                assert!(
                    m.class.label.starts_with(label.as_str()),
                    "{label} vs {}",
                    m.class.label
                );
            }
        }
    }
    let check = tracking_check(&req, &RunSettings::default()).expect("check");
    assert!(!check.forced_join_macs.is_empty());
    assert!(
        check.forced_join_macs.iter().all(|m| *m < MAC_FLOOR),
        "forced joins {:?}",
        check.forced_join_macs
    );
    eprintln!(
        "{} branches, forced-join MACs {:?}",
        result.branches.len(),
        check.forced_join_macs
    );
}

/// The 3-DOF gyroscopic system of (b): `M = I`, `K_e = diag(1, 4, 100)`,
/// `K_2 = diag(-1, -1, 0)`, `G_1 = g [[0, 1], [-1, 0]]` on the first two DOFs with `g^2 = 2`.
/// With `u = Omega^2 - 1`, `v = Omega^2 - 4` (both stiffnesses negative above 2 rad/s) the
/// pair of the first two DOFs is `lambda^4 + lambda^2 (K_1 + K_2 + g^2 Omega^2) + K_1 K_2 = 0`:
/// divergence on (1, 2) rad/s (`K_1 K_2 < 0`), gyroscopically stable while
/// `g^2 Omega^2 > (sqrt u + sqrt v)^2`, flutter above, i.e. from
/// `Omega_f^2 = (5 + sqrt 34) / 2` (`sqrt((x - 1)(x - 4)) = 5/2`), Omega_f = 2.32713 rad/s.
fn flutter_system() -> (Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>) {
    let g = 2f64.sqrt();
    let ke = Mat::<f64>::from_fn(3, 3, |i, j| if i == j { [1.0, 4.0, 100.0][i] } else { 0.0 });
    let k2 = Mat::<f64>::from_fn(3, 3, |i, j| if i == j { [-1.0, -1.0, 0.0][i] } else { 0.0 });
    let g1 = Mat::<f64>::from_fn(3, 3, |i, j| match (i, j) {
        (0, 1) => g,
        (1, 0) => -g,
        _ => 0.0,
    });
    (ke, k2, g1, Mat::<f64>::identity(3, 3))
}

/// (b) Both partners of the flutter pair are flutter, each naming the other's branch; the
/// onset is bisected to the analytic one within the edge tolerance (the sweep's step is
/// 0.1 rad/s, 4 % of the rate).
#[test]
fn both_flutter_partners_are_flagged_and_the_onset_is_refined() {
    let onset = ((5.0 + 34f64.sqrt()) / 2.0).sqrt();
    let rates: Vec<f64> = (0..=30).map(|i| 0.1 * i as f64).collect();
    let (ke, k2, g1, m) = flutter_system();
    let s = small_gyroscopic_sweep(ke, k2, g1, m, &rates, 2, Some(1.0)).expect("sweep");
    for (p, modes) in s.modes.iter().enumerate() {
        let spin = rates[p];
        let fl: Vec<_> = modes.iter().filter(|m| m.stability == "flutter").collect();
        if spin > onset {
            // Both reported modes are the pair: lambda = +-s + i w.
            assert_eq!(fl.len(), 2, "at {spin}: {modes:?}");
            let (a, b) = (fl[0], fl[1]);
            assert!((a.re + b.re).abs() < 1e-6 * a.im && (a.im - b.im).abs() < 1e-6 * a.im);
            assert!(a.re * b.re < 0.0, "one growing, one decaying: {a:?} {b:?}");
            assert_eq!(a.partner, Some(b.branch), "partner of {a:?}");
            assert_eq!(b.partner, Some(a.branch), "partner of {b:?}");
        } else {
            assert!(fl.is_empty(), "no flutter at {spin}: {modes:?}");
        }
        if spin > 1.0 + 1e-9 && spin < 2.0 - 1e-9 {
            assert!(
                modes.iter().any(|m| m.stability == "divergent"),
                "divergent at {spin}"
            );
        }
    }
    let flutter: Vec<_> = s.ranges.iter().filter(|r| r.flutter).collect();
    assert_eq!(flutter.len(), 1, "one range for the pair: {:?}", s.ranges);
    let r = flutter[0];
    assert!(r.partner.is_some() && r.partner != Some(r.branch));
    assert!((r.from_rad_s - 2.4).abs() < 1e-12 && (r.to_rad_s - 3.0).abs() < 1e-12);
    let refined = r.onset_rad_s.expect("onset refined");
    assert!(
        (refined - onset).abs() < 2.0 * FLUTTER_EDGE_TOLERANCE * onset,
        "onset {refined} vs analytic {onset}"
    );
    assert_eq!(r.end_rad_s, None, "the range runs to the end of the sweep");
    eprintln!(
        "onset {refined:.7} vs analytic {onset:.7} rad/s ({:.1e} relative), {} solves",
        (refined - onset).abs() / onset,
        s.refinement_solves
    );
    // The same system swept 1000 times finer: its first flutter point brackets the
    // bisected onset.
    let fine: Vec<f64> = (0..=1000).map(|i| 2.3 + 1e-4 * i as f64).collect();
    let (ke, k2, g1, m) = flutter_system();
    let f = small_gyroscopic_sweep(ke, k2, g1, m, &fine, 2, None).expect("fine sweep");
    let first = f
        .modes
        .iter()
        .position(|modes| modes.iter().any(|m| m.stability == "flutter"))
        .expect("flutter on the fine sweep");
    assert!(
        fine[first - 1] <= refined && refined <= fine[first],
        "{} {refined} {}",
        fine[first - 1],
        fine[first]
    );
}

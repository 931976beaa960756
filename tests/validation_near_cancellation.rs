//! The near-cancellation regime (docs/validation.md, "Near-cancellation study";
//! docs/theory.md sections 4.7 and 7.8): a heavy tip box wide along the spin axis, whose
//! negative centrifugal torsional stiffness nearly cancels the tension's stiffening of torsion.

#[path = "support/vlasov.rs"]
mod vlasov;

use boomcuf::solver::{
    BeamModel, EigenOptions, Grading, Hub, ModelSpec, Prestress, ReducedBasis, ReducedSpinParts,
    SpinSetup, SpinStiffnessPart, SpinningSystem, TipBody,
};
use faer::Par;

/// The study's middle box: 20 mm along y, 25 mm along x (the spin axis), 10 mm along z, five
/// times the boom's mass.
const BOX_M: [f64; 3] = [0.02, 0.025, 0.01];
const MASS_RATIO: f64 = 5.0;

fn setup(model: &BeamModel, prestress: Prestress) -> SpinSetup {
    SpinSetup {
        hub: Hub::default(),
        tip: Some(TipBody::cuboid(
            MASS_RATIO * model.boom_mass_kg(),
            BOX_M,
            [0.0; 3],
        )),
        prestress,
    }
}

/// Frequencies [rad/s] of the lowest `n` pairs on a basis anchored at `spin`, with one part of
/// `K_2` scaled by `factor`.
fn omegas(
    model: &BeamModel,
    part: SpinStiffnessPart,
    factor: f64,
    spin: f64,
    coriolis: bool,
    n: usize,
) -> Vec<f64> {
    let mut sys = SpinningSystem::assemble(
        model,
        &setup(model, Prestress::ConsistentRigidSection),
        Par::Seq,
    )
    .expect("system");
    sys.scale_spin_part(part, factor).expect("same pattern");
    let rb =
        ReducedBasis::build(&sys, &[spin], 16, coriolis, &EigenOptions::default()).expect("basis");
    let (modes, _) = rb.solve(spin, coriolis).expect("reduced solve");
    modes.iter().take(n).map(|m| m.omega()).collect()
}

/// The reported `d ln f / d ln s_part` of every part against a central finite difference of two
/// solves with that part of `K_2` scaled by `1 +- 1e-4`, with and without Coriolis, at 30 rad/s
/// (lowest four modes, the near-cancelling torsion among them).
#[test]
fn the_sensitivity_is_the_derivative_of_the_frequency_by_finite_differences() {
    let model = BeamModel::build(&ModelSpec::paper_boom(5, 10, Grading::Root)).expect("model");
    let (spin, n, h) = (30.0, 4, 1e-4);
    let mut largest = 0.0f64;
    for coriolis in [false, true] {
        let sys = SpinningSystem::assemble(
            &model,
            &setup(&model, Prestress::ConsistentRigidSection),
            Par::Seq,
        )
        .expect("system");
        let rb = ReducedBasis::build(&sys, &[spin], 16, coriolis, &EigenOptions::default())
            .expect("basis");
        let parts = ReducedSpinParts::for_basis(&sys, &rb, Par::Seq);
        let (modes, _) = rb.solve(spin, coriolis).expect("reduced solve");
        for (p, part) in SpinStiffnessPart::ALL.iter().enumerate() {
            let up = omegas(&model, *part, 1.0 + h, spin, coriolis, n);
            let down = omegas(&model, *part, 1.0 - h, spin, coriolis, n);
            let mut checked = 0;
            for k in 0..n {
                eprintln!("mode {k}: lambda = {}", modes[k].lambda);
                // A pair without a frequency (divergent) has no sensitivity.
                let Some(s) = parts.sensitivity(&rb, spin, coriolis, &modes[k], true) else {
                    continue;
                };
                checked += 1;
                let fd = (up[k] / down[k]).ln() / ((1.0 + h) / (1.0 - h)).ln();
                eprintln!(
                    "coriolis {coriolis}, {part:?}, mode {k}: reported {:+.6}, finite difference {fd:+.6}",
                    s.parts[p]
                );
                // 1e-3 of the figure (at least 1e-4 absolute): the finite difference's
                // truncation is O(h^2) and the reduced basis is re-anchored for each solve.
                assert!(
                    (s.parts[p] - fd).abs() < 1e-3 * s.parts[p].abs().max(0.1),
                    "coriolis {coriolis}, {part:?}, mode {k}: {} vs {fd}",
                    s.parts[p]
                );
                largest = largest.max(s.parts[p].abs());
            }
            assert!(checked >= 3, "only {checked} of {n} modes have a frequency");
        }
    }
    // The configuration is in the regime: some part moves a frequency by more than it changes.
    assert!(largest > 1.0, "largest sensitivity {largest}");
}

/// The first torsion frequency [Hz] of the paper's boom with the study's box at each spin rate
/// of the request (Coriolis off), 40 uniform B4 at TE 6, and its reported sensitivity.
fn cuf_torsion(
    intro: boomcuf::analysis::request::TipLoadIntroduction,
    spins: &[f64],
) -> Vec<(f64, f64)> {
    use boomcuf::analysis::request::{GradingInput, TipLoadInput, TipSizeInput};
    let mut req = boomcuf::analysis::paper_preset();
    req.tip_load = Some(TipLoadInput {
        mass_ratio: Some(MASS_RATIO),
        size: TipSizeInput {
            along_y_m: BOX_M[0],
            along_x_m: BOX_M[1],
            along_z_m: BOX_M[2],
        },
        ..TipLoadInput::default()
    });
    req.model.coriolis = false;
    req.model.tip_load_introduction = intro;
    req.model.elements.count = 40;
    req.model.elements.grading = GradingInput::Uniform;
    req.spin.from_rad_s = None;
    req.spin.to_rad_s = None;
    req.spin.steps = None;
    req.spin.values_rad_s = Some(spins.to_vec());
    req.output.modes = 4;
    boomcuf::analysis::validate(&req, &boomcuf::analysis::Limits::default()).expect("valid");
    let res = boomcuf::analysis::run(&req).expect("run");
    res.spin_points
        .iter()
        .map(|p| {
            let m = p
                .modes
                .iter()
                .find(|m| m.class.dominant == "torsion")
                .expect("a torsion mode");
            let s = m
                .spin_stiffness_sensitivity
                .as_ref()
                .map_or(0.0, |s| s.largest_part_sensitivity);
            (m.frequency_hz, s)
        })
        .collect()
}

/// In the cancellation regime (the 25 mm box: a 1 % change of the prestress moves the torsion
/// frequency by about 2.7 % at 40 rad/s) the rigid end section with its rigid-link term, the
/// free-section traction and the independent Vlasov model agree (docs/validation.md,
/// "Near-cancellation study": measured 0.1 % and 0.02 %).
#[test]
fn in_the_cancellation_regime_the_rigid_section_agrees_with_the_vlasov_model() {
    use boomcuf::analysis::request::TipLoadIntroduction;
    let spins = [0.0, 20.0, 40.0];
    let rigid = cuf_torsion(TipLoadIntroduction::RigidSection, &spins);
    let free = cuf_torsion(TipLoadIntroduction::FreeSectionTraction, &spins);
    let (reduced, _) = vlasov::vlasov(BOX_M, MASS_RATIO, &spins, 160);
    for (k, spin) in spins.iter().enumerate() {
        let v = reduced[k].expect("the reduced model is stable here");
        let (b, s) = rigid[k];
        let (a, _) = free[k];
        eprintln!(
            "{spin} rad/s: rigid section {b:.5} Hz (sensitivity {s:+.3}), free traction {a:.5} Hz, \
             Vlasov {v:.5} Hz"
        );
        // 0.5 %: the Vlasov beam has no section distortion and no Poisson effect (measured
        // 0.06-0.1 %).
        assert!((b - v).abs() < 5e-3 * v, "{spin} rad/s: {b} vs Vlasov {v}");
        // 0.1 %: the two load introductions have the same limit (measured 0.02 % here).
        assert!(
            (b - a).abs() < 1e-3 * a,
            "{spin} rad/s: {b} vs free traction {a}"
        );
    }
    // The spin-induced rise itself (the quantity the cancellation makes sensitive) within 2 %.
    let rise = |f: &dyn Fn(usize) -> f64| f(2) / f(0) - 1.0;
    let (rb, rv) = (
        rise(&|k| rigid[k].0),
        rise(&|k| reduced[k].unwrap_or(f64::NAN)),
    );
    assert!((rb - rv).abs() < 0.02 * rv, "rise {rb} vs Vlasov {rv}");
    assert!(
        rigid[2].1 > 2.0,
        "in the regime: sensitivity {}",
        rigid[2].1
    );
}

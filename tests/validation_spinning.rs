//! The spinning boom end to end: the prestress routine, the paper's base-radius rise, and a
//! divergence speed from the pencil against the zero of its branch on the sweep.

use boomcuf::analysis::request::{SpinInput, TipLoadInput, TipSizeInput};
use boomcuf::analysis::{paper_preset, run, validate, Limits, Stability};
use boomcuf::solver::Grading;
use boomcuf::solver::{analytic_geometric, analytic_stress_geometric, Hub};
use boomcuf::solver::{BeamModel, ModelSpec};

#[test]
fn the_full_stress_routine_fed_the_analytic_tension_reproduces_the_analytic_matrix() {
    let model = BeamModel::build(&ModelSpec::paper_boom(3, 6, Grading::Root)).expect("model");
    let hub = Hub {
        base_radius_m: 1.3,
        ..Hub::default()
    };
    let tip_pull = 0.037;
    let a = analytic_geometric(&model, &hub, tip_pull);
    let b = analytic_stress_geometric(&model, &hub, tip_pull).expect("no cancellation scope");
    let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let worst = a
        .iter()
        .zip(&b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(worst < 1e-12 * scale, "{worst:e} vs scale {scale:e}");
}

/// docs/theory.md section 9: omega = 0, Omega = 20 rad/s, delta = 1, 2, 3 raise the first frequency
/// by 53.15, 91.89 and 123.88 % over delta = 0. Tolerance: 1 percentage point.
#[test]
fn the_papers_rise_of_the_first_frequency_with_base_radius_is_reproduced() {
    let f1 = |delta: f64| {
        let mut r = paper_preset();
        r.hub.base_radius_ratio = Some(delta);
        r.spin = SpinInput {
            values_rad_s: Some(vec![20.0]),
            ..SpinInput::default()
        };
        r.output.modes = 3;
        validate(&r, &Limits::default()).expect("valid");
        run(&r).expect("run").spin_points[0].modes[0].frequency_hz
    };
    let base = f1(0.0);
    for (delta, paper) in [(1.0, 53.15), (2.0, 91.89), (3.0, 123.88)] {
        let rise = 100.0 * (f1(delta) / base - 1.0);
        assert!(
            (rise - paper).abs() < 1.0,
            "delta {delta}: rise {rise:.2} % vs paper {paper} %"
        );
    }
}

/// A tip box 0.2 m wide along the spin axis has a negative centrifugal torsional stiffness
/// (docs/theory.md section 5): the torsion branch diverges. The divergence speed from the pencil must
/// equal the zero of that branch's `w^2` on the sweep (linear interpolation between the
/// bracketing points, 0.25 rad/s apart: 1 % tolerance).
#[test]
fn the_divergence_speed_from_the_pencil_is_the_zero_of_its_branch_on_the_sweep() {
    let mut r = paper_preset();
    r.model.expansion.order = 3;
    r.model.elements.count = 6;
    r.model.coriolis = false;
    r.output.modes = 4;
    r.tip_load = Some(TipLoadInput {
        size: TipSizeInput {
            along_y_m: 0.01,
            along_x_m: 0.2,
            along_z_m: 0.01,
        },
        ..TipLoadInput::default()
    });
    r.spin = SpinInput {
        from_rad_s: Some(0.0),
        to_rad_s: Some(20.0),
        steps: Some(81),
        values_rad_s: None,
    };
    let result = run(&r).expect("run");
    let div = &result.critical_speeds.divergence;
    assert_eq!(div.len(), 1, "{div:?}");
    let omega_c = div[0].spin_rad_s;
    assert!(div[0].label.starts_with("torsion"), "{}", div[0].label);
    // Signed w^2 of the lowest mode along the sweep (divergent pairs: -Re(lambda)^2).
    let signed: Vec<(f64, f64)> = result
        .spin_points
        .iter()
        .map(|p| {
            let m = &p.modes[0];
            let w = 2.0 * std::f64::consts::PI * m.frequency_hz;
            let s = match m.stability {
                Stability::Divergent => -m.real_part_rad_s * m.real_part_rad_s,
                _ => w * w,
            };
            (p.spin_rad_s, s)
        })
        .collect();
    let k = signed
        .windows(2)
        .position(|w| w[0].1 > 0.0 && w[1].1 <= 0.0)
        .expect("the branch crosses zero on the sweep");
    let ((a, fa), (b, fb)) = (signed[k], signed[k + 1]);
    // w^2 is close to linear in Omega^2: interpolate there.
    let s0 = a * a + (b * b - a * a) * fa / (fa - fb);
    let zero = s0.sqrt();
    assert!(
        (zero - omega_c).abs() < 0.01 * omega_c,
        "pencil {omega_c} vs sweep zero {zero}"
    );
    let first_divergent = result
        .critical_speeds
        .instability_ranges
        .iter()
        .find(|x| x.kind == Stability::Divergent)
        .expect("an instability range");
    assert!(
        first_divergent.from_rad_s >= omega_c && first_divergent.from_rad_s - omega_c < 0.25 + 1e-9
    );
}

#[test]
fn the_result_states_the_largest_residual_of_the_sweep_and_where() {
    // A sweep well beyond the paper's (base radius 10 L, to 100 rad/s: the residual grows
    // with the distance from the basis' anchor at 0) on a small model.
    let mut r = paper_preset();
    r.model.expansion.order = 3;
    r.model.elements.count = 10;
    r.hub.base_radius_ratio = Some(10.0);
    r.spin = SpinInput {
        from_rad_s: Some(0.0),
        to_rad_s: Some(60.0),
        steps: Some(13),
        values_rad_s: None,
    };
    validate(&r, &Limits::default()).expect("valid");
    let out = run(&r).expect("runs");
    let rot = &out.model.rotation;
    let (worst, at) = out
        .spin_points
        .iter()
        .flat_map(|p| p.modes.iter().map(move |m| (m.residual, p.spin_rad_s)))
        .fold((0.0f64, f64::NAN), |a, b| if b.0 > a.0 { b } else { a });
    assert_eq!(
        rot.max_residual, worst,
        "the largest residual of every point"
    );
    assert_eq!(rot.max_residual_spin_rad_s, at, "and where it is");
    assert!(
        worst > 0.0 && worst <= 1e-2,
        "within the tolerance: {worst:e}"
    );
    assert!(
        !out.notes.iter().any(|n| n.contains("largest residual")),
        "no warning within the tolerance"
    );
}

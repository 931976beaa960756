use boomcuf::analysis::run::classify_system_modes;
use boomcuf::solver::eigen::EigenOptions;
use boomcuf::solver::element::Grading;
use boomcuf::solver::model::{BeamModel, ModelSpec};
use boomcuf::solver::rotation::{Hub, Prestress, SpinSetup, SpinningSystem};
use boomcuf::solver::tip::TipBody;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let order: usize = a[1].parse().unwrap();
    let el: usize = a[2].parse().unwrap();
    let w: f64 = a[3].parse().unwrap();
    let g = if a.len() > 4 { Grading::Uniform } else { Grading::Root };
    let model = BeamModel::build(&ModelSpec::paper_boom(order, el, g)).unwrap();
    for pre in [Prestress::Analytic, Prestress::Consistent] {
        let s = SpinSetup { hub: Hub::default(), tip: Some(TipBody::cuboid(model.boom_mass_kg(), [0.01, w, 0.01], [0.0; 3])), prestress: pre };
        let sys = SpinningSystem::assemble(&model, &s, faer::Par::Seq).unwrap();
        for spin in [0.0, 5.0, 10.0, 20.0] {
            let m = sys.undamped_modes(spin, &EigenOptions { modes: 5, ..Default::default() }).unwrap();
            let c = classify_system_modes(&sys, &m.vectors);
            let v: Vec<String> = m.omega2.iter().zip(&c).map(|(w2, c)| format!("{:.4}({})", w2.signum() * w2.abs().sqrt() / 6.2832, c.dominant_name())).collect();
            println!("{pre:?} spin {spin}: {}", v.join(" "));
        }
    }
}

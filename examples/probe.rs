use boomcuf::solver::classify::*;
use boomcuf::solver::eigen::EigenOptions;
use boomcuf::solver::element::{ElementKind, Grading};
use boomcuf::solver::material::Isotropic;
use boomcuf::solver::model::{BeamModel, ModelSpec};
use boomcuf::solver::section::{Section, SectionShape};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let order: usize = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(6);
    let ne: usize = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(20);
    let which = args.get(3).cloned().unwrap_or("tape".into());
    let (section, material, length, grading) = if which == "tape" {
        (
            Section {
                shape: SectionShape::OpenArc {
                    radius_m: 13.3e-3,
                    angle_rad: 1.85,
                    thickness_m: 0.1e-3,
                },
                rotation_rad: 0.0,
            },
            Isotropic {
                youngs_modulus_pa: 200e9,
                poisson_ratio: 0.3,
                density_kg_m3: 7850.0,
            },
            1.2,
            Grading::Root,
        )
    } else {
        (
            Section {
                shape: SectionShape::Rectangle {
                    width_m: 0.1,
                    height_m: 0.1,
                },
                rotation_rad: 0.0,
            },
            Isotropic {
                youngs_modulus_pa: 70e9,
                poisson_ratio: 0.3,
                density_kg_m3: 2700.0,
            },
            1.0,
            Grading::Uniform,
        )
    };
    let spec = ModelSpec {
        section,
        length_m: length,
        material,
        order,
        elements: ne,
        element_kind: ElementKind::B4,
        grading,
        quadrature_refinement: 0,
        poisson_locking_fix: std::env::var("NOFIX").is_err(),
    };
    let t = std::time::Instant::now();
    let model = BeamModel::build(&spec).unwrap();
    println!(
        "dofs {} build {:?} sec {:.4} asm {:.4} cond {:.2e}",
        model.dof_count(),
        t.elapsed(),
        model.timings.section_seconds,
        model.timings.assembly_seconds,
        model.basis.gram_condition
    );
    let t = std::time::Instant::now();
    let modes = model
        .modes(&EigenOptions {
            modes: 10,
            ..Default::default()
        })
        .unwrap();
    println!(
        "eig {:?} {:?} fac {:.4} it {:.4}",
        t.elapsed(),
        modes.method,
        modes.factor_seconds,
        modes.iterate_seconds
    );
    let rigid = RigidFields::new(&model.basis, &model.integrals.mass);
    let mut classes = vec![];
    for j in 0..modes.omega2.len() {
        let v: Vec<f64> = (0..model.dof_count())
            .map(|i| modes.vectors[(i, j)])
            .collect();
        let nodes = model.node_coefficients(&v);
        let st = sample_stations(model.mesh.kind, &model.mesh.ends, &nodes);
        classes.push(classify(&rigid, &[st]));
    }
    let ords = ordinals(&classes);
    for j in 0..modes.omega2.len() {
        println!(
            "{:2} {:10.4} Hz  res {:.1e}  {} nodes {:?}",
            j + 1,
            modes.omega2[j].sqrt() / (2.0 * std::f64::consts::PI),
            modes.residuals[j],
            classes[j].label(ords[j]),
            classes[j].nodes
        );
    }
}

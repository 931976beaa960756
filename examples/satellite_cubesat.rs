//! The CubeSat of docs/satellite.md section 8: a 3U hub (4 kg, 10 x 10 x 34 cm) with two 1.2 m
//! paper tape booms (TE 6, 20 root-graded B4) carrying 30 g tip sensors, spinning about the axis
//! normal to the booms and to the hub's long axis. Prints the Campbell table of the clamped
//! (prescribed spin) and free-hub models and writes `docs/satellite-cubesat.svg`, the two
//! diagrams side by side with the nutation branch, and the time of each sweep.
//!
//! `cargo run --release --example satellite_cubesat [points] [svg path]`

use boomcuf::solver::satellite::{
    build_satellite, damping_matrix, identify, inertial_frequency, stability, whirl, BoomKind,
    BoomMount, ComponentBasis, Damping, MassProperties, SpinModel,
};
use boomcuf::solver::{BeamModel, EigenOptions, Grading, ModelSpec, Prestress, TipBody};
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::time::Instant;

const TOP_SPIN_RAD_S: f64 = 20.0;
const SHOWN_MODES: usize = 8;
const TOP_FREQUENCY_HZ: f64 = 12.0;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let points: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(41);
    let svg_path = args
        .get(2)
        .cloned()
        .unwrap_or_else(|| "docs/satellite-cubesat.svg".into());
    let model = BeamModel::build(&ModelSpec::paper_boom(6, 20, Grading::Root)).expect("model");
    let tip = TipBody::cuboid(0.03, [0.02, 0.02, 0.02], [0.0; 3]);
    let (hub_mass, a, c) = (4.0, 0.10, 0.34);
    let i_long = hub_mass * (a * a + a * a) / 12.0;
    let i_trans = hub_mass * (a * a + c * c) / 12.0;
    // Satellite frame: hub long axis z, booms along +-x, spin axis y.
    let hub = MassProperties::from_inertia(
        hub_mass,
        Vector3::zeros(),
        Matrix3::from_diagonal(&Vector3::new(i_trans, i_trans, i_long)),
    );
    let axis = Vector3::y();
    let mounts: Vec<(usize, BoomMount)> = [1.0, -1.0]
        .iter()
        .map(|s| {
            let radial = Vector3::x() * *s;
            (
                0,
                BoomMount {
                    root_m: radial * (a / 2.0),
                    frame: Matrix3::from_columns(&[axis, radial, axis.cross(&radial)]),
                },
            )
        })
        .collect();
    let kinds = [BoomKind {
        model: &model,
        tip: Some(tip),
        prestress: Prestress::Consistent,
    }];
    let basis = ComponentBasis::Reduced {
        anchors_rad_s: vec![0.0],
        modes: SHOWN_MODES + 6,
        coriolis: true,
        opts: EigenOptions::default(),
    };
    let spins: Vec<f64> = (0..points)
        .map(|i| TOP_SPIN_RAD_S * i as f64 / (points - 1).max(1) as f64)
        .collect();
    let mut panels = Vec::new();
    for spin_model in [SpinModel::Prescribed, SpinModel::Free] {
        let t0 = Instant::now();
        let sat = build_satellite(
            &hub,
            &kinds,
            &mounts,
            &axis,
            spin_model,
            &basis,
            faer::Par::Seq,
        )
        .expect("satellite");
        let build_s = t0.elapsed().as_secs_f64();
        let damping = damping_matrix(&sat.system, &sat.components, Damping::ModalRatio(0.005));
        let t1 = Instant::now();
        let mut rows = Vec::new();
        for &spin in &spins {
            let modes = sat
                .system
                .modes_lowest(spin, SHOWN_MODES + 6)
                .expect("modes");
            let rigid = identify(&modes, &sat.system);
            let boom: Vec<f64> = modes
                .modes
                .iter()
                .enumerate()
                .filter(|(i, _)| !rigid.contains(*i))
                .map(|(_, m)| m.frequency_hz())
                .take(SHOWN_MODES)
                .collect();
            let nutation = rigid.nutation.map(|i| &modes.modes[i]);
            let verdict =
                stability(&sat.system, &modes, &rigid, Some(&damping)).expect("stability");
            rows.push((spin, boom, nutation.cloned(), verdict));
        }
        let sweep_s = t1.elapsed().as_secs_f64();
        let layout = &sat.system.layout;
        println!(
            "## {:?}: {} coordinates; build {build_s:.2} s, sweep of {points} points {sweep_s:.2} s",
            spin_model,
            sat.system.dim()
        );
        println!(
            "principal inertias {:.5} {:.5} {:.5} kg m^2 (spin axis last), rigid nutation ratio {:?}",
            layout.inertias_kg_m2[0],
            layout.inertias_kg_m2[1],
            layout.inertias_kg_m2[2],
            layout.rigid_nutation_ratio()
        );
        println!("| spin rad/s | boom modes Hz | nutation Hz (spinning, inertial) | damped Re(nutation) 1/s |");
        println!("|---|---|---|---|");
        for (spin, boom, nut, v) in &rows {
            let list: Vec<String> = boom.iter().map(|f| format!("{f:.3}")).collect();
            let nut_text = nut.as_ref().map_or("-".to_string(), |m| {
                let w = m.lambda.im;
                let inertial = inertial_frequency(w, *spin, whirl(&m.vector, m.lambda));
                format!(
                    "{:.3}, {}",
                    w / (2.0 * PI),
                    inertial.map_or("-".into(), |x| format!("{:.3}", x / (2.0 * PI)))
                )
            });
            let damped = v
                .damped_nutation
                .map_or("-".into(), |l| format!("{:.2e}", l.re));
            println!("| {spin:.1} | {} | {nut_text} | {damped} |", list.join(" "));
        }
        panels.push((spin_model, rows));
    }
    let svg = campbell_svg(&panels);
    std::fs::write(&svg_path, svg).expect("write svg");
    println!("wrote {svg_path}");
}

type Row = (
    f64,
    Vec<f64>,
    Option<boomcuf::solver::satellite::SatelliteMode>,
    boomcuf::solver::satellite::Stability,
);

fn campbell_svg(panels: &[(SpinModel, Vec<Row>)]) -> String {
    let (w, h, pad) = (420.0, 320.0, 45.0);
    let mut s = String::new();
    let _ = write!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{}" height="{}" font-family="sans-serif" font-size="11">"#,
        2.0 * w,
        h
    );
    for (p, (spin_model, rows)) in panels.iter().enumerate() {
        let x0 = p as f64 * w;
        let px = |spin: f64| x0 + pad + (w - 1.5 * pad) * spin / TOP_SPIN_RAD_S;
        let py = |f: f64| h - pad - (h - 1.7 * pad) * f / TOP_FREQUENCY_HZ;
        let _ = write!(
            s,
            r#"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="black"/>"#,
            px(0.0),
            py(TOP_FREQUENCY_HZ),
            px(TOP_SPIN_RAD_S) - px(0.0),
            py(0.0) - py(TOP_FREQUENCY_HZ)
        );
        let title = match spin_model {
            SpinModel::Prescribed => "prescribed spin (clamped booms)",
            SpinModel::Free => "free hub (4 kg, 3U)",
        };
        let _ = write!(s, r#"<text x="{}" y="18">{title}</text>"#, x0 + pad);
        for k in 0..=4 {
            let spin = TOP_SPIN_RAD_S * k as f64 / 4.0;
            let _ = write!(
                s,
                r#"<text x="{}" y="{}" text-anchor="middle">{spin:.0}</text>"#,
                px(spin),
                h - pad + 14.0
            );
        }
        for k in 0..=4 {
            let f = TOP_FREQUENCY_HZ * k as f64 / 4.0;
            let _ = write!(
                s,
                r#"<text x="{}" y="{}" text-anchor="end">{f:.0}</text>"#,
                px(0.0) - 4.0,
                py(f) + 4.0
            );
        }
        let _ = write!(
            s,
            r#"<text x="{}" y="{}" text-anchor="middle">spin rate [rad/s]; frequency in the spinning frame [Hz]</text>"#,
            x0 + w / 2.0,
            h - 8.0
        );
        for (spin, boom, nut, _) in rows {
            for f in boom.iter().filter(|f| **f <= TOP_FREQUENCY_HZ) {
                let _ = write!(
                    s,
                    r#"<circle cx="{:.1}" cy="{:.1}" r="1.6" fill="steelblue"/>"#,
                    px(*spin),
                    py(*f)
                );
            }
            if let Some(m) = nut {
                let f = m.frequency_hz();
                if f <= TOP_FREQUENCY_HZ {
                    let _ = write!(
                        s,
                        r#"<circle cx="{:.1}" cy="{:.1}" r="2.2" fill="crimson"/>"#,
                        px(*spin),
                        py(f)
                    );
                }
            }
        }
        if *spin_model == SpinModel::Free {
            let _ = write!(
                s,
                r#"<text x="{}" y="34" fill="crimson">red: nutation</text>"#,
                x0 + pad
            );
        }
    }
    s.push_str("</svg>\n");
    s
}

//! The `cubesat` preset (docs/satellite.md section 8: a 3U hub, 4 kg, 10 x 10 x 34 cm, with two
//! of the paper's 1.2 m tape booms carrying 30 g tip sensors, spinning about the axis normal to
//! the booms and to the hub's long axis) through `analysis::run`: prints the Campbell table of
//! the result's clamped analysis (the prescribed spin) and of its satellite section (the free
//! hub) and writes `docs/satellite-cubesat.svg`, the two diagrams side by side with the
//! nutation branch.
//!
//! `cargo run --release --example satellite_cubesat [points] [svg path]`

use boomcuf::analysis::request::SpinInput;
use boomcuf::analysis::{cubesat_preset, run, validate, Limits};
use std::fmt::Write as _;
use std::time::Instant;

const TOP_SPIN_RAD_S: f64 = 20.0;
const TOP_FREQUENCY_HZ: f64 = 12.0;

/// One spin rate of a panel: spin [rad/s], boom modes [Hz], nutation [Hz] if any.
type Row = (f64, Vec<f64>, Option<f64>);

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // As the `boomcuf` binary does: freed memory kept for the next solve (src/heap.rs).
    boomcuf::heap::keep_freed_memory();
    let args: Vec<String> = std::env::args().collect();
    let points: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(41);
    let svg_path = args
        .get(2)
        .cloned()
        .unwrap_or_else(|| "docs/satellite-cubesat.svg".into());
    let mut req = cubesat_preset();
    req.spin = SpinInput {
        from_rad_s: Some(0.0),
        to_rad_s: Some(TOP_SPIN_RAD_S),
        steps: Some(points),
        values_rad_s: None,
    };
    req.output.error_estimate = false;
    validate(&req, &Limits::default()).map_err(|e| format!("{e:?}"))?;
    let t0 = Instant::now();
    let result = run(&req)?;
    let seconds = t0.elapsed().as_secs_f64();
    let sat = result.satellite.as_ref().ok_or("no satellite section")?;
    println!(
        "## cubesat preset, {points} points: run {seconds:.2} s (satellite: build {:.2} s, sweep {:.2} s, {} coordinates)",
        sat.build_seconds, sat.sweep_seconds, sat.coordinates
    );
    let [i1, i2, i3] = sat.principal_inertias_kg_m2;
    println!(
        "principal inertias {i1:.5} {i2:.5} {i3:.5} kg m^2 (spin axis last: {}), rigid nutation ratio {:?}; stability: {} by the {} rule",
        sat.spin_axis_is, sat.rigid_nutation_ratio, sat.stability.verdict, sat.stability.rule
    );
    println!("| spin rad/s | clamped (prescribed spin) Hz | free hub Hz | nutation Hz (spinning, inertial) | Re(nutation), damped, 1/s |");
    println!("|---|---|---|---|---|");
    let clamped: Vec<Row> = result
        .spin_points
        .iter()
        .map(|p| {
            let f = p.modes.iter().map(|m| m.frequency_hz).collect();
            (p.spin_rad_s, f, None)
        })
        .collect();
    let free: Vec<Row> = sat
        .spin_points
        .iter()
        .map(|p| {
            let f = p.modes.iter().map(|m| m.frequency_hz).collect();
            (p.spin_rad_s, f, p.nutation.as_ref().map(|n| n.frequency_hz))
        })
        .collect();
    let list = |v: &[f64]| {
        v.iter()
            .map(|f| format!("{f:.3}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    for ((c, f), p) in clamped.iter().zip(&free).zip(&sat.spin_points) {
        let nutation = p.nutation.as_ref().map_or("-".to_string(), |n| {
            format!(
                "{:.3}, {} ({})",
                n.frequency_hz,
                n.inertial_frequency_hz
                    .map_or("-".into(), |x| format!("{x:.3}")),
                n.whirl
            )
        });
        let damped = p
            .damped_nutation_real_part_per_s
            .map_or("-".into(), |x| format!("{x:.2e}"));
        println!(
            "| {:.1} | {} | {} | {nutation} | {damped} |",
            c.0,
            list(&c.1),
            list(&f.1)
        );
    }
    let svg = campbell_svg(&[
        ("prescribed spin (clamped booms)", clamped),
        ("free hub (4 kg, 3U)", free),
    ]);
    std::fs::write(&svg_path, svg)?;
    println!("wrote {svg_path}");
    Ok(())
}

fn campbell_svg(panels: &[(&str, Vec<Row>)]) -> String {
    let (w, h, pad) = (420.0, 320.0, 45.0);
    let mut s = String::new();
    let _ = write!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{}" height="{}" font-family="sans-serif" font-size="11">"#,
        2.0 * w,
        h
    );
    for (p, (title, rows)) in panels.iter().enumerate() {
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
        for (spin, boom, nut) in rows {
            for f in boom.iter().filter(|f| **f <= TOP_FREQUENCY_HZ) {
                let _ = write!(
                    s,
                    r#"<circle cx="{:.1}" cy="{:.1}" r="1.6" fill="steelblue"/>"#,
                    px(*spin),
                    py(*f)
                );
            }
            if let Some(f) = *nut {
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
        if p == 1 {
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

//! `boomcuf analyze --plots DIR --vtk DIR` writes the Campbell diagram (SVG, CSV) and every
//! mode's VTK file, and real VTK readers read those files: the Python `vtk` package (VTK's own
//! `vtkXMLUnstructuredGridReader`, what ParaView uses) and `meshio`.
//!
//! The reader check is skipped when `python3` cannot import `vtk` and `meshio`, unless
//! `BOOMCUF_REQUIRE_VTK=1` (set by `.ci/run`, which installs both into its virtual
//! environment: `pip install vtk meshio`).

use std::path::Path;
use std::process::{Command, Stdio};

/// A small model with a tip body: TE 1 on 4 B4 elements, 3 modes, 3 spin points to 10 rad/s.
const SMALL_TIP: &str = r#"{"boom":{"length_m":1.0,"section":{"kind":"rectangle","width_m":0.01,"height_m":0.005}},"tip_load":{"mass_ratio":1.0},"model":{"expansion":{"order":1},"elements":{"count":4}},"spin":{"from_rad_s":0,"to_rad_s":10,"steps":3},"output":{"modes":3}}"#;

/// Reads one `.vtu` with both readers and prints what they found as JSON.
const READ: &str = r#"
import json, sys
import meshio
import vtk
from vtk.util.numpy_support import vtk_to_numpy
path = sys.argv[1]
r = vtk.vtkXMLUnstructuredGridReader()
r.SetFileName(path)
r.Update()
g = r.GetOutput()
pd, fd = g.GetPointData(), g.GetFieldData()
re = vtk_to_numpy(pd.GetArray("displacement_re"))
im = vtk_to_numpy(pd.GetArray("displacement_im"))
m = meshio.read(path)
print(json.dumps({
    "vtk_points": g.GetNumberOfPoints(),
    "vtk_cells": g.GetNumberOfCells(),
    "vtk_cell_types": sorted({g.GetCellType(i) for i in range(g.GetNumberOfCells())}),
    "vtk_re_shape": list(re.shape),
    "vtk_im_shape": list(im.shape),
    "vtk_max_modulus": float(((re**2 + im**2).sum(axis=1) ** 0.5).max()),
    "vtk_frequency_hz": float(fd.GetArray("frequency_hz").GetValue(0)),
    "vtk_spin_rad_s": float(fd.GetArray("spin_rad_s").GetValue(0)),
    "vtk_errors": r.GetErrorCode(),
    "meshio_points": int(m.points.shape[0]),
    "meshio_quads": int(sum(len(c.data) for c in m.cells if c.type == "quad")),
    "meshio_point_data": sorted(m.point_data.keys()),
    "meshio_parts": sorted({int(v) for v in m.cell_data["part"][0]}),
    "meshio_booms": sorted({int(v) for v in m.cell_data["boom"][0]}) if "boom" in m.cell_data else None,
    "vtk_coupled": int(fd.GetArray("coupled_satellite").GetValue(0)),
}))
"#;

fn readers_available() -> bool {
    let ok = Command::new("python3")
        .args(["-c", "import vtk, meshio"])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .map(|s| s.success())
        .unwrap_or(false);
    if !ok && std::env::var("BOOMCUF_REQUIRE_VTK").as_deref() == Ok("1") {
        panic!("BOOMCUF_REQUIRE_VTK=1 but python3 cannot import vtk and meshio");
    }
    ok
}

#[test]
fn analyze_writes_plots_and_vtk_files_that_vtk_and_meshio_read() {
    let dir = tempfile::tempdir().expect("tempdir");
    let request = dir.path().join("request.json");
    std::fs::write(&request, SMALL_TIP).expect("request");
    let (plots, vtk) = (dir.path().join("plots"), dir.path().join("vtk"));
    let out = Command::new(env!("CARGO_BIN_EXE_boomcuf"))
        .arg("analyze")
        .arg(&request)
        .arg("--plots")
        .arg(&plots)
        .arg("--vtk")
        .arg(&vtk)
        .stdin(Stdio::null())
        .output()
        .expect("run boomcuf analyze");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let result: serde_json::Value = serde_json::from_slice(&out.stdout).expect("result JSON");
    assert!(
        result["mode_shapes"]
            .as_array()
            .is_some_and(|a| a.is_empty()),
        "the printed result is the same with or without --vtk"
    );

    // The plots.
    for name in [
        "campbell.svg",
        "campbell-rpm.svg",
        "campbell.csv",
        "campbell-inertial.svg",
        "campbell-inertial.csv",
    ] {
        assert!(plots.join(name).is_file(), "{name}");
    }
    let inertial = std::fs::read_to_string(plots.join("campbell-inertial.svg")).expect("svg");
    assert!(
        inertial.contains("inertial frame"),
        "the file says its frame"
    );
    let svg = std::fs::read_to_string(plots.join("campbell.svg")).expect("svg");
    assert!(svg.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\""));
    assert_eq!(svg.matches("class=\"branch\"").count(), 3);
    let csv = std::fs::read_to_string(plots.join("campbell.csv")).expect("csv");
    assert_eq!(csv.lines().count(), 1 + 3 * 3);

    // The VTK files: every mode at the first and the last spin rate, and the collections.
    let mut names: Vec<String> = std::fs::read_dir(&vtk)
        .expect("vtk dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "mode-01-spin-0rad_s.vtu",
            "mode-01-spin-10rad_s.vtu",
            "mode-01.pvd",
            "mode-02-spin-0rad_s.vtu",
            "mode-02-spin-10rad_s.vtu",
            "mode-02.pvd",
            "mode-03-spin-0rad_s.vtu",
            "mode-03-spin-10rad_s.vtu",
            "mode-03.pvd",
            "spin-0rad_s.pvd",
            "spin-10rad_s.pvd",
        ]
    );
    // One mode over the spin rates (its time the spin rate), every mode at one spin rate (its
    // time the mode index), each naming files that are there.
    assert_eq!(
        collection(&vtk, "mode-02.pvd"),
        [
            (0.0, "mode-02-spin-0rad_s.vtu".to_string()),
            (10.0, "mode-02-spin-10rad_s.vtu".to_string())
        ]
    );
    let at_ten = collection(&vtk, "spin-10rad_s.pvd");
    assert_eq!(
        at_ten.iter().map(|(t, _)| *t).collect::<Vec<_>>(),
        [1.0, 2.0, 3.0]
    );
    if !readers_available() {
        eprintln!("skipped the reader check: python3 cannot import vtk and meshio (pip install vtk meshio)");
        return;
    }
    let f1 = result["spin_points"][2]["modes"][0]["frequency_hz"]
        .as_f64()
        .expect("f");
    let got = read(&vtk.join("mode-01-spin-10rad_s.vtu"));
    // 41 x 13 boom points and 8 tip corners; 40 x 12 boom quads and 6 tip faces.
    let (points, cells) = (41 * 13 + 8, 40 * 12 + 6);
    assert_eq!(got["vtk_errors"], 0, "{got}");
    assert_eq!(got["vtk_points"], points, "{got}");
    assert_eq!(got["vtk_cells"], cells, "{got}");
    assert_eq!(
        got["vtk_cell_types"],
        serde_json::json!([9]),
        "VTK_QUAD only: {got}"
    );
    assert_eq!(got["vtk_re_shape"], serde_json::json!([points, 3]));
    assert_eq!(got["vtk_im_shape"], serde_json::json!([points, 3]));
    // Normalized: the largest displacement modulus is 1 (to the ASCII round trip).
    let max = got["vtk_max_modulus"].as_f64().expect("max");
    assert!((max - 1.0).abs() < 1e-12, "{got}");
    assert_eq!(got["vtk_spin_rad_s"], 10.0);
    // The mode shapes are solved on a basis anchored at 10 rad/s, the sweep's on one
    // anchored at the first rate: the same frequency to the basis' accuracy.
    let f = got["vtk_frequency_hz"].as_f64().expect("f");
    assert!(
        (f / f1 - 1.0).abs() < 1e-6,
        "{f} Hz against the sweep's {f1} Hz"
    );
    assert_eq!(got["meshio_points"], points);
    assert_eq!(got["meshio_quads"], cells);
    assert_eq!(
        got["meshio_point_data"],
        serde_json::json!(["displacement_im", "displacement_modulus", "displacement_re"])
    );
    assert_eq!(got["meshio_parts"], serde_json::json!([0, 1]));
}

/// A satellite's coupled mode shapes: `--vtk` writes `satellite-mode-*` files beside the
/// clamped boom's, and both readers find every part (booms, tip bodies, the hub's box), the
/// boom of each cell, and the coupled frequency of the sweep.
#[test]
fn analyze_writes_the_coupled_satellites_mode_shapes() {
    let dir = tempfile::tempdir().expect("tempdir");
    let preset = Command::new(env!("CARGO_BIN_EXE_boomcuf"))
        .args(["preset", "cubesat", "--booms", "2", "--spin", "0,10"])
        .output()
        .expect("run boomcuf preset");
    assert!(preset.status.success());
    let mut req: serde_json::Value = serde_json::from_slice(&preset.stdout).expect("preset");
    req["output"]["modes"] = 3.into();
    let request = dir.path().join("request.json");
    std::fs::write(&request, req.to_string()).expect("request");
    let vtk = dir.path().join("vtk");
    let out = Command::new(env!("CARGO_BIN_EXE_boomcuf"))
        .arg("analyze")
        .arg(&request)
        .arg("--vtk")
        .arg(&vtk)
        .stdin(Stdio::null())
        .output()
        .expect("run boomcuf analyze");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let result: serde_json::Value = serde_json::from_slice(&out.stdout).expect("result JSON");
    let mut names: Vec<String> = std::fs::read_dir(&vtk)
        .expect("vtk dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("satellite-") && n.ends_with(".vtu"))
        .collect();
    names.sort();
    // Three boom modes at both rates, and the nutation and tilt where the hub spins.
    assert_eq!(
        names,
        [
            "satellite-mode-01-spin-0rad_s.vtu",
            "satellite-mode-01-spin-10rad_s.vtu",
            "satellite-mode-02-spin-0rad_s.vtu",
            "satellite-mode-02-spin-10rad_s.vtu",
            "satellite-mode-03-spin-0rad_s.vtu",
            "satellite-mode-03-spin-10rad_s.vtu",
            "satellite-mode-04-spin-10rad_s.vtu",
            "satellite-mode-05-spin-10rad_s.vtu",
        ]
    );
    // The coupled modes' collections beside the clamped boom's.
    assert_eq!(
        collection(&vtk, "satellite-spin-10rad_s.pvd").len(),
        5,
        "every coupled mode at 10 rad/s"
    );
    assert_eq!(collection(&vtk, "satellite-mode-04.pvd").len(), 1);
    if !readers_available() {
        eprintln!("skipped the reader check: python3 cannot import vtk and meshio (pip install vtk meshio)");
        return;
    }
    let got = read(&vtk.join("satellite-mode-01-spin-10rad_s.vtu"));
    // Two booms of 41 x 13 points with a sensor box each, and the hub's box.
    let (points, cells) = (2 * (41 * 13 + 8) + 8, 2 * (40 * 12 + 6) + 6);
    assert_eq!(got["vtk_errors"], 0, "{got}");
    assert_eq!(got["vtk_points"], points, "{got}");
    assert_eq!(got["vtk_cells"], cells, "{got}");
    assert_eq!(got["meshio_points"], points);
    assert_eq!(got["meshio_parts"], serde_json::json!([0, 1, 2]), "{got}");
    assert_eq!(got["meshio_booms"], serde_json::json!([-1, 0, 1]), "{got}");
    assert_eq!(got["vtk_coupled"], 1);
    let max = got["vtk_max_modulus"].as_f64().expect("max");
    assert!((max - 1.0).abs() < 1e-12, "{got}");
    let f1 = result["satellite"]["spin_points"][1]["modes"][0]["frequency_hz"]
        .as_f64()
        .expect("f");
    let f = got["vtk_frequency_hz"].as_f64().expect("f");
    assert!(
        (f / f1 - 1.0).abs() < 1e-6,
        "{f} Hz against the sweep's {f1} Hz"
    );
}

/// The `(timestep, file)` entries of a `.pvd` collection in `dir`, each file checked to exist.
fn collection(dir: &Path, name: &str) -> Vec<(f64, String)> {
    let text = std::fs::read_to_string(dir.join(name)).expect("the collection");
    assert!(text.contains("<VTKFile type=\"Collection\""), "{text}");
    let attr = |line: &str, key: &str| -> String {
        let start = line.find(&format!("{key}=\"")).expect("attribute") + key.len() + 2;
        let end = line[start..].find('"').expect("closing quote") + start;
        line[start..end].to_string()
    };
    text.lines()
        .filter(|l| l.starts_with("<DataSet "))
        .map(|l| {
            let file = attr(l, "file");
            assert!(
                dir.join(&file).is_file(),
                "{name} names {file}, which is not there"
            );
            (attr(l, "timestep").parse().expect("a number"), file)
        })
        .collect()
}

fn read(path: &Path) -> serde_json::Value {
    let out = Command::new("python3")
        .args(["-c", READ])
        .arg(path)
        .stdin(Stdio::null())
        .output()
        .expect("run python3");
    assert!(
        out.status.success(),
        "the readers failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON from the reader script")
}

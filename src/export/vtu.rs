//! Mode shapes as VTK XML UnstructuredGrid files (`.vtu`, ASCII), which ParaView, VisIt and
//! the Python `vtk` and `meshio` packages read (checked with both in
//! `tests/export_vtu.rs`).
//!
//! One file holds one mode at one spin rate: the boom's mid-surface quadrilaterals and the
//! tip body's six faces (VTK_QUAD, cell type 9), in the boom frame [m] (docs/theory.md
//! section 8); for a coupled satellite (`ModeShapeSet::model` `satellite`), every boom and
//! tip body and the hub's box in the satellite frame, with
//!
//! * point data `displacement_re`, `displacement_im` (3 components each: the displacement at
//!   time t is `Re((re + i im) e^{i w t})`, normalized so that the largest modulus is 1) and
//!   `displacement_modulus` (`|re + i im|` per point, for colouring);
//! * cell data `part` (0 boom, 1 tip body, 2 the hub of a coupled satellite) and, for a
//!   coupled satellite, `boom` (the boom of each boom and tip cell, 0-based; -1 on the hub);
//! * field data `frequency_hz`, `spin_rad_s`, `mode_index` (one value each), and
//!   `coupled_satellite` (1: the coupled satellite, satellite frame; 0: the clamped boom).
//!
//! In ParaView: "Warp By Vector" on `displacement_re` shows the shape at phase 0. Beside the
//! files, `.pvd` collections ([`pvd_collection`]) group one mode over the spin rates (its
//! time the spin rate) and every mode at one spin rate (its time the mode index).

use crate::analysis::result::{ModeShape, SurfaceMesh};
use std::fmt::Write as _;

/// VTK's cell type of a linear quadrilateral.
const VTK_QUAD: u8 = 9;

/// Why a mesh and a mode do not fit together.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VtuError {
    #[error("the mode has {values} {part} displacements for {points} mesh points")]
    Length {
        part: &'static str,
        values: usize,
        points: usize,
    },
    #[error("a {part} quadrilateral refers to point {index} of {points}")]
    Index {
        part: &'static str,
        index: usize,
        points: usize,
    },
}

/// The `.vtu` text of `mode` on `mesh` at `spin_rad_s`.
pub fn mode_vtu(mesh: &SurfaceMesh, mode: &ModeShape, spin_rad_s: f64) -> Result<String, VtuError> {
    check(mesh, mode)?;
    let nb = mesh.boom_points_m.len();
    let nt = mesh.tip_points_m.len();
    let points: Vec<[f64; 3]> = mesh
        .boom_points_m
        .iter()
        .chain(&mesh.tip_points_m)
        .chain(&mesh.hub_points_m)
        .copied()
        .collect();
    let cells: Vec<[usize; 4]> = mesh
        .boom_quads
        .iter()
        .copied()
        .chain(mesh.tip_quads.iter().map(|q| q.map(|i| i + nb)))
        .chain(mesh.hub_quads.iter().map(|q| q.map(|i| i + nb + nt)))
        .collect();
    let re: Vec<[f64; 3]> = mode
        .boom_re
        .iter()
        .chain(&mode.tip_re)
        .chain(&mode.hub_re)
        .copied()
        .collect();
    let im: Vec<[f64; 3]> = mode
        .boom_im
        .iter()
        .chain(&mode.tip_im)
        .chain(&mode.hub_im)
        .copied()
        .collect();
    let coupled = !mesh.hub_quads.is_empty() || !mesh.boom_of_quad.is_empty();
    let mut out = String::with_capacity(120 * points.len() + 40 * cells.len());
    out.push_str(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<UnstructuredGrid>\n",
    );
    field_data(&mut out, mode, spin_rad_s, coupled);
    let _ = writeln!(
        out,
        "<Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">",
        points.len(),
        cells.len()
    );
    point_data(&mut out, &re, &im);
    cell_data(&mut out, mesh, cells.len(), coupled);
    geometry(&mut out, &points, &cells);
    out.push_str("</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    Ok(out)
}

/// The file's `FieldData`: the mode's frequency, the spin rate, the mode's index, and whether
/// the mesh is of the coupled satellite.
fn field_data(out: &mut String, mode: &ModeShape, spin_rad_s: f64, coupled: bool) {
    out.push_str("<FieldData>\n");
    scalar_field(
        out,
        "frequency_hz",
        "Float64",
        &mode.frequency_hz.to_string(),
    );
    scalar_field(out, "spin_rad_s", "Float64", &spin_rad_s.to_string());
    scalar_field(out, "mode_index", "Int64", &mode.index.to_string());
    scalar_field(
        out,
        "coupled_satellite",
        "Int64",
        if coupled { "1" } else { "0" },
    );
    out.push_str("</FieldData>\n");
}

/// The `PointData`: the displacement's real and imaginary parts and its modulus per point.
fn point_data(out: &mut String, re: &[[f64; 3]], im: &[[f64; 3]]) {
    out.push_str("<PointData Vectors=\"displacement_re\">\n");
    vectors(out, "displacement_re", re);
    vectors(out, "displacement_im", im);
    out.push_str("<DataArray type=\"Float64\" Name=\"displacement_modulus\" format=\"ascii\">\n");
    for (a, b) in re.iter().zip(im) {
        let m = (0..3)
            .map(|c| a[c] * a[c] + b[c] * b[c])
            .sum::<f64>()
            .sqrt();
        let _ = writeln!(out, "{m}");
    }
    out.push_str("</DataArray>\n</PointData>\n");
}

/// The `CellData` of the `n_cells` quads (boom, tip body, hub in that order): the part, and
/// on a coupled mesh the boom of each quad (`-1` for the hub's).
fn cell_data(out: &mut String, mesh: &SurfaceMesh, n_cells: usize, coupled: bool) {
    out.push_str(
        "<CellData Scalars=\"part\">\n<DataArray type=\"UInt8\" Name=\"part\" format=\"ascii\">\n",
    );
    let (n_boom, n_tip) = (mesh.boom_quads.len(), mesh.tip_quads.len());
    for c in 0..n_cells {
        out.push_str(if c < n_boom {
            "0\n"
        } else if c < n_boom + n_tip {
            "1\n"
        } else {
            "2\n"
        });
    }
    out.push_str("</DataArray>\n");
    if coupled {
        out.push_str("<DataArray type=\"Int64\" Name=\"boom\" format=\"ascii\">\n");
        for c in 0..n_cells {
            let boom = if c < n_boom {
                mesh.boom_of_quad.get(c).map(|&b| b as i64)
            } else if c < n_boom + n_tip {
                mesh.boom_of_tip_quad.get(c - n_boom).map(|&b| b as i64)
            } else {
                None
            };
            let _ = writeln!(out, "{}", boom.unwrap_or(-1));
        }
        out.push_str("</DataArray>\n");
    }
    out.push_str("</CellData>\n");
}

/// The `Points` and the `Cells` (VTK quads).
fn geometry(out: &mut String, points: &[[f64; 3]], cells: &[[usize; 4]]) {
    out.push_str("<Points>\n");
    vectors(out, "points_m", points);
    out.push_str("</Points>\n<Cells>\n");
    out.push_str("<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
    for q in cells {
        let _ = writeln!(out, "{} {} {} {}", q[0], q[1], q[2], q[3]);
    }
    out.push_str("</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    for c in 1..=cells.len() {
        let _ = writeln!(out, "{}", 4 * c);
    }
    out.push_str("</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
    for _ in cells {
        let _ = writeln!(out, "{VTK_QUAD}");
    }
    out.push_str("</DataArray>\n</Cells>\n");
}

/// A file name for mode `k` at `spin_rad_s`: `mode-03-spin-12.5rad_s.vtu`.
pub fn file_name(k: usize, spin_rad_s: f64) -> String {
    format!("mode-{k:02}-spin-{spin_rad_s}rad_s.vtu")
}

/// The collection of one mode over the spin rates: `mode-03.pvd`.
pub fn mode_collection_name(k: usize) -> String {
    format!("mode-{k:02}.pvd")
}

/// The collection of every mode at one spin rate: `spin-12.5rad_s.pvd`.
pub fn spin_collection_name(spin_rad_s: f64) -> String {
    format!("spin-{spin_rad_s}rad_s.pvd")
}

/// A ParaView collection (`.pvd`) of `.vtu` files, each at its "time" `timestep`: for one
/// mode over the spin rates the time is the spin rate [rad/s] (ParaView's time slider then
/// steps through the Campbell sweep), for every mode at one spin rate it is the mode's
/// index. `files` are names relative to the collection's directory; `&`, `<`, `>` and `"`
/// are escaped.
pub fn pvd_collection(files: &[(f64, String)]) -> String {
    let mut out = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" \
         byte_order=\"LittleEndian\">\n<Collection>\n",
    );
    for (timestep, file) in files {
        let file = file
            .replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;")
            .replace('"', "&quot;");
        let _ = writeln!(
            out,
            "<DataSet timestep=\"{timestep}\" group=\"\" part=\"0\" file=\"{file}\"/>"
        );
    }
    out.push_str("</Collection>\n</VTKFile>\n");
    out
}

fn check(mesh: &SurfaceMesh, mode: &ModeShape) -> Result<(), VtuError> {
    let parts = [
        (
            "boom",
            &mesh.boom_points_m,
            &mesh.boom_quads,
            &mode.boom_re,
            &mode.boom_im,
        ),
        (
            "tip",
            &mesh.tip_points_m,
            &mesh.tip_quads,
            &mode.tip_re,
            &mode.tip_im,
        ),
        (
            "hub",
            &mesh.hub_points_m,
            &mesh.hub_quads,
            &mode.hub_re,
            &mode.hub_im,
        ),
    ];
    for (part, points, quads, re, im) in parts {
        for values in [re.len(), im.len()] {
            if values != points.len() {
                return Err(VtuError::Length {
                    part,
                    values,
                    points: points.len(),
                });
            }
        }
        if let Some(&index) = quads.iter().flatten().find(|&&i| i >= points.len()) {
            return Err(VtuError::Index {
                part,
                index,
                points: points.len(),
            });
        }
    }
    Ok(())
}

fn scalar_field(out: &mut String, name: &str, ty: &str, value: &str) {
    let _ = writeln!(
        out,
        "<DataArray type=\"{ty}\" Name=\"{name}\" NumberOfTuples=\"1\" format=\"ascii\">{value}</DataArray>"
    );
}

fn vectors(out: &mut String, name: &str, values: &[[f64; 3]]) {
    let _ = writeln!(
        out,
        "<DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"3\" format=\"ascii\">"
    );
    for v in values {
        let _ = writeln!(out, "{} {} {}", v[0], v[1], v[2]);
    }
    out.push_str("</DataArray>\n");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_collection_lists_its_files_at_their_times() {
        let text = pvd_collection(&[
            (0.0, file_name(1, 0.0)),
            (12.5, file_name(1, 12.5)),
            (1.0, "a&b.vtu".into()),
        ]);
        assert!(text.starts_with("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\""));
        assert!(text.contains(
            "<DataSet timestep=\"12.5\" group=\"\" part=\"0\" file=\"mode-01-spin-12.5rad_s.vtu\"/>"
        ));
        assert!(text.contains("file=\"a&amp;b.vtu\""));
        assert_eq!(text.matches("<DataSet ").count(), 3);
        assert!(text.ends_with("</Collection>\n</VTKFile>\n"));
        assert_eq!(mode_collection_name(3), "mode-03.pvd");
        assert_eq!(spin_collection_name(12.5), "spin-12.5rad_s.pvd");
    }

    fn square() -> (SurfaceMesh, ModeShape) {
        let mesh = SurfaceMesh {
            boom_points_m: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
            ],
            boom_quads: vec![[0, 1, 2, 3]],
            tip_points_m: vec![
                [0.0, 1.0, 0.0],
                [1.0, 1.0, 0.0],
                [1.0, 2.0, 0.0],
                [0.0, 2.0, 0.0],
            ],
            tip_quads: vec![[0, 1, 2, 3]],
            hub_points_m: Vec::new(),
            hub_quads: Vec::new(),
            boom_of_quad: Vec::new(),
            boom_of_tip_quad: Vec::new(),
        };
        let mode = ModeShape {
            index: 2,
            frequency_hz: 1.5,
            label: "bending-z 1".into(),
            boom_re: vec![[0.0, 0.0, 0.5]; 4],
            boom_im: vec![[0.0, 0.0, 0.0]; 4],
            tip_re: vec![[0.0, 0.0, 1.0]; 4],
            tip_im: vec![[0.0, 0.1, 0.0]; 4],
            hub_re: Vec::new(),
            hub_im: Vec::new(),
        };
        (mesh, mode)
    }

    #[test]
    fn the_tip_cells_are_offset_and_tagged() {
        let (mesh, mode) = square();
        let text = mode_vtu(&mesh, &mode, 4.0).expect("fits");
        assert!(text.contains("NumberOfPoints=\"8\" NumberOfCells=\"2\""));
        assert!(text.contains("\n4 5 6 7\n"), "{text}");
        assert!(text.contains("Name=\"frequency_hz\" NumberOfTuples=\"1\" format=\"ascii\">1.5<"));
        assert!(text.contains("Name=\"part\" format=\"ascii\">\n0\n1\n"));
        // |(0, 0, 1) + i (0, 0.1, 0)|
        assert!(text.contains(&format!("\n{}\n", (1.0f64 + 0.01).sqrt())));
        assert_eq!(file_name(3, 12.5), "mode-03-spin-12.5rad_s.vtu");
    }

    #[test]
    fn mismatched_meshes_are_refused() {
        let (mesh, mut mode) = square();
        mode.tip_im.pop();
        assert!(matches!(
            mode_vtu(&mesh, &mode, 0.0),
            Err(VtuError::Length { part: "tip", .. })
        ));
        let (mut mesh, mode) = square();
        mesh.boom_quads[0][2] = 9;
        assert!(matches!(
            mode_vtu(&mesh, &mode, 0.0),
            Err(VtuError::Index {
                part: "boom",
                index: 9,
                ..
            })
        ));
    }
}

//! The `.inp` text: the model (nodes, elements, sets, materials, sections, clamp), shared by all
//! spin rates, and the steps of each rate.

use super::mesh::{Mesh, Tip};
use super::options::{DeckOptions, ElementFamily, Plan};
use super::rigid::RigidJoint;
use super::section::Section;
use super::{DeckFile, MeshFacts};
use crate::analysis::request::{AnalysisRequest, SectionInput};
use std::fmt::Write as _;

/// One deck per spin rate of `plan`: a header line, `model`, the steps.
pub(super) fn deck_files(
    req: &AnalysisRequest,
    opts: &DeckOptions,
    plan: &Plan,
    model: &str,
    rigid_joint: Option<RigidJoint>,
) -> Vec<DeckFile> {
    let rates = &plan.spin_rates_rad_s;
    let axis = unit_axis(req.hub.spin_axis);
    let width = rates.len().saturating_sub(1).to_string().len();
    let coriolis = req.model.coriolis;
    rates
        .iter()
        .enumerate()
        .map(|(k, &w)| {
            let complex_modes = if w > 0.0 && coriolis { plan.modes } else { 0 };
            let mut inp = String::with_capacity(model.len() + 1024);
            let _ = writeln!(
                inp,
                "** boomcuf {} export calculix: spin rate {} rad/s ({} of {})",
                crate::analysis::SOLVER_VERSION,
                w,
                k + 1,
                rates.len()
            );
            inp.push_str(model);
            inp.push_str(&steps_text(
                w,
                axis,
                plan.basis_modes,
                complex_modes,
                opts,
                rigid_joint.is_some(),
            ));
            DeckFile {
                job_name: format!("{}_{:0width$}", opts.job_name, k),
                spin_rad_s: w,
                inp,
                frequency_modes: plan.basis_modes,
                complex_modes,
                rigid_joint: rigid_joint.clone(),
            }
        })
        .collect()
}

fn unit_axis(a: [f64; 3]) -> [f64; 3] {
    let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    [a[0] / n, a[1] / n, a[2] / n]
}

/// Nodes, elements, sets, materials, sections and the clamp: everything but the steps.
pub(super) fn model_text(
    req: &AnalysisRequest,
    opts: &DeckOptions,
    section: &Section,
    mesh: &Mesh,
    facts: &MeshFacts,
    tip: Option<&Tip>,
) -> String {
    let mut out = String::with_capacity(mesh.nodes.len() * 64 + mesh.boom_elements.len() * 120);
    push_header(&mut out, req, facts, tip);
    push_mesh(&mut out, mesh);
    push_materials(&mut out, req, opts, section, tip);
    let dofs = if opts.element == ElementFamily::Shell {
        6
    } else {
        3
    };
    let _ = writeln!(out, "*BOUNDARY\nROOT,1,{dofs}");
    out
}

/// The comment lines on the boom, mesh and tip body, and `*HEADING`.
fn push_header(out: &mut String, req: &AnalysisRequest, facts: &MeshFacts, tip: Option<&Tip>) {
    let kind = match req.boom.section {
        SectionInput::OpenArc { .. } => "open arc",
        SectionInput::ClosedTube { .. } => "closed tube",
        SectionInput::Rectangle { .. } => "rectangle",
    };
    let _ =
        writeln!(
        out,
        "** boom: {kind}, L = {} m, area = {} m^2, boom mass = {} kg, r0 = {} m, spin axis = {:?}",
        req.boom.length_m, facts.area_m2, facts.boom_mass_kg, facts.base_radius_m, req.hub.spin_axis
    );
    let _ = writeln!(
        out,
        "** mesh: {} {} elements ({} along x {} across{}), {} boom nodes; elements along {:.4e} .. {:.4e} m",
        facts.boom_elements,
        facts.element_type,
        facts.counts.along,
        facts.counts.across,
        if facts.counts.through > 0 {
            format!(" x {} through", facts.counts.through)
        } else {
            String::new()
        },
        facts.boom_nodes,
        facts.shortest_along_m,
        facts.longest_along_m
    );
    if let Some(t) = tip {
        let _ = writeln!(
            out,
            "** tip body: mass = {} kg, edges (y, x, z) = {:?} m, centre = {:?} m, inertia about centre (x, y, z) = {:?} kg m^2",
            t.mass_kg, t.edges_yxz_m, t.centre_m, t.inertia_kg_m2
        );
    }
    out.push_str("*HEADING\nboomcuf cross-check deck (see docs/calculix.md)\n");
}

/// Nodes, elements, element and node sets, and the tip body's `*RIGID BODY`.
fn push_mesh(out: &mut String, mesh: &Mesh) {
    out.push_str("*NODE, NSET=NALL\n");
    for (k, p) in mesh.nodes.iter().enumerate() {
        let _ = writeln!(out, "{},{},{},{}", k + 1, num(p[0]), num(p[1]), num(p[2]));
    }
    let _ = writeln!(out, "*ELEMENT, TYPE={}, ELSET=BOOM", mesh.boom_type);
    push_elements(out, 1, &mesh.boom_elements);
    if !mesh.tip_elements.is_empty() {
        out.push_str("*ELEMENT, TYPE=C3D20R, ELSET=TIPBLOCK\n");
        push_elements(out, mesh.boom_elements.len() + 1, &mesh.tip_elements);
        out.push_str("*ELSET, ELSET=EALL\nBOOM,TIPBLOCK\n");
    } else {
        out.push_str("*ELSET, ELSET=EALL\nBOOM\n");
    }
    out.push_str("*NSET, NSET=ROOT\n");
    push_id_list(out, &mesh.root);
    if let (Some(rf), Some(rt)) = (mesh.ref_node, mesh.rot_node) {
        out.push_str("*NSET, NSET=TIPRIGID\n");
        push_id_list(out, &mesh.rigid);
        out.push_str("*NSET, NSET=TIPREF\n");
        push_id_list(out, &[rf]);
        let _ = writeln!(
            out,
            "*RIGID BODY, NSET=TIPRIGID, REF NODE={rf}, ROT NODE={rt}"
        );
    }
}

/// The boom's material and section, and the tip block's.
fn push_materials(
    out: &mut String,
    req: &AnalysisRequest,
    opts: &DeckOptions,
    section: &Section,
    tip: Option<&Tip>,
) {
    let mat = &req.material;
    out.push_str("*MATERIAL, NAME=BOOM_MATERIAL\n*ELASTIC\n");
    let _ = writeln!(out, "{},{}", num(mat.youngs_modulus_pa), mat.poisson_ratio);
    let _ = writeln!(out, "*DENSITY\n{}", num(mat.density_kg_m3));
    match section.thickness_m() {
        Some(h) if opts.element == ElementFamily::Shell => {
            let _ = writeln!(
                out,
                "*SHELL SECTION, ELSET=BOOM, MATERIAL=BOOM_MATERIAL\n{}",
                num(h)
            );
        }
        _ => out.push_str("*SOLID SECTION, ELSET=BOOM, MATERIAL=BOOM_MATERIAL\n"),
    }
    if let Some(t) = tip {
        let [ly, lx, lz] = t.edges_yxz_m;
        let rho = t.mass_kg / (ly * lx * lz);
        let factor = opts.tip_block_stiffness_factor;
        out.push_str("*MATERIAL, NAME=TIP_MATERIAL\n*ELASTIC\n");
        // Poisson's ratio 0: the rigid face then holds back no lateral contraction.
        let _ = writeln!(out, "{},0.", num(factor * mat.youngs_modulus_pa));
        let _ = writeln!(out, "*DENSITY\n{}", num(rho));
        out.push_str("*SOLID SECTION, ELSET=TIPBLOCK, MATERIAL=TIP_MATERIAL\n");
    }
}

/// The steps at one spin rate: with spin, the static centrifugal step, the perturbed
/// `*FREQUENCY` step and (`complex_modes > 0`) the Coriolis step; without, a plain `*FREQUENCY`.
fn steps_text(
    spin_rad_s: f64,
    axis: [f64; 3],
    basis: usize,
    complex_modes: usize,
    opts: &DeckOptions,
    print_joint_forces: bool,
) -> String {
    let mut out = String::new();
    let frd = if opts.mode_shapes_to_frd {
        "*NODE FILE\nU\n"
    } else {
        ""
    };
    if spin_rad_s > 0.0 {
        out.push_str(
            "** centrifugal prestress: linear static step (no NLGEOM)\n*STEP\n*STATIC\n*DLOAD\n",
        );
        let _ = writeln!(
            out,
            "EALL,CENTRIF,{},0.,0.,0.,{},{},{}",
            num(spin_rad_s * spin_rad_s),
            num(axis[0]),
            num(axis[1]),
            num(axis[2])
        );
        if print_joint_forces {
            out.push_str("** the rigid joint's constraint forces, for rigid_joint_stiffness (docs/calculix.md)\n*NODE PRINT, NSET=TIPRIGID\nRF\n");
        }
        out.push_str("*END STEP\n");
        out.push_str(
            "** undamped modes about the prestressed state: stress stiffness and spin softening\n",
        );
        let _ = writeln!(
            out,
            "*STEP, PERTURBATION\n*FREQUENCY, STORAGE=YES\n{basis}\n{frd}*END STEP"
        );
        if complex_modes > 0 {
            out.push_str("** gyroscopic (Coriolis) frequencies, rotating frame\n");
            let _ = writeln!(
                out,
                "*STEP, PERTURBATION\n*COMPLEX FREQUENCY, CORIOLIS\n{complex_modes}\n*END STEP"
            );
        }
    } else {
        let _ = writeln!(out, "*STEP\n*FREQUENCY\n{basis}\n{frd}*END STEP");
    }
    out
}

fn push_id_list(out: &mut String, ids: &[usize]) {
    for chunk in ids.chunks(16) {
        let line: Vec<String> = chunk.iter().map(|i| i.to_string()).collect();
        out.push_str(&line.join(","));
        out.push_str(",\n");
    }
}

fn push_elements(out: &mut String, first_id: usize, elements: &[Vec<usize>]) {
    for (k, el) in elements.iter().enumerate() {
        let _ = write!(out, "{}", first_id + k);
        for (j, n) in el.iter().enumerate() {
            // ccx reads at most 16 entries per line; continue after the 15th node.
            if j == 15 {
                out.push_str(",\n");
                let _ = write!(out, "{n}");
            } else {
                let _ = write!(out, ",{n}");
            }
        }
        out.push('\n');
    }
}

/// A number as the decks write it (13 significant digits, exponent form).
pub(super) fn num(v: f64) -> String {
    format!("{v:.12e}")
}
